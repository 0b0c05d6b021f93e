"""The drilling-system SSP in the other SSP hosts, with the real hosts: libcosim (libcosimpy) and Ecos
(ecospy) on DrillingSystem_osp.ssp, OMSimulator on both forms when a binary is given (env OMSIMULATOR).
Each run: no warning, no error, our master's Jacobi run of the same file, and the monolithic truth
within the coupling error (ssp_hosts.TRUTH_BIT_SPEED_RMS).  The same with a z_torque TopDrive tuned by
``drillstring tune --ssp-set``; and the DrillingSystem FMU alone in OMSimulator against fmpy."""

from __future__ import annotations

import os
import re
import subprocess
import zipfile

import numpy as np
import pytest

from drillstring.cosim import ssp, ssp_hosts
from drillstring.studies import system
from shared_build import native_fmu, shared_build

T_END = 20.0
OMSIMULATOR = os.environ.get("OMSIMULATOR")
needs_omsimulator = pytest.mark.skipif(
    not OMSIMULATOR, reason="OMSimulator is not installable from the package registries (its package downloads "
    "its binaries at install time); build it from source (docs/ssp.md) and set OMSIMULATOR=/path/to/OMSimulator")


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    """The SSP of the session's build (shared_build.py) in both forms, and its host references."""
    build = shared_build(tmp_path_factory)
    out, paths = build["fmus"], build["paths"]
    path = out.parent / "DrillingSystem.ssp"
    assert path in paths and ssp.osp_path(path) in paths
    return {"ssp": path, "osp": ssp.osp_path(path), "refs": system.host_references(path, t_end=T_END)}


def _unpacked(ssp_path, folder) -> dict:
    """{component: its FMU} copied out of an SSP's resources/ into ``folder``."""
    fmus = {c: str(folder / f"{c}.fmu") for c in ssp.COMPONENTS}
    with zipfile.ZipFile(ssp_path) as z:
        for c in ssp.COMPONENTS:
            with open(fmus[c], "wb") as f:
                f.write(z.read(f"resources/{c}.fmu"))
    return fmus


def _check_run(run, refs, host, min_ptp=10.0):
    n = int(round(T_END / refs["step"]))
    assert (run.warnings, run.errors) == (0, 0), run.log[-3000:]
    assert run.bit_speed.shape == (n,)
    assert np.max(np.abs(run.time - refs["step"] * np.arange(1, n + 1))) < 1e-9
    assert np.ptp(run.bit_speed) > min_ptp       # the bit sticks and slips (z_torque: spins up): a real comparison
    assert np.max(np.abs(run.bit_speed - refs["master"])) <= ssp_hosts.MASTER_BIT_SPEED_MAX[host]
    assert np.sqrt(np.mean((run.bit_speed - refs["truth"]) ** 2)) < ssp_hosts.TRUTH_BIT_SPEED_RMS


@pytest.mark.parametrize("host", ["libcosim", "ecos"])
def test_libcosim_and_ecos_run_the_osp_form_as_our_master_does(built, host):
    _check_run(ssp_hosts.run_in_python(host, built["osp"], T_END), built["refs"], host)


@pytest.mark.parametrize("host", ["libcosim", "ecos"])
def test_libcosim_and_ecos_apply_the_bound_parameter_set(built, tmp_path, host):
    path = ssp.write_ssp(tmp_path / "field_osp.ssp", _unpacked(built["ssp"], tmp_path), system.parameter_sets(), "field_test", form="osp")
    run = ssp_hosts.run_in_python(host, path, 2.0)
    ours, _ = ssp.run_ssp(built["ssp"], "field_test", t_end=2.0)
    default, _ = ssp.run_ssp(built["ssp"], t_end=2.0)
    assert (run.warnings, run.errors) == (0, 0), run.log[-3000:]
    assert np.max(np.abs(run.bit_speed - ours["bit_speed"][1:])) <= ssp_hosts.MASTER_BIT_SPEED_MAX[host]
    assert np.max(np.abs(ours["bit_speed"] - default["bit_speed"])) > 0.1   # the set changes the run


def _with_bad_lag(src, dst):
    """A copy of the osp form whose default set gives TopDrive.lag = -1 s (the FMU refuses it)."""
    with zipfile.ZipFile(src) as zi, zipfile.ZipFile(dst, "w") as zo:
        for item in zi.infolist():
            data = zi.read(item.filename)
            if item.filename == f"resources/{ssp.DEFAULT_SET}/TopDrive.ssv":
                data, n = re.subn(rb'(name="lag">\s*<ssv:Real value=")[^"]*', rb"\g<1>-1.0", data)
                assert n == 1
            zo.writestr(item, data)
    return dst


@pytest.mark.parametrize("host", ["libcosim", "ecos"])
def test_a_refused_parameter_is_counted_as_an_error(built, tmp_path, host):
    run = ssp_hosts.run_in_python(host, _with_bad_lag(built["osp"], tmp_path / "bad.ssp"), 0.01)
    assert run.errors >= 1, run.log
    assert "lag = -1" in run.log


@needs_omsimulator
@pytest.mark.parametrize("form", ["ssp", "osp"])
def test_omsimulator_runs_both_forms_with_no_warning(built, form):
    _check_run(ssp_hosts.run_omsimulator(OMSIMULATOR, built[form], T_END), built["refs"], "omsimulator")


SWITCH_SET = """
model = oms_importFile(os.getenv("SSP"))
oms_deleteResources("DrillingSystem.DrillingSystem:fig6_stiff.ssv")
oms_referenceResources("DrillingSystem.DrillingSystem:field_test.ssv")
oms_setResultFile(model, "")
oms_instantiate(model)
oms_initialize(model)
print("pipe_length", oms_getReal("DrillingSystem.DrillingSystem.DrillString.section[1].length"))
print("speed_setpoint", oms_getReal("DrillingSystem.DrillingSystem.TopDrive.speed_setpoint"))
oms_terminate(model)
"""


@needs_omsimulator
def test_omsimulator_switches_to_another_parameter_set_as_docs_ssp_md_says(built, tmp_path):
    (tmp_path / "switch.lua").write_text(SWITCH_SET)
    r = subprocess.run([OMSIMULATOR, "switch.lua"], capture_output=True, text=True, cwd=tmp_path,
                       env=dict(os.environ, SSP=str(built["ssp"])))
    log = r.stdout + r.stderr
    assert r.returncode == 0 and not [x for x in log.splitlines() if x.startswith(("warning:", "error:"))], log
    got = dict(x.split("\t")[:2] for x in log.splitlines() if "\t" in x)
    assert (float(got["pipe_length"]), float(got["speed_setpoint"])) == (3100.0, 9.42)


# ------------------------------------------------------------------- a z_torque TopDrive tuned by drillstring tune
@pytest.fixture(scope="module")
def z_torque(built, tmp_path_factory):
    """The Fig. 6 case with the TopDrive values of ``drillstring tune --ssp-set z.ssv --controller z_torque`` (the
    paper's string) in both SSP forms (the FMUs of ``built``); the host references: its monolithic truth (the top
    drive the set gives, run_monolithic) and our master's Jacobi run."""
    from drillstring.cli import main

    tmp = tmp_path_factory.mktemp("z_torque")
    assert main(["tune", "--ssp-set", str(tmp / "z.ssv"), "--controller", "z_torque"]) == 0
    assert system.read_ssv(tmp / "z.ssv")["TopDrive.controller"] == 3
    path, name, case = system.write_tuned_ssp(tmp / "z_torque.ssp", tmp / "z.ssv",
                                              fmu_root=built["ssp"].parent / "fmus")
    td = case.topdrive
    assert name == "fig6_stiff_z_torque" and td.gains()["torque_feedback"] == 1.0 / td.pipe_impedance
    return {"ssp": path, "osp": ssp.osp_path(path), "refs": system.host_references(path, name, T_END, case)}


def test_a_tuned_z_torque_top_drive_couples_with_the_string_in_our_master(built, z_torque):
    refs = z_torque["refs"]
    err = refs["master"] - refs["truth"]
    print(f"z_torque, step {refs['step']} s: bit speed vs run_monolithic max {np.abs(err).max():.3g}, "
          f"RMS {np.sqrt(np.mean(err ** 2)):.3g} rad/s")
    assert np.sqrt(np.mean(err ** 2)) < ssp_hosts.TRUTH_BIT_SPEED_RMS
    assert np.abs(refs["truth"] - built["refs"]["truth"]).max() > 1.0   # not the stiff top drive's run


@pytest.mark.parametrize("host", ["libcosim", "ecos"])
def test_libcosim_and_ecos_run_the_z_torque_ssp_as_our_master_does(z_torque, host):
    _check_run(ssp_hosts.run_in_python(host, z_torque["osp"], T_END), z_torque["refs"], host, min_ptp=4.0)


@needs_omsimulator
@pytest.mark.parametrize("form", ["ssp", "osp"])
def test_omsimulator_runs_the_z_torque_ssp_as_our_master_does(z_torque, form):
    _check_run(ssp_hosts.run_omsimulator(OMSIMULATOR, z_torque[form], T_END), z_torque["refs"], "omsimulator",
               min_ptp=4.0)


# ------------------------------------------------------------------------- the DrillingSystem FMU in OMSimulator
OMS_CSV_REL = 1e-11   # OMSimulator's result file: its decimal digits cost up to a few 1e-12 of a signal's peak


@pytest.fixture(scope="module")
def drilling_system_fmu(tmp_path_factory):
    """The FMI 2.0 DrillingSystem.fmu of the session's build."""
    return native_fmu(tmp_path_factory, "DrillingSystem", 2)


@needs_omsimulator
@pytest.mark.parametrize("controller", [0, 3])   # stiff, z_torque
def test_omsimulator_runs_the_drilling_system_fmu_as_fmpy_does(drilling_system_fmu, controller):
    """The FMU alone, the Fig. 6 case (110 s, 10 ms steps; set-point, WOB, slip-rate reading and the controller
    set after instantiation by oms_setReal / oms_setInteger): each output within the result file's digits of
    fmpy's run of the same FMU, and no warning or error."""
    values = {"speed_setpoint": 7.33, "wob": 40e3, "friction_speed": 1, "controller": controller}
    run, diff, ref = ssp_hosts.omsimulator_against_fmpy(OMSIMULATOR, drilling_system_fmu, values, ssp.STOP_TIME, 0.01)
    assert (run.warnings, run.errors, run.returncode) == (0, 0, 0), run.log[-3000:]
    assert set(diff) == set(ssp_hosts.DRILLING_SYSTEM_OUTPUTS)
    assert max(diff.values()) <= OMS_CSV_REL, diff
    assert np.ptp(ref["bit_speed"]) > 1.0

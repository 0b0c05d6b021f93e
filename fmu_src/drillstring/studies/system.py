"""The drilling system: TopDrive + DrillString as one SSP file (build/DrillingSystem.ssp).

The SSP format, its reader and our master's run of it are :mod:`drillstring.cosim.ssp`; this module
holds what the product puts in it: the parameter sets (each written from a validated scenario case, so
a set means what the same keys mean in a scenario file), the build of the file beside the FMUs, and the
run of a scenario case that names an SSP.  See docs/ssp.md.
"""

from __future__ import annotations

import tempfile
import zipfile
from pathlib import Path

import numpy as np

from ..cosim.ssp import DEFAULT_SET, SSP_NAME, STEP, osp_path, read_ssp, run_ssp, write_ssp
from ..errors import ParameterError
from ..fmi.build import default_fmu_dir, native_dir
from ..model.damping import PAPER_OMEGA_I, PAPER_OMEGA_J, Rayleigh
from .scenario import scenario_from_dict
from .ssp_sets import PARAMETER_SETS

SSP_MODELS = ("TopDrive", "DrillString")


def case_of(name: str):
    """The validated scenario Case a parameter set is written from."""

    if name not in PARAMETER_SETS:
        raise ParameterError("parameter_set", name, f"must be one of {tuple(PARAMETER_SETS)}")
    return scenario_from_dict(PARAMETER_SETS[name][1](), f"parameter_set_{name}", engine="fmu").cases[0]


def parameter_values(case) -> dict:
    """{"Component.variable" or system input: value} of one parameter set from a Case (names and values by
    study's FMU mapping)."""
    string = case.fmu_parameters("DrillString")
    # Rayleigh damping as the FMU computes it from xi (paper Eq. 6): no false Boolean in the set
    wi = float(case.raw.get("damping", {}).get("omega_i", PAPER_OMEGA_I))
    wj = float(case.raw.get("damping", {}).get("omega_j", PAPER_OMEGA_J))
    want = Rayleigh.from_ratio(case.xi, wi, wj)
    if abs(want.alpha - case.damping.alpha) > 1e-12 * want.alpha or abs(want.beta - case.damping.beta) > 1e-15:
        raise ParameterError("damping", (case.damping.alpha, case.damping.beta),
                             "a parameter set gives the damping as xi, omega_i, omega_j")
    for k in ("damping_from_ratio", "rayleigh_alpha", "rayleigh_beta"):
        string.pop(k)
    string.update({"xi": case.xi, "omega_i": wi, "omega_j": wj})
    td = case.fmu_parameters("TopDrive")
    if td["gains_from_mode"]:  # kp and ki are then not used
        td.pop("kp")
        td.pop("ki")
    out = {f"{comp}.{var}": value for comp, values in (("TopDrive", td), ("DrillString", string))
           for var, value in values.items()}
    out["speed_setpoint"] = case.rotary_speed_value
    out["wob"] = case.wob_value
    return out


def check_set(case, step: float) -> None:
    """A parameter set's communication step must be a whole multiple of its internal step, and the
    internal step must satisfy the core's step condition at its WOB."""
    from ..integrate.stepper import Stepper

    n = step / case.internal_step
    if round(n) < 1 or abs(n - round(n)) > 1e-9:
        raise ParameterError("step", step, f"must be a whole multiple of the internal step {case.internal_step!r} s")
    st = Stepper(case.system(), case.friction, h=case.internal_step, topdrive=case.topdrive)
    st.check_step_condition(case.wob_value)



def ssp_fmus(out: Path, native: Path | None = None) -> dict:
    """The FMUs the SSP packs: the native FMI 2.0 ones when present, else the pythonfmu ones in ``out``."""
    native = native_dir(out) if native is None else Path(native)
    return {m: str(native / f"{m}.fmu") if (native / f"{m}.fmu").is_file() else str(Path(out) / f"{m}.fmu")
            for m in SSP_MODELS}


def ssp_path(out: Path) -> Path:
    """build/DrillingSystem.ssp for the default build/fmus (beside a folder named fmus), else in ``out``."""
    out = Path(out)
    return (out.parent if out.name == "fmus" else out) / f"{SSP_NAME}.ssp"


def parameter_sets(step: float = STEP) -> dict:
    """{name: (description, values)} of every parameter set, each checked against the core's step condition."""
    out = {}
    for name, (description, _) in PARAMETER_SETS.items():
        case = case_of(name)
        check_set(case, step)
        out[name] = (description, parameter_values(case))
    return out


def write_drilling_system(out: Path, native: Path | None = None) -> Path:
    """Write the SSP in both forms (DrillingSystem.ssp with every set, and DrillingSystem_osp.ssp with the
    default set, for libcosim and Ecos) from the FMUs :func:`ssp_fmus` picks (the parameter sets carry the
    string and its mesh); returns the path of the first."""
    fmus = ssp_fmus(out, native)
    sets = parameter_sets()
    path = write_ssp(ssp_path(out), fmus, sets, DEFAULT_SET)
    osp = write_ssp(osp_path(path), fmus, sets, DEFAULT_SET, form="osp")
    print(f"built {path} and {osp.name}  ({', '.join(f'{m}: {p}' for m, p in fmus.items())})")
    return path


def ensure_ssp(fmu_root=None) -> Path:
    """build/DrillingSystem.ssp, (re)written with its osp form when either is missing or older than the
    FMUs they pack (which cosim.ensure_fmus rebuilds when stale)."""
    from ..cosim.master import ensure_fmus

    out = Path(fmu_root) if fmu_root else default_fmu_dir()
    ensure_fmus(out)
    picked = ssp_fmus(out)
    path = ssp_path(out)
    files = (path, osp_path(path))
    newest = max(Path(p).stat().st_mtime_ns for p in picked.values())
    if not all(f.is_file() for f in files) or any(f.stat().st_mtime_ns < newest for f in files):
        path = write_drilling_system(out)
    return path


def run_case(case, progress=None, fmu_root=None):
    """A scenario case with an [ssp] key: the SSP under our master, the case's rotary_speed and wob
    profiles on the system inputs; returns the Run the studies analyse (node speeds recorded)."""
    from ..cosim.master import Instance, _speed_channels, _string_positions, _to_run

    path = Path(case.ssp)
    if path == default_fmu_dir().parent / f"{SSP_NAME}.ssp" or (fmu_root and not path.is_file()):
        path = ensure_ssp(fmu_root)
    s = read_ssp(path)
    with zipfile.ZipFile(path) as z, tempfile.TemporaryDirectory(prefix="ssp_probe_") as td:
        probe_path = Path(td) / "DrillString.fmu"
        probe_path.write_bytes(z.read(s.components["DrillString"]))
        probe = Instance("DrillString", str(probe_path), [])
    values = s.parameters(case.ssp_parameter_set)
    string_params = {k.split(".", 1)[1]: v for k, v in values.items() if k.startswith("DrillString.")}
    speeds = _speed_channels(probe)
    extra = [("DrillString", "twist"), ("DrillString", "bit_mode"), ("TopDrive", "setpoint_error")]
    extra += [("DrillString", n) for n in speeds]
    data, m = run_ssp(path, case.ssp_parameter_set, {"speed_setpoint": case.rotary_speed, "wob": case.wob},
                      t_end=case.t_end, step=case.communication_step, scheme=case.coupling_scheme,
                      sample_rate=case.sample_rate, record=extra, progress=progress)
    names = {f"{c}.{v}": v for c, v in extra}
    out = np.zeros(data.size, dtype=[(names.get(n, n), "f8") for n in data.dtype.names])
    for n in data.dtype.names:
        out[names.get(n, n)] = data[n]
    return _to_run(out, speeds, _string_positions(probe, string_params), extra=("motor_torque", "setpoint_error"),
                   meta={"engine": "fmu", "ssp": str(path), "parameter_set": case.ssp_parameter_set,
                         "step": case.communication_step, "scheme": case.coupling_scheme})


def read_ssv(path) -> dict:
    """{name: value} of a parameter set file (.ssv): Integer values as int, Boolean as bool, Real as float."""
    from xml.etree import ElementTree as ET

    kinds = {"Real": float, "Integer": int, "Boolean": lambda v: v in ("true", "1")}
    out = {}
    for par in ET.parse(path).getroot().findall(".//{*}Parameter"):
        (typed,) = list(par)
        out[par.get("name")] = kinds[typed.tag.split("}")[-1]](typed.get("value"))
    return out


def write_tuned_ssp(path, ssv, base: str = DEFAULT_SET, fmu_root=None) -> tuple:
    """The drilling-system SSP (both forms, at ``path`` and its osp path) with one parameter set: ``base`` with
    the TopDrive values of ``ssv`` (a file ``drillstring tune --ssp-set`` wrote), named ``<base>_<controller>``;
    the FMUs are those :func:`ssp_fmus` picks in ``fmu_root``.  Returns (path, set name, the case it runs: the
    base set's case with the top drive the set gives the TopDrive FMU)."""
    from dataclasses import replace

    from ..model.topdrive import TopDriveParams

    values = {**parameter_sets()[base][1], **read_ssv(ssv)}
    td = TopDriveParams.from_fmu("TopDrive", {k.split(".", 1)[1]: v for k, v in values.items()
                                              if k.startswith("TopDrive.")})
    name = f"{base}_{td.controller_in_use}"
    case = replace(case_of(base), topdrive=td)
    check_set(case, STEP)
    sets = {name: (f"{PARAMETER_SETS[base][0]}; top drive from {Path(ssv).name} (drillstring tune)", values)}
    fmus = ssp_fmus(Path(fmu_root) if fmu_root else default_fmu_dir())
    path = write_ssp(path, fmus, sets, name)
    write_ssp(osp_path(path), fmus, sets, name, form="osp")
    return path, name, case


def host_references(path, parameter_set: str = DEFAULT_SET, t_end: float = 20.0, case=None) -> dict:
    """What a run of the SSP in another host (:mod:`drillstring.cosim.ssp_hosts`) is compared with: the
    bit speed at t_1 .. t_n of the monolithic truth of the set's case (``case``: another, e.g. from
    :func:`write_tuned_ssp`) and of our master's Jacobi run of ``path``, both with the set-point and WOB held
    at their start values from t0, as the hosts run it."""
    from ..cosim.master import run_monolithic
    from ..model.profiles import constant

    case = case_of(parameter_set) if case is None else case
    step = read_ssp(path).step
    truth = run_monolithic(case.system(), case.friction, case.topdrive, constant(case.rotary_speed_value),
                           constant(case.wob_value), t_end, h=case.internal_step, sample_rate=1.0 / step)
    ours, _ = run_ssp(path, parameter_set, t_end=t_end, scheme="jacobi")
    return {"truth": truth.data["bit_speed"][1:], "master": ours["bit_speed"][1:], "step": step}

"""fmusim, the reference host of Reference-FMUs (vendored in tests/hosts/fmusim, compiled once per session), runs
every native FMU, FMI 2.0 and 3.0, in co-simulation without an error or a warning, and its result file equals
fmpy's run of the same FMU with the same inputs and start values to the 16 significant digits fmusim prints
(%.16g): every recorded output at every one of the 2001 points of 20 s at 0.01 s.  The cases: DrillString and
DrillStringLumped in the paper's Fig. 6, DrillString in a deviated well, DrillingSystem with the stiff (default)
and the z_torque controller, TopDrive with z_torque against a load torque from the input file."""

from __future__ import annotations

import csv
import importlib.util
import subprocess
from pathlib import Path

import numpy as np
import pytest

from native_helpers import DRIVE, ROOT, STRING_DRIVE

HOST = ROOT / "tests" / "hosts" / "fmusim" / "build.py"
STOP, INTERVAL = 20.0, 0.01
N = round(STOP / INTERVAL)
FIG6, SYSTEM = STRING_DRIVE, DRIVE["DrillingSystem"]   # the paper's Fig. 6: 7.33 rad/s at the top, 40 kN on the bit
# a deviated well from the profile: vertical to 300 m, build 3 deg/30 m to 35 deg, hold; cased to 900 m
WELL = {"well.kickoff_depth": 300.0, "well.hold_inclination": 0.6108652381980153, "well.shoe_depth": 900.0}


def load_torque(t):
    """TopDrive's load [N.m]: ramped up from 0 at 2 s to 8 kN.m at 4 s, stepped down to 4 kN.m at 10 s."""
    return np.where(t < 10.0, np.interp(t, [2.0, 4.0], [0.0, 8e3]), 4e3)


CASES = {   # name: (model, inputs (a constant or a function of time), start values, an output that must move)
    "fig6": ("DrillString", FIG6, {}, "bit_speed"),
    "fig6_lumped": ("DrillStringLumped", FIG6, {}, "bit_speed"),
    "fig6_deviated_well": ("DrillString", FIG6, WELL, "contact_torque"),
    "system_stiff": ("DrillingSystem", SYSTEM, {}, "bit_speed"),
    "system_z_torque": ("DrillingSystem", SYSTEM, {"controller": 3}, "bit_speed"),
    "topdrive_z_torque": ("TopDrive", {"speed_setpoint": 5.0, "load_torque": load_torque}, {"controller": 3},
                          "motor_torque"),
}


def _host_module():
    spec = importlib.util.spec_from_file_location("fmusim_build", HOST)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="session")
def fmusim(tmp_path_factory):
    host = _host_module()
    try:
        return host.build(tmp_path_factory.mktemp("fmusim"))
    except host.MissingTools as e:   # not a pass: the host cannot be built here
        pytest.fail(f"fmusim cannot be built: {e}")


def input_table(inputs: dict):
    """The inputs at every communication point t_n = n * INTERVAL, as fmpy's structured array (and, written out,
    fmusim's input file): both hosts then apply these very values (between rows fmpy interpolates as
    w0 v0 + w1 v1, which moves even a constant input by an ulp, fmusim as v0 + (t - t0) (v1 - v0) / (t1 - t0))."""
    t = np.arange(N + 1) * INTERVAL   # the hosts' t0 + n h
    table = np.zeros(N + 1, dtype=[("time", float)] + [(n, float) for n in inputs])
    table["time"] = t
    for name, value in inputs.items():
        table[name] = value(t) if callable(value) else value
    return table


def read_fmusim_csv(path: Path):
    """{column: rows}: each row a list of floats (an FMI 3.0 array is one cell of space-separated values)."""
    with open(path, newline="") as f:
        reader = csv.reader(f)
        header = next(reader)
        rows = [[[float(x) for x in cell.split()] for cell in row] for row in reader]
    return {name: [row[k] for row in rows] for k, name in enumerate(header)}


def run_fmusim(exe, fmu, table, start, out_dir):
    inputs, result = out_dir / "input.csv", out_dir / "result.csv"
    with open(inputs, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(table.dtype.names)
        w.writerows(row.tolist() for row in table)
    starts = [a for name, value in start.items() for a in ("--start-value", name, repr(value))]
    cmd = [str(exe), "--interface-type", "cs", "--output-interval", repr(INTERVAL), "--stop-time", repr(STOP),
           "--logging-on", "--log-level", "warning", *starts, "--input-file", str(inputs),
           "--output-file", str(result), str(fmu)]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    return done, read_fmusim_csv(result) if result.exists() else None


@pytest.mark.parametrize("fmi", (2, 3))
@pytest.mark.parametrize("case", CASES)
def test_fmusim_equals_fmpy(fmusim, native_fmus, tmp_path, case, fmi):
    from fmpy import simulate_fmu

    model, inputs, start, moving = CASES[case]
    fmu = native_fmus[(model, fmi)]
    table = input_table(inputs)
    done, got = run_fmusim(fmusim, fmu, table, start, tmp_path)
    assert done.returncode == 0, done.stdout + done.stderr
    assert done.stdout == "" and done.stderr == ""   # not one warning or error logged
    ref = simulate_fmu(str(fmu), stop_time=STOP, output_interval=INTERVAL, input=table, start_values=start)
    assert set(got) == set(ref.dtype.names)   # both record the time and every output
    assert len(got["time"]) == len(ref) == N + 1
    for name, cells in got.items():
        printed = np.array([float(f"{x:.16g}") for x in np.ravel(ref[name])])   # fmpy's values as fmusim prints
        assert np.array_equal(np.concatenate(cells), printed), name
    assert np.ptp(ref[moving]) > 0, moving   # the run is not at rest

"""The fmpy co-simulation master: connection checks, convergence to the monolithic truth,
failures mid-run, streaming."""

import csv
import tempfile

import numpy as np
import pytest

from drillstring.cosim.master import (CoSimulationError, Connection, Master, TOPDRIVE_CONNECTIONS, convergence_study,
                               run_direct)
from drillstring.errors import ParameterError
from drillstring.model.profiles import Ramp, constant


def test_connection_parsing():
    c = Connection.parse("TopDrive.rotary_speed -> DrillString.rotary_speed")
    assert (c.src_fmu, c.src_var, c.dst_fmu, c.dst_var) == ("TopDrive", "rotary_speed", "DrillString", "rotary_speed")
    with pytest.raises(ParameterError, match="connection"):
        Connection.parse("TopDrive.rotary_speed => DrillString")


@pytest.mark.parametrize("conn, what", [
    ("TopDrive.rotary_sped -> DrillString.rotary_speed", "rotary_sped"),       # no such output
    ("DrillString.rotary_speed -> TopDrive.speed_setpoint", "causality"),       # an input as source
    ("TopDrive.rotary_speed -> DrillString.bit_speed", "causality"),            # an output as target
    ("DrillString.bit_mode -> TopDrive.load_torque", "type mismatch"),          # Integer -> Real
    ("Motor.rotary_speed -> DrillString.rotary_speed", "unknown FMU"),
])
def test_connections_checked_before_run(built_fmus, conn, what):
    fmus = {"TopDrive": built_fmus["TopDrive"], "DrillString": built_fmus["DrillString"]}
    with pytest.raises(ParameterError) as e:
        Master(fmus, [conn])
    assert what in str(e.value)


def test_both_schemes_converge_to_monolithic_truth(built_fmus):
    rows = convergence_study(built_fmus, steps=(0.01, 0.005, 0.002), t_end=6.0)
    by = {}
    for r in rows:
        by.setdefault(r["scheme"], []).append(r)
    for scheme, rs in by.items():
        rot = [r["rotary_speed_rms"] for r in rs]
        assert rot[0] > rot[1] > rot[2], (scheme, rot)       # first order in the step
        assert rot[0] / rot[2] > 3.0, (scheme, rot)
        assert all(r["bit_speed_rms"] < 0.01 * 7.33 for r in rs)
    gs = [r["bit_speed_rms"] for r in by["gauss-seidel"]]
    assert gs[0] > gs[1] > gs[2]


def test_fmu_failure_mid_run_gives_reason_and_partial_results(built_fmus, tmp_path, monkeypatch):
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))   # where the master extracts the FMU
    # the WOB profile turns NaN at t = 2 s: the FMU must refuse it with a logged reason
    with pytest.raises(CoSimulationError) as e:
        run_direct(built_fmus["DrillString"], {}, constant(5.0), lambda t: 4e4 if t < 2.0 else float("nan"),
                   t_end=5.0)
    err = e.value
    assert "wob" in str(err)
    assert err.partial is not None and err.partial.size > 100
    assert err.partial["time"][-1] <= 2.0 + 1e-9
    assert np.all(np.isfinite(err.partial["bit_speed"]))
    # nothing is left behind: a new run in the same process works
    assert list(tmp_path.iterdir()) == []   # the failed run removed its extracted FMU
    ok = run_direct(built_fmus["DrillString"], {}, constant(5.0), constant(1e4), t_end=1.0)
    assert ok.time[-1] == pytest.approx(1.0)
    assert list(tmp_path.iterdir()) == []


def test_streaming_csv_matches_memory(built_fmus, tmp_path):
    fmus = {"TopDrive": built_fmus["TopDrive"], "DrillString": built_fmus["DrillString"]}
    common = dict(connections=list(TOPDRIVE_CONNECTIONS),
                  inputs={("TopDrive", "speed_setpoint"): Ramp(5.0, 1.0), ("DrillString", "wob"): constant(3e4)},
                  record=[("DrillString", "bit_speed"), ("TopDrive", "rotary_speed")], step=0.0025)
    mem = Master(fmus, **common).run(3.0)
    path = tmp_path / "run.csv"
    streamed = Master(fmus, **common).run(3.0, csv_path=path, keep=False, block=50)
    with open(path) as f:
        rows = list(csv.reader(f))
    assert rows[0] == ["time", "DrillString.bit_speed", "TopDrive.rotary_speed"]
    table = np.array(rows[1:], dtype=float)
    assert table.shape == (mem.size, 3)
    np.testing.assert_array_equal(table[:, 0], mem["time"])
    np.testing.assert_array_equal(table[:, 1], mem["DrillString.bit_speed"])
    assert streamed.size < mem.size  # only the last block stayed in memory
    # drift-free time: t = t0 + n H exactly at every sample
    np.testing.assert_array_equal(mem["time"], (5 * np.arange(mem.size)) * 0.0025)

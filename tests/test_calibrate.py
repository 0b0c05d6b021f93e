"""drillstring calibrate: records, point inertias, bad input, and the identifiability of the friction law and the
damping on a synthetic lab-rig record (the paper's string: tests marked slow)."""

import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

from drillstring.calibrate.calibration import calibrate
from drillstring.calibrate.fit import CalibrationError
from drillstring.calibrate.model import apply, resolve
from drillstring.calibrate.records import RecordError, read_column_map, read_record, to_grid
from drillstring.calibrate.synthetic import synthetic_record
from drillstring.cli import main
from drillstring.errors import ParameterError
from drillstring.model.fe import fe_system
from drillstring.model.modal import fe_frequencies
from drillstring.model.parameters import FIT_RANGES, check
from drillstring.studies.scenario import ScenarioError, load_scenario, scenario_from_dict

ROOT = Path(__file__).resolve().parents[1]
LAB = ROOT / "scenarios" / "lab_rig.toml"
PAPER = ROOT / "scenarios" / "paper_rotary_speed.toml"
FIT4 = "mu_static,mu_kinetic,decay,xi"
TRUTH = {"friction.mu_static": 0.62, "friction.mu_kinetic": 0.41, "friction.decay": 1.4, "damping.xi": 0.05}
TOLERANCE = {"friction.mu_static": 0.03, "friction.mu_kinetic": 0.03, "friction.decay": 0.03, "damping.xi": 0.10}


def lab_case():
    return load_scenario(LAB).cases[0]


@pytest.fixture(scope="module")
def lab_record(tmp_path_factory):
    """14 s of the lab rig with the TRUTH parameters (not the scenario's): 1 kHz, 2 % noise, 5 encoder spikes."""
    return synthetic_record(apply(lab_case(), TRUTH), tmp_path_factory.mktemp("rec") / "lab.csv", 14.0)


# ------------------------------------------------------------------------------------------ point inertias
def test_point_inertia_is_split_by_linear_interpolation_and_keeps_the_total():
    case = lab_case()
    bare = fe_system(case.geometry, case.damping)
    with_disk = case.system()
    dm = with_disk.m_diag - bare.m_diag
    assert dm[-1] == pytest.approx(0.3, rel=1e-12) and np.all(dm[:-1] == 0.0)   # at the bit node: all of it there
    two = bare.with_point_inertias([type(case.point_inertias[0])(1.05, 2.0)], 3.0)   # 0.5 of an element below node 3
    d2 = two.m_diag - bare.m_diag
    assert d2.sum() == pytest.approx(2.0, rel=1e-12)
    assert d2[3] == pytest.approx(1.0, rel=1e-9) and d2[4] == pytest.approx(1.0, rel=1e-9)
    alpha = case.damping.alpha
    assert (with_disk.c_diag - bare.c_diag)[-1] == pytest.approx(alpha * 0.3, rel=1e-9)   # C = alpha M + beta K


def test_lab_rig_first_mode_is_the_shaft_on_its_disk():
    case = lab_case()
    s = case.geometry.sections[0]
    k = s.shear_modulus * s.polar_moment / s.length
    j_shaft = s.density * s.polar_moment * s.length
    exact = math.sqrt(k / (0.3 + j_shaft / 3.0))     # Rayleigh's estimate; the shaft is 0.3 % of the disk
    assert fe_frequencies(case.system(), 1)[0] == pytest.approx(exact, rel=1e-4)


@pytest.mark.parametrize("change,key,text", [
    ({"depth": 3.5}, "geometry.point_inertias[0].depth", "below the bit"),
    ({"depth": -1.0}, "geometry.point_inertias[0].depth", "must be >= 0"),
    ({"inertia": 0.0}, "geometry.point_inertias[0].inertia", "must be > 0"),
    ({"inertia": math.inf}, "geometry.point_inertias[0].inertia", "must be finite"),
])
def test_bad_point_inertia_is_refused_naming_the_key(change, key, text):
    doc = tomllib.loads(LAB.read_text())
    doc["geometry"]["point_inertias"][0].update(change)
    with pytest.raises(ScenarioError) as e:
        scenario_from_dict(doc, LAB)
    assert key in str(e.value) and text in str(e.value)


def test_more_point_inertias_than_the_fmu_slots_are_refused_by_the_fmu_engine():
    doc = tomllib.loads(LAB.read_text())
    doc["geometry"]["point_inertias"] += [{"depth": 0.5 * k, "inertia": 0.01} for k in range(1, 5)]   # the disk first
    assert len(scenario_from_dict(doc, LAB, engine="core").cases[0].point_inertias) == 5
    with pytest.raises(ScenarioError, match=r"geometry.point_inertias = 5: engine = 'fmu': at most 4 point inertias"):
        scenario_from_dict(doc, LAB, engine="fmu")
    doc["geometry"]["point_inertias"].pop()   # four fill the slots
    values = scenario_from_dict(doc, LAB, engine="fmu").cases[0].fmu_parameters("DrillString")
    assert [values[f"point_inertia[{k}].depth"] for k in range(1, 5)] == [3.0, 0.5, 1.0, 1.5]


# ------------------------------------------------------------------------------------------ records
def test_column_map_units_and_spikes(tmp_path, lab_record):
    raw = np.genfromtxt(lab_record, delimiter=",", names=True)
    cols = {"time": ("t_ms", "ms", 1e3), "rotary_speed": ("top_rpm", "rpm", 30 / math.pi),
            "wob": ("wob_kN", "kN", 1e-3), "bit_speed": ("bit_rpm", "rpm", 30 / math.pi),
            "bit_torque": ("tob_kNm", "kN.m", 1e-3)}
    path = tmp_path / "rig.csv"
    np.savetxt(path, np.column_stack([raw[ch] * f for ch, (_, _, f) in cols.items()]), delimiter=",",
               header=",".join(c for c, _, _ in cols.values()), comments="")
    (tmp_path / "map.toml").write_text("\n".join(f'{ch} = {{ column = "{c}", unit = "{u}" }}'
                                                 for ch, (c, u, _) in cols.items()))
    rec = read_record(path, read_column_map(tmp_path / "map.toml"))
    assert rec.flags["bit_speed"]["spikes"] == 15          # the 5 encoder spikes of 3 samples, no more
    assert rec.flags["bit_torque"]["nan"] == 1
    ok = np.isfinite(rec.channels["bit_speed"])
    assert np.allclose(rec.channels["bit_speed"][ok], raw["bit_speed"][ok], rtol=1e-6, atol=1e-6)
    assert np.nanmin(rec.channels["bit_speed"]) > -0.2 * np.nanmax(rec.channels["bit_speed"])   # no spike left
    assert np.allclose(rec.time, raw["time"], atol=1e-9)
    grid = to_grid(rec, 0.005, 14.0)
    assert 0 < np.count_nonzero(~grid.valid) <= 5 * 3 + 6 * 3   # each flagged sample and its neighbours only


def test_mat_record_reads_like_csv(tmp_path, lab_record):
    from scipy.io import savemat

    raw = np.genfromtxt(lab_record, delimiter=",", names=True)
    savemat(tmp_path / "r.mat", {n: raw[n] for n in raw.dtype.names})
    a, b = read_record(lab_record), read_record(tmp_path / "r.mat")
    assert np.array_equal(a.time, b.time)
    assert np.allclose(np.nan_to_num(a.channels["bit_torque"]), np.nan_to_num(b.channels["bit_torque"]))


def test_parquet_record_reads_like_csv(tmp_path, lab_record):
    pa = pytest.importorskip("pyarrow")
    import pyarrow.parquet as pq

    raw = np.genfromtxt(lab_record, delimiter=",", names=True)
    pq.write_table(pa.table({n: raw[n] for n in raw.dtype.names}), tmp_path / "r.parquet")
    assert np.array_equal(read_record(tmp_path / "r.parquet").time, read_record(lab_record).time)


def test_missing_column_and_unknown_unit_name_file_and_column(tmp_path, lab_record):
    (tmp_path / "m.toml").write_text('bit_speed = { column = "encoder", unit = "rpm" }\n')
    with pytest.raises(RecordError, match=r"lab.csv: column 'encoder'.*missing"):
        read_record(lab_record, read_column_map(tmp_path / "m.toml"))
    (tmp_path / "u.toml").write_text('bit_torque = { column = "bit_torque", unit = "lbf.ft" }\n')
    with pytest.raises(RecordError, match=r"u.toml: bit_torque.unit = 'lbf.ft': unknown unit"):
        read_column_map(tmp_path / "u.toml")


# ------------------------------------------------------------------------------------------ bad input
def test_fit_ranges_lie_within_the_declared_bounds():
    for name, (lo, hi) in FIT_RANGES.items():
        assert check(name, lo) == lo and check(name, hi) == hi


def test_parameter_outside_its_bounds_is_refused_naming_it():
    with pytest.raises(ParameterError, match=r"damping.xi = 1.5: must be 0 < x < 1"):
        resolve(lab_case(), "mu_static,xi=0.01:1.5")
    with pytest.raises(ParameterError, match="not a fittable parameter"):
        resolve(lab_case(), "mu_statik")
    with pytest.raises(ParameterError, match="point inertias"):
        resolve(lab_case(), "point_inertias[2].inertia")


def test_record_shorter_than_the_fit_window(tmp_path, lab_record):
    with pytest.raises(RecordError, match=r"lab.csv: --fit-window = '4:20': the record is shorter.*14 s"):
        calibrate(lab_record, LAB, FIT4, fit_window="4:20", out=tmp_path)


def test_too_few_stick_slip_cycles(tmp_path, lab_record):
    with pytest.raises(CalibrationError, match=r"lab.csv: --fit-window = '4:5.5': holds [0-2] stick-slip cycles"):
        calibrate(lab_record, LAB, FIT4, fit_window="4:5.5", out=tmp_path)


def test_optimiser_that_did_not_converge_says_so_and_writes_no_scenario(tmp_path, lab_record):
    with pytest.raises(CalibrationError, match="optimiser.*did not converge after"):
        calibrate(lab_record, LAB, "mu_static,mu_kinetic", fit_window="4:14", out=tmp_path, n_starts=1, n_best=1,
                  max_nfev=1, workers=1)
    assert "DID NOT CONVERGE" in (tmp_path / "report.md").read_text()
    assert not list(tmp_path.glob("*.toml"))


def test_cli_names_the_missing_record(tmp_path, capsys):
    assert main(["calibrate", str(tmp_path / "none.csv"), "--scenario", str(LAB), "--fit", FIT4]) == 2
    assert "none.csv: file" in capsys.readouterr().err


# ------------------------------------------------------------------------------------------ identifiability
def check_recovery(cal, truth):
    for name, tol in TOLERANCE.items():
        assert cal.fit.values[name] == pytest.approx(truth[name], rel=tol), name


def test_lab_rig_recovers_friction_and_damping_and_predicts_the_held_out_part(tmp_path, lab_record):
    """From the scenario's values (0.8, 0.5, 0.9, 0.03) and Sobol starts over the whole ranges, on 10 s of
    record; the last 4 s are held out."""
    cal = calibrate(lab_record, LAB, FIT4, fit_window="2:10", check_window="10:14", out=tmp_path)
    assert cal.fit.converged
    check_recovery(cal, TRUTH)
    errors = cal.errors["check window"]
    for k in ("stick_slip_period", "stuck_fraction", "bit_speed_peak"):
        assert abs(errors[k][2]) < 0.05, (k, errors[k])
    calibrated = load_scenario(cal.files["scenario"]).cases[0]        # drillstring run accepts it
    assert calibrated.friction.mu_static == cal.fit.values["friction.mu_static"]
    assert calibrated.friction.decay == cal.fit.values["friction.decay"]
    assert calibrated.xi == cal.fit.values["damping.xi"]
    assert calibrated.point_inertias == lab_case().point_inertias
    assert "check window" in (tmp_path / "report.md").read_text()


@pytest.mark.slow
def test_paper_string_recovers_friction_and_damping(tmp_path):
    case = load_scenario(PAPER, engine="core").case("omega5.24-slip_rate")
    rec = synthetic_record(apply(case, TRUTH), tmp_path / "paper.csv", 60.0)
    cal = calibrate(rec, PAPER, FIT4, fit_window="15:45", check_window="45:60", out=tmp_path,
                    case_name="omega5.24-slip_rate")
    check_recovery(cal, TRUTH)


@pytest.mark.parametrize("name,value", [("point_inertias[1].inertia", 0.36), ("calibration.stiffness_scale", 1.15)])
def test_point_inertia_and_stiffness_scale_are_fitted_into_the_scenario(tmp_path, name, value):
    """The scenario's friction and damping, the disk 20 % heavier (or the shaft 15 % stiffer): one parameter."""
    rec = synthetic_record(apply(lab_case(), {name: value}), tmp_path / "r.csv", 14.0)
    cal = calibrate(rec, LAB, name, fit_window="2:10", out=tmp_path)
    assert cal.fit.values[name] == pytest.approx(value, rel=0.03)
    calibrated = load_scenario(cal.files["scenario"]).cases[0]
    base = lab_case()
    if name.startswith("point"):
        assert calibrated.point_inertias[0].inertia == cal.fit.values[name]
    else:
        assert calibrated.geometry.sections[0].shear_modulus == pytest.approx(
            value * base.geometry.sections[0].shear_modulus, rel=0.03)
        assert calibrated.geometry.sections[0].density == base.geometry.sections[0].density


def test_a_parameter_the_record_cannot_see_is_flagged_unidentifiable(tmp_path, lab_record):
    """The shaft's own inertia is 0.3 % of the disk's: its density factor leaves the record unchanged."""
    cal = calibrate(lab_record, LAB, "mu_static,mu_kinetic,inertia_scale", fit_window="2:10", out=tmp_path)
    assert "unidentifiable" in cal.fit.flags["calibration.inertia_scale"]
    assert "unidentifiable" not in cal.fit.flags["friction.mu_static"]
    assert "unidentifiable" in (tmp_path / "report.md").read_text()


def test_cli_calibrates_and_writes_a_scenario_that_loads(tmp_path, lab_record, capsys):
    args = ["calibrate", str(lab_record), "--scenario", str(LAB), "--fit", "mu_kinetic", "--fit-window", "2:10",
            "--check-window", "10:14", "--starts", "2", "--out", str(tmp_path)]
    assert main(args) == 0
    out = capsys.readouterr().out
    assert "friction.mu_kinetic = " in out and "check window: stick_slip_period" in out
    assert load_scenario(tmp_path / "lab_rig_calibrated.toml").cases[0].friction.mu_kinetic != 0.5


def test_a_gap_in_time_is_excluded_from_the_features(tmp_path, lab_record):
    lines = lab_record.read_text().splitlines()
    (tmp_path / "gap.csv").write_text("\n".join(lines[:5001] + lines[5201:]) + "\n")   # 4.999 .. 5.2 s missing
    rec = read_record(tmp_path / "gap.csv")
    assert rec.gaps == [(pytest.approx(4.999), pytest.approx(5.2))]
    grid, whole = to_grid(rec, 0.005, 14.0), to_grid(read_record(lab_record), 0.005, 14.0)
    near = (grid.time > 4.999 - 0.005) & (grid.time < 5.2 + 0.005)
    assert np.array_equal(grid.valid, whole.valid & ~near)     # the gap and one interval each side, nothing else

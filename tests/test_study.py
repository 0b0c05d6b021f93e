"""Study runner: the analysis it writes is the core's analysis of the same run; CSVs in fmpy's
cross-check format; a failed case is recorded and the others go on; the paper lookup."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest

from drillstring.studies import study as study_mod
from drillstring.analysis.protocol import analyse
from drillstring.model.damping import Rayleigh
from drillstring.model.fe import fe_system
from drillstring.model.friction import BitRockFriction
from drillstring.model.geometry import paper_string
from drillstring.model.profiles import Ramp, constant
from drillstring.studies.report import paper_reference
from drillstring.studies.scenario import load_scenario
from drillstring.integrate.simulate import run_profile
from drillstring.integrate.stepper import Stepper

DATA = Path(__file__).resolve().parent / "data"
ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def short_study(tmp_path_factory):
    out = tmp_path_factory.mktemp("short")
    sc = load_scenario(DATA / "short.toml")
    return study_mod.run_study(sc, out, progress=False)


def read_summary(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def test_summary_matches_the_cores_analysis_of_the_same_run(short_study):
    """Independent of the study code: build the same run from the core directly and analyse it."""
    sc = short_study.scenario
    rows = read_summary(short_study.out_dir / "summary.csv")
    for case in sc.cases:
        g = paper_string(16, 8)
        st = Stepper(fe_system(g, Rayleigh.from_ratio(0.03)), BitRockFriction(friction_speed="slip_rate"), h=5e-4)
        run = run_profile(st, Ramp(case.rotary_speed_value, 5.0), constant(case.wob_value), 20.0, sample_rate=80.0,
                          distances=case.observation_points)
        ref = analyse(run, case.protocol, case.observation_points)
        mine = [r for r in rows if r["case"] == case.name]
        assert [float(r["distance_above_bit_m"]) for r in mine] == list(case.observation_points)
        for r, p in zip(mine, ref["points"]):
            for k in ("mean", "std", "p2p", "dominant_frequency_hz"):
                assert float(r[k] or "nan") == pytest.approx(p[k], rel=1e-12, abs=1e-12, nan_ok=True), (case.name, k)
            assert float(r["stuck_fraction"]) == pytest.approx(ref["bit"]["stuck_fraction"], abs=1e-15)
            assert float(r["ssi"]) == pytest.approx(ref["bit"]["ssi"], rel=1e-12)
            assert r["stick_slip"] == ("true" if ref["bit"]["stick_slip"] else "false")


def test_verdicts_and_parameters_in_summary(short_study):
    rows = read_summary(short_study.out_dir / "summary.csv")
    stick = [r for r in rows if r["case"] == "stick"]
    slide = [r for r in rows if r["case"] == "slide"]
    assert stick and slide and all(r["error"] == "" for r in rows)
    assert {r["stick_slip"] for r in stick} == {"true"} and {r["stick_slip"] for r in slide} == {"false"}
    assert float(stick[0]["rotary_speed"]) == 7.33 and float(slide[0]["wob"]) == 10000.0
    assert stick[0]["friction_speed"] == "slip_rate" and float(stick[0]["xi"]) == 0.03
    # the scenario says paper = table5: 10 kN is the paper's no-stick-slip column
    assert slide[0]["paper_stick_slip"] == "false"
    bit = [r for r in slide if float(r["distance_above_bit_m"]) == 0.0][0]
    assert float(bit["paper_mean"]) == 6.3069


def test_timeseries_csv_is_fmpy_cross_check_format(short_study):
    from fmpy.util import read_csv

    path = short_study.out_dir / "stick.csv"
    header = path.read_text().splitlines()[0]
    assert header.startswith('"time","rotary_speed","bit_speed"') and '"speed_0m"' in header
    data = read_csv(str(path))
    run = [r for r in short_study.results if r.case.name == "stick"][0].run
    assert data.dtype.names[0] == "time" and data.size == run.time.size == 20 * 80 + 1
    np.testing.assert_array_equal(data["time"], run.time)
    np.testing.assert_array_equal(data["bit_speed"], run.data["bit_speed"])
    np.testing.assert_array_equal(data["speed_1900m"], run.speed_at(1900.0))
    assert np.all(np.diff(data["time"]) > 0)


def test_failed_case_is_recorded_and_the_others_go_on(tmp_path, monkeypatch):
    from drillstring.cosim.master import CoSimulationError

    real = study_mod._run_core

    def flaky(case, progress):
        if case.name == "stick":
            partial = np.zeros(3, dtype=[("time", "f8"), ("bit_speed", "f8")])
            partial["time"] = [0.0, 0.0125, 0.025]
            raise CoSimulationError("run stopped at t = 0.025 s: DrillString: boom", partial=partial)
        return real(case, progress)

    monkeypatch.setattr(study_mod, "_run_core", flaky)
    res = study_mod.run_study(load_scenario(DATA / "short.toml"), tmp_path, progress=False, plots=False)
    bad = [r for r in res.results if not r.ok]
    assert [r.case.name for r in bad] == ["stick"] and "boom" in bad[0].error
    assert (tmp_path / "slide.csv").exists() and not (tmp_path / "stick.csv").exists()
    assert (tmp_path / "stick.partial.csv").read_text().startswith('"time","bit_speed"')
    rows = read_summary(tmp_path / "summary.csv")
    assert [r["error"] for r in rows if r["case"] == "stick"] == [bad[0].error]
    assert len([r for r in rows if r["case"] == "slide"]) == 5
    rep = (tmp_path / "report.md").read_text()
    assert "**failed**" in rep and "boom" in rep


def test_paper_reference_lookup():
    rs = load_scenario(ROOT / "scenarios" / "paper_rotary_speed.toml")
    got = {(c.rotary_speed_value): paper_reference("table4", c)["stick_slip"] for c in rs.cases}
    assert got == {2.09: True, 5.24: True, 7.33: True, 11.52: False}
    dmp = load_scenario(ROOT / "scenarios" / "paper_damping.toml")
    v = {(c.model, c.xi): paper_reference("table7", c)["stick_slip"] for c in dmp.cases}
    assert v == {("fe", 0.05): True, ("fe", 0.10): True, ("fe", 0.13): True, ("fe", 0.20): True,
                 ("fe", 0.27): False, ("fe", 0.30): False, ("lumped", 0.10): True, ("lumped", 0.13): False}
    wob = load_scenario(ROOT / "scenarios" / "paper_wob.toml")
    ref = paper_reference("table5", wob.cases[0])
    assert ref["stick_slip"] is False and ref["means"][0.0] == 6.3069


def test_fmu_parameters_cover_the_case():
    sc = load_scenario(ROOT / "scenarios" / "paper_damping.toml")
    c = sc.case("xi0.10-slip_rate")
    p = c.fmu_parameters("DrillString")
    assert p["friction_speed"] == 1 and p["damping_from_ratio"] is False
    assert (p["rayleigh_alpha"], p["rayleigh_beta"]) == (0.234721, 0.00440474)
    assert p["section[1].length"] == 2000.0 and p["section[2].inner_diameter"] == 0.0762 and p["h"] == 5e-4
    assert p["section[3].length"] == 0.0 and p["section[1].elements"] == 64
    # the sensors: the top, then the case's observation points (depths from the top)
    assert p["sensor[1].depth"] == 0.0
    assert [2150.0 - p[f"sensor[{k}].depth"] for k in range(2, 2 + len(c.observation_points))] == \
        pytest.approx(list(c.observation_points), abs=1e-9)
    lum = sc.case("lumped_xi0.13-angular").fmu_parameters("DrillStringLumped")
    assert lum["c_hat"] == 0.1638 and lum["friction_speed"] == 0 and "rayleigh_alpha" not in lum
    td = load_scenario(ROOT / "scenarios" / "topdrive_stiff_vs_soft.toml")
    soft = td.case("soft-angular").fmu_parameters("TopDrive")
    assert soft["soft_mode"] is True and soft["gains_from_mode"] is True and soft["inertia"] == 2900.0


@pytest.fixture(scope="module")
def fmu_root(tmp_path_factory):
    """A private FMU folder (built on first use, about 15 s; one build for every mesh)."""
    return tmp_path_factory.mktemp("fmus")


def test_topdrive_drive_core(tmp_path):
    sc = load_scenario(DATA / "short_topdrive.toml")
    res = study_mod.run_study(sc, tmp_path, progress=False, plots=False)
    r = res.results[0]
    assert r.ok, r.error
    top = r.analysis["points"][0]
    assert top["distance_above_bit_m"] == 2150.0 and top["mean"] == pytest.approx(6.3, rel=0.02)
    header = (tmp_path / f"{r.case.name}.csv").read_text().splitlines()[0]
    assert '"motor_torque"' in header and '"speed_setpoint"' in header


def test_topdrive_drive_fmu_matches_core(fmu_root):
    """TopDrive.fmu + DrillString.fmu (Gauss-Seidel, 2.5 ms) against the monolithic core run."""
    a = study_mod.run_case(load_scenario(DATA / "short_topdrive.toml").cases[0])
    b = study_mod.run_case(load_scenario(DATA / "short_topdrive.toml", engine="fmu").cases[0], fmu_root=fmu_root)
    assert b.ok, b.error
    np.testing.assert_allclose(b.run.speed_at(0.0), a.run.speed_at(0.0), atol=0.05 * 6.3)
    for p, q in zip(a.analysis["points"], b.analysis["points"]):
        assert q["mean"] == pytest.approx(p["mean"], rel=5e-3)


def test_fmu_engine_gives_the_cores_analysis(fmu_root):
    """The product's default engine: DrillString.fmu under the fmpy master against the core, same
    cases."""
    sc_core = load_scenario(DATA / "short.toml", engine="core")
    sc_fmu = load_scenario(DATA / "short.toml", engine="fmu")
    for name in ("stick", "slide"):
        a = study_mod.run_case(sc_core.case(name)).analysis
        r = study_mod.run_case(sc_fmu.case(name), fmu_root=fmu_root)
        assert r.ok, r.error
        b = r.analysis
        assert b["bit"]["stick_slip"] == a["bit"]["stick_slip"]
        for p, q in zip(a["points"], b["points"]):
            assert q["mean"] == pytest.approx(p["mean"], rel=2e-3)
            assert q["dominant_frequency_hz"] == pytest.approx(p["dominant_frequency_hz"], abs=0.02, nan_ok=True)


def test_convergence_criteria():
    from drillstring.studies.study import LIMITS, convergence_criteria

    def rows(scheme, bit, rot):
        return [{"scheme": scheme, "step_s": h, "bit_speed_rms": b, "rotary_speed_rms": r}
                for h, b, r in zip((0.01, 0.005, 0.002, 0.001), bit, rot)]

    good = rows("gauss-seidel", (0.06, 0.03, 0.012, 0.006), (4e-3, 2e-3, 8e-4, 4e-4))
    floor = rows("jacobi", (4e-4, 3.9e-4, 5e-4, 5.6e-4), (4e-3, 2e-3, 8e-4, 4e-4))      # at the floor: converged
    bad = rows("bad", (0.06, 0.08, 0.07, 0.06), (4e-3, 2e-3, 8e-4, 4e-4))               # above the floor, rising
    far = rows("far", (0.9, 0.5, 0.2, 0.1), (4e-3, 2e-3, 8e-4, 4e-4))                  # decreasing, too large
    st = {c["criterion"]: c["status"] for c in convergence_criteria(good + floor + bad + far)}
    assert LIMITS["cosim_error_floor"] >= 6e-4
    assert st["co-simulation (gauss-seidel): bit-speed RMS error decreases with the step"] == "pass"
    assert st["co-simulation (jacobi): bit-speed RMS error decreases with the step"] == "pass"
    assert st["co-simulation (bad): bit-speed RMS error decreases with the step"] == "fail"
    assert st["co-simulation (far): bit-speed RMS error decreases with the step"] == "pass"
    assert st["co-simulation (far): bit-speed RMS error at 1 ms"] == "fail"
    assert st["co-simulation (gauss-seidel): bit-speed RMS error at 1 ms"] == "pass"


def test_fmu_engine_runs_a_three_section_string(fmu_root):
    """scenarios/well_4km_vertical.toml (3 sections, 162 elements) with the fmu engine, shortened to 12 s: the
    DrillString FMU takes the string as parameters (no rebuild) and its sensors give the core's speeds at the
    observation points."""
    import tomllib

    from drillstring.studies.scenario import scenario_from_dict

    doc = tomllib.loads((ROOT / "scenarios" / "well_4km_vertical.toml").read_text())
    doc.update(t_end=12.0, rotary_speed={"value": 6.283, "ramp_time": 2.0}, friction={"friction_speed": "slip_rate"},
               analysis={"statistics_window": [4.0, 12.0], "p2p_window": [6.0, 12.0], "steady_window": [6.0, 12.0]})
    doc.pop("sweep", None)
    a = study_mod.run_case(scenario_from_dict(dict(doc, scenario={"engine": "core"}), "well").cases[0])
    b = study_mod.run_case(scenario_from_dict(dict(doc, scenario={"engine": "fmu"}), "well").cases[0],
                           fmu_root=fmu_root)
    assert b.ok, b.error
    assert len(b.run.distances) == 7 and list(b.run.distances) == list(a.run.distances)
    for p, q in zip(a.analysis["points"], b.analysis["points"]):
        assert q["mean"] == pytest.approx(p["mean"], rel=2e-3, abs=1e-6)


@pytest.mark.parametrize("path", ["profile", "survey"])
def test_fmu_engine_runs_the_deviated_well_as_the_core(fmu_root, path):
    """scenarios/well_deviated_j60.toml (5 sections, J profile to 60 deg, wall contact) with the fmu engine,
    shortened to 1.5 s at a constant 150 rpm: the DrillString FMU takes the well as parameters (the profile, or the
    same path as survey stations: the exact survey text well.survey) and gives the core engine's run to 1e-12 of
    each channel's peak (bit speed, surface torque, hook load, contact torque; stuck contact nodes exactly)."""
    import tomllib

    from drillstring.studies.scenario import scenario_from_dict

    doc = tomllib.loads((ROOT / "scenarios" / "well_deviated_j60.toml").read_text())
    doc.update(t_end=1.5, sample_rate=100.0, rotary_speed={"value": 15.708}, communication_step=0.01,
               analysis={"statistics_window": [0.5, 1.5], "p2p_window": [0.5, 1.5], "steady_window": [0.5, 1.5]})
    doc.pop("case")
    if path == "survey":
        core = scenario_from_dict(dict(doc, scenario={"engine": "core"}), "j60").cases[0]
        s = core.well.survey(core.geometry.length)
        doc["well"] = {k: v for k, v in doc["well"].items() if k in ("shoe_depth", "mud_density") or k.startswith("mu_")}
        doc["well"].update(survey_md=list(s.md), survey_inclination=list(s.inclination), survey_azimuth=list(s.azimuth))
    a, b = (study_mod.run_case(scenario_from_dict(dict(doc, scenario={"engine": e}), "j60").cases[0],
                               fmu_root=fmu_root) for e in ("core", "fmu"))
    assert a.ok and b.ok, (a.error, b.error)
    for k in ("bit_speed", "surface_torque", "hook_load", "contact_torque", "stuck_contact_nodes"):
        x, y = b.run.data[k], a.run.data[k]
        assert x.shape == y.shape and np.abs(x - y).max() <= 1e-12 * max(np.abs(y).max(), 1e-300), k
    assert a.run.data["contact_torque"][-1] > 1e3 and a.run.data["hook_load"][-1] > 0

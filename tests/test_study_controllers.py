"""The deviated well with each top-drive controller (issue 18): the scenario is well_deviated_j60's string and well
driven through the top drive, each controller tuned as ``drillstring tune`` does, and a study of it reports the
controllers side by side against the stiff PI with their plots.  A 5 s run here; the 110 s study is
``drillstring run scenarios/well_deviated_j60_controllers.toml`` (benchmarks/topdrive_controllers.py)."""

from __future__ import annotations

import tomllib
from pathlib import Path

import pytest

from drillstring.model.topdrive import CONTROLLERS
from drillstring.studies.scenario import load_scenario, scenario_from_dict
from drillstring.studies.tune import first_modes

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"
CTRL = SCENARIOS / "well_deviated_j60_controllers.toml"
J60 = SCENARIOS / "well_deviated_j60.toml"


def test_the_scenario_is_the_j60_string_and_well_with_each_controller_tuned_at_its_first_mode():
    sc, ref = load_scenario(CTRL), load_scenario(J60).cases[0]
    assert [c.name for c in sc.cases] == [f"rpm{n}-{c}-{fs}" for n in (60, 150) for c in CONTROLLERS
                                          for fs in ("angular", "slip_rate")]
    for c in sc.cases:
        assert c.drive == "topdrive" and c.engine == "core" and c.name.endswith(c.friction_speed)
        assert c.geometry == ref.geometry and c.well == ref.well and c.damping == ref.damping
        assert c.wob_value == ref.wob_value
        assert c.topdrive.controller_in_use == c.name.split("-")[1]
        assert c.topdrive.stick_slip_frequency == pytest.approx(float(first_modes(c.geometry)[0]), rel=1e-8)
        assert c.topdrive.pipe_impedance == pytest.approx(ref.geometry.sections[0].impedance, rel=1e-12)
    assert sorted({c.rotary_speed_value for c in sc.cases}) == sorted(c.rotary_speed_value
                                                                      for c in load_scenario(J60).cases[:2])


@pytest.fixture(scope="module")
def short_study(tmp_path_factory):
    from drillstring.studies.plots import controller_plots
    from drillstring.studies.study import run_study

    doc = tomllib.loads(CTRL.read_text())
    doc["t_end"] = 5.0
    study = run_study(scenario_from_dict(doc, CTRL), tmp_path_factory.mktemp("ctrl"), progress=False, plots=False)
    controller_plots(study.results, study.out_dir)   # only these of the study plots (the others take long)
    return study


def _table(report: str, group: str) -> dict:
    """{controller: cells} of a group's table in the report's "Controllers side by side"."""
    section = report[report.index("## Controllers side by side"):]
    section = section[section.index(f"### {group}\n"):]
    lines = section.split("\n\n")[1].splitlines()
    head = [x.strip() for x in lines[0].strip("|").split("|")]
    rows = [[x.strip() for x in line.strip("|").split("|")] for line in lines[2:]]
    return {r[0]: dict(zip(head, r)) for r in rows}


@pytest.mark.parametrize("group", [f"rpm{n}-{fs}" for n in (60, 150) for fs in ("angular", "slip_rate")])
def test_a_short_run_reports_each_controller_against_the_stiff_pi(short_study, group):
    assert not short_study.failed
    report = (short_study.out_dir / "report.md").read_text()
    table = _table(report, group)
    assert list(table) == list(CONTROLLERS)
    for c, row in table.items():
        rpm, fs = group.split("-")
        r = next(r for r in short_study.results if r.case.name == f"{rpm}-{c}-{fs}")
        b = r.analysis["bit"]
        assert float(row["stuck fraction"]) == pytest.approx(b["stuck_fraction"], abs=5e-5)
        assert float(row["kp [N.m.s/rad]"]) == pytest.approx(r.case.topdrive.gains()["kp"], rel=1e-5)
        d = b["stuck_fraction_steady"] - next(x for x in short_study.results if x.case.name == f"{rpm}-stiff-{fs}"
                                              ).analysis["bit"]["stuck_fraction_steady"]
        assert float(row["change vs stiff, steady"]) == pytest.approx(d, abs=5e-5)
        assert row["against the stiff PI"] in (("-",) if c == "stiff" else
                                               ("cured", "made worse", "still sticks", "no stick-slip"))
        share = float(row["contact torque / surface torque"])
        assert 0.0 < share < 1.0       # the wall takes part of the surface torque in a 60 deg well
    assert (short_study.out_dir / f"controllers_{group}.png").stat().st_size > 0


def test_the_verdict_against_the_stiff_pi_follows_the_two_verdicts():
    from types import SimpleNamespace as NS

    from drillstring.studies.report import against_stiff

    def res(stick):
        return NS(analysis={"bit": {"stick_slip": stick}})

    assert [against_stiff(res(b), res(a)) for a, b in ((True, False), (False, True), (True, True), (False, False))] \
        == ["cured", "made worse", "still sticks", "no stick-slip"]


def test_a_study_with_one_controller_has_no_comparison(tmp_path):
    from drillstring.studies.study import run_study

    doc = tomllib.loads(CTRL.read_text())
    doc.update(t_end=1.0, sweep={"topdrive.controller": ["soft_torque"]})
    doc["friction"]["friction_speed"] = "slip_rate"
    study = run_study(scenario_from_dict(doc, CTRL), tmp_path, progress=False, plots=False)
    assert "## Controllers side by side" not in (tmp_path / "report.md").read_text()
    assert not study.failed


@pytest.mark.slow
def test_the_110_s_study_cures_the_150_rpm_stick_slip_with_soft_and_z_torque_only():
    """The full 110 s runs of the slip-rate cases: at 150 rpm soft_torque and z_torque cure the stiff
    PI's stick-slip and soft_speed does not; at 60 rpm none does (docs/topdrive.md)."""
    from drillstring.studies.report import against_stiff, controller_groups
    from drillstring.studies.study import run_case

    results = [run_case(c) for c in load_scenario(CTRL).cases if c.friction_speed == "slip_rate"]
    groups = controller_groups(results)
    verdicts = {g: {c: against_stiff(r, rs["stiff"]) for c, r in rs.items() if c != "stiff"}
                for g, rs in groups.items()}
    assert verdicts == {"rpm60-slip_rate": dict.fromkeys(("soft_speed", "soft_torque", "z_torque"), "still sticks"),
                        "rpm150-slip_rate": {"soft_speed": "still sticks", "soft_torque": "cured", "z_torque": "cured"}}

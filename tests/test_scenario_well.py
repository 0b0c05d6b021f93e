"""The scenario's [well] table: a profile or a survey, the hole, refusals naming the scenario key, and the core
engine running the string in the well."""

import numpy as np
import pytest

from drillstring.studies.scenario import ScenarioError, scenario_from_dict

BASE = {"scenario": {"name": "w", "engine": "core"}, "t_end": 1.0, "sample_rate": 100.0,
        "rotary_speed": {"value": 7.33}, "wob": {"value": 40e3}}
J = {"kickoff_depth": 500.0, "hold_inclination": 1.0, "shoe_depth": 800.0, "mu_kinetic_open": 0.25}


def _case(**kw):
    return scenario_from_dict(dict(BASE, **kw)).cases[0]


def test_a_profile_and_a_survey_resolve_to_the_same_well():
    a = _case(well=J).well
    assert a.path.hold_inclination == 1.0 and a.hole.shoe_depth == 800.0 and a.hole.mu_kinetic_open == 0.25
    s = a.path.survey(2150.0)
    b = _case(well={"survey_md": list(s.md), "survey_inclination": list(s.inclination),
                    "survey_azimuth": list(s.azimuth), "shoe_depth": 800.0, "mu_kinetic_open": 0.25}).well
    g = _case().geometry
    ca, cb = a.contact(g), b.contact(g)
    assert np.array_equal(ca.inclination, cb.inclination) and np.array_equal(ca.mu_kinetic, cb.mu_kinetic)
    assert _case().well is None


@pytest.mark.parametrize("well, key, value", [
    (dict(J, survey_md=[0, 3000], survey_inclination=[0, 0.5], survey_azimuth=[0, 0]), "well.kickoff_depth", 500.0),
    ({"survey_md": [0, 1000], "survey_inclination": [0, 0.5], "survey_azimuth": [0, 0]}, "well.survey_md", 1000.0),
    ({"survey_md": [0, 3000, 2000], "survey_inclination": [0, 0.5, 0.1], "survey_azimuth": [0, 0, 0]},
     "well.survey_md", 2000.0),
    ({"survey_md": [0, 3000], "survey_inclination": [0, 3.5], "survey_azimuth": [0, 0]}, "well.survey_inclination", 3.5),
    ({"hold_inclination": 4.0}, "well.hold_inclination", 4.0),
    ({"mu_static_open": 0.1}, "well.mu_kinetic_open", 0.3),
])
def test_refusals_name_the_scenario_key(well, key, value):
    with pytest.raises(ScenarioError) as e:
        _case(well=well)
    assert e.value.key == key and e.value.value == pytest.approx(value)


@pytest.mark.parametrize("engine", ["core", "fmu"])
def test_a_contact_diameter_below_the_outer_diameter_is_refused_by_key(engine):
    sections = [{"length": 2000.0, "outer_diameter": 0.127, "inner_diameter": 0.1086, "elements": 20,
                 "contact_diameter": 0.1}]
    with pytest.raises(ScenarioError) as e:
        _case(geometry={"sections": sections}, well=J, scenario={"name": "w", "engine": engine},
              communication_step=0.01)
    assert e.value.key == "geometry.sections[0].contact_diameter" and e.value.value == 0.1


def test_the_fmu_engine_refuses_a_mesh_over_the_node_limit():
    sections = [{"length": 2000.0, "outer_diameter": 0.127, "inner_diameter": 0.1086, "elements": 2000},
                {"length": 150.0, "outer_diameter": 0.2286, "inner_diameter": 0.0762, "elements": 1}]
    with pytest.raises(ScenarioError) as e:
        _case(geometry={"sections": sections}, well=J, scenario={"name": "w", "engine": "fmu"}, communication_step=0.01)
    assert e.value.key == "geometry.sections" and e.value.value == "2002 nodes" and "2001" in str(e.value)
    assert _case(geometry={"sections": sections}, well=J).geometry.sections[0].elements == 2000   # the core: any mesh


def test_a_well_needs_the_fe_model():
    with pytest.raises(ScenarioError) as e:
        scenario_from_dict(dict(BASE, well=J, model="lumped"))
    assert e.value.key == "well" and e.value.kind == "conflict"


def test_the_fmu_engine_takes_the_well_as_fmu_parameters():
    """engine = "fmu": the hole and the profile as well.*, a survey as the exact text well.survey (read back by the
    core's parser, the stations are the scenario's to the bit); more stations than the FMUs take are refused."""
    from drillstring.model.well import Survey

    fmu = dict(BASE, scenario={"name": "w", "engine": "fmu"}, communication_step=0.01)
    p = scenario_from_dict(dict(fmu, well=J)).cases[0].fmu_parameters("DrillString")
    assert p["well.hold_inclination"] == 1.0 and p["well.shoe_depth"] == 800.0 and p["well.survey"] == ""
    md, inc = [0.0, 700.0, 3000.0], [0.0, 0.1234567890123456, 1.0471975511965976]
    survey = {"survey_md": md, "survey_inclination": inc, "survey_azimuth": [0.0, 0.3, 2.9e-5]}
    p = scenario_from_dict(dict(fmu, well=survey)).cases[0].fmu_parameters("DrillString")
    back = Survey.from_text(p["well.survey"])
    assert list(back.md) == md and list(back.inclination) == inc and list(back.azimuth) == survey["survey_azimuth"]
    many = {"survey_md": [10.0 * k for k in range(301)], "survey_inclination": [0.0] * 301,
            "survey_azimuth": [0.0] * 301}
    with pytest.raises(ScenarioError) as e:
        scenario_from_dict(dict(fmu, well=many))
    assert e.value.key == "well.survey_md" and "at most 200" in str(e.value)


def test_the_core_engine_runs_the_string_in_the_well():
    from drillstring.studies.study import _run_core

    free, deviated = (_run_core(_case(**kw), None) for kw in ({}, {"well": J}))
    ts_free, ts_dev = free.data["surface_torque"], deviated.data["surface_torque"]
    assert ts_dev[-1] > 2.0 * ts_free[-1] > 0.0   # 1 s from rest: the wall holds the string back
    assert deviated.energy["contact_dissipated"] > 0 and free.energy["contact_dissipated"] == 0


def test_the_top_drive_case_runs_in_the_well():
    from drillstring.studies.study import _run_core

    run = _run_core(_case(drive="topdrive", well=J), None)
    assert run.energy["contact_dissipated"] > 0 and abs(run.energy["balance_residual"]) < 1e-9 * run.energy["input_work"]

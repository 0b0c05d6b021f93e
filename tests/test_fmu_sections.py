"""The pythonfmu DrillString FMU takes the string, its mesh and the well as parameters (issue 17, items 1-2):
the 5-section, 300-element string of tests/native/test_native_sections.py runs in fmpy in the FMU built with the
defaults (no rebuild) and equals the Python stepper on the same sections to 1e-12 of each output's peak (bit
outputs and the virtual sensors), also in the 40-station survey of tests/native/test_native_well.py (the String
well.survey; hook load, contact torque, stuck contact nodes); a gap in the slots is refused in one line naming
the slot, a bad survey at fmi2SetString naming the station."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent / "native"))

from test_fmu_lib import Fmu, built_fmus  # noqa: E402
from test_native_equality import assert_same, python_reference  # noqa: E402
from test_native_sections import DEPTHS, FIVE, slot_params  # noqa: E402
from test_native_well import fmi2_params  # noqa: E402

OUT = ("bit_speed", "bit_torque", "surface_torque", "twist", "energy_dissipated")
K = len(DEPTHS)
SENSORS = [f"sensor[{k}].{q}" for q in ("speed", "torque") for k in range(1, K + 1)]


@pytest.fixture(scope="module")
def drillstring_fmu(tmp_path_factory):
    return built_fmus(tmp_path_factory)["DrillString"]


def test_five_section_string_in_fmpy_equals_python_stepper(drillstring_fmu):
    p = slot_params(FIVE)
    st, advance = python_reference("DrillString", p)
    f = Fmu(drillstring_fmu)
    try:
        assert f.initialize(**p) == 0, f.errors()
        a, b = [], []
        for k in range(1400):
            u = {"rotary_speed": 6.0 if k < 800 else -4.0, "wob": 40e3}
            f.set(**u)
            assert f.step(0.01) == 0, f.errors()
            advance(20, u)
            a.append(f.get_many(OUT + tuple(SENSORS)))
            b.append([getattr(st, {"energy_dissipated": "dissipated"}.get(q, q)) for q in OUT]
                     + [st.sensor(p[f"sensor[{k}].depth"])[i] for i in (0, 1) for k in range(1, K + 1)])
        assert f.errors() == []
    finally:
        f.free()
    a, b = np.array(a), np.array(b)
    assert_same({q: a[:, i] for i, q in enumerate(OUT + tuple(SENSORS))},
                {q: b[:, i] for i, q in enumerate(OUT + tuple(SENSORS))})
    assert st.system.n_nodes == 301


def test_gap_in_the_slots_refused_naming_it(drillstring_fmu):
    f = Fmu(drillstring_fmu)
    try:
        assert f.initialize(**{"section[3].length": 0.0, "section[4].length": 50.0}) != 0
        errors = f.errors()
    finally:
        f.free()
    assert len(errors) == 1 and "section[3].length = 0" in errors[0] and "gap" in errors[0], errors


def test_contact_diameter_goes_through_the_slots_and_back():
    """A section's contact diameter (tool-joint OD; None: the outer diameter) is its slot's value (0: the outer
    diameter) and comes back from the slots; one smaller than the OD is refused naming the slot."""
    from drillstring.errors import ParameterError
    from drillstring.model.geometry import Section, slot_string
    from drillstring.model.parameters import MAX_NODES, fmu_values

    pipe = Section("pipe", length=1000.0, outer_diameter=0.127, inner_diameter=0.1086, elements=10,
                   contact_diameter=0.1683)
    bha = Section("bha", length=100.0, outer_diameter=0.2286, inner_diameter=0.0714, elements=5)
    v = fmu_values("DrillString", sections=(pipe, bha))
    assert v["section[1].contact_diameter"] == 0.1683 and v["section[2].contact_diameter"] == 0.0
    slots = [{f: v[f"section[{k}].{f}"] for f in ("length", "outer_diameter", "inner_diameter", "density",
                                                   "shear_modulus", "elements", "contact_diameter")}
             for k in range(1, 9)]
    back = slot_string(slots, MAX_NODES).sections
    assert [s.contact_diameter for s in back] == [0.1683, None]
    slots[1]["contact_diameter"] = 0.2
    with pytest.raises(ParameterError, match=r"sections\[1\]\.contact_diameter"):
        slot_string(slots, MAX_NODES)


WELL_OUT = OUT + ("hook_load", "contact_torque")


def test_five_sections_in_a_surveyed_well_in_fmpy_equal_the_core(drillstring_fmu):
    p = fmi2_params()
    st, advance = python_reference("DrillString", p)
    f = Fmu(drillstring_fmu)
    try:
        assert f.initialize(**p) == 0, f.errors()
        assert f.get("well.survey") == p["well.survey"]
        a, b, stuck = [], [], []
        for k in range(600):
            u = {"rotary_speed": 6.0 if k < 400 else -4.0, "wob": 40e3}
            f.set(**u)
            assert f.step(0.01) == 0, f.errors()
            advance(20, u)
            a.append(f.get_many(WELL_OUT))
            b.append([getattr(st, {"energy_dissipated": "dissipated"}.get(q, q)) for q in WELL_OUT])
            stuck.append((f.get("stuck_contact_nodes"), st.stuck_contact_nodes))
        assert f.errors() == []
    finally:
        f.free()
    a, b = np.array(a), np.array(b)
    assert_same({q: a[:, i] for i, q in enumerate(WELL_OUT)}, {q: b[:, i] for i, q in enumerate(WELL_OUT)})
    assert all(x == y for x, y in stuck) and max(x for x, _ in stuck) > 10
    assert np.abs(a[:, WELL_OUT.index("contact_torque")]).max() > 1e3


def test_bad_survey_refused_at_set_naming_the_station(drillstring_fmu):
    f = Fmu(drillstring_fmu)
    try:
        assert f.set(**{"well.survey": "0 0 0\n1000 20 0\n900 30 0\n"}) != 0
        errors = f.errors()
        assert f.get("well.survey") == ""   # refused: not taken
    finally:
        f.free()
    assert len(errors) == 1 and "well.survey: station 3 md = 900.0" in errors[0] and "must increase" in errors[0], errors


@pytest.mark.parametrize("form", ("tridiagonal", "modal"))
def test_lab_rig_with_two_point_inertias_in_fmpy_equals_the_core_engine(drillstring_fmu, form):
    """scenarios/lab_rig.toml with a second point inertia inside an element, engine fmu (its point inertias as the
    parameters point_inertia[k].*, under our master at a communication step of h), equals the core engine's run of the
    same scenario in the same form to 1e-12 (tests/native/test_native_point_inertias.py: the native FMUs)."""
    from drillstring.cosim.master import run_direct
    from drillstring.studies.study import simulate_case
    from test_native_point_inertias import OUT as PI_OUT
    from test_native_point_inertias import core_run, lab_case

    case = lab_case("fmu")
    values = {**case.fmu_parameters("DrillString"), "solver_form": {"tridiagonal": 1, "modal": 2}[form]}
    assert values["point_inertia[2].depth"] == 1.05 and values["point_inertia[3].inertia"] == 0.0
    got = run_direct(drillstring_fmu, values, case.rotary_speed, case.wob, case.t_end, step=case.communication_step,
                     sample_rate=case.sample_rate)
    assert got.meta["log"] == []
    core = lab_case("core")
    truth = simulate_case(core).data if form == "tridiagonal" else core_run(core, modal=True)
    assert_same({q: got.data[q] for q in PI_OUT}, {q: truth[q] for q in PI_OUT})


def test_bad_point_inertia_refused_naming_the_slot(drillstring_fmu):
    f = Fmu(drillstring_fmu)
    try:
        assert f.initialize(**{"point_inertia[2].depth": 2200.0, "point_inertia[2].inertia": 50.0}) != 0
        errors = f.errors()
    finally:
        f.free()
    assert len(errors) == 1 and "point_inertia[2].depth = 2200.0" in errors[0] and "below the bit" in errors[0], errors

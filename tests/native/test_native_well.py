"""The well in the native DrillString FMUs (issue 17, items 2-5): the 5-section, 300-element string in a
40-station survey (FMI 2.0: the text well.survey; FMI 3.0: the arrays survey.* sized by n_stations) runs in fmpy
and in a bare C host without rebuilding and equals the Python core in the same well to 1e-12 of each output's
peak (bit speed, surface torque, hook load, contact torque, stuck contact nodes); bad wells are refused before
any step, naming the variable and the value, and a refused set leaves the instance as it was.  The default well
is vertical: hook load = buoyed weight - wob, no contact torque."""

from __future__ import annotations

import math

import numpy as np
import pytest

from drillstring.model.parameters import SURVEY_STATIONS
from drillstring.model.well import Survey
from test_native_equality import STRING_OUT, assert_same, python_reference, run_pair
from test_native_hosts import c_host  # noqa: F401  (the C host fixture)
from test_native_sections import FIVE, configure, set_fmi3, slot_params, start_up_both_ways, structure

WELL_OUT = STRING_OUT + ("bit_mode", "hook_load", "contact_torque", "stuck_contact_nodes")
CONTACT = {"section[1].contact_diameter": 0.1683, "section[2].contact_diameter": 0.1651,   # 0: the OD
           "section[3].contact_diameter": 0.0, "section[4].contact_diameter": 0.0, "section[5].contact_diameter": 0.2159}
HOLE = {"well.mud_density": 1300.0, "well.shoe_depth": 900.0, "well.mu_static_cased": 0.25,
        "well.mu_kinetic_cased": 0.2, "well.mu_static_open": 0.35, "well.mu_kinetic_open": 0.3}


def survey_text(n=40, length=1900.0):
    """n stations to `length` m: vertical to 300 m, a build to 50 deg at 1200 m turning from azimuth 0 to 40 deg,
    then a hold (degrees with 6 decimals, as a survey listing gives them)."""
    lines = ["# md [m]  inclination [deg]  azimuth [deg]"]
    for k in range(n):
        md = length * k / (n - 1)
        f = min(1.0, max(0.0, (md - 300.0) / 900.0))
        lines.append(f"{md:.3f}\t{50.0 * f:.6f}\t{40.0 * f:.6f}")
    return "\n".join(lines) + "\n"


TEXT = survey_text()
SURVEY = Survey.from_text(TEXT)
LONG = Survey.from_text(survey_text(length=2200.0))   # for the default string (2150 m)


def fmi2_params():
    return {**slot_params(FIVE), **CONTACT, **HOLE, "well.survey": TEXT}


def arrays3(survey=SURVEY):
    return {"survey.md": survey.md, "survey.inclination": survey.inclination, "survey.azimuth": survey.azimuth}


def init3(f, p, survey=SURVEY, n_stations=None):
    """FMI 3.0: the FMI 2.0 values p (slots, well scalars) and the survey's arrays."""
    configure(f, **structure(p), n_stations=len(survey.md) if n_stations is None else n_stations)
    f.slave.enterInitializationMode(startTime=0.0)
    set_fmi3(f, {k: v for k, v in p.items() if "[" in k})
    f.set(**{k: v for k, v in p.items() if k.startswith("well.") and k != "well.survey"})
    for name, values in arrays3(survey).items():
        f.slave.setFloat64([f.vr[name]], list(values))
    return f


@pytest.mark.parametrize("fmi", (2, 3))
def test_five_sections_in_a_surveyed_well_equal_the_core(open_fmu, fmi):
    p = fmi2_params()
    st, advance = python_reference("DrillString", p)
    assert st.system.n_nodes == 301 and st.contact is not None and len(SURVEY.md) == 40
    f = open_fmu("DrillString", fmi)
    if fmi == 2:
        f.init(**p)
        assert f.get("well.survey") == TEXT
    else:
        init3(f, p)
        f.slave.exitInitializationMode()
    a, b = run_pair(f, st, advance, start_up_both_ways(), WELL_OUT)
    assert f.log == []
    assert_same(a, b)
    # the well acts: contact torque and stuck contact nodes; the hook load lies below the buoyed weight less the wob
    assert np.abs(a["contact_torque"]).max() > 1e3 and max(a["stuck_contact_nodes"]) > 10
    assert 0 < a["hook_load"][-1] < st.contact.weight.sum() - 40e3
    if fmi == 3:   # the contact torque at every node: the core's, summing to contact_torque
        nodes = np.asarray(f.get("node_contact_torque"), float)
        assert f.size("node_contact_torque") == 301 and np.array_equal(nodes, st.contact_node_torques)
        assert nodes[0] == 0.0 and nodes[-1] == 0.0 and np.count_nonzero(nodes) > 100
        assert abs(nodes.sum() - f.get("contact_torque")) <= 1e-12 * np.abs(nodes).sum()


@pytest.mark.parametrize("fmi", (2, 3))
def test_surveyed_well_in_the_c_host_equals_the_core(unzipped, c_host, fmi, tmp_path):  # noqa: F811
    """The same string and survey set in a bare C host (FMI 2.0: fmi2SetString of the survey file's text; FMI 3.0:
    n_stations in Configuration Mode, then the arrays) equals the Python core after 5 s."""
    from test_native_hosts import BIN, finals, run_host, token, vrs

    d = unzipped[("DrillString", fmi)]
    v = vrs(d, fmi)
    p = fmi2_params()
    scalars = {n: x for n, x in p.items() if n != "well.survey"}
    kind = lambda n: "i" if n.endswith(".elements") else "r"  # noqa: E731
    if fmi == 2:
        (tmp_path / "survey.txt").write_text(TEXT)
        sets = [f"{kind(n)}:{v[n]}={x!r}" for n, x in scalars.items()] + [f"s:{v['well.survey']}={tmp_path / 'survey.txt'}"]
    else:
        arrays = {}
        for n, x in scalars.items():
            if "[" not in n:
                arrays[n] = {1: x}
                continue
            base, k, field = n.replace("]", "[").split("[")
            arrays.setdefault(f"{base}{field}", {})[int(k)] = x
        arrays.update({n: dict(enumerate(a, 1)) for n, a in arrays3().items()})
        s = structure(p)
        sets = [f"u:{v['n_sections']}={s['n_sections']}", f"u:{v['n_nodes']}={s['n_nodes']}", f"u:{v['n_stations']}=40"]
        size = {"section": 5, "sensor": 16, "survey": 40}
        sets += [f"{kind(a)}:{v[a]}=" + ",".join(repr(float(x)) for k, x in sorted(xs.items())
                                                  if k <= size.get(a.split(".")[0], 1)) for a, xs in arrays.items()]
    sets += [f"r:{v['rotary_speed']}=5.0", f"r:{v['wob']}=40000.0"]
    reals = ("bit_speed", "surface_torque", "hook_load", "contact_torque")
    outs = [f"o:{v[n]}" for n in reals] + [f"n:{v['stuck_contact_nodes']}"]
    lib = d / "binaries" / BIN[fmi][0] / "DrillString.so"
    got = finals(run_host(["env", "-i", str(c_host), str(fmi), str(lib), token(d), "5.0", "0.01", *sets, *outs],
                          env={}))
    st, advance = python_reference("DrillString", p)
    for _ in range(500):
        advance(20, {"rotary_speed": 5.0, "wob": 40e3})
    for n in reals:
        want = getattr(st, n)
        assert abs(got[v[n]] - want) <= 1e-12 * max(abs(want), 1.0), (n, got[v[n]], want)
    assert got[v["stuck_contact_nodes"]] == st.stuck_contact_nodes
    assert abs(st.contact_torque) > 1e3


def test_vertical_default_well_hook_load_is_the_buoyed_weight_less_the_wob(open_fmu):
    """The default well is vertical (profile with hold_inclination 0): no wall contact, and the static hook load is
    the buoyed weight of the default string (2000 m pipe + 150 m collars, mud 1200 kg/m3) less the weight on bit."""
    f = open_fmu("DrillString", 2).init()
    for _ in range(20):
        f.set(rotary_speed=6.0, wob=40e3)
        f.step(0.01)
    g, rho, rho_m = 9.80665, 7850.0, 1200.0
    area = [math.pi / 4 * (0.127 ** 2 - 0.1086 ** 2), math.pi / 4 * (0.2286 ** 2 - 0.0762 ** 2)]
    weight = (area[0] * 2000.0 + area[1] * 150.0) * rho * g * (1 - rho_m / rho)
    assert abs(f.get("hook_load") - (weight - 40e3)) <= 1e-12 * weight
    assert f.get("contact_torque") == 0.0 and f.get("stuck_contact_nodes") == 0
    f3 = open_fmu("DrillString", 3).init()
    f3.set(rotary_speed=6.0, wob=40e3)
    f3.step(0.01)
    assert list(f3.get("node_contact_torque")) == [0.0] * 97


def test_fmi3_n_stations_sizes_the_survey_arrays(open_fmu):
    f = open_fmu("DrillString", 3)
    assert f.size("survey.md") == 0 and f.get("n_stations") == 0   # default: no survey, the profile
    configure(f, n_stations=40)
    assert f.size("survey.md") == 40 and f.size("survey.azimuth") == 40
    assert list(f.get("survey.inclination")) == [0.0] * 40
    assert f.call(f.slave.getFloat64, [f.vr["survey.md"]], nValues=39) != 0   # another size is refused
    assert "the 1 variables have 40 values" in f.last_error()
    f.slave.enterInitializationMode(startTime=0.0)
    for name, values in arrays3(LONG).items():
        f.slave.setFloat64([f.vr[name]], list(values))
    f.slave.exitInitializationMode()
    f.set(rotary_speed=6.0, wob=40e3)
    f.step(0.01)
    assert list(f.get("survey.md")) == list(LONG.md)
    assert f.get("contact_torque") != 0.0 and len(f.log) == 1   # only the refusal above


def bad_text(lines):
    return "\n".join(f"{md} {inc} {azi}" for md, inc, azi in lines)


STRAIGHT = [(0.0, 0.0, 0.0), (1000.0, 20.0, 0.0), (2500.0, 40.0, 10.0)]
SET_REFUSED = {   # FMI 2.0 survey texts refused at fmi2SetString: the words of the refusal
    "depth_not_increasing": (bad_text([(0.0, 0, 0), (1000.0, 20, 0), (1000.0, 30, 0)]),
                             ("well.survey: station 3 md = 1000", "must increase")),
    "inclination_over_180": (bad_text([(0.0, 0, 0), (1000.0, 190, 0), (2500.0, 40, 0)]),
                             ("well.survey: station 2 inclination = 3.316", "180 deg")),
    "not_three_numbers": ("0 0 0\n1000 20\n2500 40 10\n", ("well.survey: survey line 2 = 2", "three numbers")),
    "over_the_station_limit": (bad_text([(10.0 * k, 0, 0) for k in range(SURVEY_STATIONS + 1)]),
                               ("well.survey: stations = 201", f"more than {SURVEY_STATIONS} stations")),
}


@pytest.mark.parametrize("case", list(SET_REFUSED))
def test_fmi2_bad_survey_refused_at_set_instance_unchanged(open_fmu, case):
    text, words = SET_REFUSED[case]
    f = open_fmu("DrillString", 2)
    f.slave.setupExperiment(startTime=0.0)
    f.slave.enterInitializationMode()
    good = bad_text(STRAIGHT)
    f.set(**{"well.survey": good})
    assert f.call(f.slave.setString, [f.vr["well.survey"]], [text]) != 0
    assert len(f.log) == 1 and "\n" not in f.log[0][1] and all(w in f.log[0][1] for w in words), f.log
    assert f.get("well.survey") == good   # refused: the instance keeps the previous survey
    f.slave.exitInitializationMode()
    f.set(rotary_speed=6.0, wob=40e3)
    f.step(0.01)
    assert f.get("contact_torque") != 0.0


@pytest.mark.parametrize("fmi", (2, 3))
def test_well_path_shorter_than_the_string_refused_at_exit_init(open_fmu, fmi):
    short = Survey.from_text(bad_text([(0.0, 0, 0), (1000.0, 30, 0), (2000.0, 40, 0)]))   # the string: 2150 m
    f = open_fmu("DrillString", fmi)
    if fmi == 2:
        f.slave.setupExperiment(startTime=0.0)
        f.slave.enterInitializationMode()
        f.set(**{"well.survey": bad_text([(0.0, 0, 0), (1000.0, 30, 0), (2000.0, 40, 0)])})
    else:
        init3(f, {}, survey=short)
    assert f.call(f.slave.exitInitializationMode) != 0
    name = "well.survey: survey.md = 2000" if fmi == 2 else "survey.md = 2000"
    assert len(f.log) == 1 and name in f.log[0][1] and "shorter than the string" in f.log[0][1], f.log


def test_fmi3_bad_survey_arrays_refused(open_fmu):
    """FMI 3.0: an inclination beyond pi is refused at set time (its range), depths that do not increase at
    exitInitializationMode, naming the element; more stations than the limit in Configuration Mode."""
    f = open_fmu("DrillString", 3)
    f.slave.enterConfigurationMode()
    assert f.call(f.slave.setUInt64, [f.vr["n_stations"]], [SURVEY_STATIONS + 1]) != 0
    assert "n_stations = 201" in f.last_error() and "[0, 200]" in f.last_error()
    f.slave.exitConfigurationMode()
    bad = Survey.from_text(bad_text(STRAIGHT))
    init3(f, {}, survey=bad)
    inc = list(bad.inclination)
    inc[1] = 3.5
    assert f.call(f.slave.setFloat64, [f.vr["survey.inclination"]], inc) != 0
    assert "survey.inclination[2] = 3.5" in f.last_error()
    md = list(bad.md)
    md[2] = md[1]
    f.slave.setFloat64([f.vr["survey.md"]], md)
    assert f.call(f.slave.exitInitializationMode) != 0
    assert "survey.md[3] = 1000" in f.last_error() and "must increase" in f.last_error()
    assert len(f.log) == 3, f.log


def test_fmi2_state_carries_the_survey(open_fmu):
    """A serialized FMI 2.0 state carries the survey text and its stations: restored into an instance with the
    default (vertical) well, it runs on as the original and gives the text back."""
    p = {**HOLE, "section[1].contact_diameter": 0.1683, "well.survey": survey_text(length=2200.0)}
    a = open_fmu("DrillString", 2).init(**p)
    for _ in range(50):
        a.set(rotary_speed=6.0, wob=40e3)
        a.step(0.01)
    blob = a.slave.serializeFMUstate(a.slave.getFMUstate())
    b = open_fmu("DrillString", 2).init()
    b.slave.setFMUstate(b.slave.deSerializeFMUstate(blob))
    b.t = a.t
    assert b.get("well.survey") == p["well.survey"]
    for _ in range(50):
        for f in (a, b):
            f.set(rotary_speed=6.0, wob=40e3)
            f.step(0.01)
        assert b.get("bit_speed") == a.get("bit_speed") and b.get("contact_torque") == a.get("contact_torque")
    assert a.get("contact_torque") > 0.0 and a.log == [] and b.log == []


@pytest.mark.parametrize("fmi", (2, 3))
def test_vertical_default_well_steps_as_the_string_without_a_well(open_fmu, fmi):
    """The default well (vertical) leaves the step as it was: the FMU's run equals the core's stepper without any
    well bit for bit (Fig. 6 case, 4 s of stick-slip start-up)."""
    from drillstring.integrate.stepper import Stepper

    st, _ = python_reference("DrillString", {})
    plain = Stepper(st.system, st.friction, h=st.h, modal=st.modal)   # the form the FMU takes (auto)
    assert st.contact is not None and plain.contact is None
    f = open_fmu("DrillString", fmi).init()
    for _ in range(400):
        f.set(rotary_speed=7.33, wob=40e3)
        f.step(0.01)
        plain.advance(20, 7.33, 40e3)
        assert (f.get("bit_speed"), f.get("surface_torque")) == (plain.bit_speed, plain.surface_torque)
    assert f.get("bit_mode") in (-1, 0, 1) and f.get("contact_torque") == 0.0

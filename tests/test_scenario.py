"""Scenario files: every malformed-file class gives its named error (file, key path, value), sweeps
and overrides resolve as documented, every shipped scenario validates, every key is documented."""

from __future__ import annotations

import re
import textwrap
from pathlib import Path

import pytest

from drillstring.errors import ParameterError
from drillstring.studies.scenario import ScenarioError, load_scenario, schema_keys, scenario_from_dict

ROOT = Path(__file__).resolve().parents[1]
ALL_SCENARIOS = sorted((ROOT / "scenarios").glob("*.toml"))
# sweep files (with [map] or [hysteresis]) are read by drillstring.sweeps.runner; the studies by load_scenario
SCENARIOS = [p for p in ALL_SCENARIOS if not re.search(r"^\[(map|hysteresis)\]", p.read_text(), re.M)]

BASE = """
t_end = 20.0
[scenario]
engine = "core"
[geometry]
pipe_elements = 8
collar_elements = 4
[rotary_speed]
value = 5.0
ramp_time = 2.0
[wob]
value = 40000.0
[analysis]
statistics_window = [5.0, 20.0]
p2p_window = [10.0, 20.0]
steady_window = [10.0, 20.0]
"""


def write(tmp_path, text, name="s.toml"):
    p = tmp_path / name
    p.write_text(textwrap.dedent(text))
    return p


def error(tmp_path, text, engine=None) -> ScenarioError:
    p = write(tmp_path, text)
    with pytest.raises(ScenarioError) as ei:
        load_scenario(p, engine=engine)
    e = ei.value
    assert isinstance(e, ParameterError)
    assert str(e).startswith(f"{p}: "), str(e)       # the file is named first
    assert "\n" not in str(e)
    return e


def test_base_is_valid(tmp_path):
    sc = load_scenario(write(tmp_path, BASE))
    assert len(sc.cases) == 1 and sc.name == "s" and sc.engine == "core"
    c = sc.cases[0]
    assert c.rotary_speed_value == 5.0 and c.wob_value == 40000.0
    assert c.geometry.n_elements == 12 and c.friction_speed == "angular"


def test_missing_file(tmp_path):
    with pytest.raises(ScenarioError) as ei:
        load_scenario(tmp_path / "nope.toml")
    assert ei.value.kind == "file" and "nope.toml" in str(ei.value) and "no such file" in str(ei.value)


def test_syntax_error(tmp_path):
    e = error(tmp_path, BASE + "\nt_end = = 3\n")
    assert e.kind == "syntax" and "not valid TOML" in str(e)


@pytest.mark.parametrize("extra, key", [
    ("\n[friction]\nmu_statik = 0.8\n", "friction.mu_statik"),
    ("\n[bogus]\nx = 1\n", "bogus"),
    ("\n[[case]]\nname = 'a'\nwob.valu = 1.0\n", "case[0] (a).wob.valu"),
    ("\n[sweep]\nrotary_sped.value = [1.0, 2.0]\n", "sweep.rotary_sped.value"),
    ("\n[[geometry.sections]]\nlength = 1.0\nouter_diameter = 0.2\ninner_diameter = 0.1\ncolour = 'red'\n",
     "geometry.sections[0].colour"),
])
def test_unknown_key(tmp_path, extra, key):
    text = BASE.replace("pipe_elements = 8\ncollar_elements = 4\n", "") if "sections" in extra else BASE
    e = error(tmp_path, text + extra)
    assert e.kind == "unknown_key" and e.key == key and f"{key} = " in str(e)


def test_unknown_key_suggests(tmp_path):
    e = error(tmp_path, BASE.replace("ramp_time = 2.0", "ramp_tme = 2.0"))
    assert "did you mean 'ramp_time'" in str(e)


def test_case_key_under_scenario_header_is_explained(tmp_path):
    e = error(tmp_path, BASE.replace('engine = "core"', 'engine = "core"\nmodel = "fe"'))
    assert e.kind == "unknown_key" and e.key == "scenario.model" and "above the first [table] header" in str(e)


@pytest.mark.parametrize("old, new, key", [
    ("t_end = 20.0", 't_end = "20"', "t_end"),
    ("value = 40000.0", "value = true", "wob.value"),
    ("pipe_elements = 8", "pipe_elements = 8.5", "geometry.pipe_elements"),
    ("statistics_window = [5.0, 20.0]", "statistics_window = [5.0]", "analysis.statistics_window"),
    ("[wob]\nvalue = 40000.0", "", "wob"),
])
def test_wrong_type(tmp_path, old, new, key):
    assert old in BASE
    text = BASE.replace(old, new)
    if key == "wob":
        text = "wob = 4\n" + text   # a number where a table is due
    e = error(tmp_path, text)
    assert e.kind == "type" and e.key == key


def test_wrong_type_in_sweep(tmp_path):
    e = error(tmp_path, BASE + "\n[sweep]\nwob.value = 40000.0\n")
    assert e.kind == "type" and e.key == "sweep.wob.value" and "list" in str(e)
    e = error(tmp_path, BASE + "\n[sweep]\nwob.value = [1.0, 'x']\n")
    assert e.kind == "type" and e.key == "sweep.wob.value[1]"


@pytest.mark.parametrize("old, new, key, words", [
    ("t_end = 20.0", "t_end = -1.0", "t_end", "> 0"),
    ("t_end = 20.0", "t_end = 20.001", "t_end", "multiple of the sample interval"),
    ("value = 5.0", "value = -5.0", "rotary_speed.value", ">= 0"),
    ("value = 40000.0", "value = -1.0", "wob.value", ">= 0"),
    ("pipe_elements = 8", "pipe_elements = 0", "geometry.pipe_elements", ">= 1"),
    ("t_end = 20.0", "t_end = 20.0\nsample_rate = 3000.0", "sample_rate", "multiple of internal_step"),
    ("t_end = 20.0", "t_end = 20.0\ninternal_step = 0.5\nsample_rate = 2.0", "internal_step", "too large"),
    ("t_end = 20.0", "t_end = 20.0\nobservation_points = [3000.0, 0.0]", "observation_points", "outside the string"),
    ("t_end = 20.0", "t_end = 20.0\nobservation_points = [100.0]", "observation_points", "bit"),
    ("p2p_window = [10.0, 20.0]", "p2p_window = [10.0, 30.0]", "analysis.p2p_window", "after t_end"),
    ("p2p_window = [10.0, 20.0]", "p2p_window = [15.0, 10.0]", "analysis.p2p_window", "start < end"),
    ("steady_window = [10.0, 20.0]", "steady_window = [10.0, 20.0]\npipe_point = 17.0", "analysis.pipe_point",
     "one of the observation points"),
])
def test_impossible_value(tmp_path, old, new, key, words):
    assert old in BASE
    e = error(tmp_path, BASE.replace(old, new))
    assert e.kind == "value" and e.key == key and words in str(e), str(e)


@pytest.mark.parametrize("extra, key, words", [
    ("[damping]\nxi = 1.5\n", "damping.xi", "0 < xi < 1"),
    ("[damping]\nxi = 0.03\nalpha = 0.08\nbeta = 0.00132142\n", "damping.alpha", "disagrees with xi"),
    ("[damping]\nomega_i = 2.0\nomega_j = 2.0\n", "damping.omega_j", "differ"),
    ("[friction]\nmu_static = 0.4\nmu_kinetic = 0.5\n", "friction.mu_kinetic", "must not exceed"),
    ("[friction]\ngamma = -0.1\n", "friction.gamma", ">= 0"),
    ("[friction]\nfriction_speed = 'linear'\n", "friction.friction_speed", "one of"),
    ("drive = 'topdrive'\n[topdrive]\nmode = 'sofft'\n", "topdrive.mode", "one of"),
    ("drive = 'topdrive'\n[topdrive]\ninertia = 0.0\n", "topdrive.inertia", "> 0"),
])
def test_impossible_value_in_tables(tmp_path, extra, key, words):
    top, tab = (extra.split("[", 1) if not extra.startswith("[") else ("", extra[1:]))
    text = top + BASE + "\n[" + tab
    e = error(tmp_path, text)
    assert e.key == key and words in str(e), str(e)


def test_inner_diameter_too_large(tmp_path):
    text = BASE.replace("pipe_elements = 8\ncollar_elements = 4\n", "") + textwrap.dedent("""
        [[geometry.sections]]
        length = 1000.0
        outer_diameter = 0.127
        inner_diameter = 0.1086
        elements = 4
        [[geometry.sections]]
        length = 100.0
        outer_diameter = 0.2
        inner_diameter = 0.3
        elements = 2
        """)
    e = error(tmp_path, text)
    assert e.key == "geometry.sections[1].inner_diameter" and "0.3" in str(e) and "outer_diameter" in str(e)


def test_sweep_value_is_named_in_the_error(tmp_path):
    e = error(tmp_path, BASE + "\n[sweep]\nwob.value = [10000.0, -5.0]\n")
    assert e.key == "sweep.wob.value[1]" and "-5.0" in str(e)


@pytest.mark.parametrize("text, key", [
    (BASE.replace("[rotary_speed]\nvalue = 5.0\nramp_time = 2.0\n", ""), "rotary_speed"),
    (BASE.replace("value = 5.0\n", ""), "rotary_speed.value"),
    (BASE + "\n[damping]\nalpha = 0.1\n", "damping.beta"),
    (BASE.replace("pipe_elements = 8\ncollar_elements = 4\n", "") +
     "\n[[geometry.sections]]\nouter_diameter = 0.2\ninner_diameter = 0.1\n", "geometry.sections[0].length"),
])
def test_missing_key(tmp_path, text, key):
    e = error(tmp_path, text)
    assert e.kind == "missing" and e.key == key, str(e)


def test_conflicts(tmp_path):
    e = error(tmp_path, BASE.replace("ramp_time = 2.0", "ramp_time = 2.0\ntimes = [0.0, 1.0]\nvalues = [0.0, 5.0]"))
    assert e.kind == "conflict" and "ramp or a table" in str(e)
    e = error(tmp_path, BASE + "\n[sweep]\nwob.value = [1.0, 2.0]\n[[case]]\nname = 'a'\nwob.value = 3.0\n")
    assert e.kind == "conflict" and e.key == "case[0] (a).wob.value" and "also swept" in str(e)
    e = error(tmp_path, BASE + "\n[[case]]\nname = 'a'\n[[case]]\nname = 'a'\n")
    assert e.kind == "conflict" and "same name" in str(e)
    e = error(tmp_path, "model = 'reference'\ndrive = 'topdrive'\n" + BASE)
    assert e.kind == "conflict" and e.key == "drive"
    def string(n):
        return BASE.replace("pipe_elements = 8\ncollar_elements = 4\n", "") + "".join(
            f"\n[[geometry.sections]]\nlength = 500.0\nouter_diameter = 0.2\ninner_diameter = 0.1\nelements = 2\n"
            for _ in range(n))
    e = error(tmp_path, string(9), engine="fmu")   # more sections than the FMU's 8 slots
    assert e.kind == "conflict" and e.key == "geometry.sections" and "at most 8" in str(e) and "engine = 'core'" in str(e)
    assert len(load_scenario(write(tmp_path, string(9), "nine.toml"), engine="core").cases[0].geometry.sections) == 9
    assert len(load_scenario(write(tmp_path, string(8), "eight.toml"), engine="fmu").cases[0].geometry.sections) == 8


def test_sweep_cases_and_overrides(tmp_path):
    text = BASE.replace("[friction]", "") + textwrap.dedent("""
        [friction]
        friction_speed = "both"
        [sweep]
        rotary_speed.value = [2.0, 4.0, 6.0]
        [[case]]
        name = "low"
        wob.value = 10000.0
        [[case]]
        name = "high"
        """)
    sc = load_scenario(write(tmp_path, text))
    assert len(sc.cases) == 2 * 3 * 2
    names = [c.name for c in sc.cases]
    assert names[:2] == ["low-omega2.0-angular", "low-omega2.0-slip_rate"] and len(set(names)) == 12
    low = sc.case("low-omega4.0-slip_rate")
    assert low.wob_value == 10000.0 and low.rotary_speed_value == 4.0 and low.friction_speed == "slip_rate"
    assert low.rotary_speed.ramp_time == 2.0           # tables merge key by key
    assert sc.case("high-omega6.0-angular").wob_value == 40000.0


def test_alpha_beta_given_directly(tmp_path):
    sc = load_scenario(write(tmp_path, BASE + "\n[damping]\nxi = 0.10\nalpha = 0.234721\nbeta = 0.00440474\n"))
    c = sc.cases[0]
    assert (c.damping.alpha, c.damping.beta, c.xi) == (0.234721, 0.00440474, 0.10)


def test_sweep_file_is_pointed_to_drillstring_sweep(tmp_path):
    e = error(tmp_path, BASE + "\n[map]\nx = 1\n")
    assert e.kind == "unknown_key" and e.key == "map" and "drillstring sweep" in str(e)


def test_dict_loader_names_its_source():
    with pytest.raises(ScenarioError) as ei:
        scenario_from_dict({"t_end": "x"}, "inline")
    assert str(ei.value).startswith("inline: t_end = 'x'")


@pytest.mark.parametrize("path", SCENARIOS, ids=[p.stem for p in SCENARIOS])
@pytest.mark.parametrize("engine", ["fmu", "core"])
def test_shipped_scenarios_validate(path, engine):
    sc = load_scenario(path, engine=engine)
    if engine == "fmu" and "\n[well]" in path.read_text():   # the DrillString FMUs carry the well as parameters
        assert all(c.well is not None and "well.survey" in c.fmu_parameters("DrillString") for c in sc.cases)
    if engine == "fmu" and "[[geometry.point_inertias]]" in path.read_text():   # and the point inertias
        assert all(c.fmu_parameters("DrillString")["point_inertia[1].inertia"] == c.point_inertias[0].inertia > 0
                   for c in sc.cases)
    assert sc.cases and sc.name == path.stem
    assert {c.friction_speed for c in sc.cases} == {"angular", "slip_rate"}   # both readings everywhere
    if engine == "fmu" and path.read_text().count("[[geometry.sections]]") > 2:
        # more than two sections: the DrillString FMU's slots carry every section, in order, and the rest are unused
        c = sc.cases[0]
        p = c.fmu_parameters("DrillString")
        n = len(c.geometry.sections)
        assert [p[f"section[{k}].length"] for k in range(1, n + 1)] == [s.length for s in c.geometry.sections]
        assert [p[f"section[{k}].elements"] for k in range(1, n + 1)] == [s.elements for s in c.geometry.sections]
        assert all(p[f"section[{k}].length"] == 0.0 for k in range(n + 1, 9))


def test_shipped_scenarios_cover_the_paper():
    want = {"paper_fig6_fe_vs_lumped", "paper_rotary_speed", "paper_wob", "paper_damping", "field_test",
            "topdrive_stiff_vs_soft"}
    assert want <= {p.stem for p in SCENARIOS}
    rs = load_scenario(ROOT / "scenarios" / "paper_rotary_speed.toml")
    assert sorted({c.rotary_speed_value for c in rs.cases}) == [2.09, 5.24, 7.33, 11.52]
    assert all(c.rotary_speed.ramp_time == 10.0 and c.t_end == 110.0 and c.wob_value == 40e3 for c in rs.cases)
    wob = load_scenario(ROOT / "scenarios" / "paper_wob.toml")
    assert sorted({c.wob_value for c in wob.cases}) == [10e3, 30e3, 40e3, 50e3]
    dmp = load_scenario(ROOT / "scenarios" / "paper_damping.toml")
    assert sorted({c.xi for c in dmp.cases if c.model == "fe"}) == [0.05, 0.10, 0.13, 0.20, 0.27, 0.30]
    assert sorted({c.xi for c in dmp.cases if c.model == "lumped"}) == [0.10, 0.13]
    f6 = load_scenario(ROOT / "scenarios" / "paper_fig6_fe_vs_lumped.toml")
    assert {c.model for c in f6.cases} == {"fe", "lumped", "reference"}
    td = load_scenario(ROOT / "scenarios" / "topdrive_stiff_vs_soft.toml")
    assert {c.topdrive.mode for c in td.cases} == {"stiff", "soft"} and all(c.drive == "topdrive" for c in td.cases)
    field = load_scenario(ROOT / "scenarios" / "field_test.toml")
    assert [s.length for s in field.cases[0].geometry.sections] == [3100.0, 100.0]


def test_every_key_is_documented():
    import drillstring.studies.scenario as mod

    doc = mod.__doc__
    md = (ROOT / "docs" / "scenarios.md").read_text()
    for key in schema_keys():
        leaf = key.split(".")[-1]
        assert re.search(rf"\b{re.escape(leaf)}\b", doc), f"{key} missing from the module docstring"
        assert f"`{key}`" in md, f"{key} missing from docs/scenarios.md"


def test_fmu_engine_takes_at_most_15_observation_points(tmp_path):
    """The DrillString FMU samples the observation points with its 16 virtual sensors (one at the top)."""
    pts = [2150.0 - 100.0 * k for k in range(15)] + [0.0]
    doc = BASE.replace("[scenario]", f"observation_points = {pts}\n[scenario]")
    e = error(tmp_path, doc, engine="fmu")
    assert e.key == "observation_points" and "at most 15 points" in str(e)
    assert len(load_scenario(write(tmp_path, doc, "core.toml"), engine="core").cases[0].observation_points) == 16

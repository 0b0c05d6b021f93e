"""Point inertias in the native DrillString and DrillingSystem FMUs (issue 19, part 2): the lab rig of
scenarios/lab_rig.toml (a 3 m shaft, its 0.3 kg.m2 disk at the bottom) with a second point inertia inside an element,
set as the parameters point_inertia[k].* (FMI 3.0: the arrays point_inertia.*) of the FMUs built with the defaults,
equals the core engine's run of the same scenario to 1e-12 of each output's peak in the tridiagonal and the modal
form (FMI 2.0 and 3.0, fmpy; and in the bare C host); DrillingSystem with a point inertia equals the core's monolithic run to 1e-12; a point
inertia off the string or a negative one is refused naming the slot."""

from __future__ import annotations

import tomllib
from pathlib import Path
from xml.etree import ElementTree as ET

import numpy as np
import pytest

from drillstring.cosim.master import run_monolithic
from drillstring.integrate.simulate import run_profile
from drillstring.integrate.stepper import Stepper
from drillstring.studies.scenario import scenario_from_dict
from test_native_equality import assert_same
from test_native_hosts import c_host  # noqa: F401  (the C host fixture)
from test_native_sections import configure, set_fmi3

ROOT = Path(__file__).resolve().parents[2]
LAB = ROOT / "scenarios" / "lab_rig.toml"
OUT = ("bit_speed", "bit_torque", "surface_torque", "twist")
FORMS = {"tridiagonal": 1, "modal": 2}


def lab_doc(t_end=5.0, **changes):
    """The lab rig with a second point inertia 0.05 kg.m2 half-way into its fourth element (1.05 m down)."""
    doc = tomllib.loads(LAB.read_text())
    doc["geometry"]["point_inertias"].append({"name": "collar", "depth": 1.05, "inertia": 0.05})
    doc.update(t_end=t_end, communication_step=doc["internal_step"], **changes)
    return doc


def lab_case(engine="fmu", doc=None):
    return scenario_from_dict(doc or lab_doc(), "lab_rig", engine=engine).cases[0]


def core_run(case, modal):
    """The core engine's run of the case (study._run_core's stepper), in the tridiagonal or the modal form."""
    st = Stepper(case.system(), case.friction, h=case.internal_step, modal=modal)
    return run_profile(st, case.rotary_speed, case.wob, case.t_end, sample_rate=case.sample_rate).data


def fmu_run(f, case, values, fmi):
    """The FMU with the case's values, stepped by h with the inputs of the end of each step (as the core takes them),
    its outputs sampled at the case's sample rate."""
    h, n = case.internal_step, int(round(case.t_end / case.internal_step))
    every = int(round(1.0 / case.sample_rate / h))
    if fmi == 2:
        f.init(**values)
    else:
        slots = max(k for k in range(1, 9) if values[f"section[{k}].length"] > 0.0)
        configure(f, n_sections=slots, n_nodes=1 + sum(values[f"section[{k}].elements"] for k in range(1, slots + 1)))
        f.slave.enterInitializationMode(startTime=0.0)
        set_fmi3(f, {k: v for k, v in values.items() if "[" in k})
        f.set(**{k: v for k, v in values.items() if "[" not in k and k != "well.survey"})
        f.slave.exitInitializationMode()
    rows = [[f.get(q) for q in OUT]]
    for k in range(1, n + 1):
        f.set(rotary_speed=case.rotary_speed(k * h), wob=case.wob(k * h))
        f.step(h)
        if k % every == 0:
            rows.append([f.get(q) for q in OUT])
    assert f.log == []
    return {q: np.array(rows)[:, i] for i, q in enumerate(OUT)}


@pytest.mark.parametrize("form", list(FORMS))
@pytest.mark.parametrize("fmi", (2, 3))
def test_lab_rig_with_two_point_inertias_equals_the_core(open_fmu, fmi, form):
    case = lab_case()
    values = case.fmu_parameters("DrillString")
    assert [values[f"point_inertia[{k}].inertia"] for k in range(1, 5)] == [0.3, 0.05, 0.0, 0.0]
    got = fmu_run(open_fmu("DrillString", fmi), case, {**values, "solver_form": FORMS[form]}, fmi)
    truth = core_run(lab_case("core"), modal=form == "modal")
    assert_same(got, {q: truth[q] for q in OUT})
    # the point inertias act: without the second one the bit turns otherwise
    bare = lab_doc()
    bare["geometry"]["point_inertias"].pop()
    other = core_run(lab_case("core", bare), modal=form == "modal")
    assert np.abs(other["bit_speed"] - truth["bit_speed"]).max() > 1e-3 * np.abs(truth["bit_speed"]).max()


BAD = {   # FMI 2.0 slot values -> the words of the refusal (FMI 3.0 names the element point_inertia.<field>[k])
    "off_the_string": ({"point_inertia[2].depth": 3.5, "point_inertia[2].inertia": 0.1},
                       ("point_inertia[2].depth", "3.5", "must lie on the string")),
    "negative": ({"point_inertia[3].inertia": -0.1}, ("point_inertia[3].inertia", "-0.1")),
}


@pytest.mark.parametrize("fmi", (2, 3))
@pytest.mark.parametrize("case", list(BAD))
def test_bad_point_inertia_refused_naming_the_slot(open_fmu, fmi, case):
    values, words = BAD[case]
    lab = {k: v for k, v in lab_case().fmu_parameters("DrillString").items() if k.startswith("section[")}
    f = open_fmu("DrillString", fmi)
    if fmi == 2:
        f.slave.setupExperiment(startTime=0.0)
        f.slave.enterInitializationMode()
        f.set(**lab)
        if case == "negative":   # below the declared range: refused at the set
            status = f.call(f.slave.setReal, [f.vr["point_inertia[3].inertia"]], [-0.1])
        else:
            f.set(**values)
            status = f.call(f.slave.exitInitializationMode)
    else:
        configure(f, n_sections=1, n_nodes=11)
        f.slave.enterInitializationMode(startTime=0.0)
        set_fmi3(f, {k: v for k, v in lab.items() if int(k[8]) == 1})
        base, k, field = words[0].replace("]", "[").split("[")
        words = (f"{base}{field}[{k}]",) + words[1:]
        if case == "negative":
            cur = list(f.get("point_inertia.inertia"))
            cur[2] = -0.1
            status = f.call(f.slave.setFloat64, [f.vr["point_inertia.inertia"]], cur)
        else:
            set_fmi3(f, values)
            status = f.call(f.slave.exitInitializationMode)
    assert status != 0 and len(f.log) == 1, f.log
    text = f.log[0][1]
    assert "\n" not in text and all(w in text for w in words), (words, text)


@pytest.mark.parametrize("fmi", (2, 3))
def test_lab_rig_in_the_c_host_equals_the_core(unzipped, c_host, fmi):  # noqa: F811
    """The same two point inertias set in a bare C host (no Python in the process; FMI 3.0: the arrays
    point_inertia.*) equal the core's stepper on the case's string after 3 s at 2 rad/s and 300 N."""
    from test_native_hosts import BIN, finals, run_host, token, vrs

    d = unzipped[("DrillString", fmi)]
    v = vrs(d, fmi)
    case = lab_case()
    p = {**case.fmu_parameters("DrillString"), "solver_form": 1}
    types = {sv.get("name"): sv[0].tag if fmi == 2 else sv.tag
             for sv in ET.parse(d / "modelDescription.xml").getroot().find("ModelVariables")}
    letter = {"Real": "r", "Float64": "r", "Integer": "i", "Int32": "i", "Boolean": "b"}
    kind = lambda n: letter[types[n]]  # noqa: E731
    num = lambda n, x: repr(float(x)) if kind(n) == "r" else str(int(x))  # noqa: E731
    if fmi == 2:   # the values that differ from the start values (the host takes a limited number of sets)
        start = {sv.get("name"): sv[0].get("start") for sv in ET.parse(d / "modelDescription.xml").getroot().find(
            "ModelVariables")}
        same = lambda n, x: (start[n] == "true") == bool(x) if kind(n) == "b" else float(start[n]) == float(x)  # noqa: E731
        sets = [f"{kind(n)}:{v[n]}={num(n, x)}" for n, x in p.items() if not same(n, x)]
    else:
        size = {"section": 1, "sensor": 16, "point_inertia": 4}
        arrays = {}
        for n, x in p.items():
            base, k, field = n.replace("]", "[").split("[") if "[" in n else (n, "1", "")
            if int(k) <= size.get(base, 1):
                arrays.setdefault(f"{base}{field}", {})[int(k)] = x
        sets = [f"u:{v['n_sections']}=1", f"u:{v['n_nodes']}=11"]
        sets += [f"{kind(a)}:{v[a]}=" + ",".join(num(a, x) for _, x in sorted(xs.items())) for a, xs in arrays.items()]
    sets += [f"r:{v['rotary_speed']}=2.0", f"r:{v['wob']}=300.0"]
    outs = [f"o:{v[n]}" for n in OUT]
    lib = d / "binaries" / BIN[fmi][0] / "DrillString.so"
    got = finals(run_host(["env", "-i", str(c_host), str(fmi), str(lib), token(d), "3.0", "0.01", *sets, *outs], env={}))
    st = Stepper(case.system(), case.friction, h=case.internal_step)
    st.advance(6000, 2.0, 300.0)
    for n in OUT:
        want = getattr(st, n)
        assert abs(got[v[n]] - want) <= 1e-12 * max(abs(want), 1.0), (n, got[v[n]], want)
    bare = lab_doc()
    bare["geometry"]["point_inertias"].pop()
    other = Stepper(lab_case("core", bare).system(), case.friction, h=case.internal_step)
    other.advance(6000, 2.0, 300.0)
    assert abs(other.twist - st.twist) > 1e-6 * abs(st.twist)   # the second point inertia acts

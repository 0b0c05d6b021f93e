"""The eight native FMUs validate with fmpy (0 problems) and expose the pythonfmu slaves' contract (DrillingSystem:
its slave's declarations; it has no pythonfmu FMU): the same variable names, value references, causalities,
units, descriptions, min/max and start values (inputs gain a physical range where the pythonfmu declaration has
none); node_speed and node_contact_torque (the models with a well) are array variables sized by n_nodes in FMI 3.0;
no output depends on an input (no feedthrough)."""

from __future__ import annotations

import json
import sys
import tempfile
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import pytest

from native_helpers import FE_MODELS, MODELS, ROOT, SLAVES  # noqa: F401


def pythonfmu_variables(model):
    sys.path[:0] = [str(SLAVES), str(SLAVES / "models" / model)]
    import importlib

    cls = getattr(importlib.import_module(model), model)
    with tempfile.TemporaryDirectory() as td:
        (Path(td) / "build_options.json").write_text(json.dumps({}))
        xml = cls(instance_name="x", resources=td).to_xml()
    return {sv.get("name"): sv for sv in xml.find("ModelVariables")}


def md(path):
    with zipfile.ZipFile(path) as z:
        return ET.fromstring(z.read("modelDescription.xml"))


@pytest.mark.parametrize("fmi", (2, 3))
@pytest.mark.parametrize("model", MODELS)
def test_native_validates(native_fmus, fmi, model):
    from fmpy.validation import validate_fmu

    problems = validate_fmu(str(native_fmus[(model, fmi)]))
    assert problems == []


@pytest.mark.parametrize("model", MODELS)
def test_native_contract_equals_the_pythonfmu_fmu(native_fmus, model):
    ref = pythonfmu_variables(model)
    two = {sv.get("name"): sv for sv in md(native_fmus[(model, 2)]).find("ModelVariables")}
    three = {v.get("name"): v for v in md(native_fmus[(model, 3)]).find("ModelVariables")}
    assert set(two) == set(ref)
    n_nodes = sum(1 for n in ref if n.startswith("node_speed["))
    if n_nodes:   # DrillStringLumped: a fixed array
        assert three["node_speed"].find("Dimension").get("start") == str(n_nodes)
    if model in FE_MODELS:   # FMI 2.0 has no node speeds (its outputs do not depend on the mesh); 3.0 sizes them
        assert not any(n.startswith("node_speed") for n in two)
        sizes = {n: three[n].get("valueReference") for n in ("n_sections", "n_nodes")}
        assert three["node_speed"].find("Dimension").get("valueReference") == sizes["n_nodes"]
        assert three["node_contact_torque"].find("Dimension").get("valueReference") == sizes["n_nodes"]
        assert three["node_contact_torque"].get("unit") == "N.m" and "node_contact_torque" not in two
        assert three["section.length"].find("Dimension").get("valueReference") == sizes["n_sections"]
        assert three["n_sections"].tag == "UInt64" and three["n_sections"].get("causality") == "structuralParameter"
    assert not any("[" in n for n in three)
    tag3 = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean"}
    for name, r in ref.items():
        n = two[name]
        for key in ("valueReference", "causality", "variability", "description"):
            assert n.get(key) == r.get(key), (name, key)
        rc, nc = r[0], n[0]
        assert nc.tag == rc.tag
        for key in ("unit", "start", "min", "max"):
            if rc.get(key) is None:
                continue
            if key == "unit" or rc.tag in ("Boolean", "String"):
                assert nc.get(key) == rc.get(key), (name, key)
            else:
                assert float(nc.get(key)) == float(rc.get(key)), (name, key)
        if r.get("causality") == "input":
            assert nc.get("min") is not None and nc.get("max") is not None, name
        if rc.tag == "String":   # FMI 3.0: the survey text is the arrays survey.* sized by n_stations
            assert name == "well.survey" and name not in three
            assert all(three[f"survey.{a}"].find("Dimension").get("valueReference") ==
                       three["n_stations"].get("valueReference") for a in ("md", "inclination", "azimuth"))
            continue
        base, _, field = name.replace("]", "").partition("[")
        v3 = three[base + ("." + field.split(".", 1)[1] if "." in field else "")]
        assert v3.tag == tag3[rc.tag]
        if "[" not in name:
            assert v3.get("valueReference") == r.get("valueReference")
            for key in ("unit", "min", "max", "start"):
                assert v3.get(key) == nc.get(key), (name, key)
            assert v3.get("description") == r.get("description")


@pytest.mark.parametrize("fmi", (2, 3))
@pytest.mark.parametrize("model", MODELS)
def test_native_no_feedthrough_and_capabilities(native_fmus, fmi, model):
    root = md(native_fmus[(model, fmi)])
    cs = root.find("CoSimulation")
    assert cs.get("needsExecutionTool") == "false"
    assert cs.get("canHandleVariableCommunicationStepSize") == "true"
    s = "state" if fmi == 2 else "State"
    assert cs.get(f"canGetAndSetFMU{s}") == "true" and cs.get(f"canSerializeFMU{s}") == "true"
    ms = root.find("ModelStructure")
    outs = ms.find("Outputs").findall("Unknown") if fmi == 2 else ms.findall("Output")
    assert outs and all(u.get("dependencies") == "" for u in outs)
    with zipfile.ZipFile(native_fmus[(model, fmi)]) as z:
        names = set(z.namelist())
    plat = ("linux64", "win64") if fmi == 2 else ("x86_64-linux", "x86_64-windows")
    assert f"binaries/{plat[0]}/{model}.so" in names
    assert "sources/model.c" in names and "sources/dscore.c" in names
    assert (fmi == 2) or "sources/buildDescription.xml" in names


def test_native_build_without_the_cross_compiler(native_build, tmp_path, monkeypatch, capsys):
    """Where mingw-w64 is missing the build says so in one line and ships the Linux binary and the sources."""
    from fmpy.validation import validate_fmu

    monkeypatch.setattr(native_build, "MINGW", "no-such-x86_64-w64-mingw32-gcc")
    paths = native_build.build(tmp_path, only=["TopDrive"], versions=(2, 3), quiet=True)
    lines = [l for l in capsys.readouterr().out.splitlines() if "not found" in l]
    assert len(lines) == 1 and "no Windows DLLs" in lines[0]
    for p in paths:
        with zipfile.ZipFile(p) as z:
            names = z.namelist()
        assert not any(n.endswith(".dll") for n in names)
        assert any(n.endswith("TopDrive.so") for n in names) and "sources/dscore.c" in names
        assert validate_fmu(str(p)) == []


def test_native_doc_states_the_input_ranges_the_fmus_enforce(native_fmus):
    """docs/native_fmus.md quotes every input's range as `name` in [lo, hi]: the min/max the FMUs declare."""
    import re

    text = (ROOT / "docs" / "native_fmus.md").read_text()
    quoted = {m.group(1): (float(m.group(2)), float(m.group(3)))
              for m in re.finditer(r"`(\w+)` in \[(-?[\d.e+]+), (-?[\d.e+]+)\]", text)}
    declared = {}
    for model in MODELS:
        for v in md(native_fmus[(model, 3)]).find("ModelVariables"):
            if v.get("causality") == "input":
                declared[v.get("name")] = (float(v.get("min")), float(v.get("max")))
    assert quoted == declared

"""Build the native (C, no Python) FMUs: DrillString, DrillStringLumped, TopDrive and DrillingSystem (the top drive
and the string in one stepper) as FMI 2.0 and FMI 3.0 co-simulation FMUs around the one C core
(fmu_src/drillstring/core/).

    python -m drillstring.fmi.native_build [--out build] [--only NAME] [--fmi 2 3]

Layout (after the Modelica Reference-FMUs): the FMI wrappers are written once (fmi/native/fmi2Functions.c,
fmi3Functions.c, ds_cosim.c, model.h); each model is one folder fmi/models/<Model>/ with model.c (glue to the
core) and readme.md (equations).  Per FMU this script

* takes the variables (names, value references, units, descriptions, min/max, start values) from ONE function,
  :func:`native_variables`, which reads the pythonfmu slave declarations of drillstring/fmi/models/<Model>/<Model>.py, so both FMU
  kinds expose the same contract;
* generates model_variables.h (the C variable table) and modelDescription.xml (2.0 or 3.0; in 3.0 node_speed is
  one array variable), with unit definitions and a ModelStructure without feedthrough;
* compiles binaries/linux64/<id>.so (2.0) or binaries/x86_64-linux/<id>.so (3.0) with gcc -O2 (portable, no
  -march=native) and the win64 / x86_64-windows DLL with x86_64-w64-mingw32-gcc when it is installed (else one
  line says so and the other binaries ship);
* copies sources/ (everything needed to compile the FMU with a C99 compiler alone, plus buildDescription.xml in
  3.0) and documentation/, and zips to <out>/fmi2/<Model>.fmu and <out>/fmi3/<Model>.fmu.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import uuid
import zipfile
from pathlib import Path
from xml.etree import ElementTree as ET

from ..core import C_SOURCES as CORE_C
from ..core import SOURCES as CORE_SOURCES
from ..model.parameters import NATIVE_MODELS as MODELS
from ..model.parameters import calculated_dependencies, parts
from ..model.parameters import (GRID_TOLERANCE, MAX_NODES, MAX_STEPS_NATIVE, MODAL_AUTO_MAX_NODES, POINT_TOLERANCE, START_SPACING_LIMIT, START_TIME_MAX,
                                STEP_RELATIVE_TOLERANCE)
from .build import CHECKOUT, UNITS, default_fmu_dir

HERE = Path(__file__).resolve().parent            # drillstring/fmi
NATIVE = HERE / "native"
MODELS_DIR = HERE / "models"
CORE_DIR = HERE.parent / "core"
SLAVES = HERE                                     # the plumbing the pythonfmu slaves import
MINGW = "x86_64-w64-mingw32-gcc"
CFLAGS = ["-std=c99", "-O2", "-Wall", "-Wextra", "-Wno-unused-parameter"]

FMI_HEADERS = {2: ("fmi2Functions.h", "fmi2FunctionTypes.h", "fmi2TypesPlatform.h"),
               3: ("fmi3Functions.h", "fmi3FunctionTypes.h", "fmi3PlatformTypes.h")}
PLATFORMS = {2: {"linux": "linux64", "windows": "win64"}, 3: {"linux": "x86_64-linux", "windows": "x86_64-windows"}}
# the log categories the native FMUs use (<LogCategories> of both FMI versions; MV_LOG_CATEGORIES in C)
LOG_CATEGORIES = (("logStatusError", "a refused call: the function, the variable or argument and its value (always "
                                     "logged, whatever fmi2SetDebugLogging / fmi3SetDebugLogging say)"),
                  ("logEvents", "a communication point taken as the FMU's own time t0 + n h (the host's clock off "
                                f"the grid by more than {GRID_TOLERANCE:g} h)"))


# --------------------------------------------------------------------------------------------------
# the variables: one function

def _slave_class(model: str):
    """The pythonfmu slave class of ``model`` (models/<Model>/<Model>.py; its declarations are the contract)."""
    for d in (SLAVES, MODELS_DIR / model):
        if str(d) not in sys.path:
            sys.path.insert(0, str(d))
    import importlib

    return getattr(importlib.import_module(model), model)


def native_variables(model: str, fmi: int = 2, **build_options) -> dict:
    """The FMU contract of ``model`` as the pythonfmu slave declares it.

    Returns {"model", "description", "default_experiment": {start, stop, step}, "options",
    "variables": [...]}, each variable a dict with name, vr, count (n for the node_speed array), type
    (Real/Integer/Boolean), causality, variability, initial, description, start, min, max, unit.  The slave is
    instantiated the way pythonfmu's builder does and its modelDescription is read back, so the native FMUs get
    exactly the names, units, descriptions, ranges and defaults of the pythonfmu FMUs, which declare their
    inputs and parameters from the parameter schema (drillstring.model.parameters).
    """
    cls = _slave_class(model)
    with tempfile.TemporaryDirectory(prefix="dsnative_vars_") as td:
        (Path(td) / "build_options.json").write_text(json.dumps(build_options))
        slave = cls(instance_name="native_build", resources=td)
        xml = slave.to_xml()
    scalars = []
    for sv in xml.find("ModelVariables"):
        child = sv[0]
        num = lambda k: float(child.get(k)) if child.get(k) is not None else None  # noqa: E731
        start = child.get("start")
        if start is not None:
            start = {"Real": float, "Integer": int, "Boolean": lambda s: s == "true", "String": str}[child.tag](start)
        scalars.append({
            "name": sv.get("name"), "vr": int(sv.get("valueReference")), "type": child.tag,
            "causality": sv.get("causality") or "local", "variability": sv.get("variability") or "continuous",
            "initial": sv.get("initial"), "description": sv.get("description") or "", "start": start,
            "min": num("min"), "max": num("max"), "unit": child.get("unit"),
        })
    # collapse name[1..n] and name[1..n].field into one array variable (name, name.field)
    variables = []
    for v in scalars:
        m = ARRAY_ELEMENT.match(v["name"])
        if m:
            base = m.group(1) + (f".{m.group(3)}" if m.group(3) else "")
            last = variables[-1] if variables else None
            if last and last["name"] == base and last["vr"] + last["count"] == v["vr"]:
                last["count"] += 1
                last["element_descriptions"].append(v["description"])
                last["element_names"].append(v["name"])
                last["element_starts"].append(v["start"])
                continue
            v = dict(v, name=base, count=1, element_descriptions=[v["description"]], element_names=[v["name"]],
                     element_starts=[v["start"]])
            v["description"] = ARRAY_DESCRIPTIONS.get(base, re.sub(r"\b(section|sensor|point inertia) 1\b", r"\1 k",
                                                                   v["description"]))
        else:
            v = dict(v, count=1)
        if v["causality"] == "input" and (v["min"] is None or v["max"] is None):
            raise ValueError(f"{model}.{v['name']}: an input needs a range (declare it in the parameter schema)")
        variables.append(v)
    if fmi == 3 and "DrillString" in parts(model):
        variables = fmi3_structure(variables)
    # the independent variable (FMI 3.0 requires it; FMI 2.0 leaves it implicit): last value reference
    variables.append({"name": "time", "vr": max(v["vr"] + v["count"] for v in variables), "count": 1, "type": "Real",
                      "causality": "independent", "variability": "continuous", "initial": None,
                      "description": "simulation time", "start": None, "min": None, "max": None, "unit": "s"})
    de = type(slave).default_experiment
    return {"model": model, "description": type(slave).description, "options": dict(build_options),
            "author": getattr(type(slave), "author", None), "license": getattr(type(slave), "license", None),
            "default_experiment": {"start": de.start_time, "stop": de.stop_time, "step": de.step_size},
            "variables": variables}


ARRAY_ELEMENT = re.compile(r"^(\w+)\[(\d+)\](?:\.(\w+))?$")   # node_speed[3], section[2].length
ARRAY_DESCRIPTIONS = {"node_speed": "angular speed at every node from the top (rotary table, 1) to the bit",
                      "node_contact_torque": "torque of the borehole wall's contact friction at every node from the "
                                             "top (1) to the bit (> 0 resists forward rotation; 0 at the top, at the "
                                             "bit and off the wall), average over the last internal step; the sum is "
                                             "contact_torque"}


def node_array(name: str, vr: int, unit: str) -> dict:
    """An FMI 3.0 output array over the nodes (MAX_NODES value slots from ``vr``, sized by n_nodes)."""
    return {"name": name, "vr": vr, "count": MAX_NODES, "type": "Real", "causality": "output",
            "variability": "continuous", "initial": None, "description": ARRAY_DESCRIPTIONS[name],
            "start": None, "min": None, "max": None, "unit": unit,
            "element_names": [f"{name}[{k}]" for k in range(1, MAX_NODES + 1)],
            "element_starts": [0.0] * MAX_NODES, "element_descriptions": [""] * MAX_NODES}


def fmi3_structure(variables: list) -> list:
    """FMI 3.0 DrillString (and DrillingSystem): the structural parameters n_sections, n_nodes and n_stations
    (parameter schema, STRUCTURAL) after the FMI 2.0 variables, the section arrays sized by n_sections, node_speed
    (MAX_NODES value slots) sized by n_nodes, the survey arrays (SURVEY_STATIONS slots, SURVEY_ARRAYS) sized by
    n_stations in place of the survey text well.survey, then node_contact_torque sized by n_nodes
    (ARRAY_DIMENSIONS); the value table keeps every array at its maximum size, get/set use the current one."""
    from ..model.parameters import ARRAY_DIMENSIONS, STRUCTURAL, SURVEY_ARRAYS, SURVEY_STATIONS

    vr = max(v["vr"] + v["count"] for v in variables)
    out = [v for v in variables if v["type"] != "String"]
    for p in STRUCTURAL:
        out.append({"name": p.fmu, "vr": vr, "count": 1, "type": "UInt64", "causality": "structuralParameter",
                    "variability": "fixed", "initial": None, "description": p.description, "start": p.default,
                    "min": p.fmu_range[0], "max": p.fmu_range[1], "unit": None})
        vr += 1
    out.append(node_array("node_speed", vr, "rad/s"))
    vr += MAX_NODES
    for p in SURVEY_ARRAYS:
        out.append({"name": p.fmu, "vr": vr, "count": SURVEY_STATIONS, "type": "Real", "causality": "parameter",
                    "variability": "fixed", "initial": None, "description": p.description, "start": p.default,
                    "min": p.fmu_range[0], "max": p.fmu_range[1], "unit": p.unit,
                    "element_names": [f"{p.fmu}[{k}]" for k in range(1, SURVEY_STATIONS + 1)],
                    "element_starts": [p.default] * SURVEY_STATIONS, "element_descriptions": [""] * SURVEY_STATIONS})
        vr += SURVEY_STATIONS
    if any(v["name"] == "contact_torque" for v in variables):   # the models with a well
        out.append(node_array("node_contact_torque", vr, "N.m"))   # last: the other value references stay
    for v in out:
        dim = ARRAY_DIMENSIONS.get(v["name"].split(".")[0])
        if dim and "element_names" in v:
            v["dim"] = dim
    return out


def _units():
    return UNITS


# --------------------------------------------------------------------------------------------------
# generated C table

def _cnum(x, default):
    if x is None:
        return default
    if isinstance(x, bool):
        return "1.0" if x else "0.0"
    return repr(float(x)) if math.isfinite(float(x)) else default


CAUS = {"parameter": "MV_PARAMETER", "calculatedParameter": "MV_CALCULATED", "input": "MV_INPUT",
        "output": "MV_OUTPUT", "local": "MV_CONSTANT", "independent": "MV_INDEPENDENT",
        "structuralParameter": "MV_STRUCTURAL"}
TYPES = {"Real": "MV_REAL", "Integer": "MV_INTEGER", "Boolean": "MV_BOOLEAN", "UInt64": "MV_UINT64",
         "String": "MV_STRING"}


def element_name(name: str, k: int, fmi: int) -> str:
    """The name of element k (1-based) of an array variable: FMI 2.0 section[k].length, node_speed[k]; FMI 3.0
    section.length[k] (the array section.length), node_speed[k]."""
    base, _, field = name.partition(".")
    return f"{base}[{k}].{field}" if fmi == 2 and field else f"{name}[{k}]"


def field_map(model: str, fmi: int) -> list:
    """(core field, FMU variable) pairs where the two names differ, as the core's errors name them: section
    fields as sections[i].<field>, the sensors' depths as sensors[i].depth, the point inertias' fields as
    point_inertias[i].<field> (fe_string.h), the others by their field name
    (drillstring.model.parameters)."""
    from ..model.parameters import POINT_INERTIAS, SENSORS, fmu_parameters, slot_index

    out = []
    for p in fmu_parameters(model):
        if p.group in ("pipe", "collar"):
            out.append((f"sections[{('pipe', 'collar').index(p.group)}].{p.field}", p.fmu))
        elif slot_index(p) >= 0:
            out.append((f"sections[{slot_index(p)}].{p.field}", element_name(f"section.{p.field}", slot_index(p) + 1, fmi)))
        elif p.group != "fmu" and p.field != p.fmu and not p.group.startswith(("sensor[", "point_inertia[")):
            out.append((p.field, p.fmu))
    if "DrillString" in parts(model):
        out += [(f"sensors[{k}].depth", element_name("sensor.depth", k + 1, fmi)) for k in range(SENSORS)]
        out += [(f"point_inertias[{k}].{f}", element_name(f"point_inertia.{f}", k + 1, fmi))
                for f in ("depth", "inertia") for k in range(POINT_INERTIAS)]
    return out


def c_name(name: str) -> str:
    """A variable's name as a C identifier (section.length -> section_length)."""
    return name.replace(".", "_")


def model_variables_h(spec: dict, token: str, fmi: int) -> str:
    """The C variable table.  A String parameter (FMI 2.0 DrillString's well.survey) keeps its text in the instance
    and the stations it holds in value slots after the variables' (MV_N_VISIBLE ..): 1 + 3 SURVEY_STATIONS values
    (the count, md, inclination, azimuth), which FMU states carry with the other values."""
    from ..model.parameters import SURVEY_STATIONS

    vs = spec["variables"]
    n_visible = max(v["vr"] + v["count"] for v in vs)
    strings = [v for v in vs if v["type"] == "String"]
    if len(strings) > 1:
        raise ValueError(f"{spec['model']}: the native FMUs take at most one String variable")
    n_values = n_visible + (1 + 3 * SURVEY_STATIONS if strings else 0)
    index = [-1] * n_values
    for i, v in enumerate(vs):
        for k in range(v["count"]):
            index[v["vr"] + k] = i
    lines = [f"/* generated by fmu_src/drillstring/fmi/native_build.py for {spec['model']}: do not edit */",
             "#ifndef MODEL_VARIABLES_H", "#define MODEL_VARIABLES_H", "#include <math.h>",
             f'#define MV_MODEL_ID "{spec["model"]}"', f'#define MV_TOKEN "{token}"',
             f"#define DSI_MAX_NODES {MAX_NODES}",
             f"#define DSI_MODAL_AUTO_MAX_NODES {MODAL_AUTO_MAX_NODES}",
             f"#define MV_N_VARS {len(vs)}", f"#define MV_N_VALUES {n_values}", f"#define MV_N_VISIBLE {n_visible}",
             f"#define MV_N_LOG_CATEGORIES {len(LOG_CATEGORIES)}",
             f"#define DSI_GRID_TOL {GRID_TOLERANCE!r}", f"#define DSI_STEP_REL_TOL {STEP_RELATIVE_TOLERANCE!r}",
             f"#define DSI_POINT_TOL {POINT_TOLERANCE!r}", f"#define DSI_START_SPACING {START_SPACING_LIMIT!r}",
             f"#define DSI_START_MAX {START_TIME_MAX!r}",
             f"#define DSI_MAX_STEPS {MAX_STEPS_NATIVE}L"]
    if strings:
        lines += [f"#define MV_STRING_VR {strings[0]['vr']}", f"#define DSI_SURVEY_STATIONS {SURVEY_STATIONS}",
                  f"#define VS_survey {n_visible}   /* the stations of the text: count, md, inclination, azimuth */"]
    elif fmi == 3 and any(v["name"] == "survey.md" for v in vs):
        lines.append(f"#define DSI_SURVEY_STATIONS {SURVEY_STATIONS}")
    for v in vs:
        lines.append(f"#define VR_{c_name(v['name'])} {v['vr']}")
        if v["causality"] == "independent":
            lines.append(f"#define MV_TIME_VR {v['vr']}")
        if "element_names" in v:
            lines.append(f"#define N_{c_name(v['name'])} {v['count']}")
    lines += ["#ifdef MV_DEFINE_TABLE", "static const mv_var MV_VARS[MV_N_VARS] = {"]
    by_name = {v["name"]: v for v in vs}
    for v in vs:
        start = v["start"] if v["start"] is not None and v["type"] != "String" else 0.0
        element = f'"{element_name(v["name"], 0, fmi).replace("[0]", "[%u]")}"' if "element_names" in v else "0"
        dim = by_name[v["dim"]]["vr"] if v.get("dim") else -1
        lines.append(f'    {{{v["vr"]}u, {v["count"]}, {dim}, "{v["name"]}", {element}, {TYPES[v["type"]]}, '
                     f'{CAUS[v["causality"]]}, {_cnum(start, "0.0")}, {_cnum(v["min"], "-HUGE_VAL")}, '
                     f'{_cnum(v["max"], "HUGE_VAL")}}},')
    lines += ["};", "static const char *const MV_LOG_CATEGORIES[MV_N_LOG_CATEGORIES] = {"]
    lines += [f'    "{name}",' for name, _ in LOG_CATEGORIES]
    lines += ["};", "/* core field -> FMU variable (from the parameter schema) */",
              "static const char *const MV_FIELD_MAP[][2] = {"]
    lines += [f'    {{"{a}", "{b}"}},' for a, b in field_map(spec["model"], fmi)] + ["    {0, 0}"]
    starts = [0.0] * n_values
    for v in vs:
        for k in range(v["count"]):
            starts[v["vr"] + k] = 0.0 if v["type"] == "String" else \
                (v["element_starts"][k] if "element_starts" in v else v["start"]) or 0.0
    lines += ["};", "/* the start value of every value reference (each array element its own) */",
              "static const double MV_START[MV_N_VALUES] = {"]
    lines += ["    " + ", ".join(_cnum(x, "0.0") for x in starts[k:k + 8]) + "," for k in range(0, n_values, 8)]
    lines += ["};", "static const short MV_VR_INDEX[MV_N_VALUES] = {"]
    lines += ["    " + ", ".join(str(i) for i in index[k:k + 20]) + "," for k in range(0, n_values, 20)]
    lines += ["};", "#endif", "#endif", ""]
    return "\n".join(lines)


# --------------------------------------------------------------------------------------------------
# modelDescription.xml

def _fmt(x) -> str:
    if isinstance(x, bool):
        return "true" if x else "false"
    if isinstance(x, float):
        return repr(x)
    return str(x)


def _unit_definitions(root, spec):
    units = _units()
    used = []
    for v in spec["variables"]:
        u = v["unit"]
        if u and u not in used:
            if u not in units:
                raise ValueError(f"unit {u!r} of {v['name']} has no definition in drillstring.fmi.build.UNITS")
            used.append(u)
    if used:
        ud = ET.SubElement(root, "UnitDefinitions")
        for u in used:
            unit = ET.SubElement(ud, "Unit", {"name": u})
            base = ET.SubElement(unit, "BaseUnit", {k: str(x) for k, x in units[u].items()})
            if u == "Hz":
                base.set("factor", "1")


def _common_root(spec, fmi, token, sources):
    attrs = {"fmiVersion": "2.0" if fmi == 2 else "3.0", "modelName": spec["model"],
             "description": spec["description"], "generationTool": "drillstring native_build.py (C core dscore)",
             "variableNamingConvention": "structured"}
    attrs["guid" if fmi == 2 else "instantiationToken"] = token
    if spec.get("author"):
        attrs["author"] = spec["author"]
    if spec.get("license"):
        attrs["license"] = spec["license"]
    if fmi == 2:
        attrs["numberOfEventIndicators"] = "0"
    root = ET.Element("fmiModelDescription", attrs)
    cs = ET.SubElement(root, "CoSimulation", {"modelIdentifier": spec["model"], "needsExecutionTool": "false",
                                              "canBeInstantiatedOnlyOncePerProcess": "false",
                                              "canHandleVariableCommunicationStepSize": "true"})
    if fmi == 2:
        cs.attrib.update({"canNotUseMemoryManagementFunctions": "true", "canGetAndSetFMUstate": "true",
                          "canSerializeFMUstate": "true", "canInterpolateInputs": "false",
                          "providesDirectionalDerivative": "false"})
        sf = ET.SubElement(cs, "SourceFiles")
        for f in sources:
            if f.endswith(".c"):
                ET.SubElement(sf, "File", {"name": f})
    else:
        cs.attrib.update({"canGetAndSetFMUState": "true", "canSerializeFMUState": "true",
                          "providesIntermediateUpdate": "false", "hasEventMode": "false",
                          "canReturnEarlyAfterIntermediateUpdate": "false"})
    _unit_definitions(root, spec)
    cats = ET.SubElement(root, "LogCategories")
    for name, description in LOG_CATEGORIES:
        ET.SubElement(cats, "Category", {"name": name, "description": description})
    de = spec["default_experiment"]
    ET.SubElement(root, "DefaultExperiment", {"startTime": _fmt(float(de["start"])), "stopTime": _fmt(float(de["stop"])),
                                              "stepSize": _fmt(float(de["step"]))})
    return root


def model_description_fmi2(spec, token, sources) -> bytes:
    root = _common_root(spec, 2, token, sources)
    mv = ET.SubElement(root, "ModelVariables")
    index, outputs, initial = {}, [], []
    for v in spec["variables"]:
        if v["causality"] == "independent":
            continue   # implicit in FMI 2.0
        for k in range(v["count"]):
            name = v["element_names"][k] if "element_names" in v else v["name"]
            desc = v["element_descriptions"][k] if "element_descriptions" in v else v["description"]
            attrs = {"name": name, "valueReference": str(v["vr"] + k), "causality": v["causality"],
                     "variability": v["variability"], "description": desc}
            if v["initial"]:
                attrs["initial"] = v["initial"]
            sv = ET.SubElement(mv, "ScalarVariable", attrs)
            t = {}
            if v["unit"]:
                t["unit"] = v["unit"]
            if v["type"] != "Boolean":
                if v["min"] is not None:
                    t["min"] = _fmt(float(v["min"]) if v["type"] == "Real" else int(v["min"]))
                if v["max"] is not None:
                    t["max"] = _fmt(float(v["max"]) if v["type"] == "Real" else int(v["max"]))
            start = v["element_starts"][k] if "element_starts" in v else v["start"]
            if start is not None and v["causality"] in ("parameter", "input", "local"):
                t["start"] = _fmt(start)
            ET.SubElement(sv, v["type"], t)
            index[name] = len(index) + 1
            if v["causality"] == "output":
                outputs.append(index[name])
                if v["initial"] in (None, "calculated", "approx"):
                    initial.append((index[name], ""))
            elif v["causality"] == "calculatedParameter":
                initial.append((index[name], v["name"]))
    ms = ET.SubElement(root, "ModelStructure")
    o = ET.SubElement(ms, "Outputs")
    for i in outputs:   # outputs are the state after the last doStep: no input feeds through
        ET.SubElement(o, "Unknown", {"index": str(i), "dependencies": ""})
    deps = calculated_dependencies(spec["model"])   # the top drive's gains in use
    iu = ET.SubElement(ms, "InitialUnknowns")
    for i, name in initial:
        d = " ".join(str(index[x]) for x in deps.get(name, []))
        ET.SubElement(iu, "Unknown", {"index": str(i), "dependencies": d})
    ET.indent(root, space="  ")
    return b'<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="utf-8")


def model_description_fmi3(spec, token, sources) -> bytes:
    root = _common_root(spec, 3, token, sources)
    mv = ET.SubElement(root, "ModelVariables")
    tag3 = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean", "UInt64": "UInt64"}
    outputs, initial = [], []
    by_name = {v["name"]: v for v in spec["variables"]}
    # the structural parameters first, before the arrays whose <Dimension> names them: fmusim (Reference-FMUs)
    # resolves a Dimension's valueReference while it reads the variables and crashes on one declared later
    for v in sorted(spec["variables"], key=lambda v: v["causality"] != "structuralParameter"):
        attrs = {"name": v["name"], "valueReference": str(v["vr"]), "causality": v["causality"],
                 "variability": v["variability"], "description": v["description"]}
        if v["initial"]:
            attrs["initial"] = v["initial"]
        if v["unit"]:
            attrs["unit"] = v["unit"]
        if v["type"] != "Boolean":
            for key in ("min", "max"):
                if v[key] is not None:
                    attrs[key] = _fmt(float(v[key]) if v["type"] == "Real" else int(v[key]))
        size = int(by_name[v["dim"]]["start"]) if v.get("dim") else v["count"]   # the default size of an array
        if v["start"] is not None and v["causality"] in ("parameter", "input", "local", "structuralParameter"):
            attrs["start"] = " ".join(_fmt(x) for x in v.get("element_starts", [v["start"]])[:size])
        el = ET.SubElement(mv, tag3[v["type"]], attrs)
        if v.get("dim"):
            ET.SubElement(el, "Dimension", {"valueReference": str(by_name[v["dim"]]["vr"])})
        elif "element_descriptions" in v:
            ET.SubElement(el, "Dimension", {"start": str(v["count"])})
        if v["causality"] == "output":
            outputs.append(v["vr"])
            if v["initial"] in (None, "calculated", "approx"):
                initial.append((v["vr"], v["name"]))
        elif v["causality"] == "calculatedParameter":
            initial.append((v["vr"], v["name"]))
    ms = ET.SubElement(root, "ModelStructure")
    for vr in outputs:   # no feedthrough: every output depends on no input
        ET.SubElement(ms, "Output", {"valueReference": str(vr), "dependencies": ""})
    deps = calculated_dependencies(spec["model"])   # the top drive's gains in use
    for vr, name in initial:
        d = " ".join(str(by_name[x]["vr"]) for x in deps.get(name, []))
        attrs = {"valueReference": str(vr)}
        attrs["dependencies"] = d
        ET.SubElement(ms, "InitialUnknown", attrs)
    ET.indent(root, space="  ")
    return b'<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="utf-8")


def build_description(model: str, sources) -> bytes:
    root = ET.Element("fmiBuildDescription", {"fmiVersion": "3.0"})
    bc = ET.SubElement(root, "BuildConfiguration", {"modelIdentifier": model})
    sfs = ET.SubElement(bc, "SourceFileSet", {"language": "C99"})
    for f in sources:
        if f.endswith(".c"):
            ET.SubElement(sfs, "SourceFile", {"name": f})
    ET.SubElement(bc, "Library", {"name": "m", "description": "libm (not needed on Windows)"})
    ET.indent(root, space="  ")
    return b'<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="utf-8")


# --------------------------------------------------------------------------------------------------
# sources and binaries

def fmi_headers_dir() -> Path:
    import fmpy

    return Path(fmpy.__file__).parent / "c-code"


def stage_sources(model: str, fmi: int, header: str, dest: Path) -> list[str]:
    """Everything needed to compile the FMU, flat in dest: returns the file names (C files first)."""
    dest.mkdir(parents=True, exist_ok=True)
    files = {
        f"fmi{fmi}Functions.c": NATIVE / f"fmi{fmi}Functions.c",
        "ds_cosim.c": NATIVE / "ds_cosim.c",
        "model.c": MODELS_DIR / model / "model.c",
        **{name: CORE_DIR / name for name in CORE_C},
        "ds_cosim.h": NATIVE / "ds_cosim.h",
        "model.h": NATIVE / "model.h",
        "stepper_model.h": NATIVE / "stepper_model.h",
        "string_model.h": NATIVE / "string_model.h",
        "fe_string.h": NATIVE / "fe_string.h",
        "topdrive_model.h": NATIVE / "topdrive_model.h",
        **{name: CORE_DIR / name for name in CORE_SOURCES if name not in CORE_C},
    }
    for h in FMI_HEADERS[fmi]:
        files[h] = fmi_headers_dir() / h
    for name, src in files.items():
        if not src.exists():
            raise FileNotFoundError(f"{src} is missing (the C core lives in fmu_src/drillstring/core/)")
        shutil.copyfile(src, dest / name)
    (dest / "model_variables.h").write_text(header)
    return list(files) + ["model_variables.h"]


def compile_binary(src: Path, model: str, out: Path, windows: bool) -> Path:
    """Compile the FMU's shared library from its sources folder alone."""
    c_files = sorted(str(p) for p in src.glob("*.c"))
    if windows:
        cmd = [MINGW, *CFLAGS, "-shared", f"-I{src}", *c_files, "-o", str(out), "-static-libgcc",
               "-Wl,--no-insert-timestamp"]
    else:
        cmd = [shutil.which("gcc") or "cc", *CFLAGS, "-shared", "-fPIC", "-fvisibility=hidden", f"-I{src}",
               *c_files, "-o", str(out), "-lm"]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"compiling {model} failed:\n{' '.join(cmd)}\n{r.stdout}\n{r.stderr}")
    return out


def token_for(spec: dict, source_digest: str) -> str:
    h = hashlib.sha256(json.dumps(spec, sort_keys=True, default=str).encode() + source_digest.encode())
    return "{" + str(uuid.UUID(bytes=h.digest()[:16], version=5)) + "}"


def source_files(model: str) -> list[Path]:
    """The project files a native FMU of ``model`` is made from: its C sources and its variables' declarations."""
    return [NATIVE / "ds_cosim.c", NATIVE / "ds_cosim.h", NATIVE / "model.h", NATIVE / "fmi2Functions.c",
            NATIVE / "fmi3Functions.c", *(NATIVE / n for n in ("stepper_model.h", "string_model.h", "fe_string.h",
                                                               "topdrive_model.h")),
            MODELS_DIR / model / "model.c", *(CORE_DIR / n for n in CORE_SOURCES),
            MODELS_DIR / model / f"{model}.py", HERE.parent / "model" / "parameters.py"]


def _source_digest(model: str) -> str:
    h = hashlib.sha256()
    for p in source_files(model):
        h.update(p.read_bytes() if p.exists() else b"")
    return h.hexdigest()


def build_one(model: str, fmi: int, out_dir: Path, options: dict, windows: bool, spec=None) -> Path:
    spec = spec or native_variables(model, fmi, **options)
    token = token_for(spec, _source_digest(model))
    header = model_variables_h(spec, token, fmi)
    out_dir.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix=f"dsnative_{model}_{fmi}_") as td:
        stage = Path(td)
        sources = stage / "sources"
        names = stage_sources(model, fmi, header, sources)
        md = (model_description_fmi2 if fmi == 2 else model_description_fmi3)(spec, token, names)
        plat = PLATFORMS[fmi]
        (stage / "binaries" / plat["linux"]).mkdir(parents=True)
        compile_binary(sources, model, stage / "binaries" / plat["linux"] / f"{model}.so", windows=False)
        if windows:
            (stage / "binaries" / plat["windows"]).mkdir(parents=True)
            compile_binary(sources, model, stage / "binaries" / plat["windows"] / f"{model}.dll", windows=True)
        files = {"modelDescription.xml": md}
        if fmi == 3:
            files["sources/buildDescription.xml"] = build_description(model, names)
        readme = MODELS_DIR / model / "readme.md"
        if readme.exists():
            files["documentation/readme.md"] = readme.read_bytes()
        guide = CHECKOUT / "docs" / "native_fmus.md"
        if guide.exists():
            files["documentation/native_fmus.md"] = guide.read_bytes()
        target = out_dir / f"{model}.fmu"
        tmp = out_dir / f".{model}.fmu.tmp"
        with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
            for name, data in files.items():
                z.writestr(name, data)
            for p in sorted(stage.rglob("*")):
                if p.is_file():
                    z.write(p, p.relative_to(stage).as_posix())
        os.replace(tmp, target)
    return target


def build(out: Path | str | None = None, only=None, versions=(2, 3), quiet=False) -> list[Path]:
    """Build the native FMUs into <out>/fmi2/ and <out>/fmi3/; returns their paths.  DrillString's stepper form
    is its parameter solver_form (docs/native_fmus.md)."""
    out = Path(out) if out is not None else default_fmu_dir().parent
    windows = shutil.which(MINGW) is not None
    if not windows:
        print(f"native FMUs: {MINGW} not found: shipping linux binaries and sources only, no Windows DLLs "
              "(Debian/Ubuntu: apt-get install gcc-mingw-w64-x86-64)")
    jobs = []
    for model in only or MODELS:
        options = {}
        jobs += [(model, fmi, options, native_variables(model, fmi, **options)) for fmi in versions]
    # the compilers run in parallel (one FMU per worker)
    from concurrent.futures import ThreadPoolExecutor

    with ThreadPoolExecutor(max_workers=max(1, min(len(jobs), os.cpu_count() or 1))) as pool:
        futures = [pool.submit(build_one, model, fmi, out / f"fmi{fmi}", options, windows, spec)
                   for model, fmi, options, spec in jobs]
        paths = [f.result() for f in futures]
    if not quiet:
        for (model, fmi, _, spec), p in zip(jobs, paths):
            n = sum(v["count"] for v in spec["variables"])
            print(f"built {p}  (native FMI {fmi}.0, {n} values, {'linux + windows' if windows else 'linux'})")
    return paths


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default=None, help=f"output root: <out>/fmi2, <out>/fmi3 (default {default_fmu_dir().parent})")
    ap.add_argument("--only", nargs="+", choices=MODELS)
    ap.add_argument("--fmi", nargs="+", type=int, choices=(2, 3), default=(2, 3))
    a = ap.parse_args(argv)
    build(a.out, a.only, tuple(a.fmi))
    return 0


if __name__ == "__main__":
    sys.exit(main())

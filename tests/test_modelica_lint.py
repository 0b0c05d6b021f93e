"""Lint and layout of the Modelica library in modelica/ (no compiler needed).

* every .mo file is ASCII, has no tab and no trailing whitespace, ends with a newline;
* one class per file: the file X.mo starts with ``within <package>;`` and defines class X;
* every package folder has package.mo and package.order, and package.order lists exactly the
  classes of the folder (files X.mo and sub-packages X/), each once;
* every example and validation model has an experiment annotation; every component class is
  instantiated in at least one example or validation model.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1] / "modelica"
LIB = ROOT / "DrillStringDynamics"
NON_MODELICA_DIRS = {"Resources"}  # Modelica convention: Resources/ holds data files, not classes

HEAD = re.compile(r"^\s*(?:(?:encapsulated|partial|final|expandable)\s+)*"
                  r"(model|block|connector|type|package|class|record|function)\s+(\w+)", re.M)

MO_FILES = sorted(LIB.rglob("*.mo"))


def _package_dirs():
    return sorted(p for p in [LIB, *LIB.rglob("*")] if p.is_dir()
                  and not NON_MODELICA_DIRS.intersection(p.relative_to(LIB).parts))


def _classes(folder: Path, prefix: str):
    """(qualified name, kind, partial, file) for every class, in package.order order."""
    out = []
    for name in (folder / "package.order").read_text(encoding="ascii").split():
        f = folder / f"{name}.mo"
        if f.exists():
            body = f.read_text(encoding="ascii").split("\n", 1)[1]
            m = HEAD.search(body)
            out.append((f"{prefix}.{name}", m.group(1), bool(re.match(r"\s*partial\s", body)), f))
        else:
            out.append((f"{prefix}.{name}", "package", False, folder / name / "package.mo"))
            out += _classes(folder / name, f"{prefix}.{name}")
    return out


ALL_CLASSES = _classes(LIB, "DrillStringDynamics")


def test_library_present():
    assert (LIB / "package.mo").is_file()
    assert len(MO_FILES) >= 40


@pytest.mark.parametrize("path", MO_FILES, ids=lambda p: str(p.relative_to(ROOT)))
def test_mo_file_lint(path):
    raw = path.read_bytes()
    bad = [i for i, b in enumerate(raw) if b > 127]
    assert not bad, f"non-ASCII byte at offset {bad[0]}"
    text = raw.decode("ascii")
    assert "\r" not in text, "CR line ending"
    assert text.endswith("\n") and not text.endswith("\n\n"), "must end with exactly one newline"
    for n, line in enumerate(text.split("\n"), 1):
        assert "\t" not in line, f"tab on line {n}"
        assert line == line.rstrip(), f"trailing whitespace on line {n}"


@pytest.mark.parametrize("path", MO_FILES, ids=lambda p: str(p.relative_to(ROOT)))
def test_one_class_per_file(path):
    text = path.read_text(encoding="ascii")
    first, body = text.split("\n", 1)
    rel = path.relative_to(ROOT)
    within = ".".join(rel.parts[:-2] if path.name == "package.mo" else rel.parts[:-1])
    assert first == f"within {within};", f"first line must be 'within {within};'"
    name = path.parent.name if path.name == "package.mo" else path.stem
    m = HEAD.search(body)
    assert m and m.group(2) == name, f"file must define class {name}"
    assert body.rstrip().endswith(f"end {name};") or re.match(rf"\s*(connector|type)\s+{name}\s*=", body[m.start():]), \
        f"file must end with 'end {name};'"
    # no second top-level class: only one 'end <Name>;' at column 0
    ends = re.findall(r"^end (\w+);", body, re.M)
    assert ends in ([name], []), f"more than one class in the file: {ends}"


@pytest.mark.parametrize("folder", _package_dirs(), ids=lambda p: str(p.relative_to(ROOT)))
def test_package_layout(folder):
    assert (folder / "package.mo").is_file(), "package.mo missing"
    assert (folder / "package.order").is_file(), "package.order missing"
    order = (folder / "package.order").read_text(encoding="ascii").split()
    assert len(order) == len(set(order)), "duplicate entries in package.order"
    have = {p.stem for p in folder.glob("*.mo") if p.name != "package.mo"}
    have |= {p.name for p in folder.iterdir() if p.is_dir() and p.name not in NON_MODELICA_DIRS}
    assert set(order) == have, f"package.order {sorted(order)} != classes {sorted(have)}"


def _experiment_models():
    return [c for c in ALL_CLASSES if c[1] == "model" and not c[2]
            and (".Examples." in c[0] or ".Validation." in c[0])]


@pytest.mark.parametrize("cls", _experiment_models(), ids=lambda c: c[0])
def test_examples_have_experiment(cls):
    text = cls[3].read_text(encoding="ascii")
    m = re.search(r"experiment\(StartTime=([0-9.eE+-]+), StopTime=([0-9.eE+-]+)", text)
    assert m, "experiment annotation with StartTime and StopTime missing"
    assert float(m.group(2)) > float(m.group(1))


def _component_classes():
    return [c for c in ALL_CLASSES if c[1] in ("model", "block") and not c[2]
            and any(f".{p}." in c[0] for p in ("Components", "Sources", "DrillStrings"))] + \
           [c for c in ALL_CLASSES if c[0].endswith("Validation.StickSlipStatistics")]


def _instantiated_in(cls_name: str, models) -> list[str]:
    short = cls_name.split(".", 1)[1]            # e.g. Components.Inertia
    rel = short.split(".", 1)[1] if short.count(".") else short
    users = []
    for name, _, _, f in models:
        text = f.read_text(encoding="ascii")
        # a declaration 'Components.Inertia x' / 'StickSlipStatistics x', or through an extended example
        if re.search(rf"(^|\s)(DrillStringDynamics\.)?{re.escape(short)}\s+\w+", text, re.M) or \
                re.search(rf"^\s+{re.escape(rel)}\s+\w+", text, re.M):
            users.append(name)
    return users


@pytest.mark.parametrize("cls", _component_classes(), ids=lambda c: c[0])
def test_component_used_in_example_or_validation(cls):
    """Every component is exercised by at least one example or validation model, directly or
    through a string model that an example instantiates."""
    models = _experiment_models()
    direct = _instantiated_in(cls[0], models)
    if direct:
        return
    strings = [c for c in ALL_CLASSES if ".DrillStrings." in c[0] and c[1] == "model"]
    via = [s[0] for s in strings if _instantiated_in(cls[0], [s]) and _instantiated_in(s[0], models)]
    assert via, f"{cls[0]} is not used in any example or validation model"

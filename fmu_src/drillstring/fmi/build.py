"""Build DrillString.fmu, DrillStringLumped.fmu and TopDrive.fmu (FMI 2.0 co-simulation, pythonfmu).

    python build_fmu.py [--out DIR]      (or: drillstring build, python -m drillstring.fmi.build) [--pipe-elements N --collar-elements M] [--only NAME ...] [--check]

Each FMU is made with pythonfmu from a slave script in drillstring/fmi/models/<Model>/ and then completed:

* the physics core (package ``drillstring``) is embedded under ``resources/dscore_<tag>/`` with the
  C core (drillstring/core/*.c) compiled at build time into a shared library beside its sources, and the slave script
  and the shared FMI plumbing under per-build module names (``<Model>_<tag>``,
  ``dsfmu_plumbing_<tag>``): two FMUs load side by side in one interpreter without clashing;
* ``resources/python_env.txt`` records the interpreter, libpython and Python version of the build;
* the Linux binary becomes a small loader (drillstring/fmi/shim/python_loader.c, compiled here with
  gcc) in front of pythonfmu's binary: it loads libpython and starts the recorded interpreter when
  the host has no Python (C hosts, OMSimulator, Simulink), so no LD_PRELOAD is needed, and it maps
  the slave's logged errors to fmi2Error; pythonfmu's win64 binary is kept as it is;
* modelDescription.xml gets UnitDefinitions, units, min/max, a complete ModelStructure (Outputs and
  InitialUnknowns with dependencies) and the capability flags;
* ``documentation/`` holds the equations and the variable table.

``--check`` validates every FMU with fmpy.validation.validate_fmu and fails on any problem.
"""

from __future__ import annotations

import argparse
import hashlib
import html
import json
import os
import re
import shutil
import subprocess
import sys
import sysconfig
import tempfile
import zipfile
from pathlib import Path
from xml.etree import ElementTree as ET

FMU_SRC = Path(__file__).resolve().parent          # drillstring/fmi: plumbing, loader, models/<Model>/
MODELS_DIR = FMU_SRC / "models"                    # one folder per model: slave, native glue, readme (equations)
CORE_SRC = FMU_SRC.parent                         # the drillstring package, embedded in the FMUs
CHECKOUT = CORE_SRC.parents[1]                    # the source checkout, when the package runs from one
# the FMI plumbing modules (fmi_plumbing imports the others), copied into every FMU under per-build names
PLUMBING_MODULES = ("fmi_plumbing", "plumbing_core", "plumbing_vars", "plumbing_access", "plumbing_grid",
                    "plumbing_lane", "plumbing_state", "plumbing_groups")
LOADER_C = FMU_SRC / "shim" / "python_loader.c"
from ..model.parameters import FMU_MODELS as MODELS, calculated_dependencies
from .plumbing_core import core_digest, core_files
PLUMBING_IMPORT = "from fmi_plumbing import"

# unit name -> SI base-unit exponents (FMI 2.0 BaseUnit attributes)
UNITS = {
    "1": {},
    "m": {"m": 1},
    "s": {"s": 1},
    "1/s": {"s": -1},
    "Hz": {"s": -1},
    "rad": {"rad": 1},
    "rad/s": {"rad": 1, "s": -1},
    "N": {"kg": 1, "m": 1, "s": -2},
    "N.m": {"kg": 1, "m": 2, "s": -2},
    "J": {"kg": 1, "m": 2, "s": -2},
    "Pa": {"kg": 1, "m": -1, "s": -2},
    "kg/m3": {"kg": 1, "m": -3},
    "kg.m2": {"kg": 1, "m": 2},
    "N.m.s/rad": {"kg": 1, "m": 2, "s": -1, "rad": -1},
    "N.m/rad": {"kg": 1, "m": 2, "s": -2, "rad": -1},
    "N.m.s/rad/m": {"kg": 1, "m": 1, "s": -1, "rad": -1},
    "rad/(N.m.s)": {"rad": 1, "kg": -1, "m": -2, "s": 1},
    "rad/m": {"rad": 1, "m": -1},
}

# --------------------------------------------------------------------------------------------------

def in_checkout() -> bool:
    """Does the package run from a source checkout (not from an installed wheel)?"""
    return (CHECKOUT / "build_fmu.py").is_file() and (CHECKOUT / "pyproject.toml").is_file()


def default_fmu_dir() -> Path:
    """Where the FMUs are built and looked for: ``$DRILLSTRING_FMU_DIR``; else ``build/fmus`` of the
    source checkout; else (an installed package) ``drillstring/fmus`` in the user's cache folder."""
    env = os.environ.get("DRILLSTRING_FMU_DIR")
    if env:
        return Path(env)
    if in_checkout():
        return CHECKOUT / "build" / "fmus"
    cache = os.environ.get("XDG_CACHE_HOME") or (Path.home() / ".cache")
    return Path(cache) / "drillstring" / "fmus"


def sha(*parts: bytes) -> str:
    h = hashlib.sha256()
    for p in parts:
        h.update(p)
        h.update(b"\0")
    return h.hexdigest()


def python_env() -> dict:
    libdir = sysconfig.get_config_var("LIBDIR") or ""
    soname = sysconfig.get_config_var("INSTSONAME") or sysconfig.get_config_var("LDLIBRARY") or ""
    lib = str(Path(libdir) / soname) if libdir and soname else ""
    if not sysconfig.get_config_var("Py_ENABLE_SHARED"):
        print("warning: this Python has no shared libpython; the FMUs will only run in Python hosts",
              file=sys.stderr)
    env = {
        # not resolved: a venv's bin/python gives sys.prefix = the venv and its site-packages
        "executable": sys.executable,
        "libpython": lib,
        "libpython_soname": soname,
        "version": f"{sys.version_info.major}.{sys.version_info.minor}",
        "python_full_version": sys.version.split()[0],
        "site_packages": sysconfig.get_paths()["purelib"],
    }
    for mod in ("numpy", "scipy", "pythonfmu"):
        try:
            env[mod] = __import__(mod).__version__
        except Exception:  # pragma: no cover
            env[mod] = "missing"
    return env


def compile_loader(workdir: Path) -> Path | None:
    import fmpy

    headers = Path(fmpy.__file__).parent / "c-code"
    out = workdir / "python_loader.so"
    gcc = shutil.which("gcc") or shutil.which("cc")
    if gcc is None:
        print("warning: no C compiler: the FMUs keep pythonfmu's binary and need a host that already "
              "runs Python (fmpy)", file=sys.stderr)
        return None
    subprocess.run([gcc, "-shared", "-fPIC", "-O2", "-Wall", f"-I{headers}", str(LOADER_C), "-o", str(out),
                    "-ldl", "-lpthread"], check=True)
    return out


def snapshot_core(work: Path) -> Path:
    """One copy of the core for the whole build (the digest and every FMU use the same files)."""
    snap = work / "core_snapshot" / "drillstring"
    # compiled copies of the C core are left out (the build compiles its own below); sources stay
    shutil.copytree(CORE_SRC, snap, ignore=shutil.ignore_patterns("__pycache__", "*.pyc", "*.nbi", "*.nbc",
                                                                 "_dscore*.so", "_dscore*.pyd", "libdscore*"))
    compile_core(snap / "core")
    return snap


def compile_core(core_dir: Path) -> Path:
    """The C core as the shared library the embedded package loads (portable -O2 build of its C files)."""
    digest = hashlib.sha256()
    from ..core import C_SOURCES, SOURCES

    for name in SOURCES:  # the name drillstring.core.source_digest() looks for
        digest.update((core_dir / name).read_bytes())
    c_files = [str(core_dir / c) for c in C_SOURCES]
    gcc = shutil.which("gcc") or shutil.which("cc")
    if gcc is None:
        raise RuntimeError("no C compiler (gcc or cc): the pythonfmu FMUs embed the compiled C core")
    out = core_dir / f"libdscore-{digest.hexdigest()[:16]}.so"
    subprocess.run([gcc, "-std=c99", "-O2", "-fPIC", "-shared", "-o", str(out), *c_files, "-lm"],
                   check=True)
    mingw = shutil.which("x86_64-w64-mingw32-gcc")
    if mingw:  # the win64 pythonfmu binary loads the embedded package on Windows: ship the core's DLL too
        subprocess.run([mingw, "-std=c99", "-O2", "-shared", "-DDS_BUILD_DLL", "-o", str(out.with_suffix(".dll")),
                        *c_files, "-lm"], check=True)
    else:
        print("note: x86_64-w64-mingw32-gcc not found: the pythonfmu FMUs ship no Windows build of the C core "
              "(the embedded package compiles it on first use where a C compiler is available)", file=sys.stderr)
    return out


def stage_core(stage: Path, tag: str, snapshot: Path) -> Path:
    root = stage / f"dscore_{tag}"
    shutil.copytree(snapshot, root / "drillstring")
    return root


class _ModulesSwapped:
    """Hide an already imported ``drillstring`` while pythonfmu imports the staged slave in this process
    (the staged slave then imports the staged core), and put everything back afterwards."""

    def __enter__(self):
        self.saved = {k: sys.modules.pop(k) for k in list(sys.modules)
                      if k == "drillstring" or k.startswith("drillstring.")}
        return self

    def __exit__(self, *exc):
        for k in [k for k in sys.modules if k == "drillstring" or k.startswith("drillstring.")]:
            del sys.modules[k]
        sys.modules.update(self.saved)
        return False


def write_core_manifest(root: Path, digest: str, files: dict) -> None:
    version = "unknown"
    for line in (root / "drillstring" / "__init__.py").read_text().splitlines():
        if line.startswith("__version__"):
            version = line.split("=", 1)[1].strip().strip("\"'")
    mtimes = {p.relative_to(root).as_posix(): p.stat().st_mtime_ns for p in (root / "drillstring").rglob("*.py")}
    (root / "core_manifest.json").write_text(json.dumps({"digest": digest, "version": version, "files": files,
                                                         "mtimes_ns": mtimes}, indent=1))


def warm_up(stage: Path, module: str, model: str) -> float:
    """Run the staged slave in a fresh interpreter (checks that the embedded core loads and steps)."""
    code = ("import sys; sys.path.insert(0, sys.argv[1]); import importlib; "
            "m = importlib.import_module(sys.argv[2]); import drillstring; "
            "assert drillstring.__file__.startswith(sys.argv[1]), drillstring.__file__; "
            "print(getattr(m, sys.argv[3]).warm_up(sys.argv[1]))")
    env = dict(os.environ)
    env.pop("NUMBA_CACHE_DIR", None)
    env.pop("PYTHONPATH", None)
    r = subprocess.run([sys.executable, "-c", code, str(stage), module, model], capture_output=True, text=True,
                       env=env)
    if r.returncode != 0:
        raise RuntimeError(f"warm-up of {model} failed:\n{r.stdout}\n{r.stderr}")
    return float(r.stdout.strip().splitlines()[-1])


# --------------------------------------------------------------------------------------------------
# modelDescription.xml

def complete_model_description(xml: bytes, units_of: dict) -> bytes:
    root = ET.fromstring(xml)
    cs = root.find("CoSimulation")
    cs.set("canHandleVariableCommunicationStepSize", "true")
    cs.set("canGetAndSetFMUstate", "true")
    cs.set("canSerializeFMUstate", "true")
    cs.set("canInterpolateInputs", "false")
    cs.set("canBeInstantiatedOnlyOncePerProcess", "false")
    cs.set("needsExecutionTool", "true")  # a Python interpreter (see documentation/index.html)

    # units
    used = []
    for sv in root.iter("ScalarVariable"):
        for child in sv:
            u = child.get("unit")
            if u is not None and u not in used:
                if u not in UNITS:
                    raise ValueError(f"unit {u!r} of {sv.get('name')} has no definition in build_fmu.UNITS")
                used.append(u)
    if used:
        ud = ET.Element("UnitDefinitions")
        for u in used:
            unit = ET.SubElement(ud, "Unit", {"name": u})
            ET.SubElement(unit, "BaseUnit", {k: str(v) for k, v in UNITS[u].items()})
            if u == "Hz":
                unit[0].set("factor", "1")
        children = list(root)
        root.insert(children.index(cs) + 1, ud)

    # model structure: outputs are the state after the last doStep; setting an input changes no
    # output until the next step (no direct feedthrough), so every output depends on no input.
    variables = list(root.find("ModelVariables"))
    index = {sv.get("name"): i + 1 for i, sv in enumerate(variables)}
    ms = root.find("ModelStructure")
    for child in list(ms):
        ms.remove(child)
    outputs = [i + 1 for i, sv in enumerate(variables) if sv.get("causality") == "output"]
    if outputs:
        o = ET.SubElement(ms, "Outputs")
        for i in outputs:
            ET.SubElement(o, "Unknown", {"index": str(i), "dependencies": ""})
    initial = []
    for i, sv in enumerate(variables):
        c, ini = sv.get("causality"), sv.get("initial")
        if c == "output" and ini in (None, "calculated", "approx"):
            # initial outputs come from the start state (rest, zero twist), whatever the parameters
            initial.append((i + 1, ""))
        elif c == "calculatedParameter":
            deps = units_of.get("depends", {}).get(sv.get("name"), [])
            initial.append((i + 1, " ".join(str(index[d]) for d in deps)))
    if initial:
        iu = ET.SubElement(ms, "InitialUnknowns")
        for i, deps in initial:
            ET.SubElement(iu, "Unknown", {"index": str(i), "dependencies": deps})
    ET.indent(root, space="  ")
    return b'<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="utf-8")


def equations(model: str) -> str:
    """The model's equations: its readme (drillstring/fmi/models/<Model>/readme.md), written once per model."""
    return (MODELS_DIR / model / "readme.md").read_text()


def documentation(model: str, xml: bytes, env: dict) -> dict:
    root = ET.fromstring(xml)
    rows = []
    for sv in root.find("ModelVariables"):
        child = sv[0]
        rows.append("<tr>" + "".join(f"<td>{html.escape(x or '')}</td>" for x in (
            sv.get("name"), sv.get("causality"), sv.get("variability"), child.tag, child.get("unit"),
            child.get("start"), child.get("min"), child.get("max"), sv.get("description"))) + "</tr>")
    page = f"""<!DOCTYPE html>
<html><head><meta charset="utf-8"><title>{model}</title></head><body>
<h1>{model}</h1>
<p>{html.escape(root.get('description') or '')}</p>
<h2>Equations</h2>
<pre>{html.escape(equations(model))}</pre>
<h2>Variables (SI units)</h2>
<table border="1" cellspacing="0" cellpadding="3">
<tr><th>name</th><th>causality</th><th>variability</th><th>type</th><th>unit</th><th>start</th><th>min</th>
<th>max</th><th>description</th></tr>
{chr(10).join(rows)}
</table>
<h2>Host requirements</h2>
<p>This FMU runs the physics in Python. Built with Python {env['python_full_version']}, numpy {env['numpy']},
scipy {env['scipy']} and the compiled C core (dscore) shipped beside its sources; interpreter recorded in resources/python_env.txt
(<code>{html.escape(env['executable'])}</code>). On Linux the FMU's loader starts that interpreter when the host
has none; on another machine the host needs Python {env['version']} with those packages
(set <code>DRILLSTRING_FMU_PYTHON</code> to its executable, or edit resources/python_env.txt).
See fmu.md.</p>
</body></html>
"""
    files = {"documentation/index.html": page.encode()}
    md = CHECKOUT / "docs" / "fmu.md"
    if md.exists():
        files["documentation/fmu.md"] = md.read_bytes()
    return files


# --------------------------------------------------------------------------------------------------

def entry_source(model: str, module: str, plumbing: str) -> str:
    """The FMU's entry module (resources/slavemodule.txt names it): a stub that imports the slave class.

    pythonfmu 0.7's binary imports this module and then, at every fmi2Instantiate, runs the file again with
    the module's globals and a fresh dict as locals to look for the Fmi2Slave subclass.  Run on the
    slave script itself, that created a new class with new methods per instance and leaked them (with
    copies of their MRO and its reprs): 11-17 kB per instance.  The stub defines nothing in that run;
    see fmi_plumbing.entry_module and entry_rerun.
    """
    return (f'"""Entry module of {model}.fmu for pythonfmu\'s binary (written by the build): the slave is '
            f'{model} in {module}.py."""\n\n'
            f"import {plumbing} as _plumbing\n\n"
            f"if globals() is locals():  # imported\n"
            f"    from {module} import {model}  # noqa: F401\n\n"
            f"    _plumbing.entry_module(globals(), {model})\n"
            f"else:  # run again by pythonfmu\'s binary at fmi2Instantiate\n"
            f"    _plumbing.entry_rerun(globals())\n")


def build_one(model: str, out: Path, options: dict, loader: Path | None, env: dict, core_hash: str,
              work: Path, snapshot: Path) -> Path:
    from pythonfmu import FmuBuilder

    script_src = (MODELS_DIR / model / f"{model}.py").read_text()
    sources = {m: (FMU_SRC / f"{m}.py").read_text() for m in PLUMBING_MODULES}
    plumbing_src = "\0".join(sources.values())
    tag = sha(core_hash.encode(), plumbing_src.encode(), script_src.encode(),
              json.dumps(options, sort_keys=True).encode(), LOADER_C.read_bytes())[:10]
    stage = work / model
    stage.mkdir()
    if PLUMBING_IMPORT not in script_src:
        raise RuntimeError(f"{model}.py must import its base with '{PLUMBING_IMPORT} ...'")
    module = f"{model}_{tag}"
    names = {m: f"dsfmu_{m.replace('fmi_', '')}_{tag}" for m in PLUMBING_MODULES}  # dsfmu_plumbing_<tag>, ...

    def renamed(src):
        return re.sub(r"^from (\w+) import", lambda m: f"from {names.get(m.group(1), m.group(1))} import", src,
                      flags=re.M)

    (stage / f"{module}.py").write_text(renamed(script_src))
    entry = f"{model}_fmu_{tag}"  # the module pythonfmu's binary loads (see entry_source)
    (stage / f"{entry}.py").write_text(entry_source(model, module, names["fmi_plumbing"]))
    for m, src in sources.items():
        (stage / f"{names[m]}.py").write_text(renamed(src))
    (stage / "build_options.json").write_text(json.dumps(options, indent=1))
    (stage / "python_env.txt").write_text("".join(f"{k}={v}\n" for k, v in env.items()))
    core_root = stage_core(stage, tag, snapshot)
    write_core_manifest(core_root, core_hash, core_files(core_root / "drillstring"))
    seconds = warm_up(stage, module, model)

    with _ModulesSwapped():
        built = FmuBuilder.build_FMU(
            stage / f"{entry}.py", dest=work / f"{model}_raw.fmu",
            project_files=[stage / f"{module}.py", *(stage / f"{n}.py" for n in names.values()), core_root,
                           stage / "build_options.json",
                           stage / "python_env.txt"],
            canHandleVariableCommunicationStepSize=True, canGetAndSetFMUstate=True, canSerializeFMUstate=True)
    for n in (entry, module, *names.values()):
        sys.modules.pop(n, None)

    depends = calculated_dependencies(model)

    target = out / f"{model}.fmu"
    tmp_target = out / f".{model}.fmu.tmp"
    with zipfile.ZipFile(built) as zin, zipfile.ZipFile(tmp_target, "w", zipfile.ZIP_DEFLATED) as zout:
        xml = None
        for item in zin.infolist():
            data = zin.read(item.filename)
            name = item.filename
            if name == "modelDescription.xml":
                xml = complete_model_description(data, {"depends": depends})
                data = xml
            elif name == f"binaries/linux64/{model}.so" and loader is not None:
                zout.writestr(f"binaries/linux64/{model}_pythonfmu.so", data)
                data = loader.read_bytes()
            zout.writestr(name, data)
        for name, data in documentation(model, xml, env).items():
            zout.writestr(name, data)
    os.replace(tmp_target, target)
    print(f"built {target}  ({model}: {len(ET.fromstring(xml).find('ModelVariables'))} variables, "
          f"module {module}, warm-up {seconds:.1f} s)")
    return target


def build(out: Path, only=None) -> list[Path]:
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    env = python_env()
    results = []
    with tempfile.TemporaryDirectory(prefix="dsfmu_build_") as td:
        work = Path(td)
        snapshot = snapshot_core(work)
        core_hash = core_digest(snapshot)
        loader = compile_loader(work)
        for model in only or MODELS:
            results.append(build_one(model, out, {}, loader, env, core_hash, work, snapshot))
    return results


def native_dir(out: Path, fmi: str = "fmi2") -> Path:
    """Where the native FMUs of a build in ``out`` go: beside a folder named fmus (build/fmus ->
    build/fmi2), else inside ``out``."""
    out = Path(out)
    return (out.parent if out.name == "fmus" else out) / fmi


def check(paths) -> int:
    from fmpy.validation import validate_fmu

    bad = 0
    for p in [p for p in paths if Path(p).suffix == ".fmu"]:
        problems = validate_fmu(str(p))
        print(f"validate {p.name}: {len(problems)} problem(s)")
        for pr in problems:
            print(f"  - {pr}")
        bad += len(problems)
    return bad


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default=str(default_fmu_dir()),
                    help=f"output folder (default {default_fmu_dir()})")
    ap.add_argument("--only", nargs="+", choices=MODELS, help="build only these FMUs")
    ap.add_argument("--check", action="store_true", help="validate the built FMUs with fmpy")
    a = ap.parse_args(argv)
    paths = build(Path(a.out), a.only)
    if a.check and check(paths):
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())

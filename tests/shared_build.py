"""The one build of the FMUs that the test session shares (no tests in this file).

``shared_build(tmp_path_factory)`` runs the product build once per session, on first use, into a temporary
folder, as ``python build_fmu.py --out <root>/fmus`` does: the pythonfmu FMUs in ``<root>/fmus``, the native FMI 2.0
and 3.0 FMUs of the four models in ``<root>/fmi2`` and ``<root>/fmi3`` (with the win64 DLLs where mingw-w64 is
installed) and the drilling-system SSP in both forms in ``<root>``.  Every test that needs a default build of an
FMU takes it from here; the files are read only: a test that changes or rebuilds one copies it into its own
folder first (``copy_native``)."""

from __future__ import annotations

import shutil
from pathlib import Path

_CACHE = {}


def shared_build(tmp_path_factory) -> dict:
    """{"root": the build folder, "fmus": its pythonfmu folder, "paths": the paths the build returned}."""
    if "build" not in _CACHE:
        from drillstring.build import build

        out = tmp_path_factory.mktemp("shared_build") / "fmus"
        paths = build(out)
        _CACHE["build"] = {"root": out.parent, "fmus": out, "paths": paths}
    return _CACHE["build"]


def native_fmu(tmp_path_factory, model: str, fmi: int) -> Path:
    """The shared build's native ``model`` FMU of FMI ``fmi`` (2 or 3)."""
    return shared_build(tmp_path_factory)["root"] / f"fmi{fmi}" / f"{model}.fmu"


def copy_native(tmp_path_factory, model: str, out: Path, versions=(2, 3)) -> list[Path]:
    """Copies of the shared native ``model`` FMUs in ``out``/fmi2, ``out``/fmi3 (as a build there lays them out)."""
    paths = []
    for fmi in versions:
        (out / f"fmi{fmi}").mkdir(parents=True, exist_ok=True)
        paths.append(Path(shutil.copy2(native_fmu(tmp_path_factory, model, fmi), out / f"fmi{fmi}")))
    return paths

"""The product build: the FMUs and the drilling system SSP, as ``python build_fmu.py`` and
``drillstring build`` make them.

    python build_fmu.py [--out DIR] [--pipe-elements N --collar-elements M] [--only NAME ...] [--check]
                        [--no-native] [--no-ssp]

1. the pythonfmu FMUs (DrillString, DrillStringLumped, TopDrive) into build/fmus/: :mod:`drillstring.fmi.build`;
2. the native FMUs (C, FMI 2.0 and 3.0, Linux and Windows binaries plus sources) into build/fmi2/ and
   build/fmi3/ (beside the folder of 1): the same three and DrillingSystem (the top drive and the string in one
   FMU, native only): :mod:`drillstring.fmi.native_build`;
3. ``build/DrillingSystem.ssp`` (TopDrive + DrillString, the native FMI 2.0 FMUs when built, with the
   parameter sets, :mod:`drillstring.studies.system`) and its ``osp`` form ``build/DrillingSystem_osp.ssp``
   (for libcosim and Ecos), for the default mesh of 64 + 32 elements.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .fmi import build as fmu_build
from .fmi.build import MODELS, check, default_fmu_dir, native_dir
from .model.parameters import NATIVE_MODELS
from .cosim.ssp import osp_path
from .studies import system


def build(out=None, only=None, ssp: bool = True, native: bool = True) -> list:
    """Build the FMUs into ``out`` (default :func:`default_fmu_dir`), the native ones beside it
    (:func:`drillstring.fmi.build.native_dir`) and, when TopDrive and DrillString are there, the SSP in both
    forms; returns the paths written.  The string and its mesh are FMU parameters (no build option)."""
    out = Path(out) if out else default_fmu_dir()
    python_only = [m for m in only if m in MODELS] if only else None   # DrillingSystem: native only
    paths = fmu_build.build(out, python_only) if python_only is None or python_only else []
    if native:
        from .fmi import native_build

        paths += native_build.build(native_dir(out).parent, only)
    if ssp and all(Path(p).is_file() for p in system.ssp_fmus(out).values()):
        ssp = system.write_drilling_system(out)
        paths += [ssp, osp_path(ssp)]
    return paths


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="build_fmu.py", description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default=None, help=f"output folder (default {default_fmu_dir()})")
    ap.add_argument("--only", nargs="+", choices=NATIVE_MODELS, help="build only these FMUs")
    ap.add_argument("--check", action="store_true", help="validate the built FMUs with fmpy")
    ap.add_argument("--no-native", action="store_true", help="skip the native FMUs (build/fmi2, build/fmi3)")
    ap.add_argument("--no-ssp", action="store_true", help="do not write DrillingSystem.ssp")
    a = ap.parse_args(argv)
    paths = build(a.out, a.only, ssp=not a.no_ssp, native=not a.no_native)
    if a.check and check(paths):
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())

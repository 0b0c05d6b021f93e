"""Compile the vendored fmusim (Reference-FMUs, README.md here) with the system's C compiler, libxml2, zlib and
minizip (Debian: libxml2-dev zlib1g-dev libminizip-dev); no download.  ``python tests/hosts/fmusim/build.py OUT``
writes OUT/fmusim."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
UPSTREAM_COMMIT = "c8d4e6d90fa14be49d7622badf30e38eebea5e0a"
PACKAGES = {"libxml-2.0": "libxml2-dev", "zlib": "zlib1g-dev", "minizip": "libminizip-dev"}   # pkg-config: Debian


class MissingTools(RuntimeError):
    """The compiler or a library fmusim needs is not installed (the message says which)."""


def _flags() -> list[str]:
    if shutil.which("pkg-config") is None:
        raise MissingTools("pkg-config not found (Debian: apt-get install pkg-config)")
    missing = [deb for mod, deb in PACKAGES.items()
               if subprocess.run(["pkg-config", "--exists", mod]).returncode != 0]
    if missing:
        raise MissingTools(f"fmusim needs the libraries of {' '.join(missing)} (Debian: apt-get install {' '.join(missing)})")
    out = subprocess.run(["pkg-config", "--cflags", "--libs", *PACKAGES], capture_output=True, text=True, check=True)
    return out.stdout.split()


def sources() -> list[Path]:
    return [*sorted((HERE / "fmusim").glob("*.c")), *sorted((HERE / "src").glob("*.c")), HERE / "cvode_missing.c"]


def build(out: Path | str) -> Path:
    """Compile fmusim into ``out``; returns the executable.  Raises MissingTools naming what is not installed."""
    cc = shutil.which("gcc") or shutil.which("cc")
    if cc is None:
        raise MissingTools("no C compiler (gcc or cc) on PATH (Debian: apt-get install gcc)")
    flags = _flags()
    exe = Path(out) / "fmusim"
    cmd = [cc, "-O2", "-std=gnu99", f'-DFMUSIM_VERSION="{UPSTREAM_COMMIT[:7]}"', f"-I{HERE / 'fmusim'}",
           f"-I{HERE / 'include'}", *map(str, sources()), "-o", str(exe), *flags, "-ldl", "-lm"]
    done = subprocess.run(cmd, capture_output=True, text=True)
    if done.returncode != 0:
        raise RuntimeError(f"compiling fmusim failed:\n{done.stderr}")
    return exe


if __name__ == "__main__":
    print(build(sys.argv[1] if len(sys.argv) > 1 else "."))

"""Fixtures of the native-FMU tests (helpers in native_helpers.py): the eight native FMUs (four models, FMI 2.0 and 3.0)
of the session's one build (tests/shared_build.py)."""

from __future__ import annotations

import zipfile

import pytest

from native_helpers import MODELS, Native, load_native_build
from shared_build import native_fmu


@pytest.fixture(scope="session")
def native_build():
    return load_native_build()


@pytest.fixture(scope="session")
def native_fmus(tmp_path_factory):
    """{(model, fmi): path} of the eight native FMUs (64 + 32 elements; read only: copy one to change it)."""
    return {(m, v): native_fmu(tmp_path_factory, m, v) for m in MODELS for v in (2, 3)}


@pytest.fixture(scope="session")
def unzipped(native_fmus, tmp_path_factory):
    """{(model, fmi): unzipped folder}."""
    root = tmp_path_factory.mktemp("native_unzipped")
    out = {}
    for key, path in native_fmus.items():
        d = root / f"{key[0]}_fmi{key[1]}"
        with zipfile.ZipFile(path) as z:
            z.extractall(d)
        out[key] = d
    return out


@pytest.fixture
def open_fmu(unzipped):
    """open_fmu(model, fmi, **kw) -> Native (freed at teardown)."""
    made = []

    def make(model, fmi, **kw):
        f = Native(unzipped[(model, fmi)], fmi, **kw)
        made.append(f)
        return f

    yield make
    for f in made:
        if not f.freed:
            f.slave.freeInstance()
            f.freed = True

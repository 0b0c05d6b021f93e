import os
import shutil
import tempfile

import pytest

from drillstring.model.geometry import paper_string


@pytest.fixture(scope="session", autouse=True)
def session_tempdir(tmp_path_factory):
    """The system temporary directory of this session, removed at its end.  fmpy extracts an FMU there and
    does not remove it when a run raises (simulate_fmu, simulate_ssp), and so do the hosts the tests start
    (libcosim, wine, the fuzz workers); a suite run left about 900 extracted FMUs, 1.7 GB, in /tmp.  This
    points ``tempfile`` and every child process (``TMPDIR``) at a directory of the session's own."""
    path = tmp_path_factory.mktemp("tempdir")
    saved = tempfile.tempdir, os.environ.get("TMPDIR")
    tempfile.tempdir, os.environ["TMPDIR"] = str(path), str(path)
    yield path
    tempfile.tempdir = saved[0]
    if saved[1] is None:
        os.environ.pop("TMPDIR", None)
    else:
        os.environ["TMPDIR"] = saved[1]
    shutil.rmtree(path, ignore_errors=True)


@pytest.fixture(scope="session")
def paper_geometry():
    return paper_string()


@pytest.fixture(scope="session")
def built_fmus(tmp_path_factory):
    """The three FMUs, built once per test session (64 + 32 elements): the same build as
    test_fmu_lib.built_fmus, which the FMU test modules use."""
    from test_fmu_lib import built_fmus as build_once

    return {model: str(path) for model, path in build_once(tmp_path_factory).items()}

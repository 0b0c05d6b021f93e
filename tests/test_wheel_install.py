"""The package works installed from a wheel, outside the source checkout.

`pip install .` (not editable) into a fresh virtual environment, then `drillstring run SCENARIO` from a
folder outside the checkout: the default `fmu` engine builds the FMUs from the installed package (into
the user's cache folder) and runs them.  The fresh venv reuses this environment's third-party packages
through a path entry (installing numpy, scipy, ... again would only test the package index), but not
its editable `drillstring`: the test checks that the package it runs is the installed copy."""

import os
import subprocess
import sys
import venv
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

SCENARIO = """
model = "fe"
t_end = 4.0
sample_rate = 80.0
observation_points = [2150.0, 0.0]
[scenario]
name = "wheel"
engine = "fmu"
[geometry]
pipe_elements = 4
collar_elements = 2
[rotary_speed]
value = 5.0
ramp_time = 1.0
[wob]
value = 30000.0
[analysis]
statistics_window = [1.0, 4.0]
p2p_window = [2.0, 4.0]
steady_window = [2.0, 4.0]
"""


def site_packages(prefix: Path) -> Path:
    return prefix / "lib" / f"python{sys.version_info.major}.{sys.version_info.minor}" / "site-packages"


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """drillstring installed (not editable) into a fresh venv; its python, its bin/ and an environment
    without this checkout's PYTHON*/DRILLSTRING_* variables and with its own cache folder."""
    if sys.platform != "linux":
        pytest.skip("the FMUs' Python loader is built for Linux")
    tmp = tmp_path_factory.mktemp("wheel")
    env_dir = tmp / "venv"
    venv.EnvBuilder(with_pip=False).create(env_dir)
    py = env_dir / "bin" / "python"
    # third-party packages from this environment (a plain path entry: its .pth files, among them the
    # editable drillstring's, are not processed)
    here = Path(sys.prefix)
    (site_packages(env_dir) / "deps.pth").write_text(str(site_packages(here)) + "\n")
    out = subprocess.run([str(py), "-m", "pip", "install", "--no-deps", "--ignore-installed", "--quiet", str(ROOT)],
                         capture_output=True, text=True, cwd=tmp)
    assert out.returncode == 0, out.stderr[-3000:]
    installed = site_packages(env_dir) / "drillstring"
    assert (installed / "fmi" / "build.py").is_file() and (installed / "fmi" / "models" / "DrillString" / "DrillString.py").is_file()
    env = {k: v for k, v in os.environ.items() if not k.startswith(("PYTHON", "DRILLSTRING_"))}
    env["XDG_CACHE_HOME"] = str(tmp / "cache")
    return {"tmp": tmp, "py": py, "bin": env_dir / "bin", "package": installed, "env": env}


def test_pip_install_then_run_outside_the_checkout(installed, tmp_path):
    py, env = installed["py"], installed["env"]
    checkout_fmus = sorted((ROOT / "build").rglob("*.fmu")) if (ROOT / "build").exists() else []
    work = tmp_path / "elsewhere"
    work.mkdir()
    (work / "wheel.toml").write_text(SCENARIO)
    where = subprocess.run([str(py), "-c", "import drillstring, sys; print(drillstring.__file__)"],
                           capture_output=True, text=True, cwd=work, env=env)
    assert where.returncode == 0, where.stderr
    assert Path(where.stdout.strip()).resolve().is_relative_to(installed["package"].resolve()), where.stdout
    run = subprocess.run([str(installed["bin"] / "drillstring"), "run", "wheel.toml", "--quiet"],
                         capture_output=True, text=True, cwd=work, env=env, timeout=600)
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-3000:]
    fmus = installed["tmp"] / "cache" / "drillstring" / "fmus"
    assert sorted(p.name for p in fmus.glob("*.fmu")) == ["DrillString.fmu", "DrillStringLumped.fmu", "TopDrive.fmu"]
    assert (work / "results" / "wheel" / "report.md").is_file()
    # nothing built in the checkout
    assert (sorted((ROOT / "build").rglob("*.fmu")) if (ROOT / "build").exists() else []) == checkout_fmus


def test_pip_install_then_build_the_fmus_and_the_ssp_outside_the_checkout(installed, tmp_path):
    """``drillstring build --out DIR`` from the installed package: the SSP's field-test and deviated_j60 sets come
    from the package's data (scenarios/field_test.toml and well_deviated_j60.toml in the checkout link to them)."""
    for name in ("field_test.toml", "well_deviated_j60.toml"):
        assert (ROOT / "scenarios" / name).resolve() == ROOT / "fmu_src" / "drillstring" / "data" / "scenarios" / name
    assert (installed["package"] / "data" / "scenarios" / "field_test.toml").read_bytes() == \
        (ROOT / "scenarios" / "field_test.toml").read_bytes()
    out = tmp_path / "out" / "fmus"
    run = subprocess.run([str(installed["bin"] / "drillstring"), "build", "--out", str(out), "--only", "TopDrive",
                          "DrillString"], capture_output=True, text=True, cwd=tmp_path, env=installed["env"],
                         timeout=600)
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-3000:]
    check = subprocess.run([str(installed["py"]), "-c", "import sys; from drillstring.cosim import ssp; "
                            "s = ssp.read_ssp(sys.argv[1]); print(s.parameter_sets, "
                            "s.parameters('field_test')['DrillString.section[1].length'])", str(out.parent / "DrillingSystem.ssp")],
                           capture_output=True, text=True, cwd=tmp_path, env=installed["env"])
    assert check.returncode == 0, check.stderr[-3000:]
    assert check.stdout.split() == ["['deviated_j60',", "'field_test',", "'fig6_soft',", "'fig6_stiff']", "3100.0"]
    assert (out.parent / "DrillingSystem_osp.ssp").is_file()

"""The drilling-system SSP in three other SSP hosts, as a user runs it there: OMSimulator (the binary on
``DrillingSystem.ssp``), libcosim (``libcosimpy``) and Ecos (``ecospy``) on ``DrillingSystem_osp.ssp``,
the form they accept (:data:`drillstring.cosim.ssp.FORMS`).

Each run returns a :class:`HostRun`: the bit speed at every communication point t_1 .. t_n and the
warnings and errors the host logged (OMSimulator's "warning:" / "error:" lines; libcosim's and Ecos's
log lines at warning or error level and the FMUs' messages of that status, each run in a Python process
of its own).  Every host runs the file's step, stop time and bound parameter set (Ecos is given its name:
it applies no set it is not named); the system inputs keep their start values in the set.
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import ParameterError
from .ssp import SSP_NAME, read_ssp

HOSTS = ("omsimulator", "libcosim", "ecos")
# measured (benchmarks/ssp_hosts.py and omsimulator_runs.py, docs/results/; fig6_stiff, set-point and WOB
# held from t0, step 1 ms): libcosim and Ecos equal our master's Jacobi run bit for bit, OMSimulator to
# 5e-11 rad/s (its result file's digits); each is 4.28e-3 rad/s RMS from the monolithic truth over the
# tests' first 20 s (3.6e-3 over 110 s, max 8.1e-3), the Jacobi coupling error at 1 ms with a set-point
# step at t0 (bit speed peak to peak 17.4 rad/s)
MASTER_BIT_SPEED_MAX = {"omsimulator": 1e-9, "libcosim": 1e-12, "ecos": 1e-12}
TRUTH_BIT_SPEED_RMS = 4.5e-3
_ANSI = re.compile(r"\x1b\[[0-9;]*m")
# a log line at warning or error level (libcosim's boost log, Ecos's spdlog), or an FMU's message with that
# status (Ecos logs those at debug level only, and goes on)
_WARNING = re.compile(r"\[(warning|warn)\]|fmi2Warning")
_ERROR = re.compile(r"\[(error|err|critical|fatal)\]|fmi2Error|fmi2Fatal")


@dataclass
class HostRun:
    host: str
    command: str            # what was run, as a user would type it
    time: np.ndarray        # t_1 .. t_n [s]
    bit_speed: np.ndarray   # [rad/s] at those times
    warnings: int
    errors: int
    log: str


def _grid(path, stop_time):
    s = read_ssp(path)
    t_end = float(stop_time if stop_time is not None else s.stop_time)
    n = int(round((t_end - s.start_time) / s.step))
    return s, n


def _count(log: str) -> tuple:
    """(warnings, errors) among the log lines of libcosim or Ecos."""
    lines = [_ANSI.sub("", line) for line in log.splitlines()]
    return sum(1 for x in lines if _WARNING.search(x)), sum(1 for x in lines if _ERROR.search(x))


# ------------------------------------------------------------------------------------ OMSimulator
def run_omsimulator(binary, path, stop_time: float | None = None, workdir=None) -> HostRun:
    """``OMSimulator --stopTime=T --resultFile=result.csv DrillingSystem.ssp`` in ``workdir`` (default: a
    temporary folder); the bit speed is the result file's ``DrillString.bit_speed`` (in both forms; the
    ``system`` form's output ``bit_speed`` is the same signal)."""
    s, n = _grid(path, stop_time)
    t_end = s.start_time + n * s.step
    with tempfile.TemporaryDirectory(prefix="oms_") as tmp:
        work = Path(workdir or tmp)
        cmd = [str(binary), f"--stopTime={t_end!r}", "--resultFile=result.csv", str(Path(path).resolve())]
        r = subprocess.run(cmd, capture_output=True, text=True, cwd=work)
        log = r.stdout + r.stderr
        warnings = sum(1 for x in log.splitlines() if x.startswith("warning:"))
        errors = sum(1 for x in log.splitlines() if x.startswith("error:")) + (r.returncode != 0)
        csv = work / "result.csv"
        if not csv.is_file():
            raise ParameterError("OMSimulator", log[-2000:], "wrote no result file")
        time, bit = _omsimulator_column(csv, f"{SSP_NAME}.{s.name}.DrillString.bit_speed")
    idx = last_rows(time, s.start_time, s.step, n, first=1)
    command = " ".join(["OMSimulator", *cmd[1:3], Path(path).name])
    return HostRun("omsimulator", command, time[idx], bit[idx], warnings, errors, log)


def last_rows(time, start: float, step: float, n: int, first: int = 0) -> list:
    """Indices of the row OMSimulator's result file wrote last at each communication point t_k = start + k step,
    k = first .. n (it writes a row before and after each step)."""
    k = np.rint((np.asarray(time) - start) / step).astype(int)
    last = {kk: i for i, kk in enumerate(k) if first <= kk <= n}
    if sorted(last) != list(range(first, n + 1)):
        raise ParameterError("OMSimulator result", f"{len(k)} rows",
                             f"has not every communication point {first} .. {n}")
    return [last[kk] for kk in range(first, n + 1)]


def _omsimulator_column(csv: Path, name: str):
    with open(csv) as f:
        header = [h.strip('"') for h in f.readline().strip().split(",")]   # newer versions quote them
    cols = [header.index("time"), header.index(name)]
    data = np.loadtxt(csv, delimiter=",", skiprows=1, usecols=cols, ndmin=2)
    return data[:, 0], data[:, 1]


# one FMU in a weakly coupled system, its inputs and parameters set after instantiation (Lua gets no argv: the
# values come from os.getenv)
OMS_FMU_LUA = """
oms_newModel("m")
oms_addSystem("m.root", oms_system_wc)
oms_addSubModel("m.root.fmu", os.getenv("FMU"))
oms_setResultFile("m", "result.csv")
oms_setStopTime("m", tonumber(os.getenv("STOP")))
oms_setFixedStepSize("m.root", tonumber(os.getenv("STEP")))
if os.getenv("LEAVE_OUT") ~= "" then
  oms_removeSignalsFromResults("m", os.getenv("LEAVE_OUT"))
end
oms_instantiate("m")
for name, value in string.gmatch(os.getenv("REALS"), "([%w_%[%]%.]+)=([%d%.%-e+]+)") do
  oms_setReal("m.root.fmu." .. name, tonumber(value))
end
for name, value in string.gmatch(os.getenv("INTEGERS"), "([%w_%[%]%.]+)=([%d%-]+)") do
  oms_setInteger("m.root.fmu." .. name, tonumber(value))
end
oms_initialize("m")
oms_simulate("m")
oms_terminate("m")
oms_delete("m")
"""


@dataclass
class FmuRun:
    warnings: int
    errors: int
    data: dict | None       # {result-file column: array} (None: no result file)
    log: str
    returncode: int


def run_omsimulator_fmu(binary, fmu, stop_time: float, reals: dict, integers: dict | None = None, step: float = 1e-3,
                        leave_out: str = "") -> FmuRun:
    """One FMU alone in OMSimulator (:data:`OMS_FMU_LUA`): ``reals`` and ``integers`` = {variable: value} set
    after instantiation (inputs and parameters), fixed step ``step``; ``leave_out``: a regular expression of
    signals left out of the result file (``oms_removeSignalsFromResults``).  The result columns are named
    ``m.root.fmu.<variable>``."""
    def pairs(values):
        return " ".join(f"{k}={v!r}" for k, v in (values or {}).items())

    with tempfile.TemporaryDirectory(prefix="oms_fmu_") as tmp:
        (Path(tmp) / "run.lua").write_text(OMS_FMU_LUA)
        env = dict(os.environ, FMU=str(Path(fmu).resolve()), STOP=repr(float(stop_time)), STEP=repr(float(step)),
                   REALS=pairs(reals), INTEGERS=pairs(integers), LEAVE_OUT=leave_out)
        r = subprocess.run([str(binary), "run.lua"], capture_output=True, text=True, cwd=tmp, env=env)
        log = r.stdout + r.stderr
        csv = Path(tmp) / "result.csv"
        data = None
        if csv.is_file() and csv.stat().st_size:
            with open(csv) as f:
                header = [h.strip('"') for h in f.readline().strip().split(",")]   # master quotes the names
            rows = np.loadtxt(csv, delimiter=",", skiprows=1, ndmin=2)
            data = {h: rows[:, i] for i, h in enumerate(header)} if rows.size else {h: np.empty(0) for h in header}
    lines = log.splitlines()
    return FmuRun(sum(x.startswith("warning:") for x in lines), sum(x.startswith("error:") for x in lines), data, log,
                  r.returncode)


DRILLING_SYSTEM_OUTPUTS = ("bit_speed", "bit_torque", "surface_torque", "quill_speed", "motor_torque")


def omsimulator_against_fmpy(binary, fmu, values: dict, stop_time: float, step: float,
                             outputs=DRILLING_SYSTEM_OUTPUTS) -> tuple:
    """One FMU in OMSimulator (:func:`run_omsimulator_fmu`, ``values`` = {variable: float or int}) and in
    ``fmpy.simulate_fmu`` (the same values as start values), fixed step ``step``: (the OMSimulator run, {output:
    max |OMSimulator - fmpy| over t_0 .. t_n / fmpy's peak}, fmpy's result)."""
    import fmpy

    n = int(round(stop_time / step))
    reals = {k: v for k, v in values.items() if isinstance(v, float)}
    integers = {k: v for k, v in values.items() if isinstance(v, int) and not isinstance(v, bool)}
    run = run_omsimulator_fmu(binary, fmu, stop_time, reals, integers, step=step)
    ref = fmpy.simulate_fmu(str(fmu), stop_time=stop_time, step_size=step, output_interval=step, output=list(outputs),
                            start_values=values)
    if run.data is None:
        return run, {}, ref
    idx = last_rows(run.data["time"], 0.0, step, n)
    diff = {name: float(np.abs(run.data[f"m.root.fmu.{name}"][idx] - ref[name]).max() / np.abs(ref[name]).max())
            for name in outputs}
    return run, diff, ref


# ------------------------------------------------------------------------------------ libcosim, Ecos
def run_in_python(host: str, path, stop_time: float | None = None) -> HostRun:
    """libcosim or Ecos on the ``osp`` form, in a Python process of its own (``python -m
    drillstring.cosim.ssp_hosts``): libcosim ends its process with SIGABRT when an FMU call fails, and
    the process's output is the host's log.  A process that does not end normally counts as an error."""
    if host not in HOSTS[1:]:
        raise ParameterError("host", host, f"must be one of {HOSTS[1:]}")
    with tempfile.TemporaryDirectory(prefix=f"{host}_") as tmp:
        out = Path(tmp) / "run.npz"
        cmd = [sys.executable, "-m", __name__, host, str(path), "--out", str(out)]
        if stop_time is not None:
            cmd += ["--stop-time", repr(float(stop_time))]
        r = subprocess.run(cmd, capture_output=True, text=True)
        log = r.stdout + r.stderr
        w, e = _count(log)
        e += r.returncode != 0
        if not out.is_file():
            return HostRun(host, " ".join(cmd), np.empty(0), np.empty(0), w, e, log)
        z = np.load(out)
        return HostRun(host, str(z["command"]), z["time"], z["bit_speed"], w, e, log)


def _libcosim(path, n: int):
    """``CosimExecution.from_ssp_file(path)`` (step from the file's osp:FixedStepAlgorithm annotation,
    parameter set: the one bound to the components), n steps with a last-value observer."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    time, bit = np.empty(n), np.empty(n)
    log_output_level(CosimLogLevel.WARNING)
    ex = CosimExecution.from_ssp_file(str(path))
    idx = ex.slave_index_from_instance_name("DrillString")
    ref = next(v.reference for v in ex.slave_variables(idx) if v.name == b"bit_speed")
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    for k in range(n):
        ex.step(1)
        time[k] = ex.status().current_time * 1e-9
        bit[k] = obs.last_real_values(idx, [ref])[0]
    return f"CosimExecution.from_ssp_file('{Path(path).name}')", time, bit


def _ecos(path, n: int, step: float):
    """``EcosSimulation(ssp_path=path, step_size=<the file's step>)``, ``init(parameter_set=<the set the
    file binds>)`` (Ecos applies no set it is not named), n steps."""
    from ecospy import EcosLib, EcosSimulation

    pset = _bound_set(path)
    time, bit = np.empty(n), np.empty(n)
    EcosLib.set_log_level("debug")     # the FMUs' messages (a refused parameter: fmi2Error) are debug lines
    with EcosSimulation(ssp_path=str(path), step_size=step) as sim:
        sim.init(parameter_set=pset)
        for k in range(n):
            time[k] = sim.step()
            bit[k] = sim.get_real("DrillString::bit_speed")
        sim.terminate()
    return f"EcosSimulation(ssp_path='{Path(path).name}', step_size={step!r}).init(parameter_set='{pset}')", time, bit


def _bound_set(path) -> str:
    """The name of the parameter set the ``osp`` form binds to its components."""
    import zipfile
    from xml.etree import ElementTree as ET

    from .ssp import NS, SSD

    with zipfile.ZipFile(path) as z:
        root = ET.fromstring(z.read(SSD))
        b = root.find("ssd:System/ssd:Elements/ssd:Component/ssd:ParameterBindings/ssd:ParameterBinding", NS)
        if b is None:
            raise ParameterError("ssp", str(path), "binds no parameter set to its components (not the osp form)")
        return ET.fromstring(z.read(b.get("source"))).get("name")


def main(argv=None) -> int:
    """python -m drillstring.cosim.ssp_hosts {libcosim,ecos} SSP --out RUN.npz [--stop-time T]"""
    ap = argparse.ArgumentParser(prog="python -m drillstring.cosim.ssp_hosts", description=main.__doc__)
    ap.add_argument("host", choices=HOSTS[1:])
    ap.add_argument("ssp")
    ap.add_argument("--out", required=True)
    ap.add_argument("--stop-time", type=float, default=None)
    a = ap.parse_args(argv)
    s, n = _grid(a.ssp, a.stop_time)
    if a.host == "libcosim":
        command, time, bit = _libcosim(a.ssp, n)
    else:
        command, time, bit = _ecos(a.ssp, n, s.step)
    np.savez(a.out, command=command, time=time, bit_speed=bit)
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())

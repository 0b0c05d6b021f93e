"""Helpers shared by the FMU tests (no tests in this file).

``built_fmus(tmp_path_factory)`` gives the three pythonfmu FMUs of the session's one build (shared_build.py:
build_fmu.py into a temporary folder, as a user would); :class:`Fmu` drives one instance through fmpy's FMU2Slave with a
logger that records every message.
"""

from __future__ import annotations

import ctypes
import shutil
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from drillstring.fmi import build as build_fmu  # noqa: E402
from shared_build import shared_build  # noqa: E402
from fmpy import extract, read_model_description  # noqa: E402
from fmpy.fmi1 import FMICallException  # noqa: E402
from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,  # noqa: E402
                       fmi2CallbackFunctions, fmi2CallbackLoggerTYPE)

OK, WARNING, DISCARD, ERROR, FATAL = range(5)


def built_fmus(tmp_path_factory) -> dict:
    """{model: path} of the three pythonfmu FMUs, built once per session (read only: copy one to change it)."""
    out = shared_build(tmp_path_factory)["fmus"]
    return {model: out / f"{model}.fmu" for model in build_fmu.MODELS}


class Fmu:
    """One co-simulation instance of an FMU file, driven through fmpy."""

    def __init__(self, path, instance_name="instance", unzipdir=None):
        self.path = Path(path)
        self.md = read_model_description(str(path), validate=False)
        self._own_dir = unzipdir is None   # extracted here: removed by free()
        self.dir = unzipdir or extract(str(path))
        self.vars = {v.name: v for v in self.md.modelVariables}
        self.logs = []

        def log(env, name, status, category, message):
            self.logs.append((int(status), (category or b"").decode(), (message or b"").decode()))

        cb = fmi2CallbackFunctions()
        cb.logger = fmi2CallbackLoggerTYPE(log)
        cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(lambda n, size: ctypes.cast(
            ctypes.create_string_buffer(n * size), ctypes.c_void_p).value)
        cb.freeMemory = fmi2CallbackFreeMemoryTYPE(lambda p: None)
        self._cb = cb
        self.slave = FMU2Slave(guid=self.md.guid, unzipDirectory=self.dir,
                               modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=instance_name)
        try:
            self.slave.instantiate(callbacks=cb, loggingOn=False)
        except Exception as e:
            raise RuntimeError(f"cannot instantiate {self.path.name}: {self.logs}") from e
        self.time = 0.0

    # values ---------------------------------------------------------------------------------------
    def vr(self, name):
        return self.vars[name].valueReference

    def set(self, **values):
        """Set variables by name (Real, Integer, Boolean or String); returns the worst status."""
        worst = OK
        for name, value in values.items():
            v = self.vars[name]
            worst = max(worst, self.status(self._setter(v.type), [v.valueReference], [value]))
        return worst

    def _setter(self, kind):
        return {"Real": self.slave.setReal, "Integer": self.slave.setInteger,
                "Boolean": self.slave.setBoolean, "String": self.slave.setString}[kind]

    def get(self, *names):
        out = []
        for name in names:
            v = self.vars[name]
            if v.type == "Real":
                out.append(self.slave.getReal([v.valueReference])[0])
            elif v.type == "Integer":
                out.append(self.slave.getInteger([v.valueReference])[0])
            elif v.type == "String":
                out.append(self.slave.getString([v.valueReference])[0].decode())
            else:
                out.append(self.slave.getBoolean([v.valueReference])[0])
        return out[0] if len(out) == 1 else out

    def get_many(self, names):
        return np.array(self.slave.getReal([self.vr(n) for n in names]))

    # life cycle -----------------------------------------------------------------------------------
    @staticmethod
    def status(f, *args):
        try:
            r = f(*args)
        except FMICallException as e:
            return e.status
        return r if isinstance(r, int) else OK

    def initialize(self, **parameters):
        """Set parameters/start values, then setup + enter + exit initialisation; returns worst status."""
        worst = self.set(**parameters)
        worst = max(worst, self.status(self.slave.setupExperiment, None, 0.0))
        worst = max(worst, self.status(self.slave.enterInitializationMode))
        worst = max(worst, self.status(self.slave.exitInitializationMode))
        self.time = 0.0
        return worst

    def step(self, dt):
        s = self.status(self.slave.doStep, self.time, dt)
        if s in (OK, WARNING):
            self.time += dt
        return s

    def errors(self):
        return [m for s, _, m in self.logs if s >= ERROR]

    def free(self):
        try:
            self.slave.terminate()
        except FMICallException:
            pass
        self.slave.freeInstance()
        if self._own_dir:
            shutil.rmtree(self.dir, ignore_errors=True)


def run(fmu: Fmu, inputs, outputs, dt, n):
    """n communication steps of dt; ``inputs`` is a callable step-index -> dict; returns (n, len(outputs))."""
    rows = np.zeros((n, len(outputs)))
    for k in range(n):
        assert fmu.set(**inputs(k)) == OK
        assert fmu.step(dt) == OK, fmu.errors()
        rows[k] = fmu.get_many(outputs)
    return rows

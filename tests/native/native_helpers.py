"""Helpers of the native-FMU tests: the build module, and a small driver over fmpy's FMU2Slave / FMU3Slave
that records the FMU's log messages."""

from __future__ import annotations

import ctypes
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
SLAVES = ROOT / "fmu_src" / "drillstring" / "fmi"   # the pythonfmu slave scripts
MODELS = ("DrillString", "DrillStringLumped", "TopDrive", "DrillingSystem")
FE_MODELS = ("DrillString", "DrillingSystem")   # the models with DrillString's section slots, sensors and mesh
N_FREE = {"DrillString": 96, "DrillStringLumped": 4, "TopDrive": 1, "DrillingSystem": 97}   # free DOFs (default mesh)
# the inputs the tests drive each model with: the Fig. 6 case (7.33 rad/s, 40 kN); TopDrive a loaded speed step
DRIVE = {"TopDrive": {"speed_setpoint": 5.0, "load_torque": 8e3},
         "DrillingSystem": {"speed_setpoint": 7.33, "wob": 40e3}}
STRING_DRIVE = {"rotary_speed": 7.33, "wob": 40e3}


def drive_inputs(model: str) -> dict:
    """The inputs of the tests' standard run of ``model``."""
    return DRIVE.get(model, STRING_DRIVE)


def load_native_build():
    from drillstring.fmi import native_build

    return native_build


LOGGER2 = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_char_p,
                           ctypes.c_char_p)


class Native:
    """One instance of a native FMU through fmpy, with name-based access and the log recorded.

    Failing FMI calls raise fmpy's FMICallException; :meth:`call` returns the status instead."""

    def __init__(self, directory: Path, fmi: int, name="inst", instantiate=True):
        from fmpy import read_model_description

        self.dir = Path(directory)
        self.fmi = fmi
        self.md = read_model_description(str(self.dir))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.var = {v.name: v for v in self.md.modelVariables}
        self.log = []          # (status, text) of every message
        self.categories = []   # the category of each
        self.t = 0.0
        kw = dict(guid=self.md.guid, unzipDirectory=str(self.dir),
                  modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=name)
        if fmi == 2:
            from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackAllocateMemoryTYPE, \
                fmi2CallbackFreeMemoryTYPE, calloc, free

            self.slave = FMU2Slave(**kw)
            cb = fmi2CallbackFunctions()
            # the native FMUs pass the message as the format with every '%' doubled (no conversion left):
            # this logger checks that and reads the text back
            self._logger = LOGGER2(self._log2)
            from fmpy.fmi2 import fmi2CallbackLoggerTYPE
            cb.logger = ctypes.cast(self._logger, fmi2CallbackLoggerTYPE)
            cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
            cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
            self.callbacks = cb
        else:
            from fmpy.fmi3 import FMU3Slave

            self.slave = FMU3Slave(**kw)
        if instantiate:
            self.instantiate()

    def _log2(self, env, name, status, category, fmt, unused):
        text = fmt.decode() if fmt else ""
        assert "%" not in text.replace("%%", ""), text   # data, never a conversion
        self.log.append((status, text.replace("%%", "%")))
        self.categories.append(category.decode() if category else None)

    def _log3(self, env, status, category, message):
        self.log.append((status, message.decode() if message else ""))
        self.categories.append(category.decode() if category else None)

    def instantiate(self):
        if self.fmi == 2:
            self.slave.instantiate(callbacks=self.callbacks, loggingOn=False)
        else:
            self.slave.instantiate(logMessage=self._log3, loggingOn=False)

    # ---- life cycle
    def init(self, start=0.0, stop=None, **values):
        if self.fmi == 2:
            self.slave.setupExperiment(startTime=start, stopTime=stop)
            self.slave.enterInitializationMode()
        else:
            self.slave.enterInitializationMode(startTime=start, stopTime=stop)
        self.set(**values)
        self.slave.exitInitializationMode()
        self.t = start
        return self

    def step(self, dt, t=None):
        t = self.t if t is None else t
        r = self.slave.doStep(currentCommunicationPoint=t, communicationStepSize=dt)
        self.t = t + dt
        return r

    freed = False

    def free(self):
        if self.freed:
            return
        try:
            self.slave.terminate()
        except Exception:
            pass
        self.slave.freeInstance()
        self.freed = True

    # ---- values by name (node_speed: the whole array in 3.0, "node_speed[i]" in 2.0)
    def _kind(self, name):
        return self.var[name].type

    @staticmethod
    def name3(name):
        """The FMI 3.0 name of an FMI 2.0 slot element: section[2].length -> section.length[2] (others: as is)."""
        if "]." not in name:
            return name
        base, k, field = name.replace("]", "[").split("[")
        return f"{base}{field}[{k}]"

    def _set_element(self, name, value):
        """FMI 3.0: one element of an array (named the FMI 3.0 way, section.length[2]) set through its array."""
        array, k = name[:-1].split("[")
        cur = list(self.get(array))
        cur[int(k) - 1] = value
        if self.var[array].type == "Int32":
            self.slave.setInt32([self.vr[array]], [int(x) for x in cur])
        else:
            self.slave.setFloat64([self.vr[array]], [float(x) for x in cur])

    def set(self, **values):
        for name, value in values.items():
            if self.fmi == 3 and name not in self.var and "]." in name:
                self._set_element(self.name3(name), value)
                continue
            t, vr = self._kind(name), [self.vr[name]]
            if t in ("Real", "Float64"):
                (self.slave.setReal if self.fmi == 2 else self.slave.setFloat64)(vr, [float(value)])
            elif t in ("Integer", "Int32"):
                (self.slave.setInteger if self.fmi == 2 else self.slave.setInt32)(vr, [int(value)])
            elif t == "UInt64":
                self.slave.setUInt64(vr, [int(value)])
            elif t == "String":
                self.slave.setString(vr, [value])
            else:
                self.slave.setBoolean(vr, [bool(value)])

    def size(self, name):
        """The current size of an FMI 3.0 array (its Dimension's start, or its structural parameter's value); 1 for
        a scalar."""
        dims = self.var[name].dimensions
        if not dims:
            return 1
        if dims[0].valueReference is not None:
            return int(self.slave.getUInt64([dims[0].valueReference])[0])
        return int(dims[0].start)

    def get(self, name):
        t, vr = self._kind(name), [self.vr[name]]
        if t in ("Real", "Float64"):
            if self.fmi == 3:
                n = self.size(name)
                v = self.slave.getFloat64(vr, nValues=n)
                return v[0] if not self.var[name].dimensions else np.array(v)
            return self.slave.getReal(vr)[0]
        if t == "UInt64":
            return int(self.slave.getUInt64(vr)[0])
        if t == "Int32" and self.var[name].dimensions:
            return np.array(self.slave.getInt32(vr, nValues=self.size(name)))
        if t in ("Integer", "Int32"):
            return (self.slave.getInteger if self.fmi == 2 else self.slave.getInt32)(vr)[0]
        if t == "String":
            return self.slave.getString(vr)[0].decode()
        return self.slave.getBoolean(vr)[0]

    def has_node_speeds(self):
        return "node_speed" in self.var or "node_speed[1]" in self.var

    def sensor_depths(self):
        """The virtual sensors' depths (start values), [] without sensors."""
        if self.fmi == 3:
            return list(self.get("sensor.depth")) if "sensor.depth" in self.var else []
        return [self.get(f"sensor[{k}].depth") for k in range(1, 9) if f"sensor[{k}].depth" in self.var]

    def sensors(self):
        """[(speed, torque)] of the virtual sensors, sensor 1 first."""
        if self.fmi == 3:
            return list(zip(self.get("sensor.speed"), self.get("sensor.torque")))
        return [(self.get(f"sensor[{k}].speed"), self.get(f"sensor[{k}].torque"))
                for k in range(1, len(self.sensor_depths()) + 1)]

    def node_speeds(self):
        if self.fmi == 3:
            return self.get("node_speed")
        vrs = [v.valueReference for v in self.md.modelVariables if v.name.startswith("node_speed[")]
        return np.array(self.slave.getReal(vrs))

    def call(self, fn, *args, **kw):
        """Status of an FMI call that may fail (0 OK; the fmpy exception's status otherwise)."""
        from fmpy.fmi1 import FMICallException

        try:
            fn(*args, **kw)
            return 0
        except FMICallException as e:
            return int(e.status)

    def last_error(self):
        return self.log[-1][1] if self.log else ""

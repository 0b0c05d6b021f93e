"""Top drive: inertia at the quill, PI speed controller with torque limit and anti-windup, torque
feedback through a band-pass, a first-order drive-torque (VFD) lag and an encoder filter (docs/topdrive.md).

    J dw/dt = T_m - T_load                              (T_load: torque the string loads the quill with)
    e = w_set - w_meas - Z BP(s) tau_meas,  T_c = kp e + ki int(e) dt   (integration stops while |T_c| > T_max)
    BP(s) = s / ((s + 1/t_hp)(1 + t_lp s))              (tau_meas: the measured string torque)
    lag dT_m/dt = sat(T_c, T_max) - T_m                 (lag = t_vfd; 0: T_m = sat(T_c))
    t_enc dw_meas/dt = w - w_meas                       (t_enc = encoder_lag; 0: w_meas = w)
    J = inertia + gear_ratio^2 * motor_inertia          (motor inertia reflected to the quill)

Controllers (the core's ds_topdrive_gains; zeta = pipe_impedance, w_s = 2 pi stick_slip_frequency)
  stiff        high-gain PI: kp = J w_c, ki = kp w_c / 5 with bandwidth w_c = ``stiff_bandwidth``
  soft_speed   SoftSpeed (Kyllingstad & Nessjoen 2009; mode "soft"): kp = zeta, ki = w_s^2 J
  soft_torque  SoftTorque: kp = 4 zeta, ki = w_s^2 J
  z_torque     Z-Torque (Dwars 2015): kp = 100 zeta, ki = 5 J [1/s^2], Z = 1/zeta
kp / ki / torque_feedback given explicitly override the controller's values.
"""

from __future__ import annotations

import ctypes
from dataclasses import dataclass

import numpy as np

from .chain import ChainSystem
from ..errors import ParameterError, check_nonnegative, check_positive
from .geometry import StringGeometry, paper_string
from .parameters import core_values, default, parameter

MODES = parameter("topdrive.mode").choices
CONTROLLERS = parameter("topdrive.controller").choices


@dataclass(frozen=True)
class TopDriveParams:
    """inertia               top-drive inertia at the quill [kg.m2] (typical field value 2900)
    motor_inertia          motor rotor inertia [kg.m2], reflected through gear_ratio
    gear_ratio             motor speed / quill speed [-]
    mode                   "stiff" or "soft"
    kp                     proportional gain [N.m.s/rad] (None: from mode)
    ki                     integral gain [N.m/rad] (None: from mode)
    torque_limit           maximum |motor torque| at the quill [N.m]
    lag                    drive torque time constant [s] (0: none)
    pipe_impedance         zeta = I_p sqrt(G rho) of the drill pipe [N.m.s/rad] (soft tuning)
    stick_slip_frequency   f_s the soft tuning aims at [Hz]
    stiff_bandwidth        w_c of the stiff tuning [rad/s]
    bearing_damping        viscous loss of the top drive to ground [N.m.s/rad]
    controller             "stiff", "soft_speed", "soft_torque" or "z_torque" ("stiff" with mode "soft":
                           soft_speed)
    encoder_lag            t_enc of the speed encoder [s] (0: none)
    torque_feedback        Z [rad/(N.m.s)] (None: from the controller)
    highpass_time          t_hp of the band-pass [s]
    lowpass_time           t_lp of the band-pass [s]
    """

    inertia: float = default("topdrive.inertia")
    motor_inertia: float = default("topdrive.motor_inertia")
    gear_ratio: float = default("topdrive.gear_ratio")
    mode: str = default("topdrive.mode")
    kp: float | None = None
    ki: float | None = None
    torque_limit: float = default("topdrive.torque_limit")
    lag: float = default("topdrive.lag")
    pipe_impedance: float = paper_string().sections[0].impedance
    stick_slip_frequency: float = default("topdrive.stick_slip_frequency")
    stiff_bandwidth: float = default("topdrive.stiff_bandwidth")
    bearing_damping: float = default("topdrive.bearing_damping")
    controller: str = default("topdrive.controller")
    encoder_lag: float = default("topdrive.encoder_lag")
    torque_feedback: float | None = None
    highpass_time: float = default("topdrive.highpass_time")
    lowpass_time: float = default("topdrive.lowpass_time")

    def __post_init__(self):
        check_positive("inertia", self.inertia)
        check_nonnegative("motor_inertia", self.motor_inertia)
        check_positive("gear_ratio", self.gear_ratio)
        if self.mode not in MODES:
            raise ParameterError("mode", self.mode, f"must be one of {MODES}")
        if self.kp is not None:
            check_nonnegative("kp", self.kp)
        if self.ki is not None:
            check_nonnegative("ki", self.ki)
        check_positive("torque_limit", self.torque_limit)
        check_nonnegative("lag", self.lag)
        check_positive("pipe_impedance", self.pipe_impedance)
        check_positive("stick_slip_frequency", self.stick_slip_frequency)
        check_positive("stiff_bandwidth", self.stiff_bandwidth)
        check_nonnegative("bearing_damping", self.bearing_damping)
        if self.controller not in CONTROLLERS:
            raise ParameterError("controller", self.controller, f"must be one of {CONTROLLERS}")
        check_nonnegative("encoder_lag", self.encoder_lag)
        if self.torque_feedback is not None:
            check_nonnegative("torque_feedback", self.torque_feedback)
        check_positive("highpass_time", self.highpass_time)
        check_positive("lowpass_time", self.lowpass_time)

    @property
    def label(self) -> str:
        """The controller as reports name it: the former mode ("stiff", "soft") while ``controller`` is its
        default, else the controller."""
        return self.mode if self.controller == "stiff" else self.controller

    @property
    def controller_in_use(self) -> str:
        """The controller the core runs: ``controller``, or soft_speed for the former mode "soft"."""
        return "soft_speed" if self.controller == "stiff" and self.mode == "soft" else self.controller

    @classmethod
    def from_fmu(cls, model: str, values: dict) -> "TopDriveParams":
        """The parameters an FMU (TopDrive, DrillingSystem) runs with, from its variables {FMU name: value}: kp,
        ki and torque_feedback unused when gains_from_mode."""
        kw = core_values(model, "topdrive", values)
        if core_values(model, "fmu", values)["gains_from_mode"]:  # kp, ki and torque_feedback are then not used
            kw["kp"] = kw["ki"] = kw["torque_feedback"] = None
        return cls(**kw)

    @classmethod
    def for_string(cls, geometry: StringGeometry, **kw) -> "TopDriveParams":
        """Parameters with the pipe impedance of the string's top section."""
        return cls(pipe_impedance=geometry.sections[0].impedance, **kw)

    def core_struct(self, controller: str | None = None, explicit_gains: bool = True):
        """The parameters as the C core's ds_topdrive (``controller``: another controller's, or "soft" /
        "stiff" of the former modes)."""
        from .. import core

        name = self.controller_in_use if controller is None else {"soft": "soft_speed"}.get(controller, controller)
        kp_given = explicit_gains and self.kp is not None
        ki_given = explicit_gains and self.ki is not None
        z_given = explicit_gains and self.torque_feedback is not None
        return core.ds_topdrive(self.inertia, self.motor_inertia, self.gear_ratio, CONTROLLERS.index(name),
                                self.kp if kp_given else 0.0, self.ki if ki_given else 0.0, int(kp_given),
                                int(ki_given), self.torque_limit, self.lag, self.pipe_impedance,
                                self.stick_slip_frequency, self.stiff_bandwidth, self.bearing_damping,
                                self.encoder_lag, self.torque_feedback if z_given else 0.0, int(z_given),
                                self.highpass_time, self.lowpass_time)

    @property
    def total_inertia(self) -> float:
        """inertia + gear_ratio^2 motor_inertia [kg.m2] (the core's equation)."""
        from .. import core

        return float(core.lib.ds_topdrive_total_inertia(ctypes.byref(self.core_struct())))

    def _core_controller(self, controller, explicit):
        from .. import core

        c, e = core.ds_controller(), core.ds_error()
        if core.lib.ds_topdrive_controller(ctypes.byref(self.core_struct(controller, explicit)), ctypes.byref(c),
                                           ctypes.byref(e)):
            core.raise_error(e)
        return c

    def _core_gains(self, mode, explicit) -> tuple[float, float]:
        c = self._core_controller(mode, explicit)
        return c.kp, c.ki

    def controller_gains(self, controller: str | None = None) -> dict:
        """{kp, ki, torque_feedback} of a controller's tuning (default: the one in use, with the gains given)."""
        c = self._core_controller(controller, controller is None)
        return {"kp": c.kp, "ki": c.ki, "torque_feedback": c.z}

    def impedance(self, omega) -> np.ndarray:
        """C(i omega) [N.m.s/rad], the torque resisting the string per quill speed (the core's
        ds_topdrive_impedance: controller, filters, inertia and bearing damping)."""
        from .. import core

        st, e = self.core_struct(), core.ds_error()
        out = []
        for w in np.atleast_1d(np.asarray(omega, dtype=float)):
            re, im = ctypes.c_double(), ctypes.c_double()
            if core.lib.ds_topdrive_impedance(ctypes.byref(st), float(w), ctypes.byref(re), ctypes.byref(im),
                                              ctypes.byref(e)):
                core.raise_error(e)
            out.append(complex(re.value, im.value))
        return np.array(out)

    def reflection(self, frequency, zeta: float | None = None) -> np.ndarray:
        """R(f) = abs((C - zeta) / (C + zeta)) of a torsional wave arriving at the top drive from a pipe of
        impedance zeta (default: pipe_impedance), frequency in Hz."""
        zeta = self.pipe_impedance if zeta is None else zeta
        c = self.impedance(2.0 * np.pi * np.asarray(frequency, dtype=float))
        return np.abs((c - zeta) / (c + zeta))

    def soft_gains(self) -> tuple[float, float]:
        """kp = pipe impedance, ki = (2 pi f_s)^2 J."""
        return self._core_gains("soft", False)

    def stiff_gains(self) -> tuple[float, float]:
        """kp = J w_c, ki = kp w_c / 5."""
        return self._core_gains("stiff", False)

    def gains(self) -> dict:
        c = self._core_controller(None, True)
        return {"kp": c.kp, "ki": c.ki, "torque_feedback": c.z, "torque_limit": self.torque_limit, "lag": self.lag}


def topdrive_system(params: TopDriveParams) -> ChainSystem:
    """The top drive alone: one node (the Stepper adds total_inertia and bearing_damping there)."""
    return ChainSystem(np.array([0.0]), np.zeros(0), np.array([0.0]), np.zeros(0), np.zeros(0), np.array([0.0]),
                       name="top drive", meta={"kind": "topdrive"})

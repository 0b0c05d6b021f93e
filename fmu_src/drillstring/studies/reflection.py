"""How much of a torsional wave the top drive reflects, measured by simulation (the analytic R(f) is
``TopDriveParams.reflection``, from the core's impedance C(i omega)).

A pulse travels up a uniform pipe (FE, no damping, no bit) to the top drive (the core's motor mode, set-point 0);
the pipe's lower end carries a dashpot of the pipe's impedance, so what comes down is absorbed there and the run
can last until the top drive's own response has died away.  At a sensor near the top the wave is split into its
up-going (incident) and down-going (reflected) parts,

    a_up = (w - tau/zeta) / 2,   a_down = (w + tau/zeta) / 2     (tau > 0 when the top leads),

and R(f) = sqrt(E_down(f) / E_up(f)) = abs(A_down(f)) / abs(A_up(f)) from their Fourier transforms.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..model.fe import fe_system
from ..model.geometry import Section, StringGeometry, paper_string
from ..model.topdrive import TopDriveParams

PULSE_WIDTH = 100.0   # [m] standard deviation of the Gaussian speed pulse: flat spectrum to about 2 Hz
PULSE_SPEED = 0.01    # [rad/s] its peak (small: the controller stays linear, far from its torque limit)
TOP_LENGTH, TOP_ELEMENT = 40.0, 0.5   # [m] the finely meshed top of the pipe (see graded)


def pipe(length: float = 2000.0, element_length: float = 8.0, section: Section | None = None) -> Section:
    """A uniform pipe of the drill pipe's cross-section (default: the paper's)."""
    s = section or paper_string().sections[0]
    return replace(s, length=length, elements=int(round(length / element_length)))


def graded(sec: Section, top_length: float = TOP_LENGTH, top_element: float = TOP_ELEMENT) -> StringGeometry:
    """The pipe meshed with short elements at the top: the FE top node carries half an element of pipe, whose
    inertia the surface torque (the measured torque of z_torque) includes; short elements make it negligible."""
    top = replace(sec, name="top", length=top_length, elements=int(round(top_length / top_element)))
    rest = replace(sec, length=sec.length - top_length,
                   elements=max(1, int(round(sec.elements * (sec.length - top_length) / sec.length))))
    return StringGeometry((top, rest))


def measured_reflection(topdrive: TopDriveParams, frequency, section: Section | None = None, *,
                        duration: float = 120.0, h: float = 5e-4, sensor_depth: float = 100.0,
                        sample_every: int = 8) -> np.ndarray:
    """R(f) of ``topdrive`` measured by simulation (module docstring) at the frequencies ``frequency`` [Hz]."""
    from ..integrate.stepper import Stepper

    sec = section or pipe()
    zeta, c = sec.impedance, sec.wave_speed
    system = fe_system(graded(sec))
    system.c_diag[-1] += zeta   # the absorbing lower end
    st = Stepper(system, None, h=h, topdrive=topdrive)
    x = system.positions[0] - system.positions           # depth of each node from the top
    x0 = 0.5 * (sensor_depth + sec.length)
    g1 = PULSE_SPEED / c * np.exp(-0.5 * ((x - x0) / PULSE_WIDTH) ** 2)   # theta = g(x + c t): up-going
    state = st.get_state()
    n = st.n_free
    state[:n] = np.cumsum(np.concatenate(([0.0], 0.5 * (g1[1:] + g1[:-1]) * np.diff(x))))
    state[n:2 * n] = c * g1
    state[0] = state[n] = 0.0                            # the quill at rest
    st.set_state(state)
    steps = int(round(duration / h)) // sample_every
    up, down = np.empty(steps), np.empty(steps)
    for k in range(steps):
        st.advance(sample_every, speed_setpoint=0.0)
        w, tau = st.sensor(sensor_depth)
        up[k] = 0.5 * (w - tau / zeta)
        down[k] = 0.5 * (w + tau / zeta)
    t = h * sample_every * np.arange(1, steps + 1)
    f = np.atleast_1d(np.asarray(frequency, dtype=float))
    kernel = np.exp(-2j * np.pi * np.outer(f, t))
    return np.abs(kernel @ down) / np.abs(kernel @ up)

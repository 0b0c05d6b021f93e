"""``drillstring tune``: the top drive's controllers tuned for a string (docs/topdrive.md).

For the string of a scenario: its first torsional modes from the FE model (top clamped, bit free), the impedance
zeta of its top section, the gains of every controller with f_c = the first mode, and the reflection coefficient
R(f) of each (TopDriveParams.reflection: the core's impedance with the scenario's filters and inertia) at the
first three modes, with a plot of R(f) and, optionally, one controller's tuning as an SSP parameter set.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np

from ..errors import ParameterError
from ..model.fe import fe_system
from ..model.modal import fe_frequencies
from ..model.parameters import fmu_kind, parameter
from ..model.topdrive import CONTROLLERS, TopDriveParams

N_MODES = 3
PLOT_BAND = (0.01, 5.0)   # [Hz]
SSP_FIELDS = ("controller", "inertia", "motor_inertia", "gear_ratio", "torque_limit", "lag", "pipe_impedance",
              "stick_slip_frequency", "bearing_damping", "encoder_lag", "highpass_time", "lowpass_time")


def first_modes(geometry, mass: str = "consistent", n: int = N_MODES) -> np.ndarray:
    """The string's lowest ``n`` (or fewer) natural frequencies [Hz]; ParameterError when not even the first is
    found (a non-finite or zero frequency)."""
    try:
        w = fe_frequencies(fe_system(geometry, mass=mass), n)
    except (ValueError, np.linalg.LinAlgError) as e:
        raise ParameterError("geometry", len(geometry.sections), f"the first torsional mode cannot be found ({e})")
    f = w / (2 * np.pi)
    if f.size == 0 or not np.isfinite(f[0]) or f[0] <= 0.0:
        raise ParameterError("geometry", f.tolist(), "the first torsional mode cannot be found (the FE model has "
                             "no positive finite natural frequency)")
    return f


def tuned(base: TopDriveParams, controller: str, f_c: float) -> TopDriveParams:
    """``base`` (its inertia, filters and limits) with ``controller``'s own gains aimed at f_c [Hz]."""
    return replace(base, controller=controller, mode="stiff", kp=None, ki=None, torque_feedback=None,
                   stick_slip_frequency=f_c)


def tune(geometry, topdrive: TopDriveParams, mass: str = "consistent") -> dict:
    """The tuning table: modes [Hz], zeta, and per controller its gains and R at the modes."""
    modes = first_modes(geometry, mass)
    zeta = geometry.sections[0].impedance
    base = replace(topdrive, pipe_impedance=zeta)
    rows = []
    for c in CONTROLLERS:
        p = tuned(base, c, float(modes[0]))
        rows.append({"controller": c, **p.controller_gains(), "reflection_at_modes": p.reflection(modes).tolist()})
    return {"modes_hz": modes.tolist(), "pipe_impedance": zeta, "top_inertia": base.total_inertia,
            "lag": base.lag, "encoder_lag": base.encoder_lag, "controllers": rows,
            "note": None if modes.size >= N_MODES else f"the FE model has only {modes.size} mode(s)"}


def plot(result: dict, topdrive: TopDriveParams, path: Path) -> Path:
    """R(f) of every controller over PLOT_BAND, the modes marked."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    f = np.geomspace(*PLOT_BAND, 400)
    base = replace(topdrive, pipe_impedance=result["pipe_impedance"])
    fig, ax = plt.subplots(figsize=(7, 4))
    top = 1.0
    for row in result["controllers"]:
        r = tuned(base, row["controller"], result["modes_hz"][0]).reflection(f)
        top = max(top, float(r.max()))
        ax.semilogx(f, r, label=row["controller"])
    for k, m in enumerate(result["modes_hz"]):
        ax.axvline(m, color="0.6", lw=0.8, ls="--", label="FE modes" if k == 0 else None)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("reflection coefficient R (> 1: the drive feeds the wave)")
    ax.set_ylim(0, 1.05 * top)
    ax.grid(True, which="both", lw=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def ssp_set(result: dict, topdrive: TopDriveParams, controller: str, path: Path) -> Path:
    """One controller's tuning as an SSP 1.0 parameter set (.ssv) for the TopDrive component: the controller's
    code, the string's pipe impedance and first mode, and the scenario's top-drive parameters; the FMU derives the
    gains from them (gains_from_mode stays true, so the set needs no Boolean)."""
    from ..cosim.ssp import _ssv

    if controller not in CONTROLLERS:
        raise ParameterError("--controller", controller, f"must be one of {CONTROLLERS}")
    p = tuned(replace(topdrive, pipe_impedance=result["pipe_impedance"]), controller, result["modes_hz"][0])
    values, types = {}, {}
    for field in SSP_FIELDS:
        spec = parameter(f"topdrive.{field}")
        value = getattr(p, field)
        values[f"TopDrive.{spec.fmu}"] = spec.fmu_codes[spec.choices.index(value)] if spec.choices else value
        types[f"TopDrive.{spec.fmu}"] = {float: "Real", int: "Integer", bool: "Boolean"}[fmu_kind(spec)]
    path = Path(path)
    path.write_bytes(_ssv(f"tune_{controller}", f"{controller} tuned for f_c = {p.stick_slip_frequency:.6g} Hz "
                          f"(drillstring tune)", values, types))
    return path

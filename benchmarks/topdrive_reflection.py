"""The reflection coefficient R(f) of each top-drive controller: analytic (the core's impedance C(i w) with the
filters and the inertia) against measured (a pulse up 2000 m of the paper's drill pipe into the top drive, the
core's motor mode; drillstring.studies.reflection), 12 frequencies over 0.05-2 Hz and f_c.  Writes
docs/results/topdrive_reflection.md.

    python benchmarks/topdrive_reflection.py
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from _results import write
from drillstring.studies.reflection import measured_reflection, pipe
from drillstring.model.topdrive import CONTROLLERS, TopDriveParams

F_C = 0.19188   # [Hz] the paper's first mode (its omega_i / 2 pi)


def cases(zeta):
    base = TopDriveParams(pipe_impedance=zeta, stick_slip_frequency=F_C)
    out = {c: replace(base, controller=c) for c in CONTROLLERS}
    out["soft_torque, lag 0"] = replace(base, controller="soft_torque", lag=0.0)
    out["soft_torque, lag 0, kp = zeta"] = replace(base, controller="soft_torque", lag=0.0, kp=zeta)
    return out


def main():
    sec = pipe()
    f = np.append(np.geomspace(0.05, 2.0, 12), F_C)
    rows = []
    for name, td in cases(sec.impedance).items():
        a, m = td.reflection(f), measured_reflection(td, f, sec)
        rel = np.abs(m - a) / a
        rows.append(f"| {name} | {a[-1]:.4f} | {m[-1]:.4f} | {a.min():.4f} .. {a.max():.4f} | "
                    f"{np.abs(m - a).max():.2e} | {rel[a >= 0.01].max() * 100:.2f} % |")
    body = (f"Pipe: {sec.length:g} m of the paper's drill pipe (zeta = {sec.impedance:.6g} N.m.s/rad), 40 m at the "
            "top in 0.5 m elements, the rest in 8 m, a dashpot zeta at the lower end; Gaussian speed pulse (100 m), "
            "120 s, h = 0.5 ms; wave split at 100 m below the top.  f_c = 0.19188 Hz; the controllers' defaults "
            "(drive lag 10 ms).\n\n"
            "| controller | R(f_c) analytic | R(f_c) measured | R analytic over the band | max abs(R_sim - R) | "
            "max relative error (R >= 0.01) |\n|---|---|---|---|---|---|\n" + "\n".join(rows) + "\n")
    print(body)
    write("topdrive_reflection", "Reflection coefficient of the top-drive controllers: analytic vs simulated", body)


if __name__ == "__main__":
    main()

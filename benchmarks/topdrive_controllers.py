"""Top-drive controllers side by side on two strings, each driven through the top drive (set-point ramped over
10 s from rest, 40 kN, slip-rate friction, xi = 0.03, 110 s) in the core's monolithic stepper, every controller
tuned as ``drillstring tune`` does (f_c = the string's first FE mode): the paper's Fig. 6 case (7.33 rad/s, FE 64 +
32) and the field-test string of scenarios/field_test.toml (9.42 rad/s).  Bit speed, surface torque, motor torque
and stuck fraction.  Writes docs/results/topdrive_controllers.md and docs/results/topdrive/<case>.png.

    python benchmarks/topdrive_controllers.py
"""

from __future__ import annotations

from pathlib import Path

from _results import RESULTS, write
from drillstring.analysis.protocol import analyse, default_protocol, signal_statistics
from drillstring.cosim.master import run_monolithic
from drillstring.model.damping import Rayleigh
from drillstring.model.fe import fe_system
from drillstring.model.friction import BitRockFriction
from drillstring.model.geometry import paper_string
from drillstring.model.profiles import Ramp, constant
from drillstring.model.topdrive import CONTROLLERS, TopDriveParams
from drillstring.studies.scenario import load_scenario
from drillstring.studies.tune import first_modes, tuned

T_END = 110.0
FIELD = Path(__file__).resolve().parents[1] / "scenarios" / "field_test.toml"


def cases():
    """(name, geometry, system, friction, set-point, wob)"""
    g = paper_string(64, 32)
    yield ("fig6", "the paper's Fig. 6 case, 7.33 rad/s", g, fe_system(g, Rayleigh.from_ratio(0.03)),
           BitRockFriction(friction_speed="slip_rate"), Ramp(7.33, 10.0), constant(40e3))
    c = next(c for c in load_scenario(FIELD, engine="core").cases if c.friction_speed == "slip_rate")
    yield ("field_test", f"the field-test string, {c.rotary_speed_value:g} rad/s", c.geometry, c.system(),
           c.friction, c.rotary_speed, c.wob)


def main():
    head = ("| controller | kp N.m.s/rad | ki N.m/rad | Z rad/(N.m.s) | stuck fraction | stuck fraction 70-110 s | "
            "stick-slip 70-110 s | bit speed peak 70-110 s rad/s | bit speed std 10-110 s rad/s | surface torque "
            "70-110 s N.m | motor torque 70-110 s N.m |\n|---|---|---|---|---|---|---|---|---|---|---|\n")
    body = ("Statistics window 10-110 s, steady window 70-110 s (the paper's protocol); WOB 40 kN, slip-rate friction, "
            "set-point ramped over 10 s.\n")
    for key, title, g, system, friction, setpoint, wob in cases():
        f1 = float(first_modes(g)[0])
        runs, rows = {}, []
        for c in CONTROLLERS:
            td = tuned(TopDriveParams.for_string(g), c, f1)
            run = run_monolithic(system, friction, td, setpoint, wob, T_END, sample_rate=80.0)
            protocol = default_protocol(T_END)
            m = analyse(run, protocol, points=(0.0,))
            bit_std = signal_statistics(run.time, run.data["bit_speed"], protocol)["std"]
            b, t = m["bit"], m["topdrive"]
            runs[c] = run
            rows.append(f"| {c} | {td.gains()['kp']:.6g} | {td.gains()['ki']:.6g} | {td.gains()['torque_feedback']:.4g} | "
                        f"{b['stuck_fraction']:.4f} | {b['stuck_fraction_steady']:.4f} | {'yes' if b['stick_slip'] else 'no'} | "
                        f"{b['bit_speed_peak']:.3f} | {bit_std:.3f} | "
                        f"{t['surface_torque']['min']:.0f} .. {t['surface_torque']['max']:.0f} | "
                        f"{t['motor_torque']['min']:.0f} .. {t['motor_torque']['max']:.0f} |")
        png = plot(runs, key).relative_to(RESULTS).as_posix()
        body += (f"\n## {title}\n\nFirst FE mode f_c = {f1:.5f} Hz.\n\n" + head + "\n".join(rows)
                 + f"\n\nFigure: [{png}]({png})\n")
    print(body)
    write("topdrive_controllers", "Top-drive controllers side by side: the Fig. 6 case and the field-test string", body)


def plot(runs, key):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(3, 1, figsize=(9, 8), sharex=True)
    for c, run in runs.items():
        t = run.time
        for ax, signal in zip(axes, ("bit_speed", "surface_torque", "motor_torque")):
            ax.plot(t, run.data[signal] / (1.0 if signal == "bit_speed" else 1e3), lw=0.8, label=c)
    for ax, lab in zip(axes, ("bit speed [rad/s]", "surface torque [kN.m]", "motor torque [kN.m]")):
        ax.set_ylabel(lab)
        ax.grid(True, lw=0.3)
    axes[0].legend(fontsize=8, ncol=4)
    axes[-1].set_xlabel("time [s]")
    axes[-1].set_xlim(60, 110)
    fig.tight_layout()
    out = RESULTS / "topdrive" / f"{key}.png"
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


if __name__ == "__main__":
    main()

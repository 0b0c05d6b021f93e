"""Top-drive controllers side by side on three strings, each driven through the top drive (set-point ramped over
10 s from rest, slip-rate friction, 110 s) in the core's monolithic stepper, every controller tuned as
``drillstring tune`` does (f_c = the string's first FE mode): the paper's Fig. 6 case (7.33 rad/s, FE 64 + 32,
40 kN, xi = 0.03), the field-test string of scenarios/field_test.toml (9.42 rad/s, 40 kN) and the deviated well of
scenarios/well_deviated_j60_controllers.toml (60 and 150 rpm, 60 kN, wall contact; its cases run as ``drillstring
run`` runs them and are tabled by the study report's "Controllers side by side").  Bit speed, surface torque, motor
torque, stuck fraction, and in the well the contact torque share and the stuck contact nodes.  Writes
docs/results/topdrive_controllers.md, docs/results/topdrive/<case>.png and
docs/results/topdrive/well_deviated_j60/controllers_<case>.png.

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
from drillstring.studies.plots import controller_plots, controllers_plot
from drillstring.studies.report import controller_tables
from drillstring.studies.scenario import load_scenario
from drillstring.studies.study import run_case
from drillstring.studies.tune import first_modes, tuned

T_END = 110.0
SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"
FIELD = SCENARIOS / "field_test.toml"
WELL = SCENARIOS / "well_deviated_j60_controllers.toml"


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
    body = ("Fig. 6 case and field test: statistics window 10-110 s, steady window 70-110 s (the paper's protocol); "
            "WOB 40 kN, slip-rate friction, set-point ramped over 10 s.\n")
    for key, title, g, system, friction, setpoint, wob in cases():
        f1 = float(first_modes(g)[0])
        runs, rows, stuck = {}, [], {}
        for c in CONTROLLERS:
            td = tuned(TopDriveParams.for_string(g), c, f1)
            run = run_monolithic(system, friction, td, setpoint, wob, T_END, sample_rate=80.0)
            protocol = default_protocol(T_END)
            m = analyse(run, protocol, points=(0.0,))
            bit_std = signal_statistics(run.time, run.data["bit_speed"], protocol)["std"]
            b, t = m["bit"], m["topdrive"]
            runs[c] = run
            stuck[c] = (b["stuck_fraction"], b["stuck_fraction_steady"])
            rows.append(f"| {c} | {td.gains()['kp']:.6g} | {td.gains()['ki']:.6g} | {td.gains()['torque_feedback']:.4g} | "
                        f"{b['stuck_fraction']:.4f} | {b['stuck_fraction_steady']:.4f} | {'yes' if b['stick_slip'] else 'no'} | "
                        f"{b['bit_speed_peak']:.3f} | {bit_std:.3f} | "
                        f"{t['surface_torque']['min']:.0f} .. {t['surface_torque']['max']:.0f} | "
                        f"{t['motor_torque']['min']:.0f} .. {t['motor_torque']['max']:.0f} |")
        png = controllers_plot(runs, RESULTS / "topdrive" / f"{key}.png", title, (60.0, T_END),
                               stuck).relative_to(RESULTS).as_posix()
        body += (f"\n## {title}\n\nFirst FE mode f_c = {f1:.5f} Hz.\n\n" + head + "\n".join(rows)
                 + f"\n\nFigure: [{png}]({png})\n")
    body += well_section()
    print(body)
    write("topdrive_controllers", "Top-drive controllers side by side: the Fig. 6 case, the field-test string and a "
          "deviated well", body)


def well_section() -> str:
    """The deviated well's cases through the study machinery: the report's controller tables and plots."""
    sc = load_scenario(WELL)
    results = [run_case(c) for c in sc.cases]
    failed = [f"{r.case.name}: {r.error}" for r in results if not r.ok]
    if failed:
        raise RuntimeError("; ".join(failed))
    out = RESULTS / "topdrive" / "well_deviated_j60"
    controller_plots(results, out)
    rel = out.relative_to(RESULTS).as_posix()
    c = sc.cases[0]
    return (f"\n## the deviated well of {WELL.name}\n\n{sc.description}. First FE mode f_c = "
            f"{float(first_modes(c.geometry)[0]):.5f} Hz; statistics window {c.protocol.statistics_window[0]:g}-"
            f"{c.protocol.statistics_window[1]:g} s, steady window {c.protocol.steady_window[0]:g}-"
            f"{c.protocol.steady_window[1]:g} s. Torques in kN.m.\n\n"
            + "\n".join(controller_tables(results, lambda name: f"[{rel}/{name}]({rel}/{name})")))


if __name__ == "__main__":
    main()

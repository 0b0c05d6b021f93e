"""The Modelica library against the core: the comparisons whose figures docs/modelica.md quotes, run with rumoca
through the helpers of tests/test_modelica.py (the same runs and comparisons the tests assert on), each figure
beside the tolerance the test holds it to.  Writes docs/results/modelica.md.

    python benchmarks/modelica_compare.py

Several minutes: besides the 16 + 8 element runs it runs the paper's 64 + 32 mesh (the FE example and the two
top-drive controllers, 110 s each), Examples.DeviatedWell and the shoe well's 110 s run, about a minute of rumoca
each; and Examples.SurveyedWell (16 + 8, 15 s).  Not part of the test suite.
"""

from __future__ import annotations

import sys
import time
from importlib.metadata import version
from pathlib import Path

import numpy as np

from _results import write

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
import test_modelica as tm  # noqa: E402

from drillstring.analysis.protocol import bit_metrics  # noqa: E402

PROTOCOL = ("bit_speed_peak", "stick_slip_period", "stuck_fraction")
WALL = {}   # rumoca run -> wall time [s]


def timed(label: str, fn, *args):
    """fn(*args), its wall time kept in WALL under ``label``."""
    t0 = time.perf_counter()
    out = fn(*args)
    WALL[label] = time.perf_counter() - t0
    return out


def fmt(x) -> str:
    """A table cell: floats to 6 digits; a "|" (|tau|) escaped so that it does not split the cell."""
    return (f"{x:.6g}" if isinstance(x, (float, np.floating)) else str(x)).replace("|", "\\|")


class Table:
    """A markdown table of figures: Modelica value, reference value, difference, tolerance, within it."""

    def __init__(self, title: str, note: str = ""):
        self.title, self.note, self.rows = title, note, []

    def add(self, figure: str, model, ref, diff: float, tol: float, what: str = "relative"):
        self.rows.append(f"| {fmt(figure)} | {fmt(model)} | {fmt(ref)} | {diff:.2g} {what} | {tol:.2g} | "
                         f"{'yes' if diff <= tol else 'NO'} |")

    def check(self, figure: str, value, condition: str, ok: bool):
        """A figure held to a condition rather than to a reference value."""
        self.rows.append(f"| {fmt(figure)} | {fmt(value)} | | | {condition} | {'yes' if ok else 'NO'} |")

    def rel(self, figure: str, model: float, ref: float, tol: float = tm.RTOL):
        self.add(figure, model, ref, tm.rel(model, ref), tol)

    def text(self) -> str:
        head = (f"## {self.title}\n\n" + (self.note + "\n\n" if self.note else "")
                + "| figure | Modelica | reference | difference | tolerance | within |\n|---|---|---|---|---|---|\n")
        return head + "\n".join(self.rows) + "\n"


def protocol_rows(t: Table, case: str, mm: dict, mr: dict, keys=PROTOCOL):
    for key in keys:
        t.rel(f"{case}: {key}", mm[key], mr[key])


def bit_protocol() -> Table:
    t = Table("Bit-speed protocol figures", "Bit speed at 80 Hz, the paper's protocol: peak and period over 70-110 s, "
              "stuck fraction over 10-110 s; reference: the Python RK45 + Karnopp run (LumpedFig6), else the core's "
              "stepper with the same lumped-mass discretisation. The largest |bit speed| while stuck is the speed the "
              "bit keeps from its located zero crossing (the core's is exactly 0).")
    ref = tm.lumped_reference()
    r = timed("Examples.LumpedFig6, 110 s", tm.lumped_example)
    protocol_rows(t, "Examples.LumpedFig6", tm.metrics(r, "string.bit.w", "bitRock.mode"),
                  bit_metrics(ref.time, ref.data["bit_speed"], ref.data["bit_mode"]))
    stuck_speed(t, "Examples.LumpedFig6", r, "string.bit.w", "bitRock.mode")
    for mesh in ((16, 8), (64, 32)):
        n = sum(mesh)
        r = timed(f"Examples.FEString733 {mesh[0]} + {mesh[1]}, 110 s", tm.fe_example, *mesh)
        run = tm.core_fe_run(*mesh)
        case = f"Examples.FEString733 {mesh[0]} + {mesh[1]}"
        protocol_rows(t, case, tm.metrics(r, f"string.node[{n}].w", "bitRock.mode"),
                      bit_metrics(run.time, run.data["bit_speed"], run.data["bit_mode"]))
        stuck_speed(t, case, r, f"string.node[{n}].w", "bitRock.mode")
    r = timed("Validation.VerticalWell4kmReference, 110 s", tm.well_4km_validation)
    run = tm.make_reference.well_4km_run()
    protocol_rows(t, "VerticalWell4km 30 + 9 + 2", tm.metrics(r, "string.w_bit", "bitRock.mode"),
                  bit_metrics(run.time, run.data["bit_speed"], run.data["bit_mode"]))
    mm, mc = timed("shoe well (FMUs.DrillString 16 + 8, contact), 110 s", tm.shoe_well_run_figures)
    protocol_rows(t, "shoe well 16 + 8", mm, mc, (*PROTOCOL, *(f"{k}" for k in tm.SHOE_WELL_MEANS)))
    return t


def stuck_speed(t: Table, case: str, r, speed: str, mode: str):
    m = np.rint(np.asarray(r[mode]))
    w = np.abs(np.asarray(r[speed]))[m == 0]
    t.add(f"{case}: largest bit speed while stuck [rad/s]", float(w.max()), 0.0, float(w.max()), 1e-8, "rad/s")


def modes() -> Table:
    from drillstring.model.fe import fe_system
    from drillstring.model.geometry import paper_string

    t = Table("Natural frequencies and matrices", "The ten lowest frequencies of the model's own nodal inertias and "
              "element stiffnesses (top clamped, bit free) against the core's fe_frequencies; the first one also from "
              "the simulated free vibration of Validation.FEModes (16 + 8).")
    cases = [(f"{a} + {b}", *tm.model_matrices(a, b), fe_system(paper_string(a, b), None, mass="lumped"))
             for a, b in ((16, 8), (64, 32))]
    cases.append(("4 km well 122 + 36 + 4", *tm.well_4km_matrices()))
    for name, J, k, system in cases:
        w_model, w_core = tm.modal_frequencies(J, k, system)
        t.add(f"{name}: f1 [Hz], ten lowest frequencies", w_model[0] / (2 * np.pi), w_core[0] / (2 * np.pi),
              float(np.max(np.abs(w_model / w_core - 1.0))), 1e-9)
        t.add(f"{name}: nodal inertias and element stiffnesses", "", "",
              float(max(np.max(np.abs(J / system.m_diag - 1)), np.max(np.abs(k / system.k_el - 1)))), 1e-12)
    r, f1_core = timed("Validation.FEModes, 40 s", tm.free_vibration)
    t.rel("free vibration f1 [Hz]", tm.final(r, "f1"), f1_core, 1e-3)
    return t


def topdrive() -> Table:
    t = Table("Top drive", "Speeds against 2 % of the 7.33 rad/s set-point, torques against 2 % of the core's largest "
              "value (the tests' tolerances); differences are the largest over the run.")
    r, run = timed("Examples.TopDriveString, 110 s", tm.topdrive_string)
    tg, w = tm.uniform(r, "topDrive.w", 110.0)
    steady, wc = tg >= 100.0, run.data["rotary_speed"][run.time >= 100.0]
    t.add("Examples.TopDriveString: mean quill speed 100-110 s [rad/s]", float(np.mean(w[steady])), float(np.mean(wc)),
          abs(float(np.mean(w[steady]) - np.mean(wc))), 1e-3 * 7.33, "rad/s")
    t.add("Examples.TopDriveString: quill speed range 100-110 s [rad/s]",
          f"{w[steady].min():.5f}-{w[steady].max():.5f}", f"{wc.min():.5f}-{wc.max():.5f}",
          float(np.max(np.abs(w[steady] - 7.33))), 2e-3 * 7.33, "rad/s from 7.33")
    for controller in ("soft_torque", "z_torque"):
        for lag in (0.0, 0.005):
            w, tq, _, wc, tqc = tm.topdrive_controller_fmu_vs_core(controller, lag)
            case = f"FMUs.TopDrive {controller}, encoder_lag {lag:g} s, 20 s"
            t.add(f"{case}: quill speed [rad/s]", "", "", float(np.max(np.abs(w - wc))), tm.RTOL * 7.33, "rad/s")
            t.add(f"{case}: motor torque [N.m]", "", f"max {np.max(np.abs(tqc)):.6g}", float(np.max(np.abs(tq - tqc))),
                  tm.RTOL * float(np.max(np.abs(tqc))), "N.m")
    for mesh, t_end in (((16, 8), 40.0), ((64, 32), 110.0)):
        for controller in ("soft_torque", "z_torque"):
            f1, run = tm.core_controllers_run(controller, *mesh, t_end)
            case = f"Examples.TopDriveControllers {controller}, {mesh[0]} + {mesh[1]}, {t_end:g} s"
            r = timed(case, tm.controllers_example, controller, *mesh, f1, t_end)
            diffs, mode = tm.controllers_differences(r, run, t_end)
            for name, (diff, scale) in diffs.items():
                t.add(f"{case}: {name}", "", f"max {scale:.6g}" if "torque" in name else "", diff, tm.RTOL * scale,
                      "rad/s" if "speed" in name else "N.m")
            t.add(f"{case}: share of samples with another bit mode", "", "",
                  float(np.mean(mode != run.data["bit_mode"])), tm.RTOL, "")
    return t


def contact() -> Table:
    t = Table("Wall contact")
    res = timed("Validation.InclinedHoleTorque, 60 s", tm.modelica_contact_run, tm.ContactCase())
    ref = tm.straight_hole_contact_torque(30.0)
    t.rel("straight hole 30 deg: surface torque - torque on bit [N.m]",
          res["surface_torque"][-1] - res["bit_torque"][-1], ref, 1e-6)
    t.rel("straight hole 30 deg: total contact torque [N.m]", res["contact_torque"][-1], ref, 1e-12)
    res = timed("stuck contact nodes (0.2 rad/s), 20 s", tm.modelica_contact_run,
                tm.ContactCase(rotary_speed=0.2, t_end=20.0))
    mode, w, tau, tau0 = res["node_mode"], res["node_speed"], res["node_torque"], res["node_tau0"]
    stuck, sliding = mode == 0, mode == 1
    t.check("0.2 rad/s: contact nodes stuck at the end", int(res["n_stuck"][-1]), "some, not all 23",
            0 < res["n_stuck"][-1] < mode.shape[0])
    ratio = float(np.max(np.abs(tau[stuck]) / tau0[stuck]))
    t.check("0.2 rad/s: largest |tau| / mu_s r N while stuck", f"{ratio:.16g}", "<= 1 + 1e-9, > 0.999 (the cone is "
            "reached)", 0.999 < ratio <= 1 + 1e-9)
    t.add("0.2 rad/s: largest |speed| of a stuck node [rad/s]", float(np.max(np.abs(w[stuck]))), 0.0,
          float(np.max(np.abs(w[stuck]))), 1e-9, "rad/s")
    kinetic = 0.3 / 0.35 * tau0[sliding]
    t.add("0.2 rad/s: sliding nodes' |tau| against mu_k r N", "", "",
          float(np.max(np.abs(np.abs(tau[sliding]) - kinetic) / kinetic)), 1e-9)
    deviated_well(t)
    st, _, _ = tm.shoe_well_core(3.0)
    r = tm.simulate(tm.shoe_well_model(), 3.0, dt=0.05)
    for field, (diff, scale) in tm.sensor_differences(r, st).items():
        t.add(f"shoe well after 3 s: virtual sensor {field} (of its largest value)", "", f"max {scale:.6g}",
              diff / scale, tm.RTOL)
    return t


def deviated_well(t: Table):
    """Examples.DeviatedWell's figures (the test's checks, and the torque split over 30-60 s on the 80 Hz grid)."""
    r = timed("Examples.DeviatedWell, 60 s", tm.deviated_well)
    col = lambda name: np.asarray(r[name], float)  # noqa: E731
    node = lambda v: np.array([col(f"string.contact[{i}].{v}") for i in range(1, 40)])  # noqa: E731
    mode, w, tau0 = node("mode"), node("w"), node("tau0")
    tg, bit_speed = tm.uniform(r, "string.w_bit", 60.0)
    _, bit_mode = tm.uniform(r, "bitRock.mode", 60.0, hold=True)
    case = "Examples.DeviatedWell"
    t.check(f"{case}: bit-speed peak [rad/s]", float(bit_speed.max()), "> 1.5 x 7.33 (stick-slip)",
            bit_speed.max() > 1.5 * 7.33)
    t.check(f"{case}: stuck fraction 10-60 s (80 Hz)", float(np.mean(bit_mode[tg >= 10.0] == 0)), "> 0",
            np.any(bit_mode[tg >= 10.0] == 0))
    restuck = int(sum(np.any((mode[i, 1:] == 0) & (mode[i, :-1] != 0)) for i in range(39)))
    t.check(f"{case}: contact nodes that stick again", restuck, ">= 5", restuck >= 5)
    t.check(f"{case}: contact nodes without normal force", int(np.sum(np.all(tau0 == 0, axis=1))),
            "nodes 1-7 (above the kick-off)", bool(np.all(tau0[:7] == 0) and np.all(tau0[7:] > 0)))
    stuck = (mode == 0) & (tau0 > 0)
    t.add(f"{case}: largest |speed| of a stuck contact node [rad/s]", float(np.max(np.abs(w[stuck]))), 0.0,
          float(np.max(np.abs(w[stuck]))), 1e-9, "rad/s")
    all_sliding = np.all(mode == 1, axis=0)
    kinetic = 0.3 / 0.35 * tau0.sum(axis=0)
    t.add(f"{case}: contact torque while every node slides against sum mu_k r N [N.m]", "", "",
          float(np.max(np.abs(col("string.tau_contact")[all_sliding] - kinetic[all_sliding]))), 1e-9 * kinetic.max(),
          "N.m")
    for name, label in (("string.tau_surface", "surface torque"), ("bitRock.tau", "torque on bit"),
                        ("string.tau_contact", "wall contact torque")):
        y = tm.uniform(r, name, 60.0)[1][tg >= 30.0]
        t.check(f"{case}: mean {label} over 30-60 s [N.m]", float(np.mean(y)), "(not tested)", True)


def point_inertias() -> Table:
    t = Table("Point inertias", "FEString with 100 kg.m2 on node 16 (2000 m) and 400 kg.m2 at 2100 m (16 + 8) against "
              "the core's chain; FMUs.DrillString with 400 kg.m2 at 2140 m against the core's stepper with it (top "
              "ramped to 7.33 rad/s over 2 s, 40 kN, 15 s), bit speed of the set-point, surface torque of its largest "
              "value; the core's run without the point inertia must differ by more than the tolerance.")
    J, c_diag = tm.point_string_matrices(tm.POINTS)
    core = tm.point_chain(tm.POINTS)
    t.add("nodal inertias", "", "", float(np.max(np.abs(J / core.m_diag - 1))), 1e-12)
    t.add("damping diagonal", "", "", float(np.max(np.abs(c_diag / core.c_diag - 1))), 1e-12)
    run = tm.point_inertia_core_run(tm.HEAVY_POINT)
    r = timed("point inertia run (FMUs.DrillString 16 + 8), 15 s", tm.point_inertia_model_run, tm.HEAVY_POINT)
    without = tm.run_differences(tm.point_inertia_core_run(()).data, run)
    for key, diff in tm.run_differences(tm.model_series(r), run).items():
        t.add(f"run: {key}", "", "", diff, tm.RTOL, "of the scale")
        t.check(f"run: {key}, the core without the point inertia against the core with it (of the scale)",
                without[key], f"> {tm.RTOL:g} (the check can fail)", without[key] > tm.RTOL)
    return t


def surveys() -> Table:
    from drillstring.model.well import Survey

    t = Table("Survey stations", "Functions.surveyInclinationAzimuth at the 90 depths of the test's survey with every case "
              "of the core's interpolation against ds_well_min_curvature; Examples.SurveyedWell (16 + 8, build to 44.5 deg "
              "while turning through south) against the core's ds_well_string, ds_well_forces and stepper of the same "
              "stations at 40 kN (normal forces, torque bounds: of their largest values); its 15 s run (top ramped to "
              "7.33 rad/s over 2 s) against the core's stepper: bit speed of the set-point, surface torque of its "
              "largest value, mean contact torque over 2-15 s relative; the core's run with the turn left out (the "
              "first station's azimuth throughout) must differ by more than the tolerance.")
    d = tm.survey_function_differences()
    for key in ("inclination", "azimuth"):
        t.add(f"surveyInclinationAzimuth: {key} [rad]", "", "", d[key], 1e-12, "rad")
    d = timed("Examples.SurveyedWell 16 + 8, static", tm.surveyed_well_static_differences)
    for key in ("inclination", "azimuth"):
        t.add(f"Examples.SurveyedWell: {key} at the nodes [rad]", "", "", d[key], 1e-12, "rad")
    for key in ("normal force", "static torque bound", "kinetic torque bound", "hook load"):
        t.add(f"Examples.SurveyedWell: {key}", "", "", d[key], 1e-12)
    figures = timed("Examples.SurveyedWell 16 + 8, 15 s", tm.surveyed_well_run_figures)
    r, survey = tm.surveyed_well_run(tm.SURVEY_RUN_T_END)
    planar = tm.surveyed_well_run_figures(Survey(survey.md, survey.inclination, np.full(len(survey.md), survey.azimuth[0])))
    for key, diff in figures.items():
        t.add(f"run: {key}", "", "", diff, tm.RTOL, "of the scale" if key in tm.POINT_RUN_SERIES else "relative")
        t.check(f"run: {key}, the core without the turn against the core", planar[key],
                f"> {tm.RTOL:g} (the check can fail)", planar[key] > tm.RTOL)
    return t


def main():
    tables = [f() for f in (bit_protocol, modes, topdrive, contact, point_inertias, surveys)]
    wall = ("## Wall times of the rumoca runs\n\n| run | wall time [s] |\n|---|---|\n"
            + "\n".join(f"| {k} | {v:.1f} |" for k, v in WALL.items()) + "\n")
    ok = all("| NO |" not in row for t in tables for row in t.rows)
    body = (f"rumoca {version('rumoca')}; every figure within its tolerance: {'yes' if ok else 'NO'}.\n\n"
            + "\n".join(t.text() for t in tables) + "\n" + wall)
    print(body)
    write("modelica", "The Modelica library against the core (rumoca)", body)


if __name__ == "__main__":
    main()

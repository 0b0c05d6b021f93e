"""Sweeps on dask.distributed (issue 6): grid expansion, resume, failures, worker-count independence,
the map against direct runs, hysteresis chains.  A 16 + 8 element string and 20 s runs keep this fast."""

import copy
import sys

import numpy as np
import pytest

pytest.importorskip("distributed")
pytest.importorskip("pyarrow")

import cloudpickle  # noqa: E402

from drillstring.sweeps import runner as S
from drillstring.sweeps import tables as T  # noqa: E402
from drillstring.analysis.protocol import Protocol, bit_metrics  # noqa: E402
from drillstring.model.damping import Rayleigh  # noqa: E402
from drillstring.model.fe import fe_system  # noqa: E402
from drillstring.model.friction import BitRockFriction  # noqa: E402
from drillstring.model.geometry import paper_string  # noqa: E402
from drillstring.model.profiles import Ramp, constant  # noqa: E402
from drillstring.integrate.simulate import run_profile  # noqa: E402
from drillstring.integrate.stepper import Stepper  # noqa: E402

# the fault-injecting runners below travel to the worker processes by value
cloudpickle.register_pickle_by_value(sys.modules[__name__])

T_END = 20.0
WINDOWS = {"statistics_window": [4.0, 20.0], "p2p_window": [10.0, 20.0], "steady_window": [10.0, 20.0]}
PROTOCOL = Protocol((4.0, 20.0), (10.0, 20.0), (10.0, 20.0), 80.0)


def tiny_doc(speeds=(2.0, 7.33), wobs=(10000.0, 40000.0), **over):
    doc = {"model": "fe", "drive": "direct", "t_end": T_END,
           "scenario": {"name": "tiny", "engine": "core"},
           "geometry": {"pipe_elements": 16, "collar_elements": 8},
           "damping": {"xi": 0.03}, "friction": {"friction_speed": "angular"},
           "rotary_speed": {"ramp_time": 0.0}, "wob": {"value": 40000.0},
           "analysis": dict(WINDOWS), "map": {"paper_runs": False},
           "sweep": {"rotary_speed": {"value": list(speeds)}, "wob": {"value": list(wobs)}}}
    for k, v in over.items():
        doc[k] = v
    return doc


@pytest.fixture(scope="module")
def client2():
    client, cluster = S.start_client(workers=2)
    yield client
    client.close()
    cluster.close()


# ------------------------------------------------------------------------------------------ expansion
def test_grid_expansion_ids_and_chains():
    doc = tiny_doc(speeds=(1.0, 2.0, 3.0), wobs=(1e4, 2e4), drive="topdrive")
    doc["sweep"]["topdrive"] = {"mode": ["stiff", "soft"]}
    sw = S.sweep_from_dict(doc)
    assert len(sw.runs) == 12
    pts = {(r.case.rotary_speed_value, r.case.wob_value, r.case.topdrive.mode) for r in sw.runs}
    assert pts == {(w, W, m) for w in (1.0, 2.0, 3.0) for W in (1e4, 2e4) for m in ("stiff", "soft")}
    ids = [r.run_id for r in sw.runs]
    assert len(set(ids)) == 12
    # stable: the same file gives the same ids; any parameter change gives new ones
    assert [r.run_id for r in S.sweep_from_dict(copy.deepcopy(doc)).runs] == ids
    doc2 = copy.deepcopy(doc)
    doc2["t_end"] = 40.0
    doc2["analysis"] = {**WINDOWS}
    assert not set(ids) & {r.run_id for r in S.sweep_from_dict(doc2).runs}
    doc3 = copy.deepcopy(doc)
    doc3["damping"] = {"xi": 0.05}
    assert not set(ids) & {r.run_id for r in S.sweep_from_dict(doc3).runs}

    h = tiny_doc(speeds=(3.0, 1.0, 2.0), wobs=(1e4, 2e4), hysteresis={"enabled": True, "ramp_time": 2.0})
    hs = S.sweep_from_dict(h)
    assert all(r.kind == "hysteresis" for r in hs.runs) and len(hs.runs) == 12
    for W in (1e4, 2e4):
        chain = [r for r in hs.runs if r.case.wob_value == W]
        assert [r.case.rotary_speed_value for r in chain] == [1.0, 2.0, 3.0, 3.0, 2.0, 1.0]
        assert [r.direction for r in chain] == ["up"] * 3 + ["down"] * 3
        assert chain[0].prev_run_id == ""
        assert [r.prev_run_id for r in chain[1:]] == [r.run_id for r in chain[:-1]]   # down starts from up's end
    # a chained run is not the independent run of the same point
    with_map = S.sweep_from_dict(tiny_doc(speeds=(1.0, 2.0), wobs=(1e4,), hysteresis={"enabled": True, "map": True}))
    assert len({r.run_id for r in with_map.runs}) == 2 + 4


@pytest.mark.parametrize("name, grid", [("map_rotary_speed_wob", (21, 31)), ("map_topdrive_stiff_vs_soft", (21, 31)),
                                        ("hysteresis_rotary_speed", (29, 3))])
def test_shipped_sweep_scenarios(name, grid):
    from pathlib import Path

    sw = S.load_sweep(Path(__file__).resolve().parents[1] / "scenarios" / f"{name}.toml")
    assert sw.name == name
    speeds = {r.case.rotary_speed_value for r in sw.runs}
    wobs = {r.case.wob_value for r in sw.runs}
    assert (len(speeds - {2.09, 5.24, 7.33, 11.52, 6.3}), len(wobs)) == grid
    assert min(speeds) == 1.0 and max(speeds) == 15.0
    if name.startswith("map"):
        assert min(wobs) == 5e3 and max(wobs) == 80e3 and grid[0] >= 20 and grid[1] >= 20
        assert all(r.case.t_end == 110.0 and r.case.engine == "core" for r in sw.runs)
    if name == "map_topdrive_stiff_vs_soft":
        assert {r.case.topdrive.mode for r in sw.runs} == {"stiff", "soft"}
    if name == "hysteresis_rotary_speed":
        assert all(r.kind == "hysteresis" for r in sw.runs) and len(sw.runs) == 29 * 2 * 6


def test_sweep_options_are_checked():
    from drillstring.studies.scenario import ScenarioError

    with pytest.raises(ScenarioError, match="map.metric"):
        S.sweep_from_dict(tiny_doc(map={"metric": "stuckfraction"}))
    with pytest.raises(ScenarioError, match="hysteresis.directions"):
        S.sweep_from_dict(tiny_doc(hysteresis={"enabled": True, "directions": ["sideways"]}))
    with pytest.raises(ScenarioError, match="hysteresis.ramp_tme"):
        S.sweep_from_dict(tiny_doc(hysteresis={"ramp_tme": 1.0}))
    doc = tiny_doc(hysteresis={"enabled": True})
    del doc["sweep"]["rotary_speed"]
    doc["rotary_speed"]["value"] = 2.0
    with pytest.raises(ScenarioError, match="sweep.rotary_speed.value"):
        S.sweep_from_dict(doc)
    with pytest.raises(ScenarioError, match="wob.value"):      # the scenario layer's own checks still apply
        S.sweep_from_dict(tiny_doc(wobs=(-1.0,)))


# ------------------------------------------------------------------------------------------ resume
def test_resume_runs_exactly_the_missing_ones(client2, tmp_path):
    sw = S.sweep_from_dict(tiny_doc(speeds=(2.0, 5.0, 7.33, 12.0), wobs=(1e4, 4e4)))
    all_ids = {r.run_id for r in sw.runs}
    first = S.run_sweep(sw, tmp_path, client=client2, progress=False, stop_after=3)
    assert first.stopped and not first.complete
    assert len(first.executed) == 3
    rec1 = {r["run_id"]: r for r in T.read_runs(tmp_path)}
    assert set(rec1) == set(first.executed)
    assert not (tmp_path / "summary.md").exists()
    # what a kill in the middle of a write leaves behind: a hidden temporary part, ignored
    (tmp_path / "runs.parquet" / ".part-99999999999999999999-deadbeef.parquet.tmp").write_bytes(b"PAR1 garbage")
    second = S.run_sweep(S.sweep_from_dict(tiny_doc(speeds=(2.0, 5.0, 7.33, 12.0), wobs=(1e4, 4e4))), tmp_path,
                         client=client2, progress=False)
    assert set(second.skipped) == set(first.executed)
    assert sorted(second.executed) == sorted(all_ids - set(first.executed))
    assert second.complete
    rows = T.read_runs(tmp_path)
    assert {r["run_id"] for r in rows} == all_ids and len(rows) == len(all_ids)
    for rid, r in rec1.items():   # finished runs are untouched
        again = next(x for x in rows if x["run_id"] == rid)
        assert again["finished_at"] == r["finished_at"] and again["stuck_fraction"] == r["stuck_fraction"]
    import pyarrow.parquet as pq

    assert pq.read_table(tmp_path / "runs.parquet").num_rows == len(all_ids)   # compacted, no duplicates
    third = S.run_sweep(sw, tmp_path, client=client2, progress=False)
    assert third.executed == [] and (tmp_path / "stability_map.png").exists()


# ------------------------------------------------------------------------------------------ failures
def failing_runner(spec):
    if spec.case.rotary_speed_value == 5.0:
        raise RuntimeError("injected failure at 5 rad/s")
    return S.execute_run(spec)


def failing_chained(spec, prev):
    if spec.case.rotary_speed_value == 2.0 and spec.direction == "up" and spec.case.wob_value == 1e4:
        raise RuntimeError("injected chain failure")
    return S.execute_chained(spec, prev)


def test_failing_run_is_recorded_and_the_rest_go_on(client2, tmp_path):
    sw = S.sweep_from_dict(tiny_doc(speeds=(2.0, 5.0, 12.0), wobs=(1e4, 4e4)))
    # batches of 4: each failing run shares its task with runs that finish
    res = S.run_sweep(sw, tmp_path, client=client2, progress=False, runner=failing_runner, batch_size=4)
    rows = {r["run_id"]: r for r in res.rows}
    assert len(rows) == 6
    bad = [r for r in rows.values() if r["status"] != "ok"]
    assert len(bad) == 2 and all(r["rotary_speed"] == 5.0 for r in bad)
    assert all("injected failure at 5 rad/s" in r["error"] and r["status"] == "error" for r in bad)
    assert all(r["stuck_fraction"] is None for r in bad)
    good = [r for r in rows.values() if r["status"] == "ok"]
    assert len(good) == 4 and all(0.0 <= r["stuck_fraction"] <= 1.0 for r in good)
    assert "injected failure" in (tmp_path / "summary.md").read_text()
    # recorded failures are finished runs; --retry-failed redoes exactly them
    again = S.run_sweep(sw, tmp_path, client=client2, progress=False)
    assert again.executed == []
    retry = S.run_sweep(sw, tmp_path, client=client2, progress=False, retry_failed=True)
    assert sorted(retry.executed) == sorted(r["run_id"] for r in bad)
    assert all(r["status"] == "ok" for r in retry.rows)


def test_failing_chained_run_skips_its_successors_only(client2, tmp_path):
    doc = tiny_doc(speeds=(1.0, 2.0, 3.0), wobs=(1e4, 4e4), hysteresis={"enabled": True, "ramp_time": 2.0})
    res = S.run_sweep(S.sweep_from_dict(doc), tmp_path, client=client2, progress=False, chained_runner=failing_chained)
    rows = res.rows
    assert len(rows) == 12
    low = sorted((r for r in rows if r["wob"] == 1e4), key=lambda r: (r["direction"] != "up", r["step"]))
    assert [r["status"] for r in low] == ["ok", "error"] + ["skipped"] * 4
    assert all(r["status"] == "ok" for r in rows if r["wob"] == 4e4)


# ------------------------------------------------------------------------------------------ workers
def test_workers_run_with_the_glibc_settings_and_the_client_keeps_its_environment(client2):
    import os

    envs = client2.run(lambda: {k: os.environ.get(k) for k in S.WORKER_MALLOC})
    assert len(envs) == 2 and all(e == {k: str(v) for k, v in S.WORKER_MALLOC.items()} for e in envs.values())
    assert all(os.environ.get(k) != str(v) for k, v in S.WORKER_MALLOC.items())


def test_one_and_two_workers_give_identical_metrics(client2, tmp_path):
    doc = tiny_doc(speeds=(2.0, 7.33, 12.0), wobs=(1e4, 4e4))
    c1, k1 = S.start_client(workers=1)
    try:
        r1 = S.run_sweep(S.sweep_from_dict(doc), tmp_path / "w1", client=c1, progress=False, outputs=False)
    finally:
        c1.close()
        k1.close()
    r2 = S.run_sweep(S.sweep_from_dict(doc), tmp_path / "w2", client=client2, progress=False, outputs=False)
    assert (r1.workers, r2.workers) == (1, 2)
    a = {r["run_id"]: r for r in r1.rows}
    b = {r["run_id"]: r for r in r2.rows}
    assert set(a) == set(b) and len(a) == 6
    assert len({r["worker_pid"] for r in a.values()}) == 1
    for rid in a:
        assert a[rid]["status"] == b[rid]["status"] == "ok"
        for k in T.METRIC_COLUMNS:
            assert a[rid][k] == b[rid][k] or (a[rid][k] != a[rid][k] and b[rid][k] != b[rid][k]), k


# ------------------------------------------------------------------------------------------ the map
def _direct(omega, wob, friction_speed="angular", modal=False):
    st = Stepper(fe_system(paper_string(16, 8), Rayleigh.from_ratio(0.03)), BitRockFriction(friction_speed=friction_speed),
                 modal=modal)
    run = run_profile(st, constant(omega), constant(wob), T_END)
    return bit_metrics(run.time, run.data["bit_speed"], run.data["bit_mode"], PROTOCOL)


def test_stability_map_reproduces_direct_runs(client2, tmp_path):
    speeds, wobs = (2.0, 12.0), (1e4, 4e4)
    doc = tiny_doc(speeds=speeds, wobs=wobs, map={"paper_runs": True})
    doc["sweep"]["friction"] = {"friction_speed": ["angular", "slip_rate"]}
    sw = S.sweep_from_dict(doc)
    assert sum(r.kind == "paper" for r in sw.runs) == 8 * 2     # the paper's 8 points, both readings
    res = S.run_sweep(sw, tmp_path, client=client2, progress=False)
    grids = T.stability_grid(res.rows, metric="stuck_fraction")
    ssi = T.stability_grid(res.rows, metric="ssi")
    assert set(grids) == {"friction.friction_speed=angular", "friction.friction_speed=slip_rate"}
    verdicts = []
    for fs in ("angular", "slip_rate"):
        xs, ys, Z = grids[f"friction.friction_speed={fs}"]
        assert list(xs) == list(speeds) and list(ys) == list(wobs)
        for j, W in enumerate(wobs):
            for i, w in enumerate(speeds):
                ref = _direct(w, W, fs, modal=True)     # the map's direct runs use the modal form
                assert Z[j, i] == pytest.approx(ref["stuck_fraction"], abs=1e-12)
                assert ssi[f"friction.friction_speed={fs}"][2][j, i] == pytest.approx(ref["ssi"], rel=1e-12)
                verdicts.append(ref["stick_slip"])
    assert any(verdicts) and not all(verdicts)       # the grid crosses the stick-slip boundary
    exact = T.paper_case_rows(res.rows)["friction.friction_speed=slip_rate"]
    assert len(exact) == 8
    for w, W in [(2.09, 4e4), (6.3, 1e4)]:
        assert exact[(w, W)]["stuck_fraction"] == pytest.approx(_direct(w, W, "slip_rate", True)["stuck_fraction"],
                                                               abs=1e-12)
    png = tmp_path / "stability_map.png"
    assert png.exists() and png.stat().st_size > 10_000
    text = (tmp_path / "summary.md").read_text()
    assert "7.33 rad/s, 40 kN" in text and "## Stick-slip boundary" in text


# ------------------------------------------------------------------------------------------ fast path
# execute_run (the modal form where it applies, run_sampled, batches) against execute_reference_run (Stepper +
# run_profile in the tridiagonal form, every channel, one run per task: the path before).  The tolerance stated
# in docs/sweeps.md: these metrics identical, every other one within MODAL_TOLERANCE * max(1, |value|) (SI).
SAME = ("stick_slip", "stick_events", "micro_slips", "backward_rotation", "stuck_fraction", "stuck_fraction_steady",
        "stick_slip_period", "bit_dominant_frequency_hz", "pipe_dominant_frequency_hz", "top_speed_mean",
        "top_speed_std")
MODAL_TOLERANCE = 1e-8


def assert_metrics_agree(fast: dict, ref: dict, exact: bool = False) -> None:
    for k in T.METRIC_COLUMNS:
        a, b = fast[k], ref[k]
        if isinstance(b, float) and b != b:
            assert a != a, k
        elif exact or k in SAME:
            assert a == b, (k, a, b)
        else:
            assert abs(a - b) <= MODAL_TOLERANCE * max(1.0, abs(b)), (k, a, b)


def by_point(rows):
    return {(r["kind"], r["friction_speed"], r["topdrive_mode"], r["rotary_speed"], r["wob"]): r for r in rows}


def test_fast_path_matches_the_reference_path(client2, tmp_path):
    direct = tiny_doc(speeds=(2.0, 7.33, 12.0), wobs=(1e4, 4e4))
    direct["sweep"]["friction"] = {"friction_speed": ["angular", "slip_rate"]}
    topdrive = tiny_doc(speeds=(2.0, 12.0), wobs=(4e4,), drive="topdrive")
    topdrive["scenario"] = {"name": "tiny_td", "engine": "core"}
    for doc, form in ((direct, "modal"), (topdrive, "tridiagonal")):
        sw = S.sweep_from_dict(doc)
        fast = S.run_sweep(sw, tmp_path / form / "fast", client=client2, progress=False, outputs=False, batch_size=3)
        ref = S.run_sweep(sw, tmp_path / form / "ref", client=client2, progress=False, outputs=False,
                          runner=S.execute_reference_run, batch_size=1)
        a, b = by_point(fast.rows), by_point(ref.rows)
        assert set(a) == set(b) and len(a) == len(sw.runs)
        assert {r["form"] for r in fast.rows} == {form}
        for key in a:
            assert a[key]["status"] == b[key]["status"] == "ok"
            assert_metrics_agree(a[key], b[key], exact=form == "tridiagonal")   # the same stepper: bit for bit
        verdicts = [r["stick_slip"] for r in a.values()]
        assert any(verdicts) and not all(verdicts)


def test_fast_map_reproduces_todays_run_table(client2, tmp_path):
    """68 runs of the shipped map (paper points, corners, both sides of the boundary, interior), stored from the
    code before the fast path (tests/data/map_rotary_speed_wob_reference.json)."""
    import json
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    table = json.loads((root / "tests" / "data" / "map_rotary_speed_wob_reference.json").read_text())["runs"]
    full = S.load_sweep(root / "scenarios" / "map_rotary_speed_wob.toml")
    want = {(r["kind"], r["friction_speed"], r["rotary_speed"], r["wob"]) for r in table}
    runs = [r for r in full.runs if (r.kind, r.case.friction_speed, r.case.rotary_speed_value, r.case.wob_value) in want]
    assert len(runs) == len(table) == 68
    sw = S.Sweep(full.scenario, runs, full.map, full.hysteresis, full.paper_protocol)
    res = S.run_sweep(sw, tmp_path, client=client2, progress=False, outputs=False)
    got = {(r["kind"], r["friction_speed"], r["rotary_speed"], r["wob"]): r for r in res.rows}
    assert {r["form"] for r in res.rows} == {"modal"}
    for ref in table:
        row = got[(ref["kind"], ref["friction_speed"], ref["rotary_speed"], ref["wob"])]
        assert row["status"] == "ok"
        assert_metrics_agree(row, ref)
    verdicts = {r["friction_speed"]: [] for r in table}
    for r in table:
        verdicts[r["friction_speed"]].append(r["stick_slip"])
    assert all(any(v) and not all(v) for v in verdicts.values())   # the table crosses the boundary in both panels


@pytest.mark.parametrize("drive, modal, bit", [("direct", False, True), ("direct", True, True), ("topdrive", False, True),
                                               ("direct", False, False)])
def test_run_sampled_equals_run_profile(drive, modal, bit):
    from drillstring.integrate.simulate import SAMPLED_CHANNELS, run_sampled
    from drillstring.model.topdrive import TopDriveParams

    g = paper_string(16, 8)
    pts = (1900.0, 1000.0, 0.0)     # a node, a point between nodes, the bit

    def stepper():
        return Stepper(fe_system(g, Rayleigh.from_ratio(0.03)), BitRockFriction() if bit else None, modal=modal,
                       topdrive=TopDriveParams.for_string(g) if drive == "topdrive" else None)

    speed, wob = Ramp(7.33, 2.0), constant(4e4)
    ref = run_profile(stepper(), speed, wob, T_END, distances=pts)
    st = stepper()
    fast = run_sampled(st, speed, wob, T_END, distances=pts)
    assert not bit or (np.any(ref.data["bit_mode"] == 0) and np.any(ref.data["bit_mode"] != 0))  # sticks and slips
    assert fast.data.size == ref.data.size and np.array_equal(fast.time, ref.time)
    assert np.array_equal(fast.data["bit_mode"], ref.data["bit_mode"])
    assert np.array_equal(fast.data["surface_torque"], ref.data["surface_torque"])
    peak = np.max(np.abs(ref.speeds))
    for ch in SAMPLED_CHANNELS:   # modal: the node sums in another order; tridiagonal: copies
        tol = 1e-13 * peak if modal else 0.0
        assert np.max(np.abs(fast.data[ch] - ref.data[ch])) <= tol, ch
    assert np.max(np.abs(fast.speeds - ref.speeds)) <= 1e-13 * peak
    assert not bit or np.all(fast.data["bit_speed"][fast.data["bit_mode"] == 0] == 0.0)
    assert fast.energy == ref.energy
    other = stepper()
    run_profile(other, speed, wob, T_END)
    assert np.array_equal(st.get_state(), other.get_state())   # reading the node map left no trace


def test_reused_stepper_gives_the_same_row():
    sw = S.sweep_from_dict(tiny_doc(speeds=(2.0, 12.0), wobs=(4e4,)))
    first = S.execute_run(sw.runs[0])
    S.execute_run(sw.runs[1])                         # the same stepper, reset, in between
    again = S.execute_run(sw.runs[0])
    assert first["status"] == again["status"] == "ok"
    assert_metrics_agree(again, first, exact=True)


def test_runs_in_threads_of_one_worker_do_not_share_a_stepper():
    from concurrent.futures import ThreadPoolExecutor

    sw = S.sweep_from_dict(tiny_doc(speeds=(2.0, 12.0), wobs=(4e4,)))
    alone = [S.execute_run(s) for s in sw.runs]
    with ThreadPoolExecutor(4) as pool:      # a multi-threaded worker (e.g. dask-worker --nthreads 4)
        together = list(pool.map(S.execute_run, sw.runs * 4))
    for i, row in enumerate(together):
        assert_metrics_agree(row, alone[i % 2], exact=True)


def dying_runner(spec):
    import os

    if spec.case.rotary_speed_value == 5.0 and spec.case.wob_value == 1e4:
        os._exit(3)                                   # the worker process dies
    return S.execute_run(spec)


def test_a_worker_that_dies_loses_only_its_run(tmp_path):
    import dask

    with dask.config.set({"distributed.scheduler.allowed-failures": 0}):
        client, cluster = S.start_client(workers=2)
    try:
        sw = S.sweep_from_dict(tiny_doc(speeds=(2.0, 5.0, 12.0), wobs=(1e4, 4e4)))
        res = S.run_sweep(sw, tmp_path, client=client, progress=False, outputs=False, runner=dying_runner,
                          batch_size=3)
    finally:
        client.close()
        cluster.close()
    rows = {(r["rotary_speed"], r["wob"]): r for r in res.rows}
    assert len(rows) == 6
    assert rows[(5.0, 1e4)]["status"] == "error" and "KilledWorker" in rows[(5.0, 1e4)]["error"]
    assert all(r["status"] == "ok" for k, r in rows.items() if k != (5.0, 1e4))


# ------------------------------------------------------------------------------------------ hysteresis
def test_chained_runs_continue_from_the_previous_state_and_resume(client2, tmp_path):
    doc = tiny_doc(speeds=(2.0, 7.33, 12.0), wobs=(4e4,), hysteresis={"enabled": True, "ramp_time": 2.0})
    sw = S.sweep_from_dict(doc)
    first = S.run_sweep(sw, tmp_path / "a", client=client2, progress=False, stop_after=2)
    assert len(first.executed) == 2
    rest = S.run_sweep(S.sweep_from_dict(doc), tmp_path / "a", client=client2, progress=False)
    assert len(rest.executed) == len(sw.runs) - 2
    whole = S.run_sweep(S.sweep_from_dict(doc), tmp_path / "b", client=client2, progress=False)
    a = {r["run_id"]: r for r in rest.rows}
    b = {r["run_id"]: r for r in whole.rows}
    assert set(a) == set(b)
    for rid in a:   # the resumed chain equals the uninterrupted one
        for k in T.METRIC_COLUMNS:
            assert a[rid][k] == b[rid][k] or (a[rid][k] != a[rid][k] and b[rid][k] != b[rid][k])
    # run the first two steps of the up-sweep by hand: step 2 starts from step 1's final state
    st = Stepper(fe_system(paper_string(16, 8), Rayleigh.from_ratio(0.03)), BitRockFriction())
    run_profile(st, constant(2.0), constant(4e4), T_END)
    state = st.get_state()
    st2 = Stepper(st.system, st.friction, t0=-st.step_count * st.h)
    st2.set_state(state)
    run = run_profile(st2, Ramp(7.33, 2.0, initial=2.0), constant(4e4), T_END)
    ref = bit_metrics(run.time, run.data["bit_speed"], run.data["bit_mode"], PROTOCOL)
    up = sorted((r for r in whole.rows if r["direction"] == "up"), key=lambda r: r["step"])
    assert up[1]["rotary_speed"] == 7.33
    assert up[1]["stuck_fraction"] == pytest.approx(ref["stuck_fraction"], abs=1e-12)
    # from rest, an abrupt 7.33 rad/s start sticks (the paper's Fig. 6); continuing from the
    # 2 rad/s state is a different run
    cold = _direct(7.33, 4e4)
    assert cold["stick_slip"]
    assert (tmp_path / "b" / "hysteresis.png").exists()


def test_topdrive_chains_per_case_variant(client2, tmp_path):
    doc = tiny_doc(speeds=(2.0, 12.0), wobs=(4e4,), drive="topdrive", hysteresis={"enabled": True, "ramp_time": 2.0})
    doc["case"] = [{"name": "stiff", "topdrive": {"mode": "stiff"}}, {"name": "soft", "topdrive": {"mode": "soft"}}]
    sw = S.sweep_from_dict(doc)
    chains = {r.chain for r in sw.runs}
    assert len(chains) == 4 and any(c.startswith("soft/") for c in chains)
    res = S.run_sweep(sw, tmp_path, client=client2, progress=False)
    assert all(r["status"] == "ok" and r["drive"] == "topdrive" and r["engine"] == "core" for r in res.rows)
    curves = T.hysteresis_curves(res.rows)
    assert len(curves) == 2 and all(len(d["up"]) == len(d["down"]) == 2 for d in curves.values())
    soft = next(d for k, d in curves.items() if k.startswith("soft/"))
    assert soft["up"][0]["top_speed_std"] > 10 * next(d for k, d in curves.items()
                                                        if k.startswith("stiff/"))["up"][0]["top_speed_std"]


# ------------------------------------------------------------------------------------------ FMU engine
def test_fmu_engine_sweep_matches_core_engine(client2, tmp_path, built_fmus):
    from pathlib import Path

    def doc(engine):
        d = tiny_doc(speeds=(2.0, 12.0), wobs=(4e4,))
        d["scenario"] = {"name": f"tiny_{engine}", "engine": engine}
        d["geometry"] = {"pipe_elements": 64, "collar_elements": 32}   # the built FMUs' string
        return d

    root = Path(built_fmus["DrillString"]).parent
    fmu = S.run_sweep(S.sweep_from_dict(doc("fmu")), tmp_path / "fmu", client=client2, progress=False,
                      outputs=False, fmu_root=root)
    core = S.run_sweep(S.sweep_from_dict(doc("core")), tmp_path / "core", client=client2, progress=False,
                       outputs=False)
    assert {r["engine"] for r in fmu.rows} == {"fmu"} and all(r["status"] == "ok" for r in fmu.rows)
    a = {r["rotary_speed"]: r for r in fmu.rows}
    b = {r["rotary_speed"]: r for r in core.rows}
    assert [a[w]["stick_slip"] for w in (2.0, 12.0)] == [b[w]["stick_slip"] for w in (2.0, 12.0)] == [True, False]
    for w in (2.0, 12.0):
        assert a[w]["stuck_fraction"] == pytest.approx(b[w]["stuck_fraction"], abs=1e-3)
        assert a[w]["bit_speed_mean"] == pytest.approx(b[w]["bit_speed_mean"], rel=1e-3)


# ------------------------------------------------------------------------------------------ CLI
def test_cli_function(tmp_path):

    toml = tmp_path / "s.toml"
    toml.write_text("""
model = "fe"
t_end = 20.0
[scenario]
name = "cli_tiny"
engine = "core"
[geometry]
pipe_elements = 16
collar_elements = 8
[rotary_speed]
value = 2.0
[wob]
value = 40000.0
[analysis]
statistics_window = [4.0, 20.0]
p2p_window = [10.0, 20.0]
steady_window = [10.0, 20.0]
[sweep]
rotary_speed.value = [2.0, 12.0]
""")
    from drillstring.cli import build_parser

    args = build_parser().parse_args(["sweep", str(toml), "--workers", "1", "--out", str(tmp_path / "out"),
                                      "--no-progress"])
    assert args.func(args) == 0
    assert {f.name for f in (tmp_path / "out").iterdir()} >= {"runs.parquet", "stability_map.png", "summary.md"}
    assert len(T.read_runs(tmp_path / "out")) == 2

"""The FMU fuzzer (benchmarks/fuzz_fmus.py, with its rule cases in fuzz_rules.py, crafted states in
fuzz_crafted.py and the win64 DLLs under wine in fuzz_wine.py): its generic parts, a default campaign of >= 1,000
random runs and every rule case over every FMU of the build (native, pythonfmu, and the win64 DLLs under wine;
each batch in a subprocess), and the full campaign behind the ``slow`` marker."""

import importlib.util
import json
import math
import struct
import random
import sys
import tempfile
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tests"))
from shared_build import shared_build  # noqa: E402
from test_fmu_lib import built_fmus  # noqa: E402

_spec = importlib.util.spec_from_file_location("fuzz_fmus", ROOT / "benchmarks" / "fuzz_fmus.py")
fuzz = importlib.util.module_from_spec(_spec)
sys.modules["fuzz_fmus"] = fuzz   # the module fuzz_rules imports
_spec.loader.exec_module(fuzz)
import fuzz_crafted  # noqa: E402  (beside fuzz_fmus.py, on sys.path once it is loaded)
import fuzz_rules  # noqa: E402
import fuzz_wine  # noqa: E402

sys.path.insert(0, str(ROOT / "fmu_src" / "drillstring" / "fmi"))
import plumbing_state  # noqa: E402  (the pythonfmu FMUs' state codec: pure, no core import)


@pytest.fixture(scope="module")
def build_dir(tmp_path_factory):
    """The pythonfmu FMUs (the session's build)."""
    paths = built_fmus(tmp_path_factory)
    return Path(next(iter(paths.values()))).parent


@pytest.fixture(scope="module")
def every_fmu(build_dir, tmp_path_factory):
    """A build folder as `python build_fmu.py` makes it: fmus/ (pythonfmu), fmi2/ and fmi3/ (native); a copy of
    the session's build, without its SSPs."""
    import shutil

    root = tmp_path_factory.mktemp("fuzz_build")
    shutil.copytree(build_dir, root / "fmus", ignore=shutil.ignore_patterns("*.ssp", "[0-9]*x[0-9]*"))
    for fmi in ("fmi2", "fmi3"):
        shutil.copytree(shared_build(tmp_path_factory)["root"] / fmi, root / fmi)
    return root


def test_discover_finds_every_fmu_below_a_folder(tmp_path):
    for rel in ("fmus/A.fmu", "fmi2/B.fmu", "fmi3/C.fmu", "fmi3/.C.fmu.tmp", "other.txt"):
        (tmp_path / rel).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / rel).write_bytes(b"")
    assert [p.relative_to(tmp_path).as_posix() for p in fuzz.discover(tmp_path)] == \
        ["fmi2/B.fmu", "fmi3/C.fmu", "fmus/A.fmu"]


def test_describe_reads_version_variables_and_ranges(build_dir):
    d = fuzz.describe(build_dir / "TopDrive.fmu")
    assert d["fmi"] == "2" and d["model"] == "TopDrive" and d["states"] and d["serialize"]
    ins = {v["name"]: v for v in fuzz.by_causality(d, "input")}
    assert set(ins) == {"speed_setpoint", "load_torque"}
    assert ins["speed_setpoint"]["min"] == -100.0 and ins["speed_setpoint"]["max"] == 100.0


def test_generators_stay_in_range_and_corrupt_changes_bytes():
    rng = random.Random(0)
    v = dict(min=-2.0, max=3.0)
    assert all(-2.0 <= fuzz.physical_value(rng, v) <= 3.0 for _ in range(1000))
    hostile = [fuzz.hostile_value(rng, v) for _ in range(1000)]
    assert any(math.isnan(x) for x in hostile) and any(x > 3.0 for x in hostile)
    texts = {fuzz.hostile_value(rng, dict(v, type="String")) for _ in range(500)}
    assert texts == set(fuzz.HOSTILE_TEXT) and "" in texts   # a String parameter gets every hostile text
    blob = bytes(range(256)) * 4
    assert all(fuzz.corrupt(rng, blob) != blob for _ in range(200))


@pytest.mark.parametrize("msg,ok", [("wob = -1.0 N: must be >= 0.0", True), ("", False),
                                    ("x = np.float64(1.0): bad", False), ("step failed: KeyError('a')", False),
                                    ("fmi2SetFMUstate: FMUstate = NULL is not a state", True)])
def test_named(msg, ok):
    assert fuzz.named(msg) is ok


def test_batches_group_kinds_up_to_the_batch_size():
    assert fuzz.batches(("a", "b", "c"), 20, 60) == [("a,b,c", 20)]
    assert fuzz.batches(("a", "b", "c"), 30, 60) == [("a,b", 30), ("c", 30)]
    assert fuzz.batches(("a", "b"), 100, 60) == [("a", 60), ("a", 40), ("b", 60), ("b", 40)]


def test_a_crash_and_a_hang_are_counted(build_dir, monkeypatch, tmp_path):
    """batch_process counts a worker that dies or runs over its time, and removes what the worker extracted."""
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    monkeypatch.setenv("TMPDIR", str(tmp_path))
    res, _ = fuzz.batch_process(build_dir / "missing.fmu", "inputs", 3, 0, 60)
    assert res["crashes"] == 1
    res, _ = fuzz.batch_process(build_dir / "TopDrive.fmu", "inputs", 10 ** 6, 0, 5)
    assert res["hangs"] == 1
    assert list(tmp_path.iterdir()) == []   # the killed worker's extracted FMU is gone too


def test_crafted_states_know_the_core_layout_and_recompute_the_checksum():
    """The scalar indices come from dscore.h (the contact scalars' count from ds_well.h); a crafted native state
    (layout version 2: a core with a well's contact scalars, then the String's text) carries the edit and a valid
    FNV-1a."""
    assert len(fuzz_crafted.SCALAR) == fuzz_crafted.N_SCALARS and "DS_I_MODE" in fuzz_crafted.SCALAR
    assert fuzz_crafted.N_CONTACT == 3
    assert fuzz_crafted.fnv1a(b"a") == 0xAF63DC4C8601EC8C   # the FNV-1a 64 test vector
    nv, nf = 3, 2
    core = [float(i) for i in range(2 * nf + fuzz_crafted.N_SCALARS + fuzz_crafted.N_CONTACT)]
    text = b"0 0 0\n3000 10 0\n"
    body = (b"DSNATFMU" + struct.pack("<4I", 2, 2, nv, 1) + struct.pack("<Q", 7) + b"\0" * 8
            + struct.pack("<iidqd", 2, 0, 0.0, 4, 0.002) + struct.pack(f"<{nv}d", 1.0, 2.0, 3.0)
            + struct.pack("<q", len(core)) + struct.pack(f"<{len(core)}d", *core) + struct.pack("<Q", len(text)) + text)
    blob = bytearray(body + b"\0" * 8)
    struct.pack_into("<Q", blob, 32, len(blob))
    struct.pack_into("<Q", blob, len(blob) - 8, fuzz_crafted.fnv1a(bytes(blob[:-8])))
    desc = {"variables": [{"name": "pipe_elements", "vr": 1}]}
    cases = [c for c in fuzz_crafted.CASES if fuzz_crafted.applicable(c, desc)]
    assert "bit_mode output 7" not in cases and "pipe_elements 5" in cases
    for case in cases:
        out = fuzz_crafted.craft(bytes(blob), case, desc)
        assert struct.unpack_from("<Q", out, len(out) - 8)[0] == fuzz_crafted.fnv1a(out[:-8])
        assert (out == bytes(blob)) == case.startswith("control"), case
    out = fuzz_crafted.craft(bytes(blob), "bit_mode 7", desc)
    mode = 2 * nf + fuzz_crafted.SCALAR["DS_I_MODE"]
    assert struct.unpack_from("<d", out, 72 + 8 * nv + 8 + 8 * mode)[0] == 7.0
    assert struct.unpack_from("<d", fuzz_crafted.craft(bytes(blob), "pipe_elements 5", desc), 72 + 8)[0] == 5.0
    with pytest.raises(ValueError):
        fuzz_crafted.craft(bytes(blob[:-1]) + b"x", "t0 1e300", desc)   # a checksum this module does not know


def test_crafted_pythonfmu_states_are_in_the_fmus_format():
    """A state serialized by plumbing_state (the format the pythonfmu FMUs write) is crafted into one that
    plumbing_state reads back (a valid CRC-32) with exactly the edit; the control case gives the same bytes."""
    nf = 3
    core = np.arange(2 * nf + fuzz_crafted.N_SCALARS, dtype=float)
    state = {"model": "DrillString", "p": {"h": 5e-4}, "u": {"wob": 1.0}, "phase": plumbing_state.STEP, "t0": 0.0,
             "t_stop": None, "host_next": 0.01, "constants": {"pipe_elements": 64}, "core": core}
    blob = plumbing_state.to_bytes(state)
    desc = {"variables": [{"name": "pipe_elements", "vr": 1}]}
    assert fuzz_crafted.craft(blob, "control (valid contents, checksum recomputed)", desc) == blob
    edited = {"bit_mode 7": lambda s: s["core"].__setitem__(2 * nf + fuzz_crafted.SCALAR["DS_I_MODE"], 7.0),
              "bit angle -1.7e308": lambda s: s["core"].__setitem__(nf - 1, -fuzz_crafted.HUGE),
              "t0 1e300": lambda s: s.update(t0=1e300),
              "pipe_elements 5": lambda s: s["constants"].update(pipe_elements=5)}
    for case, edit in edited.items():
        got = plumbing_state.from_bytes(fuzz_crafted.craft(blob, case, desc))
        want = {**state, "constants": dict(state["constants"]), "core": core.copy()}
        edit(want)
        assert "error" not in got, (case, got)
        assert got["core"].tolist() == want.pop("core").tolist() and {k: got[k] for k in want} == want, case


def test_host_clocks_are_the_hosts_of_the_issue():
    dts = {label: dt for label, _, dt in fuzz_rules.CLOCKS}
    assert dts["float64 t += float32(1 ms)"] == 0.0010000000474974513
    assert dts["float64 t += 0.9999999863 ms"] == 0.0009999999863197218
    assert {bits for _, bits, _ in fuzz_rules.CLOCKS} == {32, 64}
    assert fuzz_rules.POINT_TOLERANCE == 0.5


def test_wine_doubles_travel_exactly():
    for x in (0.1, -0.0, 5e-324, 1.7e308, math.inf):
        assert fuzz_wine.unhexd(fuzz_wine.hexd(x)) == x
    assert math.isnan(fuzz_wine.unhexd(fuzz_wine.hexd(math.nan)))


def test_a_foreign_state_case_that_kills_its_process_is_counted_and_the_next_runs(build_dir):
    """Each of the 4 cases with a source that cannot be loaded ends its process: 4 violations of 4 checks."""
    res, _ = fuzz.foreign_process(str(build_dir / "TopDrive.fmu"), json.dumps([str(build_dir / "missing.fmu")]),
                                  0, 120)
    assert res["checks"]["foreign_states"] == 4 and res["viol"]["foreign_states"] == 4
    assert res["crashes"] == 4


# the rule cases that apply to every FMU (int_ranges: FMUs with integer outputs; unfreed_states: not under wine)
ALWAYS = set(fuzz_rules.RULES) - {"int_ranges", "unfreed_states"}


def test_default_campaign_finds_nothing(every_fmu):
    """>= 1,000 random runs and every rule case over every FMU the build makes, pythonfmu and native, FMI 2.0 and
    3.0, and the win64 DLLs under wine (printed as the tables the benchmark writes)."""
    fmus = fuzz.discover(every_fmu)
    assert len(fmus) == 11, fmus   # 3 pythonfmu, 4 native (DrillingSystem native only) x FMI 2.0 and 3.0
    results = fuzz.campaign(fmus, runs=1080, seed=7, jobs=2, batch_size=60, memory_cycles=0, clock_steps=2000,
                            wine=fuzz_wine.available())
    print("\n" + fuzz.table(results) + "\n\n" + fuzz.rules_table(results))
    if not fuzz_wine.available():
        print(f"SKIPPED: {fuzz_wine.MINGW} or wine missing: the win64 DLLs are not fuzzed (CI installs both)")
    assert len(results) == (19 if fuzz_wine.available() else 11)   # + the 8 win64 DLLs under wine
    assert sum(r["runs"] for r in results.values()) >= 1000
    for name, r in results.items():
        missing = [k for k in ALWAYS if not r["checks"].get(k)]
        assert not missing, (name, "rule cases that checked nothing", missing)
        assert bool(r["checks"].get("int_ranges")) == ("TopDrive" not in name), name
        assert bool(r["checks"].get("unfreed_states")) == (not name.startswith("win64/")), name
    assert_no_findings(results)


def assert_no_findings(results):
    """Every count 0 (the message lists every FMU with findings, and their first examples)."""
    findings = {name: fuzz.violations(r) for name, r in results.items() if fuzz.violations(r)}
    assert not findings, (findings, {name: results[name]["examples"][:3] for name in findings})


@pytest.mark.slow
def test_full_campaign_finds_nothing(every_fmu):
    results = fuzz.campaign(fuzz.discover(every_fmu), runs=10800, seed=11, jobs=2, batch_size=60,
                            memory_cycles=100, clock_steps=100_000, wine=fuzz_wine.available())
    print("\n" + fuzz.table(results) + "\n\n" + fuzz.rules_table(results))
    assert_no_findings(results)

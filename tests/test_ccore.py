"""The C core (fmu_src/drillstring/core/): stored references of the former numba stepper,
state and serialisation, refusals, FE assembly against an independent dense assembly."""

import ctypes as C
import importlib.util
import math
import struct
import tomllib
from pathlib import Path

import numpy as np
import pytest

from drillstring import core as K
from drillstring.model.chain import ChainSystem
from drillstring.model.damping import Rayleigh
from drillstring.errors import ParameterError
from drillstring.model.fe import fe_system
from drillstring.model.friction import BitRockFriction
from drillstring.model.geometry import Section, StringGeometry, paper_string
from drillstring.model.lumped import LumpedParameters
from drillstring.integrate.stepper import Stepper
from drillstring.model.topdrive import TopDriveParams

REF = Path(__file__).resolve().parent / "data" / "reference_trajectories"
_spec = importlib.util.spec_from_file_location("make_references", REF / "make_references.py")
MR = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(MR)
CASES = MR.cases()
OMEGA, W = 7.33, 40e3


@pytest.fixture(scope="module", params=sorted(CASES))
def case(request):
    name = request.param
    factory, om, wb, ld = CASES[name]
    return name, MR.run_case(factory, om, wb, ld), np.load(REF / f"{name}.npz")


def test_core_reproduces_the_numba_references(case):
    """Every recorded channel to 1e-9 of its peak (the trajectories are in fact bit for bit equal:
    only the energy sums differ, by the summation order, ~1e-15)."""
    name, out, ref = case
    assert np.array_equal(out["step_modes"], ref["step_modes"]), name
    for k in ref.files:
        if k in ("versions", "nodes", "balance_residual"):
            continue
        a, b = np.asarray(out[k], float), np.asarray(ref[k], float)
        if k == "final_state":  # the core appended one scalar (numerical dissipation, 0 here) to the state
            assert a[b.size:].tolist() == [0.0]
            a = a[:b.size]
        scale = max(np.max(np.abs(b)), 1e-300)
        assert np.max(np.abs(a - b)) <= 1e-9 * scale, (name, k)
    # the balance residual is a rounding-level quantity: compare it on the scale of the input work
    assert np.max(np.abs(out["balance_residual"] - ref["balance_residual"])) <= 1e-12 * ref["input_work"][-1]


def test_energy_balance_of_the_references(case):
    name, out, _ = case
    assert out["input_work"][-1] > 1e5
    assert np.max(np.abs(out["balance_residual"])) <= 1e-9 * out["input_work"][-1], name


# ------------------------------------------------------------------------------------------ state

def fe_stepper(**kw):
    return Stepper(fe_system(paper_string(), Rayleigh.from_ratio(0.03)), BitRockFriction(), **kw)


def test_state_round_trip_bit_for_bit():
    st = fe_stepper()
    st.advance(4000, OMEGA, W)
    saved, blob = st.get_state(), st.serialize()
    traj = []
    for _ in range(50):
        st.advance(40, OMEGA, W)
        traj.append(st.get_state())
    for restore in (lambda s: s.set_state(saved), lambda s: s.deserialize(blob)):
        other = fe_stepper()
        restore(other)
        assert np.array_equal(other.get_state(), saved)
        for k in range(50):
            other.advance(40, OMEGA, W)
            assert np.array_equal(other.get_state(), traj[k])
    # serialise -> deserialise -> serialise gives the same bytes
    other = fe_stepper()
    other.deserialize(blob)
    assert other.serialize() == blob


def fnv1a(data: bytes) -> int:
    h = 14695981039346656037
    for b in data:
        h = ((h ^ b) * 1099511628211) & 0xFFFFFFFFFFFFFFFF
    return h


def reseal(body: bytearray) -> bytes:
    """Recompute the checksum of a modified blob (to reach the checks behind it)."""
    return bytes(body[:-8]) + struct.pack("<Q", fnv1a(bytes(body[:-8])))


HDR = 6 * 4 + 8 + 8


def refused(st, blob, variable=None):
    before = st.get_state()
    with pytest.raises(ParameterError) as e:
        st.deserialize(blob)
    assert np.array_equal(st.get_state(), before)
    if variable is not None:
        assert e.value.field == variable, (e.value.field, e.value.reason)
    return e.value


def test_serialisation_refuses_corruption_and_leaves_the_state():
    st = Stepper(fe_system(paper_string(8, 4), Rayleigh.from_ratio(0.03)), BitRockFriction())
    st.advance(3000, OMEGA, W)
    blob = st.serialize()
    target = Stepper(fe_system(paper_string(8, 4), Rayleigh.from_ratio(0.03)), BitRockFriction())
    target.advance(17, 2.0, W)
    # every single-bit flip anywhere in the blob
    for i in range(len(blob)):
        for bit in (0, 3, 7):
            bad = bytearray(blob)
            bad[i] ^= 1 << bit
            refused(target, bytes(bad))
    # truncated / padded
    for n in (0, 3, HDR - 1, HDR, len(blob) - 8, len(blob) - 1):
        refused(target, blob[:n])
    refused(target, blob + b"\0", "size")
    # a valid checksum over wrong content
    hdr = bytearray(blob)
    struct.pack_into("<I", hdr, 4, 2)
    refused(target, reseal(hdr), "version")
    hdr = bytearray(blob)
    struct.pack_into("<I", hdr, 0, 0x12345678)
    refused(target, reseal(hdr), "magic")
    nf = target.n_free
    sc0 = HDR + 8 * 2 * nf
    for offset, value, variable in ((HDR + 8 * 3, math.nan, "state[3]"), (HDR + 8 * nf, math.inf, f"state[{nf}]"),
                                    (sc0 + 8 * K.I_MODE, 2.0, "state.bit_mode"),
                                    (sc0 + 8 * K.I_MODE, 0.5, "state.bit_mode"),
                                    (sc0 + 8 * K.I_N, -1.0, "state.step_count"),
                                    (sc0 + 8 * K.I_N, 10.5, "state.step_count"),
                                    (sc0 + 8 * K.I_SAT, 0.5, "state.saturated")):
        body = bytearray(blob)
        struct.pack_into("<d", body, offset, value)
        e = refused(target, reseal(body), variable)
        assert e.value == value or (math.isnan(value) and math.isnan(e.value))
    # a blob of another model: other damping (fingerprint), other h, other size
    other = Stepper(fe_system(paper_string(8, 4), Rayleigh.from_ratio(0.05)), BitRockFriction())
    refused(other, blob, "fingerprint")
    other = Stepper(fe_system(paper_string(8, 4), Rayleigh.from_ratio(0.03)), BitRockFriction(), h=2.5e-4)
    refused(other, blob, "h")
    other = Stepper(fe_system(paper_string(8, 5), Rayleigh.from_ratio(0.03)), BitRockFriction())
    refused(other, blob, "n_nodes")
    target.deserialize(blob)
    assert np.array_equal(target.get_state(), st.get_state())


def test_state_set_refuses_bad_states_unchanged():
    st = fe_stepper()
    st.advance(500, OMEGA, W)
    good = st.get_state()
    nf = st.n_free
    for idx, value, field in ((0, math.nan, "state[0]"), (2 * nf + K.I_MODE, 3.0, "state.bit_mode"),
                              (2 * nf + K.I_N, -2.0, "state.step_count"), (2 * nf + K.I_N, 0.25, "state.step_count")):
        bad = good.copy()
        bad[idx] = value
        with pytest.raises(ParameterError) as e:
            st.set_state(bad)
        assert e.value.field == field
        assert np.array_equal(st.get_state(), good)


# ------------------------------------------------------------------------------------------ refusals

def test_factorisation_refuses_nan_inf_and_nonpositive_pivots():
    e = K.ds_error()
    for diag, off, bad in (([1.0, math.nan, 2.0], [0.1, 0.1], math.nan), ([1.0, math.inf, 2.0], [0.1, 0.1], None),
                           ([1.0, 2.0, -1.0], [0.1, 0.1], None), ([0.0, 2.0], [0.0], 0.0),
                           ([1.0, 1.0], [1.0], 0.0)):
        d, o = np.array(diag), np.array(off)
        l, dd = np.zeros(d.size), np.zeros(d.size)
        assert K.lib.ds_ldl_tridiagonal(d.size, K.ptr(d), K.ptr(o), K.ptr(l), K.ptr(dd), b"S", C.byref(e)) != 0
        assert e.variable == b"S" and b"not positive definite" in e.message
        if bad is not None:
            assert e.value == bad or (math.isnan(bad) and math.isnan(e.value))
    # through the Python stepper: a free node without inertia and stiffness
    sys = ChainSystem(np.array([1.0, 0.0]), np.zeros(1), np.zeros(2), np.zeros(1), np.zeros(1), np.array([1.0, 0.0]))
    with pytest.raises(ParameterError) as pe:
        Stepper(sys, BitRockFriction())
    assert pe.value.field == "system"


def test_stepper_new_refuses_non_finite_chain():
    ch, arrs = K.chain_struct(4)
    arrs["m_diag"][:] = 1.0
    arrs["k_el"][:] = 1.0
    arrs["c_off"][2] = math.nan
    e = K.ds_error()
    assert not K.lib.ds_stepper_new(C.byref(ch), None, None, 1e-3, 0.0, C.byref(e))
    assert e.variable == b"c_off[2]" and math.isnan(e.value)
    arrs["c_off"][2] = 0.0
    assert not K.lib.ds_stepper_new(C.byref(ch), None, None, -1e-3, 0.0, C.byref(e))
    assert e.variable == b"h" and e.value == -1e-3


def test_advance_with_a_bad_value_inside_a_sequence_is_atomic():
    st = fe_stepper()
    st.advance(100, OMEGA, W)
    before = st.get_state()
    om = np.full(50, OMEGA)
    om[37] = math.nan
    wb = np.full(50, W)
    with pytest.raises(ParameterError) as e:
        st._run(50, om, wb, np.zeros(1))   # the core checks every element it will use
    assert e.value.field == "rotary_speed" and math.isnan(e.value.value)
    wb[12] = -3.0
    with pytest.raises(ParameterError) as e:
        st._run(50, np.full(1, OMEGA), wb, np.zeros(1))
    assert e.value.field == "wob" and e.value.value == -3.0
    assert np.array_equal(st.get_state(), before)


def _sampled_cases():
    from drillstring.model.well import Hole, Profile, Well

    well = Well(Profile(kickoff_depth=500.0, hold_inclination=math.radians(60.0)), Hole(shoe_depth=800.0))
    g = paper_string()
    return {"tridiagonal": lambda: fe_stepper(), "modal": lambda: fe_stepper(modal=True),
            "top drive": lambda: fe_stepper(topdrive=TopDriveParams.for_string(g, controller="z_torque")),
            "deviated well": lambda: fe_stepper(contact=well.contact(g))}


@pytest.mark.parametrize("case", sorted(_sampled_cases()))
def test_advance_sampled_equals_one_advance_call_per_sample(case):
    """ds_stepper_advance_sampled (the recording loop of run_sampled in C) against the loop it replaces: one
    ds_stepper_advance call of k steps per sample and a copy of the live state after it, bit for bit."""
    make = _sampled_cases()[case]
    n_samples, k = 81, 200   # 8 s: the bit sticks and slips
    m = (n_samples - 1) * k
    t = (np.arange(m) + 1) * 5e-4
    om, wb, ld = 7.33 * np.minimum(1.0, t / 0.2), 40e3 * (1.0 + 0.3 * np.sin(7.0 * t)), np.zeros(m)
    ref, fast = make(), make()
    width = ref._state.size - ref.n_free
    expect = np.empty((n_samples, width))
    expect[0] = ref._state[ref.n_free:]
    for i in range(1, n_samples):
        a = (i - 1) * k
        ref._run(k, om[a:a + k], wb[a:a + k], ld[a:a + k])
        expect[i] = ref._state[ref.n_free:]
    block = np.full((n_samples, width), np.nan)
    assert K.lib.ds_stepper_advance_sampled(fast._p, n_samples, k, K.ptr(om), K.ptr(wb), K.ptr(ld), K.ptr(block),
                                            fast._perr) == 0
    assert np.array_equal(block, expect) and np.array_equal(fast.get_state(), ref.get_state())
    assert case == "top drive" or len(set(expect[:, ref.n_free + K.I_MODE])) > 1   # the bit sticks and slips
    assert np.all(np.any(np.diff(expect, axis=0) != 0.0, axis=1))   # the state moves in every sample


def test_advance_sampled_refuses_bad_arguments_and_names_them():
    st = fe_stepper()
    before = st.get_state()
    om, wb, ld, block = np.full(10, OMEGA), np.full(10, W), np.zeros(10), np.zeros((3, st._state.size))
    for n_samples, k, name in ((0, 5, b"n_samples"), (3, 0, b"steps_per_sample")):
        assert K.lib.ds_stepper_advance_sampled(st._p, n_samples, k, K.ptr(om), K.ptr(wb), K.ptr(ld), K.ptr(block),
                                                st._perr) != 0
        assert st._err.variable == name
        assert np.array_equal(st.get_state(), before)
    om[7] = math.inf   # in the second call: the first sample is taken, then the call names the value
    assert K.lib.ds_stepper_advance_sampled(st._p, 3, 5, K.ptr(om), K.ptr(wb), K.ptr(ld), K.ptr(block), st._perr) != 0
    assert st._err.variable == b"rotary_speed" and st._err.value == math.inf
    assert st.step_count == 5


# ------------------------------------------------------------------------------------------ equations

def dense_fe(geometry, mass, alpha, beta):
    """Independent assembly: element matrices in a loop, added into dense M, K."""
    n = geometry.n_elements + 1
    M, Kd = np.zeros((n, n)), np.zeros((n, n))
    e = 0
    for s in geometry.sections:
        I = math.pi * (s.outer_diameter ** 4 - s.inner_diameter ** 4) / 32.0
        L = s.length / s.elements
        for _ in range(s.elements):
            me = s.density * I * L
            ke = s.shear_modulus * I / L
            Me = {"consistent": me / 6.0 * np.array([[2.0, 1.0], [1.0, 2.0]]),
                  "lumped": me / 2.0 * np.eye(2),
                  "mixed": me / 12.0 * np.array([[5.0, 1.0], [1.0, 5.0]])}[mass]
            M[e:e + 2, e:e + 2] += Me
            Kd[e:e + 2, e:e + 2] += ke * np.array([[1.0, -1.0], [-1.0, 1.0]])
            e += 1
    return M, alpha * M + beta * Kd, Kd


@pytest.mark.parametrize("mass", ["consistent", "lumped", "mixed"])
def test_fe_assembly_matches_a_dense_assembly(mass):
    g = StringGeometry((Section("pipe", 1200.0, 0.127, 0.1086, 7850.0, 7.96e10, 7),
                        Section("hwdp", 300.0, 0.127, 0.0762, 7800.0, 8.0e10, 3),
                        Section("collars", 150.0, 0.2286, 0.0762, 7850.0, 7.96e10, 5)))
    r = Rayleigh.from_ratio(0.05, 1.3, 40.0)
    sys = fe_system(g, r, mass=mass)
    M, Cm, Km = dense_fe(g, mass, r.alpha, r.beta)
    for got, want in zip(sys.matrices(), (M, Cm, Km)):
        assert np.allclose(got, want, rtol=1e-14, atol=1e-14 * np.abs(want).max())
    assert np.allclose(sys.positions, 1650.0 - np.concatenate(([0.0], np.cumsum(
        [1200 / 7] * 7 + [100.0] * 3 + [30.0] * 5))), rtol=0, atol=1e-9)
    assert sys.positions[-1] == 0.0
    # rigid rotation: K annihilates it, M carries the whole inertia
    one = np.ones(sys.n_nodes)
    assert np.max(np.abs(Km @ one)) <= 1e-6 * np.abs(Km).max()
    J = sum(s.density * s.polar_moment * s.length for s in g.sections)
    assert one @ M @ one == pytest.approx(J, rel=1e-13)


def test_rayleigh_table3_and_topdrive_equations():
    r = Rayleigh.from_ratio(0.03, 1.205618, 44.2)
    assert r.modal_ratio(1.205618) == pytest.approx(0.03, rel=1e-12)
    assert r.modal_ratio(44.2) == pytest.approx(0.03, rel=1e-12)
    with pytest.raises(ParameterError) as e:
        Rayleigh.from_ratio(0.03, 2.0, 2.0)
    assert e.value.field == "omega_j"
    g = paper_string()
    p = LumpedParameters.from_geometry(g)
    pipe, col = g.sections
    assert p.k_p == pytest.approx(pipe.shear_modulus * pipe.polar_moment * 4.0 / pipe.length, rel=1e-15)
    assert p.J_b == pytest.approx(col.density * col.polar_moment * col.length
                                  + pipe.density * pipe.polar_moment * pipe.length / 8.0, rel=1e-15)
    td = TopDriveParams(inertia=2000.0, motor_inertia=3.0, gear_ratio=10.0, stiff_bandwidth=15.0)
    assert td.total_inertia == 2300.0
    assert td.gains()["kp"] == pytest.approx(2300.0 * 15.0) and td.gains()["ki"] == pytest.approx(2300.0 * 45.0)
    soft = TopDriveParams(mode="soft", stick_slip_frequency=0.2, ki=7.0)
    assert soft.gains()["kp"] == soft.pipe_impedance and soft.gains()["ki"] == 7.0
    assert soft.soft_gains()[1] == pytest.approx((2 * math.pi * 0.2) ** 2 * 2900.0, rel=1e-15)


def test_single_step_alternation_counter():
    assert K.count_single_step_alternations([1, 1, 0, 1, 1, 0, 0, 1, 0, 1]) == 3
    assert K.count_single_step_alternations([0, 0, 0]) == 0
    assert K.count_single_step_alternations([1]) == 0


def test_every_build_compiles_every_core_file():
    """The extension build (pyproject) and the other builds (drillstring.core.C_SOURCES) list the same C files,
    and these are all the core's C files: a file added to the core and left out of a build fails here."""
    core = Path(K.__file__).parent
    ext = tomllib.loads((core.parents[2] / "pyproject.toml").read_text())["tool"]["setuptools"]["ext-modules"][0]
    assert [Path(s).name for s in ext["sources"]] == [*K.C_SOURCES, "_dscore_pyinit.c"]
    assert sorted(p.name for p in core.glob("*.c") if p.name != "_dscore_pyinit.c") == sorted(K.C_SOURCES)
    assert all((core / h).is_file() for h in K.SOURCES)

"""The modal form of the C core (ds_options.modal) against the tridiagonal form it must equal.

Same scheme, same exact friction: only rounding and the accuracy of the basis (Sturm bisection + inverse
iteration, eigenvalues from element-wise Rayleigh quotients) separate them.  Stated accuracy (docs/native_fmus.md,
the DrillString FMU's form): 1e-9 of the peak on bit speed, surface torque, twist and bit torque over the 20 s Fig. 6
start (also mixed/lumped mass, slip-rate friction, a WOB step, theta 0.51); 1e-10 over the full 110 s paper case (96
elements); 1e-9 with the string driven by the stiff top drive; 1e-6 at 2000 elements over 20 s.  The modal form's
damping work (from the per-mode energy identity) equals the tridiagonal form's element-wise booking to 1e-11 of the
input work at 96 elements."""

import math

import numpy as np
import pytest

from drillstring.model.damping import Rayleigh
from drillstring.errors import ParameterError
from drillstring.model.fe import fe_system
from drillstring.model.friction import BitRockFriction
from drillstring.model.geometry import paper_string
from drillstring.model.lumped import LumpedParameters
from drillstring.model.modal import fe_frequencies
from drillstring.integrate.stepper import HF_THETA, Stepper
from drillstring.model.topdrive import TopDriveParams

OMEGA, W = 7.33, 40e3


def paired(theta=0.5, friction=None, mass="consistent", t_end=20.0, every=20, wob=None):
    sys = fe_system(paper_string(), Rayleigh.from_ratio(0.03), mass=mass)
    fr = friction or BitRockFriction()
    a, b = Stepper(sys, fr, theta=theta, modal=True), Stepper(sys, fr, theta=theta)
    for st in (a, b):
        st.reset(OMEGA)
    n = int(round(t_end / a.h)) // every
    rows = np.zeros((n, 2, 5))
    for k in range(n):
        w = W if wob is None else wob(k * every * a.h)
        for j, st in enumerate((a, b)):
            st.advance(every, OMEGA, w)
            rows[k, j] = (st.bit_speed, st.surface_torque, st.twist, st.bit_torque, st.bit_mode)
    return a, b, rows


@pytest.mark.parametrize("theta, mass, fs", [(0.5, "consistent", "angular"), (0.5, "mixed", "slip_rate"),
                                             (HF_THETA, "lumped", "angular")])
def test_modal_equals_tridiagonal_at_96_elements(theta, mass, fs):
    a, b, rows = paired(theta, BitRockFriction(friction_speed=fs), mass,
                        wob=lambda t: W if t < 8.0 else 50e3)
    for c in range(4):
        peak = np.max(np.abs(rows[:, 1, c]))
        assert np.max(np.abs(rows[:, 0, c] - rows[:, 1, c])) <= 1e-9 * peak, c
    assert np.array_equal(rows[:, 0, 4], rows[:, 1, 4])            # same stick/slip sequence
    assert np.all(rows[rows[:, 0, 4] == 0, 0, 0] == 0.0)            # stuck -> bit speed exactly 0
    ea, eb = a.energy, b.energy
    for k in ("input_work", "damping_dissipated", "friction_dissipated", "kinetic", "strain",
              "numerical_dissipated"):
        assert ea[k] == pytest.approx(eb[k], rel=1e-9, abs=1e-9 * eb["input_work"]), k
    assert abs(ea["balance_residual"]) <= 1e-9 * ea["input_work"]
    assert np.allclose(a.node_speeds, b.node_speeds, rtol=0, atol=1e-9 * np.max(np.abs(rows[:, 1, 0])))
    assert np.allclose(a.node_angles, b.node_angles, rtol=1e-12, atol=1e-9)


def test_modal_frequencies_and_state():
    sys = fe_system(paper_string(16, 8), Rayleigh.from_ratio(0.03))
    st = Stepper(sys, BitRockFriction(), modal=True)
    from drillstring import core as K

    w = np.array([K.lib.ds_modal_frequency(st._p, k) for k in range(st.n_free)])
    assert np.allclose(w, fe_frequencies(sys, st.n_free), rtol=1e-12)
    st.reset(OMEGA)
    st.advance(3000, OMEGA, W)
    saved, blob = st.get_state(), st.serialize()
    st.advance(500, OMEGA, W)
    after = st.get_state()
    st.set_state(saved)
    st.advance(500, OMEGA, W)
    assert np.array_equal(st.get_state(), after)
    st.deserialize(blob)
    assert np.array_equal(st.get_state(), saved)
    tri = Stepper(sys, BitRockFriction())
    with pytest.raises(ParameterError) as e:   # a blob of the other form is refused (fingerprint)
        tri.deserialize(blob)
    assert e.value.field == "fingerprint"


def test_modal_refusals():
    g = paper_string()
    with pytest.raises(ParameterError) as e:   # Table 3 damping is not Rayleigh
        Stepper(LumpedParameters.from_geometry(g).system(), BitRockFriction(), modal=True)
    assert e.value.field == "c_diag"
    with pytest.raises(ParameterError) as e:
        Stepper(fe_system(g, Rayleigh.from_ratio(0.03)), BitRockFriction(), topdrive=TopDriveParams(), modal=True)
    assert e.value.field == "modal"
    with pytest.raises(ParameterError) as e:
        Stepper(fe_system(g, Rayleigh.from_ratio(0.03)), None, modal=True)
    assert e.value.field == "modal"
    # an undamped string is fine (alpha = beta = 0)
    st = Stepper(fe_system(paper_string(8, 4)), BitRockFriction(), modal=True)
    st.advance(100, OMEGA, W)
    assert math.isfinite(st.bit_speed)


def outputs(st):
    return [st.bit_speed, st.surface_torque, st.twist, st.bit_torque, st.bit_mode]


def assert_forms_agree(rows, tol):
    rows = np.array(rows)   # (samples, form, output): form 0 modal, 1 tridiagonal
    for c in range(4):
        peak = np.max(np.abs(rows[:, 1, c]))
        assert np.max(np.abs(rows[:, 0, c] - rows[:, 1, c])) <= tol * peak, c
    assert np.array_equal(rows[:, 0, 4], rows[:, 1, 4])   # the same stick/slip sequence
    assert (rows[:, 1, 4] == 0).any() and (rows[:, 1, 4] == 1).any()


def ramp_pair(system, t_end, every=20):
    """The paper case: ramp 0 -> 7.33 rad/s over 10 s, 40 kN, both forms, sampled every ``every`` steps."""
    pair = Stepper(system, BitRockFriction(), modal=True), Stepper(system, BitRockFriction())
    rows = []
    for k in range(int(round(t_end / pair[0].h)) // every):
        om = OMEGA * min(1.0, (k + 1) * every * pair[0].h / 10.0)
        for st in pair:
            st.advance(every, om, W)
        rows.append([outputs(st) for st in pair])
    return pair, rows


@pytest.mark.parametrize("elements, t_end, tol", [((64, 32), 110.0, 1e-10), ((1334, 666), 20.0, 1e-6)])
def test_modal_form_accuracy_on_the_paper_case(elements, t_end, tol):
    (a, b), rows = ramp_pair(fe_system(paper_string(*elements), Rayleigh.from_ratio(0.03)), t_end)
    assert_forms_agree(rows, tol)
    ea, eb = a.energy, b.energy
    assert abs(ea["balance_residual"]) <= 1e-12 * ea["input_work"]
    assert ea["damping_dissipated"] == pytest.approx(eb["damping_dissipated"], rel=10 * tol)
    if elements == (64, 32):   # the damping work of the energy identity against the element-wise booking
        assert abs(ea["damping_dissipated"] - eb["damping_dissipated"]) <= 1e-11 * eb["input_work"]


def test_modal_form_accuracy_with_the_top_drive():
    """The DrillString FMU's case in the drilling system: the stiff top drive drives the string's top (1 ms
    Jacobi-style exchange as a co-simulation master does), 40 s through the first stick-slip cycles."""
    from drillstring.model.topdrive import topdrive_system

    g = paper_string()
    p = TopDriveParams.for_string(g, mode="stiff")
    system = fe_system(g, Rayleigh.from_ratio(0.03))
    pairs = [(Stepper(topdrive_system(p), None, topdrive=p), Stepper(system, BitRockFriction(), modal=modal))
             for modal in (True, False)]
    rows = []
    for _ in range(40000):
        for td, ds in pairs:
            td.advance(2, speed_setpoint=OMEGA, load_torque=ds.surface_torque)
            ds.advance(2, td.rotary_speed, W)
        if _ % 10 == 9:
            rows.append([outputs(ds) for _, ds in pairs])
    assert_forms_agree(rows, 1e-9)

"""Tests that fail on wrong code the suite let pass before issue 12 (each names the wrong change it
catches): the set-valued stick test, the top-drive state round trip, interpolation between nodes,
the FMU following a WOB that changes while the bit slips, the consistent mass matrix in a dynamic
run, and the lumped model against the RK45 reference at the README's figures."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from drillstring.analysis.protocol import bit_metrics
from drillstring.model.damping import Rayleigh
from drillstring.model.fe import fe_system
from drillstring.model.friction import BitRockFriction
from drillstring.model.geometry import paper_string
from drillstring.model.lumped import LumpedParameters
from drillstring.model.profiles import Ramp, Table, constant
from drillstring.integrate.reference import simulate_lumped_reference
from drillstring.integrate.simulate import run_profile
from drillstring.integrate.stepper import Stepper
from drillstring.model.topdrive import TopDriveParams


# -------------------------------------------------------------------- stick is set-valued (|v| <= sigma T0)
@pytest.mark.parametrize("omega", [0.0, 1e-3])
def test_bit_at_rest_without_wob_stays_stuck(omega):
    """wob = 0: T0 = 0 and a bit at rest has v_pred = 0, on the boundary |v_pred| <= sigma T0 (a strict
    test reports a slip, backward with v_pred = 0)."""
    st = Stepper(fe_system(paper_string(8, 4), Rayleigh.from_ratio(0.03)), BitRockFriction())
    st.advance(1, 0.0, 0.0)
    assert st.bit_mode == 0 and st.bit_speed == 0.0 and st.bit_torque == 0.0
    st.advance(200, omega, 0.0)     # with a turning top and no WOB the bit is free: it follows forwards
    assert st.bit_mode in (0, 1) and st.bit_speed >= 0.0


# -------------------------------------------------------------------- top-drive state round trip (core)
def test_topdrive_state_round_trip_restores_the_pi_integrator():
    g = paper_string(8, 4)
    td = TopDriveParams.for_string(g, mode="soft")
    make = lambda: Stepper(fe_system(g, Rayleigh.from_ratio(0.03)), BitRockFriction(), topdrive=td)  # noqa: E731
    a = make()
    run_profile(a, Ramp(7.33, 2.0), constant(40e3), 6.0)
    state = a.get_state()
    assert abs(a.setpoint_error) > 1e-3           # the integrator holds a non-trivial value
    ref = run_profile(a, constant(7.33), constant(40e3), 9.0)
    b = make()
    b.set_state(state)
    assert np.array_equal(b.get_state(), state)
    got = run_profile(b, constant(7.33), constant(40e3), 9.0)
    for k in ("rotary_speed", "bit_speed", "motor_torque", "surface_torque", "setpoint_error"):
        assert np.array_equal(got.data[k], ref.data[k]), k


# -------------------------------------------------------------------- interpolation between nodes
def test_speed_between_nodes_is_the_linear_interpolation():
    g = paper_string(8, 4)                        # nodes every 250 m in the pipe, 37.5 m in the collars
    system = fe_system(g, Rayleigh.from_ratio(0.03))
    pos = system.positions
    d = [pos[2] + 0.25 * (pos[1] - pos[2]), 10.0, pos[5]]    # a quarter below node 1, near the bit, a node
    W = system.observation_weights(d)
    v = np.arange(system.n_nodes, dtype=float) ** 2          # distinct speeds at every node
    want0 = 0.25 * v[1] + 0.75 * v[2]
    i = int(np.searchsorted(-pos, -10.0))
    want1 = v[i - 1] + (v[i] - v[i - 1]) * (pos[i - 1] - 10.0) / (pos[i - 1] - pos[i])
    assert W @ v == pytest.approx([want0, want1, v[5]], rel=1e-14)
    st = Stepper(system, BitRockFriction())
    run = run_profile(st, Ramp(5.0, 1.0), constant(2e4), 3.0, distances=d)
    full = run_profile(Stepper(system, BitRockFriction()), Ramp(5.0, 1.0), constant(2e4), 3.0)
    assert np.allclose(run.speeds[:, 0], 0.25 * full.speeds[:, 1] + 0.75 * full.speeds[:, 2], rtol=0, atol=1e-12)


# -------------------------------------------------------------------- FMU follows a WOB that changes while it slips
def test_drillstring_fmu_follows_wob_while_slipping(built_fmus):
    from drillstring.cosim.master import run_direct

    H, h = 0.01, 5e-4
    speed = Ramp(7.33, 2.0)
    wob = Table([0.0, 1.0, 5.0, 6.0, 7.0], [0.0, 40e3, 40e3, 15e3, 50e3])   # changes from 5 s on
    run = run_direct(built_fmus["DrillString"], {"friction_speed": 1}, speed, wob, t_end=9.0, step=H,
                     sample_rate=100.0)
    st = Stepper(fe_system(paper_string(), Rayleigh.from_ratio(0.03)), BitRockFriction(friction_speed="slip_rate"),
                 modal=True)   # the FMU's form (solver_form auto at 96 elements)
    n = int(round(9.0 / H))
    bit, torque = [st.bit_speed], [st.bit_torque]
    for k in range(n):                             # the master gives u(t_{k+1}) at each step
        t1 = (k + 1) * H
        st.advance(int(round(H / h)), speed(t1), wob(t1))
        bit.append(st.bit_speed)
        torque.append(st.bit_torque)
    bit, torque = np.array(bit), np.array(torque)
    slipping = (run.time > 5.0) & (run.time < 7.0) & (run.data["bit_mode"] == 1)
    assert slipping.sum() > 50                    # the WOB changes while the bit slips
    assert np.max(np.abs(run.data["bit_speed"] - bit)) <= 1e-12 * np.max(np.abs(bit))
    assert np.max(np.abs(run.data["bit_torque"] - torque)) <= 1e-12 * np.max(np.abs(torque))
    assert np.ptp(torque[(run.time > 5.0) & slipping]) > 1e3   # the torque on bit does follow the WOB


# -------------------------------------------------------------------- the consistent mass matrix, dynamically
def _textbook_system(g, alpha, beta):
    """M, C, K of the FE string assembled here from the element matrices (rho I L/6 [[2,1],[1,2]],
    G I / L [[1,-1],[-1,1]]), independently of drillstring.model.fe."""
    els = [(s.density * s.polar_moment * s.length / s.elements, s.shear_modulus * s.polar_moment * s.elements / s.length)
           for s in g.sections for _ in range(int(s.elements))]
    n = len(els) + 1
    M, K = np.zeros((n, n)), np.zeros((n, n))
    for e, (m, k) in enumerate(els):
        M[e:e + 2, e:e + 2] += m / 6.0 * np.array([[2.0, 1.0], [1.0, 2.0]])
        K[e:e + 2, e:e + 2] += k * np.array([[1.0, -1.0], [-1.0, 1.0]])
    return M, alpha * M + beta * K, K


def test_consistent_mass_dynamic_response_matches_an_independent_integration():
    """Top driven by a speed ramp, bit free (wob = 0), 8 s: the stepper against scipy's DOP853 on
    M a + C v + K u = 0 with the top motion prescribed.  Measured difference 8.6e-9 of the bit-speed
    range at h = 0.1 ms (tested at 1e-7); a wrong mass matrix (e.g. off-diagonal m/12) gives percent-level errors."""
    g = paper_string(8, 4)
    ray = Rayleigh.from_ratio(0.03)
    M, C, K = _textbook_system(g, ray.alpha, ray.beta)
    prof = Ramp(5.0, 2.0)
    acc = lambda t: 5.0 / 2.0 if t < 2.0 else 0.0   # noqa: E731
    f = slice(1, None)

    def rhs(t, y):
        nf = M.shape[0] - 1
        u, v = y[:nf], y[nf:]
        u0, v0 = prof.integral(t), prof(t)
        r = -(C[f, f] @ v + K[f, f] @ u + M[f, 0] * acc(t) + C[f, 0] * v0 + K[f, 0] * u0)
        return np.concatenate((v, np.linalg.solve(M[f, f], r)))

    T = 8.0
    t_eval = np.arange(0, 801) / 100.0
    ref = solve_ivp(rhs, (0, T), np.zeros(2 * (M.shape[0] - 1)), method="DOP853", rtol=1e-11, atol=1e-12,
                    t_eval=t_eval, max_step=0.01)
    bit_ref = ref.y[2 * (M.shape[0] - 1) - 1]
    st = Stepper(fe_system(g, ray), BitRockFriction(), h=1e-4)
    run = run_profile(st, prof, constant(0.0), T, sample_rate=100.0)
    err = np.max(np.abs(run.data["bit_speed"] - bit_ref)) / np.ptp(bit_ref)
    assert err < 1e-7, err


# -------------------------------------------------------------------- lumped vs RK45 at the README's figures
def test_lumped_stepper_matches_rk45_at_the_readme_figures():
    """README: against the RK45 reference the lumped stepper's bit-speed peak differs by 0.007 %, the
    period by less than one sample (12.5 ms), the stuck fraction by 0.34 %.  Tested at 0.01 %, one
    sample and 0.5 %."""
    lp = LumpedParameters.from_geometry(paper_string())
    ref = simulate_lumped_reference(lp, BitRockFriction(), Ramp(7.33, 0.0), 40e3, 110.0)
    st = Stepper(lp.system(), BitRockFriction())
    st.reset(7.33)
    run = run_profile(st, constant(7.33), constant(40e3), 110.0)
    a = bit_metrics(run.time, run.data["bit_speed"], run.data["bit_mode"])
    b = bit_metrics(ref.time, ref.data["bit_speed"], ref.data["bit_mode"])
    assert a["stick_slip"] and b["stick_slip"]
    assert abs(a["bit_speed_peak"] / b["bit_speed_peak"] - 1) <= 1e-4
    assert abs(a["stick_slip_period"] - b["stick_slip_period"]) <= 1.0 / 80.0
    assert abs(a["stuck_fraction"] / b["stuck_fraction"] - 1) <= 5e-3

"""The fit: ``scipy.optimize.least_squares`` on the feature residuals (``features.residuals``), multi-start.

Why features, not samples: the model runs the whole fit window from the record's start, driven by the measured top
speed and WOB.  A stick-slip limit cycle drifts in phase between model and rig (a 1 % error in the period is a
half-cycle after 50 cycles), so sample-by-sample least squares has a minimum at the right parameters only for a
short time and a landscape of local minima beyond.  Short multiple-shooting windows would need the state of every
node at each window's start, which a record (top and bit only) does not give.  The features (quantiles of each
channel, the protocol's stuck fraction and period, the friction curve) do not depend on the phase and are smooth in
the parameters over many cycles.

Method: the box is ``model.FIT_RANGES`` in log coordinates (``model.Coordinates``).  Stage 1 evaluates the cost at
the scenario's own values, at the friction law read off the measured friction curve (``curve_values``) and at
``n_starts`` scrambled Sobol points spread over the box; stage 2 runs the trust-region reflective solver from the
``n_best`` best of them (forward differences of a 2 % change of each parameter, ``_Shifted``), restarted from its end
while that still lowers the cost (``_refine``); the lowest cost wins.  Starts run in parallel processes
(``workers``).

Uncertainty: from the Jacobian J at the solution, cov = s^2 (J^T J)^-1 with s^2 = |r|^2 / (m - n), mapped from the
log coordinates to the parameters; correlations from cov.  A parameter is flagged *unidentifiable* when its relative
standard deviation exceeds ``UNIDENTIFIABLE_REL_STD`` or the Jacobian is rank deficient in its direction, *at bound*
when it ends within 1 % (in log) of its range's edge, a pair *correlated* beyond ``CORRELATED``, and a parameter
*not unique* when another refined start ended more than 5 % away from it with a cost within 3 times the best's
(``_non_unique``).
"""

from __future__ import annotations

import os
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import least_squares
from scipy.stats import qmc

from ..errors import ParameterError
from ..model.parameters import FIT_RANGES
from .features import Features, features, residuals
from .model import Coordinates, apply, simulate
from .records import RESPONSES, Grid

MIN_CYCLES = 3                 # stick-slip cycles the fit window must hold to fit a friction law
UNIDENTIFIABLE_REL_STD = 0.5
CORRELATED = 0.95
NON_UNIQUE_COST, NON_UNIQUE_SPREAD = 3.0, 0.05
RESTARTS, RESTART_GAIN = 5, 0.01
DIFF_STEP = 2e-2               # finite-difference step (log coordinates): a 2 % change of each parameter
FAILED_RESIDUAL = 10.0         # the residual of a parameter set the core refuses (e.g. the step condition)


class CalibrationError(ParameterError):
    """A calibration that cannot be done or did not converge: names the file and the window or value."""

    def __init__(self, path, key, value, reason):
        self.path = str(path)
        super().__init__(key, value, reason)

    def __str__(self):
        return f"{self.path}: {self.field} = {self.value!r}: {self.reason}"


@dataclass
class Problem:
    """The residual function of one calibration: the case, the fitted parameters, the record on the model's grid,
    the fit window and the measured features there."""

    case: object
    coords: Coordinates
    grid: Grid
    window: tuple
    measured: Features | None
    evaluations: int = 0

    def simulated(self, values: dict, t_end: float | None = None) -> dict:
        """{channel: samples} of the model with ``values`` from 0 to ``t_end`` (default: the window's end)."""
        return simulate(apply(self.case, values), self.grid, self.window[1] if t_end is None else t_end)

    def features_of(self, sim: dict, window) -> Features:
        n = next(iter(sim.values())).size
        ch = {k: sim[k] for k in RESPONSES if k in self.grid.channels}   # what the record has
        ch["wob"] = self.grid.channels["wob"][:n]
        edges = None if self.measured is None or self.measured.curve is None else self.measured.curve[0]
        return features(self.grid.time[:n], ch, self.grid.valid[:n], window, edges)

    def __call__(self, x) -> np.ndarray:
        self.evaluations += 1
        try:
            sim = self.simulated(self.coords.values(x))
        except ParameterError:
            return np.full(self.size, FAILED_RESIDUAL)
        return residuals(self.features_of(sim, self.window), self.measured)

    @property
    def size(self) -> int:
        return residuals(self.measured, self.measured).size


@dataclass
class Fit:
    """The result: parameter values, their standard deviations and correlations, flags, convergence."""

    values: dict
    std: dict
    correlation: np.ndarray
    names: list
    cost: float
    rms: float
    converged: bool
    message: str
    evaluations: int
    wall: float
    starts: list = field(default_factory=list)     # per refined start: (start values, end values, cost, status)
    flags: dict = field(default_factory=dict)      # name -> list of 'unidentifiable', 'at bound', 'correlated with x'


def _starts(problem: Problem, n: int, seed: int) -> np.ndarray:
    """The scenario's own values (when inside the box), the friction law read off the measured friction curve
    (``curve_values``, when the record has one and friction is fitted) and ``n`` scrambled Sobol points over the
    box."""
    coords = problem.coords
    base = {p.name: p.base for p in coords.params}
    pts = qmc.Sobol(coords.lower.size, scramble=True, seed=seed).random(max(n, 1))
    xs = [coords.lower + pts * (coords.upper - coords.lower)]
    curve = curve_values(problem)
    for extra in ([dict(base, **curve)] if curve else []) + [base]:
        x = coords.coordinates(extra)
        if np.all((x > coords.lower) & (x < coords.upper)):
            xs.insert(0, x[None, :])
    return np.vstack(xs)


def curve_values(problem: Problem) -> dict:
    """The fitted friction coefficients of the law mu(v) = mu_k + (mu_s - mu_k) exp(-decay v) fitted directly to
    the measured friction curve (mean torque / (WOB R_b) against the mean speed per bin; linear least squares in
    mu_k and mu_s - mu_k on a grid of decays): a start near the valley's floor, where the kinetic coefficient and the
    decay trade off.  {} without a measured curve or fitted friction."""
    names = {p.name for p in problem.coords.params}
    m = problem.measured
    if m is None or m.curve is None or not names & {"friction.mu_static", "friction.mu_kinetic", "friction.decay"}:
        return {}
    fr = problem.case.friction
    mu = m.curve[1] / fr.bit_radius
    v = m.curve[2] * (fr.bit_radius if fr.friction_speed == "slip_rate" else 1.0)
    best = None
    for g in np.geomspace(*FIT_RANGES["friction.decay"], 200):
        A = np.column_stack([np.ones_like(v), np.exp(-g * v)])
        coef, *_ = np.linalg.lstsq(A, mu, rcond=None)
        err = float(np.sum((A @ coef - mu) ** 2))
        if coef[0] > 0 and coef[1] >= 0 and (best is None or err < best[0]):
            best = (err, g, coef)
    if best is None:
        return {}
    _, g, (mu_k, d) = best
    found = {"friction.mu_static": mu_k + d, "friction.mu_kinetic": mu_k, "friction.decay": g}
    return {k: float(x) for k, x in found.items() if k in names}


def _cost(problem: Problem, x) -> float:
    return float(0.5 * np.sum(problem(x) ** 2))


class _Shifted:
    """The problem in coordinates y = x - lower + 1 >= 1, with a forward-difference Jacobian of absolute step
    DIFF_STEP (a 2 % change of each parameter, backwards at the upper edge).  Shifted because the trust region
    starts with the radius |y0|: log coordinates near 0 (a parameter near 1) would start it tiny, and steps of a
    fraction of a percent see the features' fine-scale roughness and collapse it."""

    def __init__(self, problem: Problem):
        self.problem = problem
        self.shift = problem.coords.lower - 1.0
        self.upper = problem.coords.upper - self.shift
        self._last = (None, None)

    def __call__(self, y):
        y = np.asarray(y, float)
        if self._last[0] is not None and np.array_equal(y, self._last[0]):
            return self._last[1]
        r = self.problem(y + self.shift)
        self._last = (y.copy(), r)
        return r

    def jac(self, y):
        r0 = self(y)
        J = np.empty((r0.size, y.size))
        for i in range(y.size):
            h = DIFF_STEP if y[i] + DIFF_STEP <= self.upper[i] else -DIFF_STEP
            yi = np.array(y, float)
            yi[i] += h
            J[:, i] = (self(yi) - r0) / h
        return J


def _refine(problem: Problem, x0, max_nfev: int):
    """Trust-region reflective least squares from x0, restarted from its end (a fresh trust region and Jacobian)
    while a restart lowers the cost by more than RESTART_GAIN, at most RESTARTS times: a long curved valley (the
    kinetic coefficient against the decay) stalls one run's trust region.  Converged: the last run stopped on its
    own tolerances and a restart gained nothing."""
    n0 = problem.evaluations
    f = _Shifted(problem)
    best, y = None, np.asarray(x0, float) - f.shift
    converged = False
    for _ in range(RESTARTS):
        res = least_squares(f, y, jac=f.jac, bounds=(np.ones_like(y), f.upper), method="trf", x_scale=1.0,
                            max_nfev=max_nfev)
        gained = best is None or res.cost < (1.0 - RESTART_GAIN) * best.cost
        if best is None or res.cost < best.cost:
            best = res
        if not gained:
            converged = res.status > 0
            break
        y = res.x
    message = best.message if converged else f"still improving after {RESTARTS} restarts ({best.message})"
    status = best.status if converged else 0
    return best.x + f.shift, best.fun, best.jac, best.cost, status, message, problem.evaluations - n0


def _map(fn, args, workers: int):
    if workers <= 1:
        return [fn(*a) for a in args]
    import multiprocessing as mp

    with ProcessPoolExecutor(workers, mp_context=mp.get_context("fork")) as ex:
        return list(ex.map(fn, *zip(*args)))


def fit(problem: Problem, n_starts: int = 8, n_best: int = 2, max_nfev: int = 60, workers: int | None = None,
        seed: int = 0) -> Fit:
    """Multi-start least squares (module docstring).  ``workers``: processes (default: the machine's cores, at most
    ``n_best``)."""
    t0 = time.perf_counter()
    coords = problem.coords
    workers = min(workers or os.cpu_count() or 1, max(n_best, 1))
    xs = _starts(problem, n_starts, seed)
    costs = _map(_cost, [(problem, x) for x in xs], workers)
    order = np.argsort(costs)[:n_best]
    runs = _map(_refine, [(problem, xs[i], max_nfev) for i in order], workers)
    evaluations = len(xs) + sum(r[6] for r in runs)
    best = min(range(len(runs)), key=lambda i: runs[i][3])
    x, r, J, cost, status, message, _ = runs[best]
    names = [p.name for p in coords.params]
    std, corr = _uncertainty(coords, x, r, J)
    values = coords.values(x)
    out = Fit(values, dict(zip(names, std)), corr, names, float(cost), float(np.sqrt(np.mean(r ** 2))),
              status > 0, str(message), evaluations, time.perf_counter() - t0,
              [(coords.values(xs[i]), coords.values(run[0]), float(run[3]), int(run[4]))
               for i, run in zip(order, runs)])
    out.flags = _flags(coords, x, values, out.std, corr, J)
    for name, text in _non_unique(out).items():
        out.flags[name].append(text)
    return out


def _non_unique(f: Fit) -> dict:
    """{name: flag} of the parameters on which another refined start ended more than NON_UNIQUE_SPREAD away from
    the best with a cost within NON_UNIQUE_COST times the best's: the record does not single out one value (the
    Jacobian at one solution cannot see this)."""
    out = {}
    for _, end, cost, _ in f.starts:
        if end == f.values or cost > NON_UNIQUE_COST * max(f.cost, 1e-300):
            continue
        for name in f.names:
            if abs(end[name] / f.values[name] - 1.0) > NON_UNIQUE_SPREAD and name not in out:
                out[name] = f"not unique (another start ended at {end[name]:.4g}, cost {cost:.3g})"
    return out


def _uncertainty(coords: Coordinates, x, r, J) -> tuple:
    """(standard deviations of the parameters, their correlation matrix) from the Jacobian (module docstring)."""
    m, n = J.shape
    s2 = float(np.sum(r ** 2)) / max(m - n, 1)
    cov_x = s2 * np.linalg.pinv(J.T @ J)
    T = coords.jacobian(x)
    cov = T @ cov_x @ T.T
    std = np.sqrt(np.maximum(np.diag(cov), 0.0))
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = cov / np.outer(std, std)
    return std, np.nan_to_num(corr)


def _flags(coords, x, values, std, corr, J) -> dict:
    names = [p.name for p in coords.params]
    flags = {n: [] for n in names}
    sv = np.linalg.svd(J, compute_uv=False) if J.size else np.zeros(0)
    deficient = sv.size == 0 or sv[-1] < 1e-8 * max(sv[0], 1e-300)
    cols = np.linalg.norm(J, axis=0)
    for i, n in enumerate(names):
        if std[n] > UNIDENTIFIABLE_REL_STD * abs(values[n]) or cols[i] < 1e-8 * max(cols.max(), 1e-300) \
                or (deficient and std[n] == 0.0):
            flags[n].append("unidentifiable")
        span = coords.upper[i] - coords.lower[i]
        if min(x[i] - coords.lower[i], coords.upper[i] - x[i]) < 0.01 * span:
            flags[n].append("at bound")
        for j, m in enumerate(names):
            if j != i and abs(corr[i, j]) > CORRELATED:
                flags[n].append(f"correlated with {m} ({corr[i, j]:+.2f})")
    return flags

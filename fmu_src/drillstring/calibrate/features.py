"""Features of a record window, measured or simulated, through one code path: what the calibration fits and what
the prediction check reports.

Phase-free by construction (a stick-slip limit cycle drifts in phase between model and rig, so the samples of two
records are not compared one by one):

* per response channel, its quantiles at ``QUANTILE_LEVELS`` (the distribution of the signal over the window: mean,
  peak-to-peak, the stuck plateau and the slip peaks in one smooth vector);
* the bit's stick-slip metrics from the paper's protocol (``analysis.protocol.bit_metrics``: stuck fraction, bit-speed
  peak, stick-slip period), the bit counted as stuck where the filtered bit speed is below ``STUCK_FRACTION`` of its
  peak in the window (the same rule for a noisy measurement and the model's exact stick);
* the friction curve the data shows: the mean bit torque per unit WOB in ``CURVE_BINS`` bins of the slipping bit
  speed (edges from the measured speeds);
* the dominant frequency and normalised amplitude spectrum of each channel (``analysis.protocol.spectrum``), reported.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..analysis.protocol import Protocol, bit_metrics, spectrum

QUANTILE_LEVELS = np.linspace(0.02, 0.98, 25)
STUCK_FRACTION = 0.05    # the bit is stuck below this fraction of the window's bit-speed peak
CURVE_BINS = 12
CURVE_WEIGHT = 3.0


@dataclass
class Features:
    """The features of one window [t0, t1] (module docstring)."""

    window: tuple
    quantiles: dict                  # channel -> QUANTILE_LEVELS quantiles (SI)
    bit: dict = field(default_factory=dict)        # bit_metrics of the protocol (bit speed recorded)
    torque: dict = field(default_factory=dict)     # channel -> {'mean', 'p2p'} [N.m]
    curve: tuple | None = None       # (bin edges [rad/s], mean torque / WOB per bin [m], mean |bit speed| per bin
    #                                  [rad/s]) or None
    spectra: dict = field(default_factory=dict)    # channel -> (f [Hz], normalised amplitude, dominant f [Hz])


def stuck_mode(bit_speed, in_window) -> np.ndarray:
    """The protocol's bit mode (0 stuck, 1 slipping) of a filtered bit-speed signal (module docstring)."""
    w = np.abs(np.asarray(bit_speed, float))
    peak = float(np.max(w[in_window])) if np.any(in_window) else 0.0
    return np.where(w < STUCK_FRACTION * peak, 0.0, 1.0)


def features(t, channels: dict, valid, window, edges=None) -> Features:
    """Features of ``channels`` {name: samples on ``t``} over ``window`` using the ``valid`` samples only; ``edges``:
    the friction curve's bin edges (default: from these bit speeds, the measured record's)."""
    t = np.asarray(t, float)
    inw = (t >= window[0] - 1e-9) & (t <= window[1] + 1e-9)
    use = inw & np.asarray(valid, bool)
    q = {ch: np.quantile(x[use], QUANTILE_LEVELS) for ch, x in channels.items()
         if ch in ("bit_speed", "bit_torque", "surface_torque")}
    f = Features(tuple(window), q)
    proto = Protocol(tuple(window), tuple(window), tuple(window), 1.0 / float(t[1] - t[0]))
    if "bit_speed" in channels:
        w = channels["bit_speed"]
        mode = stuck_mode(w, use)
        f.bit = bit_metrics(t, np.where(mode == 0.0, 0.0, w), mode, proto)
        f.bit["stuck_fraction"] = float(np.mean(mode[use] == 0.0))   # the valid samples only
    for ch in ("bit_torque", "surface_torque"):
        if ch in channels:
            x = channels[ch][use]
            f.torque[ch] = {"mean": float(np.mean(x)), "p2p": float(np.max(x) - np.min(x))}
    if "bit_speed" in channels and "bit_torque" in channels and "wob" in channels:
        f.curve = friction_curve(channels, use, edges)
    for ch, x in channels.items():
        if ch in ("bit_speed", "bit_torque", "surface_torque"):
            fr, amp, fd, _ = spectrum(t, np.where(use, x, np.mean(x[use])), window)
            f.spectra[ch] = (fr, amp, fd)
    return f


def friction_curve(channels, use, edges=None) -> tuple:
    """(edges, mean bit torque / WOB per bin, mean |bit speed| per bin) over the slipping samples (|bit speed|
    above the stuck limit); an empty bin takes the values of the nearest filled one."""
    w = np.abs(channels["bit_speed"])
    slip = use & (stuck_mode(channels["bit_speed"], use) == 1.0) & (channels["wob"] > 0)
    if edges is None:
        edges = np.quantile(w[slip], np.linspace(0.0, 1.0, CURVE_BINS + 1)) if np.any(slip) \
            else np.linspace(0.0, 1.0, CURVE_BINS + 1)
    mu = channels["bit_torque"][slip] / channels["wob"][slip]
    idx = np.clip(np.searchsorted(edges, w[slip], side="right") - 1, 0, CURVE_BINS - 1)
    count = np.bincount(idx, minlength=CURVE_BINS)
    filled = count > 0
    centres = np.arange(CURVE_BINS)

    def mean(x):
        total = np.bincount(idx, weights=x, minlength=CURVE_BINS)
        return np.interp(centres, centres[filled], total[filled] / count[filled]) if np.any(filled) \
            else np.zeros(CURVE_BINS)
    return np.asarray(edges), mean(mu), mean(w[slip])


def residuals(sim: Features, meas: Features) -> np.ndarray:
    """The calibration's residual vector.  Blocks: each channel's quantiles and the friction curve scaled by the
    measured spread (so a mismatch of the spread is O(1)), the stuck fraction and the relative period error; every
    block weighted by 1 / sqrt(its length), so each feature counts alike whatever its number of values, and the
    friction curve, the one feature the decay shapes directly, ``CURVE_WEIGHT`` times."""
    blocks = []
    for ch, qm in meas.quantiles.items():
        blocks.append((sim.quantiles[ch] - qm) / max(float(qm[-1] - qm[0]), 1e-12))
    if meas.bit:
        blocks.append([sim.bit["stuck_fraction"] - meas.bit["stuck_fraction"]])
        pm, ps = meas.bit["stick_slip_period"], sim.bit["stick_slip_period"]
        if np.isfinite(pm):
            blocks.append([((ps if np.isfinite(ps) else 0.0) - pm) / pm])
    if meas.curve is not None:
        cm = meas.curve[1]
        blocks.append(CURVE_WEIGHT * (sim.curve[1] - cm) / max(float(np.max(cm) - np.min(cm)),
                                                               1e-3 * float(np.max(np.abs(cm))), 1e-12))
    return np.concatenate([np.asarray(b, float) / np.sqrt(len(b)) for b in blocks])


def feature_errors(sim: Features, meas: Features) -> dict:
    """{feature: (measured, simulated, relative error)} of the headline features (the prediction check)."""
    rows = {}
    if meas.bit:
        for k in ("stick_slip_period", "stuck_fraction", "bit_speed_peak"):
            rows[k] = (meas.bit[k], sim.bit[k])
    for ch, d in meas.torque.items():
        for k in ("mean", "p2p"):
            rows[f"{ch}_{k}"] = (d[k], sim.torque[ch][k])
    for ch, (_, _, fd) in meas.spectra.items():
        rows[f"{ch}_dominant_frequency"] = (fd, sim.spectra[ch][2])
    return {k: (m, s, (s - m) / m if m not in (0.0,) and np.isfinite(m) else float("nan"))
            for k, (m, s) in rows.items()}

"""Synthetic records made with the model itself (identifiability tests, the benchmark, the docs' examples): a known
case run on the C core from rest, sampled like a lab rig, with Gaussian noise and encoder spikes."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..integrate.simulate import run_sampled
from ..integrate.stepper import Stepper

CHANNELS = ("rotary_speed", "wob", "bit_speed", "bit_torque", "surface_torque")


def synthetic_record(case, path, t_end: float, rate: float = 1000.0, noise: float = 0.02, spikes: int = 5,
                     seed: int = 0) -> Path:
    """Write a CSV record (SI columns ``time`` and CHANNELS) of ``case`` over ``t_end`` [s] at ``rate`` [Hz]: every
    channel with Gaussian noise of standard deviation ``noise`` times its range, and ``spikes`` encoder spikes in the
    bit speed (3 samples at minus three times its peak) and one NaN sample per 10 s in the bit torque."""
    rng = np.random.default_rng(seed)
    st = Stepper(case.system(), case.friction, h=case.internal_step, contact=case.contact())
    run = run_sampled(st, case.rotary_speed, case.wob, t_end, sample_rate=rate)
    cols = {"time": run.time}
    for ch in CHANNELS:
        x = run.data[ch] if ch != "wob" else np.broadcast_to(np.asarray(case.wob(run.time), float), run.time.shape)
        span = float(np.ptp(x)) or abs(float(np.mean(x)))
        cols[ch] = x + rng.normal(0.0, noise * span, x.size)
    peak = float(np.max(run.data["bit_speed"]))
    for i in rng.choice(np.arange(10, run.time.size - 10), spikes, replace=False):
        cols["bit_speed"][i:i + 3] = -3.0 * peak
    cols["bit_torque"][rng.choice(run.time.size, max(1, int(t_end // 10)), replace=False)] = np.nan
    path = Path(path)
    header = ",".join(cols)
    np.savetxt(path, np.column_stack(list(cols.values())), delimiter=",", header=header, comments="", fmt="%.9g")
    return path

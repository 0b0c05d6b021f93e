"""Measured records: reading (CSV, Parquet, MATLAB .mat), units, spikes, gaps, resampling, a quality report.

A record is a table of channels over time.  The channels the calibration knows (SI inside):

    time            [s]      required
    rotary_speed    [rad/s]  required: the top (rotary table / quill) speed, drives the model
    wob             [N]      required: the weight on bit, drives the model
    bit_speed       [rad/s]  \\
    bit_torque      [N.m]     } at least one: what the model must reproduce
    surface_torque  [N.m]    /

A column map (TOML, ``--columns``) names the file's column and its unit for each channel::

    time = { column = "t", unit = "ms" }
    rotary_speed = { column = "top_rpm", unit = "rpm" }
    bit_torque = { column = "TOB", unit = "kN.m" }

Without a map (or for a channel the map leaves out) the column is the channel's own name in SI units.

Cleaning, per channel: NaN and non-finite samples are flagged; spikes are flagged by a Hampel filter (a sample
further than ``SPIKE_SIGMAS`` robust deviations from the running median of ``SPIKE_WINDOW`` samples; the deviation
is the channel's median absolute deviation from that median, floored at ``SPIKE_FLOOR`` of its range), e.g. an encoder
briefly reporting large negative speeds; a step in time over 1.5 sampling intervals is a gap.  Flagged samples and
gaps are excluded from every feature (``Grid.valid``); the inputs are interpolated linearly across them (the model
needs a value at every step) and the quality report says how much was filled.

Resampling (``to_grid``): the cleaned channels are low-pass filtered (zero-phase Butterworth, order 4, cut-off
``LOWPASS_FRACTION`` of the grid's Nyquist frequency: the anti-alias filter, which also takes most of the sensor noise
out) and interpolated onto the model's output grid t = n dt; the simulated channels go through the same filter.
"""

from __future__ import annotations

import functools
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import ParameterError

UNITS = {"rpm": math.pi / 30.0, "rad/s": 1.0, "kN.m": 1e3, "N.m": 1.0, "kN": 1e3, "N": 1.0, "s": 1.0, "ms": 1e-3}
CHANNEL_UNITS = {   # channel -> (SI unit, the units a column may be given in)
    "time": ("s", ("s", "ms")),
    "rotary_speed": ("rad/s", ("rad/s", "rpm")),
    "wob": ("N", ("N", "kN")),
    "bit_speed": ("rad/s", ("rad/s", "rpm")),
    "bit_torque": ("N.m", ("N.m", "kN.m")),
    "surface_torque": ("N.m", ("N.m", "kN.m")),
}
INPUTS = ("rotary_speed", "wob")
RESPONSES = ("bit_speed", "bit_torque", "surface_torque")
SPIKE_WINDOW = 21        # samples of the running median
SPIKE_SIGMAS = 8.0       # robust deviations beyond which a sample is a spike
SPIKE_FLOOR = 1e-3       # the deviation's floor, as a fraction of the channel's 0.5-99.5 % range
GAP_FACTOR = 1.5         # a time step over this many median sampling intervals is a gap
LOWPASS_FRACTION = 0.4   # filter cut-off / Nyquist frequency of the model's grid


class RecordError(ParameterError):
    """A record that cannot be used: names the file and the column or value."""

    def __init__(self, path, key: str, value, reason: str):
        self.path = str(path)
        super().__init__(key, value, reason)

    def __str__(self):
        return f"{self.path}: {self.field} = {self.value!r}: {self.reason}"


@dataclass
class Record:
    """A record in SI units, cleaned.

    path      the file
    time      sample times [s], strictly increasing, starting where the file starts
    channels  {channel: samples (SI)}; flagged samples are NaN
    flags     {channel: {'nan': count, 'spikes': count}}
    gaps      [(start, end)] [s] of the steps in time over GAP_FACTOR intervals
    columns   {channel: (file column, unit)}
    """

    path: str
    time: np.ndarray
    channels: dict
    flags: dict = field(default_factory=dict)
    gaps: list = field(default_factory=list)
    columns: dict = field(default_factory=dict)

    @property
    def duration(self) -> float:
        return float(self.time[-1] - self.time[0])

    @property
    def sample_rate(self) -> float:
        return 1.0 / float(np.median(np.diff(self.time)))


def read_column_map(path) -> dict:
    """{channel: (column, unit)} of a column-map TOML file (module docstring), checked."""
    path = Path(path)
    try:
        doc = tomllib.loads(path.read_text())
    except FileNotFoundError:
        raise RecordError(path, "file", str(path), "no such column map") from None
    except tomllib.TOMLDecodeError as e:
        raise RecordError(path, "toml", str(path), f"not valid TOML: {e}") from None
    out = {}
    for ch, spec in doc.items():
        if ch not in CHANNEL_UNITS:
            raise RecordError(path, ch, spec, f"unknown channel; known: {', '.join(CHANNEL_UNITS)}")
        if not isinstance(spec, dict) or "column" not in spec or "unit" not in spec:
            raise RecordError(path, ch, spec, 'must be a table { column = "...", unit = "..." }')
        _check_unit(path, ch, spec["unit"])
        out[ch] = (str(spec["column"]), spec["unit"])
    return out


def _check_unit(path, channel, unit):
    allowed = CHANNEL_UNITS[channel][1]
    if unit not in allowed:
        raise RecordError(path, f"{channel}.unit", unit, f"unknown unit for {channel}; use one of {allowed}")


def _read_table(path: Path) -> dict:
    """{column: float array} of a CSV (header row), Parquet or .mat file."""
    suffix = path.suffix.lower()
    if not path.is_file():
        raise RecordError(path, "file", str(path), "no such record")
    if suffix == ".csv":
        with path.open() as f:
            header = [h.strip() for h in f.readline().strip().split(",")]
        data = np.genfromtxt(path, delimiter=",", skip_header=1, dtype=float, invalid_raise=False)
        data = data.reshape(-1, len(header))
        return {h: data[:, i] for i, h in enumerate(header)}
    if suffix == ".parquet":
        try:
            import pyarrow.parquet as pq
        except ImportError:
            raise RecordError(path, "file", str(path), "reading Parquet needs pyarrow (pip install "
                              "'drillstring[sweep]')") from None
        table = pq.read_table(path)
        return {n: np.asarray(table.column(n).to_numpy(), float) for n in table.column_names}
    if suffix == ".mat":
        from scipy.io import loadmat

        doc = loadmat(path, squeeze_me=True)
        return {k: np.asarray(v, float).ravel() for k, v in doc.items()
                if not k.startswith("__") and np.asarray(v).dtype.kind in "fiu" and np.asarray(v).size > 1}
    raise RecordError(path, "file", str(path), "unknown record format; use .csv, .parquet or .mat")


def read_record(path, columns: dict | None = None) -> Record:
    """Read and clean a record; ``columns`` {channel: (column, unit)} (``read_column_map``).  RecordError names
    the file and the column for a missing column, an unknown unit, a time column that does not increase, a
    record without a response channel."""
    path = Path(path)
    table = _read_table(path)
    cmap = {ch: (ch, CHANNEL_UNITS[ch][0]) for ch in CHANNEL_UNITS}
    cmap.update(columns or {})
    channels, used = {}, {}
    for ch, (col, unit) in cmap.items():
        _check_unit(path, ch, unit)
        if col not in table:
            if ch in ("time", *INPUTS) or (columns and ch in columns):
                raise RecordError(path, f"column {col!r}", None, f"missing ({ch} [{unit}]); the file has "
                                  f"{', '.join(table) or 'no columns'}")
            continue
        channels[ch] = table[col] * UNITS[unit]
        used[ch] = (col, unit)
    if not any(c in channels for c in RESPONSES):
        raise RecordError(path, "columns", sorted(table), f"no response channel: give at least one of {RESPONSES}")
    t = channels.pop("time")
    bad_t = ~np.isfinite(t)
    if np.any(bad_t):
        raise RecordError(path, f"column {used['time'][0]!r}", float(t[bad_t][0]), "time must be finite")
    if t.size < 3 or np.any(np.diff(t) <= 0):
        i = int(np.argmax(np.diff(t) <= 0)) if t.size >= 3 else 0
        raise RecordError(path, f"column {used['time'][0]!r}", float(t[i + 1]) if t.size > i + 1 else t.size,
                          f"time must increase strictly (sample {i + 1})")
    rec = Record(str(path), t, {}, {}, _gaps(t), used)
    for ch, x in channels.items():
        rec.channels[ch], rec.flags[ch] = flag_samples(x)
    return rec


def _gaps(t) -> list:
    dt = np.diff(t)
    big = np.flatnonzero(dt > GAP_FACTOR * np.median(dt))
    return [(float(t[i]), float(t[i + 1])) for i in big]


def flag_samples(x) -> tuple:
    """(x with NaN where flagged, {'nan': count, 'spikes': count}): non-finite samples and spikes (Hampel filter:
    module docstring), vectorised over sliding windows."""
    x = np.asarray(x, float).copy()
    nan = ~np.isfinite(x)
    x[nan] = np.nan
    k = SPIKE_WINDOW // 2
    pad = np.pad(x, k, mode="edge")
    med = np.nanmedian(np.lib.stride_tricks.sliding_window_view(pad, SPIKE_WINDOW), axis=1)
    dev = np.abs(x - med)
    ok = np.isfinite(dev)
    lo, hi = np.percentile(x[ok], [0.5, 99.5]) if np.any(ok) else (0.0, 0.0)
    sigma = max(1.4826 * float(np.median(dev[ok])) if np.any(ok) else 0.0, SPIKE_FLOOR * (hi - lo), 1e-300)
    spikes = ok & (dev > SPIKE_SIGMAS * sigma)
    x[spikes] = np.nan
    return x, {"nan": int(nan.sum()), "spikes": int(spikes.sum())}


@dataclass
class Grid:
    """A record on the model's output grid t = n dt (from 0), filtered; ``valid`` marks the samples features use
    (no flagged sample, no gap within one interval)."""

    time: np.ndarray
    channels: dict
    valid: np.ndarray
    dt: float


def smooth(t, x, dt: float, n: int) -> np.ndarray:
    """``x`` sampled at ``t`` on the grid 0, dt, ..., n dt: interpolated linearly onto a grid ten times finer,
    low-pass filtered there (the anti-alias filter of the module docstring) and decimated.  The same operator for
    the measured channels and the simulated ones (sampled on the grid itself)."""
    from scipy.signal import sosfiltfilt

    fine = np.arange(10 * n + 1) * (dt / 10.0)
    return sosfiltfilt(_filter(), np.interp(fine, t, x))[::10]


@functools.cache
def _filter():
    from scipy.signal import butter

    return butter(4, LOWPASS_FRACTION / 10.0, output="sos")   # the grid's cut-off on the 10x finer grid


def _filled(t, x):
    """x with its NaN samples interpolated linearly (edges held)."""
    ok = np.isfinite(x)
    return np.interp(t, t[ok], x[ok]) if not np.all(ok) else x


def to_grid(rec: Record, dt: float, t_end: float) -> Grid:
    """The record on t = 0, dt, ..., t_end (record time from its first sample): each channel filled across its
    flagged samples, interpolated onto a fine grid (dt / 10), low-pass filtered and decimated; a grid sample is
    valid when no channel has a flagged sample or a gap within one interval of it."""
    t = rec.time - rec.time[0]
    n = int(round(t_end / dt))
    grid = np.arange(n + 1) * dt
    out = {}
    bad = np.zeros(grid.size, bool)
    for ch, x in rec.channels.items():
        out[ch] = smooth(t, _filled(t, x), dt, n)
        flagged = t[~np.isfinite(x)]
        bad |= _near(grid, flagged, dt)
    for a, b in rec.gaps:
        bad |= (grid > a - dt) & (grid < b + dt)
    return Grid(grid, out, ~bad, dt)


def _near(grid, times, dt):
    if times.size == 0:
        return np.zeros(grid.size, bool)
    i = np.searchsorted(times, grid)
    left = np.abs(grid - times[np.clip(i - 1, 0, times.size - 1)])
    right = np.abs(times[np.clip(i, 0, times.size - 1)] - grid)
    return np.minimum(left, right) <= dt


def input_steps(grid: Grid, h: float, n_steps: int, channel: str) -> np.ndarray:
    """An input channel at the ends of the model's internal steps t = (1..n_steps) h: the grid's filtered channel
    (the true top speed and WOB are smooth; the filter takes out the sensor noise), interpolated linearly."""
    return np.interp(np.arange(1, n_steps + 1) * h, grid.time, grid.channels[channel])


def quality_report(rec: Record) -> str:
    """Markdown: duration, sampling, and per channel its column, unit, range, NaN and spike counts; the gaps."""
    lines = [f"Record `{rec.path}`: {rec.time.size} samples over {rec.duration:.3f} s at {rec.sample_rate:.1f} Hz "
             f"(median interval); {len(rec.gaps)} gaps in time" +
             ("" if not rec.gaps else " (longest %.3f s)" % max(b - a for a, b in rec.gaps)) + ".", "",
             "| channel | column [unit] | min | max (SI) | NaN | spikes flagged |", "|---|---|---|---|---|---|"]
    for ch, x in rec.channels.items():
        col, unit = rec.columns[ch]
        f = rec.flags[ch]
        lines.append(f"| {ch} | `{col}` [{unit}] | {np.nanmin(x):.4g} | {np.nanmax(x):.4g} | {f['nan']} | "
                     f"{f['spikes']} |")
    return "\n".join(lines)

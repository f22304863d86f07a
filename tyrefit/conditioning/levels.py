"""Held levels of load, camber, pressure and speed: detection and per-sample assignment.

This is the one held-level detector: the segment table, the per-row ``*_level`` columns
of :func:`tyrefit.conditioning.condition` (:data:`LEVEL_COLUMNS`), fit weighting, stage
qualification, ``tyrefit inspect`` and the report panels all read its result.

A rig programme holds each condition (Fz, γ, p, V) at a few set points and sweeps slip
in between; inside a sweep the held channel *drifts* (load control wanders a few per
cent, more at high slip; pressure rises with tread temperature). A level is therefore
not a value but a stretch of values where the channel spends a lot of time, separated
from the next by values it only passes through. For one channel:

1. smooth it (centred moving average, ``smooth_time``) and estimate the noise σ of the
   smoothed channel (1.4826 · MAD of the residual, over √(samples averaged)); the
   resolution ``tolerance`` is ``max(absolute, relative · max|x|, 4 σ)`` (or given);
2. keep the *steady* samples, around which the smoothed channel moves by less than
   ``tolerance / 2`` in ``rate_time`` (set-point changes are faster) and which are not
   on a slow ramp (a spring-rate test: moving one way at ``tolerance`` per
   ``trend_time`` or faster for ``trend_time / 2``; drift wanders; a ramp slower than
   that is told from drift only by step 3), and histogram them (bins of
   ``tolerance / 4``, smoothed over three bins): time spent per value;
3. the candidate levels are the runs of bins holding at least a quarter of the *held*
   density (``min_hold_time`` per ``tolerance / 2``) that reach the held density somewhere
   (hysteresis: a drifting level stays one piece); a candidate splits where its density
   falls below :data:`VALLEY_FRACTION` of the lower of the highest peaks on either side
   (the values a slow set-point ramp passes through hold a few per cent of a level's
   time; a drift fills its range far more evenly), and pieces holding less than
   ``min_hold_time`` are not levels;
4. each level's value is the median of its steady samples; neighbouring levels whose
   values are closer than ``tolerance`` are one, and so are two neighbours the channel
   *swings* between (a set point the load control oscillates around: a sinusoid dwells
   at its extremes, so its histogram has two peaks): it visits them alternately, two
   visits in a row (one to each) lasting less than ``swing_time`` each, between visits
   to the other, and their values differ by less than :data:`SWING_SPAN` of their mean (an
   oscillation of ±5 %). A programme holds a set point for a sweep or more and moves to
   the next once per change of condition, and its set points lie further apart. The
   joined value is the mean of theirs;
5. a sample inside a level's range of values belongs to it; a stretch outside every range
   belongs to the level it left if it comes back to it (or the record ends) without
   going further than ``tolerance`` beyond the range or past the middle of the gap to the
   next level (drift); a stretch that moves from one level to another is a set-point
   change, and a level held for less than ``min_hold_time`` in a row was passed through.
   Samples not assigned are between levels (-1).

Default tolerances (SI) are ``max(absolute, relative · max|x|)``: Fz 100 N / 3 %,
γ 0.25°, p 3 kPa / 3 %, V 0.5 m/s / 3 %; a published TTC importer uses 150 N, 0.2°,
5 kPa (teasit magic-formula-tyre-library, ``FSAETTC_SI_ISO_Mat``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pandas as pd
from scipy import ndimage

from tyrefit.conditioning.filters import MAD_TO_SIGMA, moving_average, run_bounds, window_samples
from tyrefit.errors import InputError

#: channel → (absolute tolerance [SI], relative tolerance [-] of max|x|)
DEFAULT_TOLERANCES: dict[str, tuple[float, float]] = {
    "fz": (100.0, 0.03),
    "gamma": (0.25 * math.pi / 180.0, 0.0),
    "p": (3.0e3, 0.03),
    "vx": (0.5, 0.03),
}
LEVEL_CHANNELS = tuple(DEFAULT_TOLERANCES)
#: channel → the per-row column of conditioned data holding the row's held level [SI]
LEVEL_COLUMNS: dict[str, str] = {name: f"{name}_level" for name in LEVEL_CHANNELS}
#: a level splits where its time density falls below this fraction of the lower peak
VALLEY_FRACTION = 0.15
#: two levels the channel swings between are one set point only when closer than this
#: fraction of their mean (the dwell peaks of a wander of up to ±5 %)
SWING_SPAN = 0.1
#: the tolerance is at least this many noise standard deviations of the smoothed channel
NOISE_FACTOR = 4.0
_MAX_BINS = 200_000


@dataclass(frozen=True)
class ChannelLevels:
    """The held levels found in one channel.

    ``values`` [SI] ascending, ``counts`` samples assigned to each, ``lower`` / ``upper``
    [SI] the range of values assigned to each, ``tolerance`` [SI] the resolution used,
    ``noise`` [SI] the noise estimated for the smoothed channel.
    """

    channel: str
    values: np.ndarray
    counts: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    tolerance: float
    noise: float = 0.0

    def __len__(self) -> int:
        return int(self.values.size)

    def as_dict(self) -> dict:
        """Plain-Python summary (for JSON)."""
        return {"values": [float(v) for v in self.values],
                "counts": [int(c) for c in self.counts],
                "lower": [float(v) for v in self.lower],
                "upper": [float(v) for v in self.upper],
                "tolerance": float(self.tolerance), "noise": float(self.noise)}


def default_tolerance(channel: str, values: np.ndarray) -> float:
    """The default resolution of ``channel`` for these values [SI], before the noise
    floor: ``max(absolute, relative · max|x|)``."""
    absolute, relative = DEFAULT_TOLERANCES[channel]
    finite = values[np.isfinite(values)]
    peak = float(np.max(np.abs(finite))) if finite.size else 0.0
    return max(absolute, relative * peak)


def same_level_ids(values: np.ndarray, channel: str) -> np.ndarray:
    """Group ids of held-level values [SI] of ``channel`` (-1 for NaN): values closer
    than the channel's default resolution (:func:`default_tolerance`) to their sorted
    neighbour are one set point (the levels of several files differ by their drift);
    ids increase with the values."""
    values = np.asarray(values, dtype=np.float64)
    ids = np.full(values.size, -1, dtype=np.int64)
    finite = np.flatnonzero(np.isfinite(values))
    if finite.size == 0:
        return ids
    order = finite[np.argsort(values[finite], kind="stable")]
    jumps = np.diff(values[order]) >= default_tolerance(channel, values)
    ids[order] = np.r_[0, np.cumsum(jumps)]
    return ids


def held_level_count(rows: pd.DataFrame, channel: str) -> int:
    """Number of distinct held levels of ``channel`` ("fz", "gamma", "p", "vx") among
    ``rows`` (conditioned rows with the :data:`LEVEL_COLUMNS` columns; 0 without them).
    Rows between levels (NaN) do not count; see :func:`same_level_ids` for "distinct"."""
    if channel not in LEVEL_COLUMNS:
        raise InputError(f"'{channel}' is not a level channel",
                         hint="level channels: " + ", ".join(LEVEL_CHANNELS))
    column = LEVEL_COLUMNS[channel]
    if column not in rows:
        return 0
    ids = same_level_ids(rows[column].to_numpy(dtype=np.float64), channel)
    return int(ids.max(initial=-1)) + 1


def detect_levels(
    values: np.ndarray,
    dt: float,
    *,
    channel: str,
    tolerance: float | None = None,
    min_hold_time: float = 1.0,
    smooth_time: float = 0.5,
    rate_time: float = 1.0,
    trend_time: float = 6.0,
    swing_time: float = 5.0,
) -> tuple[ChannelLevels, np.ndarray]:
    """Find the held levels of ``values`` [SI] (sampled every ``dt`` s) and assign samples.

    ``tolerance`` [SI]: the resolution (default: from the channel's table and the noise);
    ``min_hold_time`` [s]: the least time a level is held; ``smooth_time`` [s]: the
    smoothing window; a steady channel moves less than ``tolerance / 2`` in ``rate_time``
    [s] and does not keep moving one way at ``tolerance`` per ``trend_time`` [s] or
    faster for half of ``trend_time``; ``swing_time`` [s]: visits shorter than this that
    alternate between two neighbouring levels are an oscillation of one set point.
    Returns the levels and the level index of every sample (-1: between levels).
    """
    x = np.asarray(values, dtype=np.float64)
    n_smooth = window_samples(smooth_time, dt)
    smooth = moving_average(x, n_smooth)
    stride = window_samples(0.05, dt)   # the histogram needs ~20 samples per second
    noise = _noise(x[::stride], smooth[::stride], n_smooth)
    if tolerance is None:
        tol = max(default_tolerance(channel, x), NOISE_FACTOR * noise)
    else:
        tol = float(tolerance)
    if not tol > 0:
        raise InputError(f"the level tolerance of {channel} must be positive, not {tol:g}")
    steady = _steady(smooth, window_samples(rate_time, dt), window_samples(trend_time, dt),
                     tol)
    sample = smooth[::stride][steady[::stride]]
    lower, upper = _candidate_ranges(sample, tol, min_hold_time / (dt * stride))
    centres = np.array([np.median(sample[(sample >= a) & (sample <= b)])
                        for a, b in zip(lower, upper, strict=True)])
    swings = _swinging(smooth[::stride], lower, upper, swing_time / (dt * stride))
    centres, lower, upper = _merge(centres, lower, upper, tol, swings)
    lo, hi = _acceptance(lower, upper, tol)
    index = _assign(smooth, lower, upper, lo, hi, window_samples(min_hold_time, dt))
    counts = np.bincount(index[index >= 0], minlength=centres.size)
    return ChannelLevels(channel=channel, values=centres, counts=counts, lower=lo, upper=hi,
                         tolerance=tol, noise=noise), index


def _steady(x: np.ndarray, n_rate: int, n_trend: int, tol: float) -> np.ndarray:
    """Samples where ``x`` moves by at most ``tol / 2`` over ``n_rate`` samples and that
    are not on a ramp: at least ``n_trend / 2`` samples in a row moving one way at
    ``tol`` per ``n_trend`` samples or faster (drift wanders, dips at high slip turn
    back within a sweep, a ramp keeps going)."""
    steady = np.abs(_change(x, n_rate)) <= tol / 2.0
    trend = _change(x, max(1, n_trend // 4))
    for moving in (trend >= tol / 4.0, trend <= -tol / 4.0):
        starts, stops = run_bounds(moving)
        ramp = moving[starts] & (stops - starts >= n_trend // 2)
        steady &= ~np.repeat(ramp, stops - starts)
    return steady


def _change(x: np.ndarray, n: int) -> np.ndarray:
    """Centred change of ``x`` over ``n`` samples (the record's ends repeat)."""
    if x.size == 0:
        return np.zeros(0)
    half = max(1, n // 2)
    padded = np.pad(x, half, mode="edge")
    return padded[2 * half:] - padded[:-2 * half]


def _noise(x: np.ndarray, smooth: np.ndarray, n_smooth: int) -> float:
    """Standard deviation [SI] of the noise left in a moving average of ``n_smooth``."""
    residual = np.abs(x - smooth)
    residual = residual[np.isfinite(residual)]
    if residual.size == 0:
        return 0.0
    return MAD_TO_SIGMA * float(np.median(residual)) / math.sqrt(n_smooth)


def _candidate_ranges(x: np.ndarray, tol: float, min_count: float
                      ) -> tuple[np.ndarray, np.ndarray]:
    """Value ranges [lo, hi] of the levels in the steady samples ``x`` (see the module
    doc, step 3); ``min_count``: samples in ``min_hold_time``."""
    x = x[np.isfinite(x)]
    if x.size < min_count or x.size == 0:
        return np.empty(0), np.empty(0)
    lo = float(x.min())
    width = max(tol / 4.0, (float(x.max()) - lo) / _MAX_BINS)
    n_bins = math.floor((float(x.max()) - lo) / width) + 1
    counts = np.bincount(((x - lo) / width).astype(np.int64), minlength=n_bins)
    density = ndimage.uniform_filter1d(counts.astype(np.float64), 3, mode="constant")
    held = min_count * width / (tol / 2.0)
    above = density >= held / 4.0
    keep = np.zeros(n_bins, dtype=bool)
    starts, stops = run_bounds(above)
    for a, b in zip(starts, stops, strict=True):
        if above[a] and density[a:b].max() >= held:
            keep[a:b] = _without_valleys(density[a:b])
    starts, stops = run_bounds(keep)
    inside = keep[starts]
    starts, stops = starts[inside], stops[inside]
    total = np.add.reduceat(counts, starts) if starts.size else np.empty(0)
    enough = total >= min_count
    return lo + width * starts[enough], lo + width * stops[enough]


def _without_valleys(density: np.ndarray) -> np.ndarray:
    """Bins of one candidate that are not a valley: density at least
    :data:`VALLEY_FRACTION` of the lower of the highest peaks on its two sides."""
    left = np.maximum.accumulate(density)
    right = np.maximum.accumulate(density[::-1])[::-1]
    return density >= VALLEY_FRACTION * np.minimum(left, right)


def _swinging(x: np.ndarray, lower: np.ndarray, upper: np.ndarray, max_visit: float
              ) -> np.ndarray:
    """Whether ``x`` swings between each pair of neighbouring level ranges [``lower``,
    ``upper``]: visits (runs inside one range, the stretches outside every range left
    out) alternate A, B, A, B with the two middle ones shorter than ``max_visit``
    samples each (see the module doc, step 4)."""
    swings = np.zeros(max(lower.size - 1, 0), dtype=bool)
    if lower.size <= 1 or x.size == 0:
        return swings
    where = np.clip(np.searchsorted(lower, x, side="right") - 1, 0, lower.size - 1)
    rows = np.flatnonzero((x >= lower[where]) & (x <= upper[where]))
    label = where[rows]
    starts, stops = run_bounds(label)
    visited = label[starts]
    short = rows[stops - 1] - rows[starts] < max_visit
    middle = np.arange(1, visited.size - 2)
    alternate = ((visited[middle - 1] == visited[middle + 1])
                 & (visited[middle] == visited[middle + 2])
                 & (np.abs(visited[middle] - visited[middle + 1]) == 1)
                 & short[middle] & short[middle + 1])
    pair = np.minimum(visited[middle], visited[middle + 1])[alternate]
    swings[pair] = True
    return swings


def _merge(centres: np.ndarray, lower: np.ndarray, upper: np.ndarray, tol: float,
           swings: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Join neighbouring levels whose values are closer than ``tol`` (one set point seen
    as two pieces) or that the channel swings between (``swings``, per neighbouring
    pair): the joined value is the mean of theirs, the range the union."""
    if centres.size <= 1:
        return centres, lower, upper
    gaps = np.diff(centres)
    # a swing joins only neighbours as close as a load control wanders (the two dwell
    # peaks of a ±SWING_SPAN/2 oscillation), never two set points of a programme
    close = gaps <= SWING_SPAN * np.abs(0.5 * (centres[1:] + centres[:-1]))
    group = np.r_[0, np.cumsum((gaps >= tol) & ~(swings & close))]
    n = int(group[-1]) + 1
    sums = np.bincount(group, weights=centres, minlength=n)
    sizes = np.bincount(group, minlength=n)
    lo = np.full(n, np.inf)
    hi = np.full(n, -np.inf)
    np.minimum.at(lo, group, lower)
    np.maximum.at(hi, group, upper)
    return sums / sizes, lo, hi


def _acceptance(lower: np.ndarray, upper: np.ndarray, tol: float
                ) -> tuple[np.ndarray, np.ndarray]:
    """Values an excursion from a level may reach and still belong to it: the level's
    range widened by ``tol``, up to the middle of the gap to its neighbours."""
    lo, hi = lower - tol, upper + tol
    if lower.size > 1:
        middle = 0.5 * (upper[:-1] + lower[1:])
        hi[:-1] = np.minimum(hi[:-1], middle)
        lo[1:] = np.maximum(lo[1:], middle)
    return lo, hi


def _assign(x: np.ndarray, lower: np.ndarray, upper: np.ndarray, lo: np.ndarray,
            hi: np.ndarray, min_samples: int) -> np.ndarray:
    """Level index of every sample of the smoothed channel ``x`` (-1: between levels).

    A sample inside a level's range [``lower``, ``upper``] belongs to it. A run of samples
    outside every range belongs to the level it leaves when it returns to that level (or
    the record ends) without leaving the acceptance [``lo``, ``hi``]: drift; a run that
    moves from one level to another is a set-point change. A level held for fewer than
    ``min_samples`` samples in a row is passed through (a ramp), not held.
    """
    index = np.full(x.size, -1, dtype=np.int64)
    if lower.size == 0 or x.size == 0:
        return index
    where = np.clip(np.searchsorted(lower, x, side="right") - 1, 0, lower.size - 1)
    inside = (x >= lower[where]) & (x <= upper[where])
    index[inside] = where[inside]
    starts, stops = run_bounds(inside)
    starts, stops = starts[~inside[starts]], stops[~inside[starts]]
    if starts.size:
        before = np.where(starts > 0, index[np.maximum(starts - 1, 0)], -1)
        after = np.where(stops < x.size, index[np.minimum(stops, x.size - 1)], -1)
        level = np.where(before >= 0, before, after)
        same = (level >= 0) & ((before == after) | (before < 0) | (after < 0))
        run = np.repeat(np.arange(starts.size), stops - starts)
        rows = np.flatnonzero(~inside)
        candidate = np.maximum(level[run], 0)
        near = (x[rows] >= lo[candidate]) & (x[rows] <= hi[candidate])
        whole = np.minimum.reduceat(near, np.r_[0, np.cumsum(stops - starts)[:-1]])
        ok = (same & whole)[run]
        index[rows[ok]] = level[run][ok]
    starts, stops = run_bounds(index)
    short = (stops - starts < min_samples) & (index[starts] >= 0)
    index[np.repeat(short, stops - starts)] = -1
    return index

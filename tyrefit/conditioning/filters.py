"""Signal helpers: moving averages, rolling ranges, zero-phase low-pass, outlier masks.

All functions take 1-D float64 arrays (or a frame plus segment labels) and work
segment by segment where crossing a segment boundary would smear one held condition
into the next.

Outliers (:func:`judge_outliers`) are judged channel by channel, on the channels asked
for only, after the once-per-revolution ripple of the wheel is taken out
(:func:`spin_phase`, :func:`remove_ripple`); a channel carrying noise only
(:func:`noise_only`) is not judged at all — a Hampel test on pure noise flags noise.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd
from scipy import ndimage, signal

from tyrefit.errors import InputError

#: 1.4826 · MAD estimates the standard deviation of normally distributed data
MAD_TO_SIGMA = 1.4826


def window_samples(seconds: float, dt: float) -> int:
    """Number of samples in a window of ``seconds`` at time step ``dt`` (at least 1)."""
    return max(1, round(seconds / dt))


def moving_average(x: np.ndarray, n: int) -> np.ndarray:
    """Centred moving average over ``n`` samples (edges: nearest value repeated)."""
    if n <= 1:
        return np.asarray(x, dtype=np.float64)
    return ndimage.uniform_filter1d(np.asarray(x, dtype=np.float64), size=n, mode="nearest")


def rolling_range(x: np.ndarray, n: int) -> np.ndarray:
    """max − min over a centred window of ``n`` samples."""
    x = np.asarray(x, dtype=np.float64)
    if n <= 1:
        return np.zeros_like(x)
    return (ndimage.maximum_filter1d(x, size=n, mode="nearest")
            - ndimage.minimum_filter1d(x, size=n, mode="nearest"))


def run_bounds(labels: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Start and stop (exclusive) indices of the runs of equal consecutive labels."""
    labels = np.asarray(labels)
    if labels.size == 0:
        return np.empty(0, dtype=np.int64), np.empty(0, dtype=np.int64)
    change = np.flatnonzero(labels[1:] != labels[:-1]) + 1
    starts = np.concatenate([[0], change])
    stops = np.concatenate([change, [labels.size]])
    return starts, stops


def segment_median(x: np.ndarray, labels: np.ndarray, stride: int = 4) -> np.ndarray:
    """Median of ``x`` per segment label, broadcast back to every row.

    Estimated from every ``stride``-th sample (a scale estimate does not need all of
    them); segments shorter than ``stride`` use all their samples.
    """
    sample = pd.Series(x[::stride]).groupby(labels[::stride]).median()
    per_label = np.full(int(labels.max()) + 1 if labels.size else 0, np.nan)
    per_label[sample.index.to_numpy()] = sample.to_numpy()
    missing = np.flatnonzero(np.isnan(per_label))
    if missing.size:
        full = pd.Series(x).groupby(labels).median()
        per_label[missing] = full.reindex(missing).to_numpy()
    return per_label[labels]


def lowpass(
    data: pd.DataFrame,
    channels: list[str],
    labels: np.ndarray,
    *,
    cutoff_hz: float,
    sample_rate: float,
    order: int = 4,
) -> tuple[pd.DataFrame, int]:
    """Zero-phase Butterworth low-pass (forward-backward, ``sosfiltfilt``) per segment.

    ``labels``: segment id per row; each contiguous run is filtered on its own so a load
    change does not leak into the neighbouring segments. Returns the filtered copy and
    the number of runs too short to filter (left as they were).
    """
    if not 0.0 < cutoff_hz < 0.5 * sample_rate:
        raise InputError(
            f"low-pass cutoff {cutoff_hz:g} Hz is outside (0, {0.5 * sample_rate:g}) Hz",
            hint="the cutoff must lie below half the sample rate")
    sos = signal.butter(order, cutoff_hz, btype="low", fs=sample_rate, output="sos")
    min_length = 3 * (2 * sos.shape[0] + 1)
    out = data.copy()
    starts, stops = run_bounds(labels)
    long_enough = (stops - starts) > min_length
    for name in channels:
        column = out[name].to_numpy(dtype=np.float64, copy=True)
        for start, stop in zip(starts[long_enough], stops[long_enough], strict=True):
            column[start:stop] = signal.sosfiltfilt(sos, column[start:stop])
        out[name] = column
    return out, int(np.count_nonzero(~long_enough))


#: a time step over this many sample steps is a gap: the outlier test does not look
#: across it
GAP_STEPS = 3.0
#: the local scale of the outlier test: a running median over this many Hampel windows
LOCAL_SCALE_WINDOWS = 15


def running_median(x: np.ndarray, n: int, points: int = 25) -> np.ndarray:
    """Centred running median of ``x`` over about ``n`` samples, estimated from every
    ``n // points``-th sample (a scale needs no more) and held between them."""
    x = np.asarray(x, dtype=np.float64)
    stride = max(1, n // points)
    thin = ndimage.median_filter(x[::stride], size=max(1, n // stride) | 1, mode="nearest")
    return np.repeat(thin, stride)[:x.size]


def outlier_mask(
    data: pd.DataFrame,
    channels: list[str],
    labels: np.ndarray,
    *,
    window: int,
    threshold: float = 5.0,
) -> np.ndarray:
    """Rows where any channel departs from its running median by > ``threshold`` σ.

    Hampel-type identifier: the residual is taken from a centred running median over
    ``window`` samples (one spike does not move the median of its neighbours, so only
    the spike is flagged); σ is estimated per segment as 1.4826 · median(|x − q|), with
    q a Savitzky–Golay quadratic over the same window — a running median's own residual
    is zero on a steep ramp and would understate the noise — or, if larger (a quantised
    signal has a MAD of zero), as 1.2533 · mean |x − q|. σ is floored at 1 % of the
    channel's robust range: lab signals are low-passed, so their residuals understate
    the noise and, without the floor, every curved stretch of a clean sweep would be
    flagged (a glitch worth removing is larger than that). σ is at least the local
    scale of the running median's residual (a running median over
    :data:`LOCAL_SCALE_WINDOWS` windows). A flagged sample must also depart from the
    line through its two neighbours by ``threshold`` times the local scale of that
    departure: so the peaks of an oscillation sampled a few times per period (ripple
    left over at 50 Hz) are not glitches. Samples within half a window of a run's ends
    (``labels`` runs: segments, or the samples between time gaps) are not judged.
    Returns a boolean mask.
    """
    mask = np.zeros(data.shape[0], dtype=bool)
    length = max(5, window | 1)
    if data.shape[0] <= length:
        return mask
    for name in channels:
        x = data[name].to_numpy(dtype=np.float64)
        spike = np.abs(x - ndimage.median_filter(x, size=length, mode="nearest"))
        noise = np.abs(x - signal.savgol_filter(x, length, 2, mode="interp"))
        # 1.4826 MAD, or for quantised signals (MAD 0) the mean absolute residual
        clipped = np.minimum(noise, np.percentile(_thin(noise), 99.0))
        mean_abs = (np.bincount(labels, weights=clipped)
                    / np.maximum(np.bincount(labels), 1))[labels]
        sigma = np.maximum(MAD_TO_SIGMA * segment_median(noise, labels), 1.2533 * mean_abs)
        # a low-passed signal's quadratic residual understates the scale of the running
        # median's own residual (the spike's measure), and ripple left over from the
        # harmonic fit swells and fades with the load: take the larger of the two, the
        # latter as a running median over LOCAL_SCALE_WINDOWS windows
        sigma = np.maximum(sigma, MAD_TO_SIGMA * running_median(
            spike, LOCAL_SCALE_WINDOWS * length))
        lo, hi = np.percentile(_thin(x), [0.5, 99.5])
        floor = max(1e-2 * float(hi - lo), 1e-9 * max(1.0, float(np.max(np.abs(x)))))
        # a glitch also departs from the line through its two neighbours; a peak of an
        # oscillation the window cannot resolve (ripple at a few samples per period)
        # does not, by much more than its neighbours do
        kink = np.abs(x - 0.5 * (np.r_[x[:1], x[:-1]] + np.r_[x[1:], x[-1:]]))
        kink_sigma = MAD_TO_SIGMA * running_median(kink, LOCAL_SCALE_WINDOWS * length)
        mask |= (spike > threshold * np.maximum(sigma, floor)) & (
            kink > threshold * np.maximum(kink_sigma, 0.5 * floor))
    # the running median of the first and last samples of a run (a segment, or the
    # samples between two time gaps) mixes in another run: no verdict there
    starts, stops = run_bounds(labels)
    edge = np.zeros(mask.size + 1, dtype=np.int64)
    half = length // 2
    for bounds in (starts, stops - half):
        np.add.at(edge, np.clip(bounds, 0, mask.size), 1)
        np.add.at(edge, np.clip(bounds + half, 0, mask.size), -1)
    return mask & (np.cumsum(edge)[:-1] == 0)


#: harmonics of the wheel spin removed before the outlier test, and the length of the
#: running fit of their amplitudes [revolutions]
RIPPLE_HARMONICS = 2
RIPPLE_REVOLUTIONS = 4.0
#: a channel whose smoothed spread (5th..95th percentile over ``NOISE_SMOOTH_TIME``) is
#: below this many noise σ carries noise only
NOISE_ONLY_RATIO = 4.0
NOISE_SMOOTH_TIME = 0.5


def spin_phase(data: pd.DataFrame, t: np.ndarray) -> tuple[np.ndarray, str] | None:
    """Wheel rotation angle [rad] per row and where the spin speed came from: ``omega``,
    else ``vx / rl``, else ``vx / re``; None without any of them. Time gaps longer than
    five sample steps add no rotation (the phase is lost across them anyway)."""
    if "omega" in data.columns:
        w, source = np.abs(data["omega"].to_numpy(dtype=np.float64)), "omega"
    else:
        radius = next((r for r in ("rl", "re") if r in data.columns), None)
        if radius is None or "vx" not in data.columns:
            return None
        r = data[radius].to_numpy(dtype=np.float64)
        with np.errstate(divide="ignore", invalid="ignore"):
            w = np.where(r > 0.05, np.abs(data["vx"].to_numpy(dtype=np.float64)) / r, 0.0)
        source = f"vx/{radius}"
    w = np.where(np.isfinite(w), w, 0.0)
    step = np.diff(t, prepend=t[0]) if t.size else t
    dt = float(np.median(step[1:])) if t.size > 1 else 1.0
    step = np.where((step > 0) & (step <= 5.0 * dt), step, 0.0)
    return np.cumsum(w * step), source


def spin_frequency(phase: np.ndarray, t: np.ndarray) -> float:
    """Median wheel spin frequency [Hz] of the rows where the wheel turns (NaN if never)."""
    if phase.size < 3:
        return float("nan")
    with np.errstate(divide="ignore", invalid="ignore"):
        f = _thin(np.gradient(phase, t)) / (2.0 * np.pi)
    turning = f[np.isfinite(f) & (f > 0.05)]
    return float(np.median(turning)) if turning.size else float("nan")


#: samples a scale estimate (median, percentile) is taken from at most
SCALE_SAMPLES = 200_000


def _thin(x: np.ndarray) -> np.ndarray:
    """Every k-th sample of ``x``, at most :data:`SCALE_SAMPLES` of them."""
    return x[::max(1, x.size // SCALE_SAMPLES)]


def ripple_basis(phase: np.ndarray, harmonics: int = RIPPLE_HARMONICS
                 ) -> list[tuple[np.ndarray, np.ndarray]]:
    """(cos kφ, sin kφ) for k = 1..``harmonics`` (computed once for every channel)."""
    c1, s1 = np.cos(phase), np.sin(phase)
    basis = [(c1, s1)]
    for _ in range(2, harmonics + 1):
        c, s = basis[-1]
        basis.append((c * c1 - s * s1, s * c1 + c * s1))
    return basis


def remove_ripple(x: np.ndarray, basis: list[tuple[np.ndarray, np.ndarray]],
                  spin_hz: float, rate: float, *,
                  revolutions: float = RIPPLE_REVOLUTIONS) -> np.ndarray:
    """``x`` without its once-per-revolution ripple (harmonics 1..``harmonics``).

    The slow signal is a centred moving average over one revolution (its zeros lie on
    the spin frequency ``spin_hz`` [Hz] and its harmonics); on the rest, clipped at 4 σ
    so a glitch does not shape the ripple, the amplitudes of cos kφ and sin kφ
    (``basis``: :func:`ripple_basis`) are fitted over a running window of
    ``revolutions`` wheel turns (sample rate ``rate`` [Hz]), and the
    fitted ripple is subtracted.
    """
    x = np.asarray(x, dtype=np.float64)
    if not (np.isfinite(spin_hz) and 0.0 < spin_hz < 0.5 * rate) or x.size < 30:
        return x
    rest = x - moving_average(x, window_samples(1.0 / spin_hz, 1.0 / rate))
    scale = MAD_TO_SIGMA * float(np.median(np.abs(_thin(rest))))
    if scale > 0.0:
        np.clip(rest, -4.0 * scale, 4.0 * scale, out=rest)
    n = window_samples(revolutions / spin_hz, 1.0 / rate)
    out = x.copy()
    for c, s in basis:
        for b in (c, s):   # local least squares: sum(r b) / sum(b b), exact at the ends
            out -= _window_sum(rest * b, n) / np.maximum(_window_sum(b * b, n), 1e-9) * b
    return out


def _window_sum(x: np.ndarray, n: int) -> np.ndarray:
    """Centred running mean over ``n`` samples with zeros beyond the ends."""
    return ndimage.uniform_filter1d(x, size=n, mode="constant")


def noise_sigma(x: np.ndarray) -> float:
    """Noise σ of ``x`` from its sample-to-sample differences (robust; quantised
    signals fall back on the mean absolute difference)."""
    d = _thin(np.abs(np.diff(np.asarray(x, dtype=np.float64))))
    if d.size == 0:
        return 0.0
    sigma = MAD_TO_SIGMA * float(np.median(d))
    if sigma == 0.0:
        sigma = 1.2533 * float(np.mean(d))
    return sigma / np.sqrt(2.0)


def noise_only(x: np.ndarray, dt: float) -> tuple[bool, float, float]:
    """Whether ``x`` carries noise only: (verdict, spread of the smoothed signal, noise σ).

    The spread is the 5th..95th percentile range of ``x`` averaged over
    :data:`NOISE_SMOOTH_TIME`; noise only when it is below :data:`NOISE_ONLY_RATIO` σ.
    """
    sigma = noise_sigma(x)
    smooth = moving_average(x, window_samples(NOISE_SMOOTH_TIME, dt))
    lo, hi = np.percentile(_thin(smooth), [5.0, 95.0])
    spread = float(hi - lo)
    return spread < NOISE_ONLY_RATIO * sigma, spread, sigma


@dataclass(frozen=True)
class OutlierJudgement:
    """Outliers per channel: ``masks`` (rows flagged, per judged channel), ``skipped``
    (channel → why it was not judged), ``ripple`` (where the spin speed came from, empty
    if the ripple was not removed) and ``spin_hz`` [Hz]."""

    masks: dict[str, np.ndarray] = field(default_factory=dict)
    skipped: dict[str, str] = field(default_factory=dict)
    ripple: str = ""
    spin_hz: float = float("nan")

    def any(self, n: int) -> np.ndarray:
        """Rows flagged in any judged channel (``n`` rows)."""
        mask = np.zeros(n, dtype=bool)
        for m in self.masks.values():
            mask |= m
        return mask


def judge_outliers(
    data: pd.DataFrame,
    channels: list[str],
    labels: np.ndarray,
    t: np.ndarray,
    *,
    window: int,
    threshold: float,
) -> OutlierJudgement:
    """Judge ``channels`` of ``data`` for outliers one by one (see the module doc):
    ripple at the wheel spin removed, noise-only channels skipped, then the Hampel test
    of :func:`outlier_mask` per segment (``labels``) at ``threshold`` σ."""
    dt = float(np.median(np.diff(t))) if t.size > 1 else 1.0
    found = spin_phase(data, t)
    phase, source = found if found is not None else (None, "")
    spin = spin_frequency(phase, t) if phase is not None else float("nan")
    basis = ripple_basis(phase) if phase is not None and np.isfinite(spin) else None
    masks: dict[str, np.ndarray] = {}
    skipped: dict[str, str] = {}
    gap = np.r_[False, np.diff(t) > GAP_STEPS * dt]
    runs = np.cumsum(gap | np.r_[False, np.diff(labels) != 0])
    for name in channels:
        x = data[name].to_numpy(dtype=np.float64)
        if basis is not None:
            x = remove_ripple(x, basis, spin, 1.0 / dt)
        only_noise, spread, sigma = noise_only(x, dt)
        if only_noise:
            skipped[name] = (f"noise only (spread {spread:.3g} below {NOISE_ONLY_RATIO:g} "
                             f"x noise sigma {sigma:.3g})")
            continue
        masks[name] = outlier_mask(pd.DataFrame({name: x}), [name], runs, window=window,
                                   threshold=threshold)
    return OutlierJudgement(masks, skipped, source if np.isfinite(spin) else "", spin)

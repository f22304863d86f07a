"""The measurement chain of a virtual rig: what the sensors and the data system do.

Applied to the true channels of a run, in this order (each step can be switched off in
the rig file's ``[measurement]`` tables):

1. **crosstalk** — ``measured[target] += k * true[source]`` for every entry
   ``crosstalk.<target>.<source> = k`` (load-cell cross-axis sensitivity, e.g. a small
   share of ``fz`` seen by the ``fx`` bridge);
2. **offset** — a constant zero error per channel (``offset.<channel>``, in the
   channel's unit, e.g. ``"5 N"``);
3. **noise** — Gaussian white noise with standard deviation ``noise.<channel>``, drawn
   from ``numpy.random.default_rng(seed)`` in a fixed channel order, so the same seed
   gives the same file;
4. **low-pass filter** — a Butterworth filter of order ``filter_order`` and cut-off
   ``filter_cutoff`` run forwards and backwards (``scipy.signal.sosfiltfilt``): zero
   phase, so it adds no lag. It runs over each programme step on its own, so a jump in
   the set points between steps is not smeared into its neighbours;
5. **quantisation** — rounding to ``resolution.<channel>`` (the recorded resolution).

Everything is in the internal frame (ISO-W, SI). Which channels are sensed is
:data:`MEASURED_CHANNELS`; the slips are then computed from the measured kinematics
(:mod:`tyrefit.rig.kinematics`), like a lab does.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace

import numpy as np
from scipy import signal

from tyrefit.rig.realism import Realism

#: channels the rig's sensors deliver (forces, moments, radius, spin, speed, angles, p)
MEASURED_CHANNELS = ("fx", "fy", "fz", "mx", "my", "mz", "rl", "omega", "vs", "alpha",
                     "gamma", "p")


@dataclass(frozen=True)
class MeasurementSettings:
    """Sampling and sensor settings of a rig (SI units).

    ``sample_rate`` [Hz]; ``filter_cutoff`` [Hz] (0: no filter); ``filter_order`` of the
    Butterworth low-pass; ``moment_reference`` ``"contact"`` (moments about the contact
    centre C) or ``"wheel_centre"`` (about the wheel centre, forces as the spindle sees
    them); ``seed`` of the noise; per-channel ``noise`` (standard deviation), ``offset``
    and ``resolution`` (quantisation step) in SI; ``crosstalk[target][source]`` [-];
    ``realism``: the lab-realism effects (:mod:`tyrefit.rig.realism`; None: none).
    """

    sample_rate: float = 100.0
    filter_cutoff: float = 0.0
    filter_order: int = 4
    moment_reference: str = "contact"
    seed: int = 0
    noise: Mapping[str, float] = field(default_factory=dict)
    offset: Mapping[str, float] = field(default_factory=dict)
    resolution: Mapping[str, float] = field(default_factory=dict)
    crosstalk: Mapping[str, Mapping[str, float]] = field(default_factory=dict)
    realism: Realism | None = None

    def ideal(self) -> MeasurementSettings:
        """The same sampling with perfect sensors (no crosstalk, offset, noise, filter,
        quantisation); the lab-realism effects stay as set."""
        return replace(self, filter_cutoff=0.0, noise={}, offset={}, resolution={},
                       crosstalk={})

    @property
    def is_ideal(self) -> bool:
        return not (self.filter_cutoff or any(self.noise.values())
                    or any(self.offset.values()) or any(self.resolution.values())
                    or any(v for t in self.crosstalk.values() for v in t.values()))


def measure(
    true: Mapping[str, np.ndarray],
    settings: MeasurementSettings,
    segments: np.ndarray,
    *,
    seed: int | None = None,
) -> dict[str, np.ndarray]:
    """Apply the measurement chain to the ``true`` channels (1-D arrays, one per channel).

    ``segments`` [-]: an integer label per sample; the filter runs within runs of equal
    labels (the programme steps). ``seed`` overrides ``settings.seed``. Channels not in
    ``true`` are ignored; the result has the same keys as ``true``.
    """
    if settings.is_ideal:
        return {name: np.asarray(values, dtype=np.float64) for name, values in true.items()}
    rng = np.random.default_rng(settings.seed if seed is None else seed)
    out = {name: np.array(values, dtype=np.float64) for name, values in true.items()}
    for target, sources in settings.crosstalk.items():
        if target in out:
            for source, k in sources.items():
                if source in true and k:
                    out[target] += k * np.asarray(true[source], dtype=np.float64)
    for name in sorted(out):
        if settings.offset.get(name):
            out[name] += settings.offset[name]
    n = len(segments)
    for name in MEASURED_CHANNELS:
        sd = settings.noise.get(name, 0.0)
        if name in out and sd:
            out[name] += sd * rng.standard_normal(n)
    if settings.filter_cutoff and out:
        names = list(out)
        filtered = lowpass_segments(np.vstack([out[k] for k in names]), segments,
                                    settings.sample_rate, settings.filter_cutoff,
                                    settings.filter_order)
        out.update(zip(names, filtered, strict=True))
    for name, step in settings.resolution.items():
        if name in out and step:
            out[name] = quantise(out[name], step)
    return out


def quantise(x: np.ndarray, step: float) -> np.ndarray:
    """Round ``x`` to the nearest multiple of ``step`` (same unit as ``x``)."""
    return np.round(x / step) * step


def lowpass_sos(sample_rate: float, cutoff: float, order: int) -> np.ndarray:
    """Second-order sections of a Butterworth low-pass [Hz, Hz, -]."""
    return signal.butter(order, cutoff, btype="low", fs=sample_rate, output="sos")


def lowpass_segments(
    x: np.ndarray, segments: np.ndarray, sample_rate: float, cutoff: float, order: int
) -> np.ndarray:
    """Zero-phase low-pass of the rows of ``x`` (channels × samples) within each segment.

    Segments of equal length are filtered together in one call; segments too short to
    pad are left as they are (they have no frequency content below the cut-off to keep).
    """
    sos = lowpass_sos(sample_rate, cutoff, order)
    padlen = 3 * (2 * len(sos) + 1)
    out = np.array(x, dtype=np.float64, copy=True)
    starts, lengths = segment_bounds(segments)
    for length in np.unique(lengths):
        if length <= 2:
            continue
        first = starts[lengths == length]
        index = first[:, None] + np.arange(length)[None, :]
        block = out[:, index]  # channels × segments × length
        out[:, index] = signal.sosfiltfilt(sos, block, axis=-1,
                                           padlen=min(padlen, int(length) - 1))
    return out


def segment_bounds(segments: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Start index and length of every run of equal labels in ``segments``."""
    segments = np.asarray(segments)
    if segments.size == 0:
        return np.zeros(0, dtype=int), np.zeros(0, dtype=int)
    change = np.flatnonzero(np.diff(segments) != 0) + 1
    starts = np.concatenate(([0], change))
    ends = np.concatenate((change, [segments.size]))
    return starts, ends - starts

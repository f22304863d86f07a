"""The points a fit uses: conditioned measurements in the native frame.

:class:`FitData` wraps one DataFrame with glossary columns (ISO-W, SI) plus
``segment`` (int id) and ``segment_class`` (``alpha_sweep``, ``kappa_sweep``,
``combined``, ``free_rolling``, ...), as :mod:`tyrefit.conditioning` produces them.
Several files are concatenated with distinct segment ids.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
import pandas as pd

from tyrefit.conditioning.binning import Binning, rebin
from tyrefit.conditioning.dynamics import Dynamics
from tyrefit.conventions import INPUT_CHANNELS
from tyrefit.errors import FitError
from tyrefit.fit.plan import Selector

#: column of the file index of every row when several files are fitted together
FILE_COLUMN = "file"
#: held-level channels: a parameter whose term needs one is free only with >= 2 held
#: levels of it (>= 3 for a quadratic term) in the stage's data
HELD_CHANNELS = ("fz", "gamma", "p", "vx")
#: slip channels: the smallest span [SI] of |values| that excites a term of them
SLIP_SPAN = {"kappa": 0.02, "alpha": np.radians(2.0), "phit": 0.05}


@dataclass(frozen=True)
class FitData:
    """Conditioned points for fitting (see module docstring)."""

    frame: pd.DataFrame
    sources: tuple[Mapping[str, Any], ...] = ()
    metadata: Mapping[str, Any] = field(default_factory=dict)
    series: pd.DataFrame | None = None
    segments: pd.DataFrame | None = None
    binning: Binning | None = None

    def __post_init__(self) -> None:
        missing = [c for c in ("segment", "segment_class") if c not in self.frame]
        if missing:
            raise FitError(f"fit data lack the column '{missing[0]}'",
                           hint="condition the measurements first (tyrefit.conditioning)")
        if "fz" not in self.frame:
            raise FitError("fit data have no 'fz' channel")

    @classmethod
    def from_conditioned(cls, conditioned, series=None, source: Mapping[str, Any] | None
                         = None, dynamics: Dynamics | None = None) -> FitData:
        """From :class:`tyrefit.conditioning.ConditionedData` (binned or not); ``series``
        is the unbinned conditioning of the same file, for transient fits; ``dynamics``
        its mode (:func:`tyrefit.conditioning.dynamics.detect_dynamics`), kept in the
        metadata as ``mode``."""
        opts = conditioned.options
        metadata = dict(conditioned.measurement.metadata)
        if dynamics is not None:
            metadata["mode"] = dynamics.mode
        binned = opts.get("points_per_curve") or opts.get("average_passes")
        binning = (Binning(points_per_curve=int(opts.get("points_per_curve") or 50),
                           average_passes=bool(opts.get("average_passes")),
                           dt=1.0 / conditioned.sample_rate) if binned else None)
        return cls(conditioned.data, (dict(source),) if source else (), metadata,
                   None if series is None else series.data,
                   None if series is None else series.segments, binning)

    def rebinned(self, **channels: np.ndarray) -> FitData:
        """A copy whose binned points come from the series with some channels replaced
        (for example de-lagged slips), binned as the original was."""
        if self.series is None or self.segments is None:
            raise FitError("no unbinned series to rebin")
        series = self.series.assign(**channels)
        frame = rebin(series, self.segments, self.binning) if self.binning else series
        return replace(self, frame=frame, series=series)

    @classmethod
    def concat(cls, parts: Iterable[FitData]) -> FitData:
        """Join several datasets, renumbering segments so that ids stay unique."""
        parts = list(parts)
        if not parts:
            raise FitError("no data to fit")
        if len(parts) == 1:
            return parts[0]
        frames, series, tables, sources, offset = [], [], [], [], 0
        meta: dict[str, Any] = {}
        for number, part in enumerate(parts):
            shift = offset
            frames.append(part.frame.assign(segment=part.frame["segment"].astype(int) + shift,
                                            **{FILE_COLUMN: number}))
            ids = [int(part.frame["segment"].max()) + 1 if len(part.frame) else 0]
            if part.series is not None and part.segments is not None:
                series.append(part.series.assign(
                    segment=part.series["segment"].astype(int) + shift,
                    **{FILE_COLUMN: number}))
                tables.append(part.segments.assign(id=part.segments["id"] + shift))
                ids.append(int(part.segments["id"].max()) + 1)
            offset = shift + max(ids)
            sources += list(part.sources)
            meta = {**part.metadata, **meta}
        whole = len(series) == len(parts)
        return cls(pd.concat(frames, ignore_index=True), tuple(sources), meta,
                   pd.concat(series, ignore_index=True) if whole else None,
                   pd.concat(tables, ignore_index=True) if whole else None,
                   parts[0].binning)

    def select(self, selector: Selector, channels: Iterable[str], *,
               series: bool = False) -> tuple[pd.DataFrame, str]:
        """Rows the selector admits that have finite values in ``channels``; from the
        unbinned time series when ``series`` (transient stages).

        Returns the rows and, when empty, the reason (which condition removed them).
        """
        if series and self.series is None:
            return self.frame.iloc[0:0], "the data hold no unbinned time series"
        f = self.series if series else self.frame
        if series and "t" not in f:
            return f.iloc[0:0], "the data have no time channel 't'"
        mask = np.ones(len(f), dtype=bool)
        reason = ""
        if selector.classes:
            mask &= f["segment_class"].isin(selector.classes).to_numpy()
            if not mask.any():
                found = sorted(set(f["segment_class"]))
                reason = (f"no segment of class {'/'.join(selector.classes)} "
                          f"(found: {', '.join(found) or 'none'})")
        for channel, limit in selector.abs_max.items():
            if channel not in f:
                continue
            before = mask.any()
            mask &= np.abs(f[channel].to_numpy()) <= limit
            if before and not mask.any():
                reason = f"no point with |{channel}| <= {limit:.4g}"
        for channel, limit in selector.abs_min.items():
            if channel not in f:
                reason = reason or f"the data have no '{channel}' channel"
                mask &= False
                continue
            before = mask.any()
            mask &= np.abs(f[channel].to_numpy()) >= limit
            if before and not mask.any():
                reason = f"no point with |{channel}| >= {limit:.4g}"
        for channel in channels:
            if channel not in f:
                return f.iloc[0:0], f"the data have no '{channel}' channel"
            before = mask.any()
            mask &= np.isfinite(f[channel].to_numpy())
            if before and not mask.any():
                reason = f"channel '{channel}' has no finite values there"
        rows = f.loc[mask]
        if series:
            return rows, reason
        if selector.max_points and len(rows) > selector.max_points:
            take = np.linspace(0, len(rows) - 1, selector.max_points).round().astype(int)
            rows = rows.iloc[take]
        return rows, reason


def held_levels(rows: pd.DataFrame, channel: str) -> np.ndarray:
    """The held level [SI] of every row for ``channel`` (NaN between levels): the
    conditioning's held-level column when the rows have it, else the channel's values
    (grouped like levels by :func:`~tyrefit.conditioning.levels.same_level_ids`)."""
    from tyrefit.conditioning.levels import LEVEL_COLUMNS

    column = LEVEL_COLUMNS.get(channel)
    if column in rows:
        return rows[column].to_numpy(dtype=float)
    if channel not in rows:
        return np.full(len(rows), np.nan)
    return rows[channel].to_numpy(dtype=float)


#: spring-rate ramps spanning this share of the largest load count as this many load
#: levels (a ramp excites load continuously: linear and quadratic load terms)
RAMP_SPAN = 0.3
RAMP_LEVELS = 3


def excitation(rows: pd.DataFrame) -> dict[str, float]:
    """What ``rows`` excite: the number of distinct held levels of each held channel
    (spring-rate ramps over a wide load range count as :data:`RAMP_LEVELS` load levels),
    and the span [SI] of each slip channel."""
    from tyrefit.conditioning.levels import same_level_ids

    out: dict[str, float] = {}
    for channel in HELD_CHANNELS:
        levels = held_levels(rows, channel) if len(rows) else np.empty(0)
        ids = same_level_ids(levels, channel) if levels.size else np.empty(0, dtype=int)
        out[channel] = float(np.unique(ids[ids >= 0]).size)
    if out.get("fz", 0.0) < RAMP_LEVELS and "segment_class" in rows and "fz" in rows:
        ramp = rows["fz"].to_numpy(dtype=float)[
            (rows["segment_class"] == "spring_rate").to_numpy()]
        if ramp.size and np.ptp(ramp) >= RAMP_SPAN * np.max(np.abs(rows["fz"])):
            out["fz"] = float(RAMP_LEVELS)  # a load ramp excites load continuously
    for channel in SLIP_SPAN:
        values = rows[channel].to_numpy(dtype=float) if channel in rows else np.empty(0)
        values = values[np.isfinite(values)]
        out[channel] = float(np.ptp(values)) if values.size else 0.0
    return out


def load_levels(rows: pd.DataFrame) -> np.ndarray:
    """An integer id per row for its held load level (one set point in several files is
    one level; rows between levels: their own group)."""
    if "fz" not in rows or not len(rows):
        return np.zeros(len(rows), dtype=np.int64)
    from tyrefit.conditioning.levels import same_level_ids

    _, ids = np.unique(same_level_ids(held_levels(rows, "fz"), "fz"), return_inverse=True)
    return ids.ravel()


def inputs_from(rows: pd.DataFrame) -> dict[str, np.ndarray]:
    """The model inputs present in ``rows`` (measured omega included when present)."""
    return {c: rows[c].to_numpy(dtype=float) for c in INPUT_CHANNELS if c in rows}

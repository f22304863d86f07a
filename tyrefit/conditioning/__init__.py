"""Conditioning: from a raw measurement to fit-ready, classified segments.

:func:`condition` runs, in order:

1. drop rows with missing values in the channels used (counted per segment);
2. detect the held levels of Fz, γ, p, V (:mod:`~tyrefit.conditioning.levels`);
3. split the run into segments and classify them (:mod:`~tyrefit.conditioning.segments`);
4. optionally remove outliers (Hampel, :func:`~tyrefit.conditioning.filters.outlier_mask`),
   load-cell offsets (:mod:`~tyrefit.conditioning.offsets`), and low-pass filter each
   segment with a zero-phase Butterworth filter;
5. keep the rows of kept segments and, if asked, bin the sweeps along slip with up and
   down passes averaged (:mod:`~tyrefit.conditioning.binning`).

The result, :class:`ConditionedData`, holds the conditioned rows (native frame plus
``segment``, ``segment_class`` and the held level of each level channel,
:data:`~tyrefit.conditioning.levels.LEVEL_COLUMNS`), the segment table with why each
segment was kept or dropped, the levels found, and writers for both;
:func:`~tyrefit.conditioning.nominals.suggest_nominals` reads nominal values from it,
:func:`~tyrefit.conditioning.dynamics.detect_dynamics` whether the run is steady or
transient, and :func:`~tyrefit.conditioning.binning.rebin` bins it again after a channel
changed (:class:`~tyrefit.conditioning.binning.Binning`). Which fit stages the data feed
is for the fit plans' selectors to say (:func:`tyrefit.fit.qualify.preview`).
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from tyrefit.conditioning.binning import bin_sweeps
from tyrefit.conditioning.filters import lowpass, outlier_mask
from tyrefit.conditioning.levels import (
    LEVEL_CHANNELS,
    LEVEL_COLUMNS,
    ChannelLevels,
    detect_levels,
    held_level_count,
)
from tyrefit.conditioning.nominals import suggest_nominals
from tyrefit.conditioning.offsets import OFFSET_CHANNELS, Offset, estimate_offsets
from tyrefit.conditioning.offsets import remove_offsets as subtract_offsets
from tyrefit.conditioning.segments import (
    SEGMENT_CLASSES,
    SegmentationSettings,
    segment_run,
)
from tyrefit.errors import InputError
from tyrefit.io.atomic import atomic_open
from tyrefit.io.measurements import Measurement, write_measurements

__all__ = [
    "LEVEL_COLUMNS",
    "SEGMENT_CLASSES",
    "ChannelLevels",
    "ConditionedData",
    "Offset",
    "SegmentationSettings",
    "condition",
    "held_level_count",
    "suggest_nominals",
]

#: channels whose missing values drop a row
USED_CHANNELS = ("t", "fz", "kappa", "alpha", "gamma", "p", "vx", "fx", "fy", "mx", "my",
                 "mz")
FORCE_CHANNELS = ("fz", "fx", "fy", "mx", "my", "mz")
FILTERED_CHANNELS = ("fz", "fx", "fy", "mx", "my", "mz", "alpha", "kappa", "gamma")


@dataclass(frozen=True)
class ConditionedData:
    """A conditioned measurement.

    ``data``: the conditioned rows (native frame; ``segment`` id, ``segment_class`` and
    ``fz_level``, ``gamma_level``, ``p_level``, ``vx_level``: the held level [SI] of the
    row's segment, NaN between levels; binned rows also ``n_avg`` and, per pass,
    ``pass``). ``segments``: one row
    per segment (id, class, start/stop time [s], row_start/row_stop in the source rows,
    n, n_dropped, n_outliers, levels of fz/gamma/p/vx [SI], slip ranges, kept, reason).
    ``levels``: the held levels per channel. ``offsets``: load-cell offsets removed.
    """

    data: pd.DataFrame
    segments: pd.DataFrame
    levels: dict[str, ChannelLevels]
    measurement: Measurement
    sample_rate: float
    options: dict[str, Any] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)
    offsets: dict[str, Offset] = field(default_factory=dict)

    def kept(self, *classes: str) -> pd.DataFrame:
        """Rows of the segment table that were kept (of ``classes`` if given)."""
        seg = self.segments.loc[self.segments["kept"]]
        return seg.loc[seg["class"].isin(classes)] if classes else seg

    def rows(self, segment_ids: list[int] | np.ndarray) -> pd.DataFrame:
        """The conditioned rows of the given segments."""
        return self.data.loc[self.data["segment"].isin(list(segment_ids))].reset_index(
            drop=True)

    def to_measurement(self) -> Measurement:
        """The conditioned rows as a :class:`Measurement` (options in the metadata)."""
        meta = {**self.measurement.metadata, "conditioning": self.options}
        return replace(self.measurement, data=self.data, metadata=meta,
                       notes=[*self.measurement.notes, *self.notes])

    def write_data(self, path: str | Path, *, to: str = "native",
                   overwrite: bool = False) -> Path:
        """Write the conditioned rows (native CSV/Parquet by extension, or ttc/tydex)."""
        return write_measurements(path, self.to_measurement(), to=to, overwrite=overwrite)

    def write_segments(self, path: str | Path, *, overwrite: bool = False) -> Path:
        """Write the segment table: ``.csv``, or ``.json`` with the levels as well."""
        path = Path(path)
        if path.suffix.lower() == ".json":
            text = json.dumps(self.summary(), indent=2) + "\n"
            with atomic_open(path, "w", overwrite=overwrite, encoding="utf-8") as fh:
                fh.write(text)
            return path
        with atomic_open(path, "w", overwrite=overwrite, encoding="utf-8",
                         newline="") as fh:
            self.segments.to_csv(fh, index=False, lineterminator="\n")
        return path

    def summary(self) -> dict[str, Any]:
        """Levels (SI values per level channel) and segments as plain Python."""
        return {
            "levels": {name: ([float(v) for v in self.levels[name].values]
                              if name in self.levels else []) for name in LEVEL_CHANNELS},
            "level_details": {name: lv.as_dict() for name, lv in self.levels.items()},
            "segments": [_plain_row(r) for r in self.segments.to_dict("records")],
            "offsets": {k: v.value for k, v in self.offsets.items()},
            "options": self.options,
        }


def condition(
    measurement: Measurement,
    *,
    tolerances: Mapping[str, float] | None = None,
    min_hold_time: float = 1.0,
    settings: SegmentationSettings | None = None,
    outliers: bool = True,
    outlier_threshold: float = 5.0,
    outlier_window: int = 7,
    remove_offsets: bool = False,
    offset_channels: tuple[str, ...] = OFFSET_CHANNELS,
    lowpass_hz: float | None = None,
    filter_order: int = 4,
    points_per_curve: int | None = None,
    average_passes: bool = False,
    include_dropped: bool = False,
    sample_rate: float | None = None,
) -> ConditionedData:
    """Detect levels, segment, classify and clean ``measurement`` (see the module doc).

    ``tolerances``: level tolerances [SI] by channel (fz, gamma, p, vx) overriding the
    defaults; ``min_hold_time`` [s]: shortest hold that makes a level. ``outliers``:
    Hampel filter at ``outlier_threshold`` σ over ``outlier_window`` samples. ``remove_offsets``:
    subtract load-cell offsets estimated at free rolling. ``lowpass_hz``: zero-phase
    low-pass cutoff [Hz] (None: off). ``points_per_curve`` / ``average_passes``: bin the
    sweeps (``average_passes`` alone bins at 50 points). ``include_dropped``: keep the
    rows of dropped segments in ``data``. ``sample_rate`` [Hz]: builds ``t`` when the
    measurement has none.
    """
    options = {k: v for k, v in locals().items() if k not in ("measurement", "settings")}
    options["tolerances"] = dict(tolerances or {})
    options["settings"] = (settings or SegmentationSettings()).__dict__.copy()
    notes: list[str] = []
    frame = _with_time(measurement, sample_rate, notes)
    _check_tolerances(tolerances)
    used = [c for c in USED_CHANNELS if c in frame.columns]
    finite = np.ones(frame.shape[0], dtype=bool)
    for name in used:
        finite &= np.isfinite(frame[name].to_numpy(dtype=np.float64))
    dropped_t = frame["t"].to_numpy()[~finite]
    source_rows = np.flatnonzero(finite)
    work = frame if finite.all() else select_rows(frame, finite)
    if work.shape[0] < 2:
        raise InputError("fewer than two rows with all channels present",
                         path=measurement.source,
                         hint="check the missing values reported when the file was read")
    if dropped_t.size:
        notes.append(f"{dropped_t.size} rows with missing values dropped")
    t = work["t"].to_numpy()
    dt = float(np.median(np.diff(t)))
    if not dt > 0:
        raise InputError("the time step is zero", path=measurement.source, column="t")
    rate = 1.0 / dt

    levels, index = _levels(work, dt, tolerances or {}, min_hold_time, notes)
    slips = {k: work[k].to_numpy() for k in ("alpha", "kappa", "gamma", "fx", "fz")
             if k in work}
    labels, table = segment_run(t, slips, index, {k: v.values for k, v in levels.items()},
                                settings)
    table = _map_rows(table, source_rows, frame.shape[0])
    table["n_dropped"] = _count_in(table, dropped_t)
    work = work.assign(segment=labels, segment_class=class_column(table, labels),
                       **level_columns(table, labels))

    keep = np.ones(work.shape[0], dtype=bool)
    n_outliers = np.zeros(len(table), dtype=np.int64)
    channels = [c for c in FORCE_CHANNELS if c in work.columns]
    if outliers and channels:
        mask = outlier_mask(work, channels, labels, window=outlier_window,
                            threshold=outlier_threshold)
        n_outliers = np.bincount(labels[mask], minlength=len(table))
        if mask.any():
            notes.append(f"{int(mask.sum())} outlier rows removed (Hampel, "
                         f"{outlier_threshold:g} sigma, {outlier_window} samples)")
        keep &= ~mask
    table.insert(table.columns.get_loc("n_dropped") + 1, "n_outliers", n_outliers)
    table["reason"] = [_annotate(r, d, o) for r, d, o in
                       zip(table["reason"], table["n_dropped"], n_outliers, strict=True)]
    if not include_dropped:
        keep &= table["kept"].to_numpy()[labels]
    if not keep.all():
        work = select_rows(work, keep)

    offsets: dict[str, Offset] = {}
    if remove_offsets:
        offsets = _offsets(work, table, offset_channels, notes)
        work = subtract_offsets(work, offsets)
    if lowpass_hz is not None:
        channels = [c for c in FILTERED_CHANNELS if c in work.columns]
        work, short = lowpass(work, channels, work["segment"].to_numpy(),
                              cutoff_hz=lowpass_hz, sample_rate=rate, order=filter_order)
        notes.append(f"low-pass {lowpass_hz:g} Hz (order {filter_order} Butterworth, "
                     "forward and backward: zero phase) per segment"
                     + (f"; {short} segments too short to filter" if short else ""))
    if points_per_curve is not None or average_passes:
        n_points = points_per_curve or 50
        work = bin_sweeps(work, table, points_per_curve=n_points,
                          average_passes=average_passes, dt=dt)
        notes.append(f"sweeps binned to {n_points} points per curve"
                     + (", up and down passes averaged" if average_passes else
                        ", each pass on its own"))
    counts = table.loc[table["kept"], "class"].value_counts()
    notes.append(f"{len(table)} segments, {int(table['kept'].sum())} kept ("
                 + ", ".join(f"{k} {v}" for k, v in counts.items()) + ")")
    return ConditionedData(data=work, segments=table, levels=levels,
                           measurement=measurement, sample_rate=rate, options=options,
                           notes=notes, offsets=offsets)


# --- internals ------------------------------------------------------------------------


def select_rows(frame: pd.DataFrame, mask: np.ndarray) -> pd.DataFrame:
    """The rows of ``frame`` where ``mask`` is True (column by column, new index)."""
    index = np.flatnonzero(mask)
    columns = {}
    for name in frame.columns:
        column = frame[name]
        if column.dtype.kind in "fiub":
            columns[name] = column.to_numpy()[index]
        else:
            columns[name] = column.take(index).reset_index(drop=True)
    return pd.DataFrame(columns, copy=False)


def level_columns(table: pd.DataFrame, labels: np.ndarray) -> dict[str, np.ndarray]:
    """The :data:`LEVEL_COLUMNS` of every row: its segment's held level [SI] of each
    level channel (NaN between levels, or without the channel)."""
    return {column: table[name].to_numpy(dtype=np.float64)[labels]
            for name, column in LEVEL_COLUMNS.items()}


def class_column(table: pd.DataFrame, labels: np.ndarray) -> pd.Categorical:
    """The ``segment_class`` column: the class of each row's segment (categorical)."""
    categories = list(SEGMENT_CLASSES)
    codes = np.array([categories.index(c) for c in table["class"]], dtype=np.int8)
    return pd.Categorical.from_codes(codes[labels], categories=categories)


def _with_time(measurement: Measurement, sample_rate: float | None,
               notes: list[str]) -> pd.DataFrame:
    frame = measurement.data
    if "t" in frame.columns:
        return frame
    if sample_rate is None:
        raise InputError("the measurement has no time channel 't'", path=measurement.source,
                         hint="conditioning works on time series; pass the sample rate "
                         "(sample_rate=..., --sample-rate) to number the rows")
    if not sample_rate > 0:
        raise InputError(f"sample rate must be positive, not {sample_rate:g}")
    notes.append(f"t = row / {sample_rate:g} Hz (no time channel)")
    return frame.assign(t=np.arange(frame.shape[0]) / sample_rate)


def _check_tolerances(tolerances: Mapping[str, float] | None) -> None:
    for name in tolerances or {}:
        if name not in LEVEL_CHANNELS:
            raise InputError(f"no level tolerance for '{name}'",
                             hint="level channels: " + ", ".join(LEVEL_CHANNELS))


def _levels(work: pd.DataFrame, dt: float, tolerances: Mapping[str, float],
            min_hold_time: float, notes: list[str]
            ) -> tuple[dict[str, ChannelLevels], dict[str, np.ndarray]]:
    levels: dict[str, ChannelLevels] = {}
    index: dict[str, np.ndarray] = {}
    for name in LEVEL_CHANNELS:
        if name not in work.columns:
            continue
        lv, idx = detect_levels(work[name].to_numpy(), dt, channel=name,
                                tolerance=tolerances.get(name),
                                min_hold_time=min_hold_time)
        levels[name], index[name] = lv, idx
        if len(lv) == 0:
            notes.append(f"{name}: no held level found (tolerance {lv.tolerance:.4g})")
    return levels, index


def _map_rows(table: pd.DataFrame, source_rows: np.ndarray, n_source: int) -> pd.DataFrame:
    """Row numbers of the segment table in the rows of the source measurement."""
    table = table.copy()
    starts = table["row_start"].to_numpy()
    stops = table["row_stop"].to_numpy()
    table["row_start"] = source_rows[starts]
    table["row_stop"] = np.where(stops < source_rows.size,
                                 source_rows[np.minimum(stops, source_rows.size - 1)],
                                 n_source)
    return table


def _count_in(table: pd.DataFrame, times: np.ndarray) -> np.ndarray:
    """How many of ``times`` fall into each segment's [start, stop)."""
    if times.size == 0:
        return np.zeros(len(table), dtype=np.int64)
    where = np.searchsorted(table["start"].to_numpy(), times, side="right") - 1
    inside = where >= 0
    return np.bincount(where[inside], minlength=len(table))


def _annotate(reason: str, dropped: int, outliers: int) -> str:
    extra = []
    if dropped:
        extra.append(f"{dropped} rows with missing values dropped")
    if outliers:
        extra.append(f"{outliers} outlier rows removed")
    return reason + ("; " + ", ".join(extra) if extra else "")


def _offsets(work: pd.DataFrame, table: pd.DataFrame, channels: tuple[str, ...],
             notes: list[str]) -> dict[str, Offset]:
    free_ids = table.loc[table["kept"] & (table["class"] == "free_rolling"), "id"]
    free = np.isin(work["segment"].to_numpy(), free_ids.to_numpy())
    loads = int(table.loc[table["id"].isin(free_ids), "fz"].dropna().round(6).nunique())
    offsets = estimate_offsets(work, free, load_levels=loads, channels=channels)
    if not offsets:
        notes.append(f"offsets not removed: free rolling at {loads} load level(s); an "
                     "offset cannot be told from the tyre's own residual force with "
                     "fewer than two")
    else:
        notes.append("load-cell offsets removed (free rolling extrapolated to zero load): "
                     + ", ".join(f"{k} {v.value:.4g}" for k, v in offsets.items()))
    return offsets


def _plain_row(row: dict[str, Any]) -> dict[str, Any]:
    out = {}
    for key, value in row.items():
        if isinstance(value, np.generic):
            value = value.item()
        if isinstance(value, float) and not np.isfinite(value):
            value = None
        out[str(key)] = value
    return out

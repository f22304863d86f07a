"""Conditioning: from a raw measurement to fit-ready, classified segments.

:func:`condition` runs, in order:

1. drop rows with missing values in the channels used (counted per segment); a slip
   ratio ``kappa`` that is zero throughout while ``sr`` varies is replaced by ``sr``;
2. detect the held levels of Fz, γ, p, V (:mod:`~tyrefit.conditioning.levels`);
3. split the run into segments and classify them (:mod:`~tyrefit.conditioning.segments`:
   warm-up and cold sweeps, spring-rate ramps, measurement sweeps, ...);
4. apply the user's selection (:mod:`~tyrefit.conditioning.selection`: time windows,
   segment ids, channel windows);
5. remove outliers, judged per channel on the channels asked for, after the wheel's
   once-per-revolution ripple is taken out
   (:func:`~tyrefit.conditioning.filters.judge_outliers`);
6. detect load-cell offsets (:mod:`~tyrefit.conditioning.offsets`: always reported,
   removed if asked), fit the spring-rate ramps (:mod:`~tyrefit.conditioning.ramps`:
   ``ConditionedData.vertical``), and low-pass filter each segment if asked;
7. keep the rows of kept segments and, if asked, bin the sweeps along slip with up and
   down passes averaged (:mod:`~tyrefit.conditioning.binning`).

Every rule says what it did, with counts, in ``notes``, in the segment table
(``n_dropped``, ``n_deselected``, ``n_outliers``, ``reason``) and in
:meth:`ConditionedData.summary` (``rules``).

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
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from tyrefit.conditioning.binning import bin_sweeps
from tyrefit.conditioning.filters import OutlierJudgement, judge_outliers, lowpass
from tyrefit.conditioning.levels import (
    LEVEL_CHANNELS,
    LEVEL_COLUMNS,
    ChannelLevels,
    detect_levels,
    held_level_count,
)
from tyrefit.conditioning.nominals import suggest_nominals
from tyrefit.conditioning.offsets import OFFSET_CHANNELS, Offset, detect_offsets
from tyrefit.conditioning.offsets import remove_offsets as subtract_offsets
from tyrefit.conditioning.ramps import SpringRate, spring_rate
from tyrefit.conditioning.segments import (
    SEGMENT_CLASSES,
    SegmentationSettings,
    segment_run,
)
from tyrefit.conditioning.selection import (
    Selection,
    apply_selection,
    check_drop,
    parse_selection,
)
from tyrefit.errors import InputError
from tyrefit.io.atomic import atomic_open
from tyrefit.io.formats import write_measurements
from tyrefit.io.measurement import Measurement

__all__ = [
    "LEVEL_COLUMNS",
    "SEGMENT_CLASSES",
    "ChannelLevels",
    "ConditionedData",
    "Offset",
    "SegmentationSettings",
    "Selection",
    "SpringRate",
    "condition",
    "held_level_count",
    "parse_selection",
    "spring_rate",
    "suggest_nominals",
]

#: the shortest time step [s] of a rig run (1 MHz); shorter ones are a unit mistake
MIN_TIME_STEP = 1e-6
#: channels whose missing values drop a row
USED_CHANNELS = ("t", "fz", "kappa", "alpha", "gamma", "p", "vx", "fx", "fy", "mx", "my",
                 "mz")
FORCE_CHANNELS = ("fz", "fx", "fy", "mx", "my", "mz")
FILTERED_CHANNELS = ("fz", "fx", "fy", "mx", "my", "mz", "alpha", "kappa", "gamma")
#: share of a channel's rows whose removal as outliers is a warning
OUTLIER_WARNING_SHARE = 0.02


@dataclass(frozen=True)
class ConditionedData:
    """A conditioned measurement.

    ``data``: the conditioned rows (native frame; ``segment`` id, ``segment_class`` and
    ``fz_level``, ``gamma_level``, ``p_level``, ``vx_level``: the held level [SI] of the
    row's segment, NaN between levels; binned rows also ``n_avg`` and, per pass,
    ``pass``). ``segments``: one row
    per segment (id, class, start/stop time [s], row_start/row_stop in the source rows,
    n, n_dropped, n_deselected, n_outliers, levels of fz/gamma/p/vx [SI], slip ranges,
    kept, reason). ``levels``: the held levels per channel. ``offsets``: load-cell offsets
    removed; ``detected_offsets``: those found (reported whether removed or not).
    ``vertical``: vertical stiffness and free radius from the spring-rate ramps
    (:func:`~tyrefit.conditioning.ramps.spring_rate`; None without ramps and RL).
    ``rules``: what each rule did, with counts (rows, outliers per channel, selection).
    """

    data: pd.DataFrame
    segments: pd.DataFrame
    levels: dict[str, ChannelLevels]
    measurement: Measurement
    sample_rate: float
    options: dict[str, Any] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)
    offsets: dict[str, Offset] = field(default_factory=dict)
    detected_offsets: dict[str, Offset] = field(default_factory=dict)
    vertical: SpringRate | None = None
    rules: dict[str, Any] = field(default_factory=dict)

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

    def binned(self, points_per_curve: int | None = None,
               average_passes: bool = False) -> ConditionedData:
        """These rows with the sweeps binned, as ``condition(...,
        points_per_curve=..., average_passes=...)`` gives them, without conditioning the
        measurement again (``average_passes`` alone bins at 50 points)."""
        if points_per_curve is None and not average_passes:
            return self
        n_points = points_per_curve or 50
        data = bin_sweeps(self.data, self.segments, points_per_curve=n_points,
                          average_passes=average_passes, dt=1.0 / self.sample_rate)
        options = {**self.options, "points_per_curve": points_per_curve,
                   "average_passes": average_passes}
        return replace(self, data=data, options=options,
                       notes=[*self.notes[:-1], _binning_note(n_points, average_passes),
                              *self.notes[-1:]])

    def summary(self) -> dict[str, Any]:
        """Levels (SI values per level channel) and segments as plain Python."""
        return {
            "levels": {name: ([float(v) for v in self.levels[name].values]
                              if name in self.levels else []) for name in LEVEL_CHANNELS},
            "level_details": {name: lv.as_dict() for name, lv in self.levels.items()},
            "segments": [_plain_row(r) for r in self.segments.to_dict("records")],
            "offsets": {k: v.value for k, v in self.offsets.items()},
            "detected_offsets": {k: {"value": v.value, "n": v.n, "terms": list(v.terms),
                                     "removed": k in self.offsets}
                                 for k, v in self.detected_offsets.items()},
            "vertical": self.vertical.as_dict() if self.vertical else None,
            "rules": self.rules,
            "notes": list(self.notes),
            "options": self.options,
        }


def condition(
    measurement: Measurement,
    *,
    tolerances: Mapping[str, float] | None = None,
    min_hold_time: float = 1.0,
    settings: SegmentationSettings | None = None,
    outliers: bool | float | str = True,
    outlier_threshold: float = 5.0,
    outlier_window: int = 7,
    outlier_channels: Sequence[str] | None = None,
    selection: Selection | None = None,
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
    True (Hampel at ``outlier_threshold`` σ over ``outlier_window`` samples), a number
    (that σ), or False / ``"off"``; ``outlier_channels``: the channels judged (default:
    the force and moment channels present; a fit passes the channels its stages fit).
    ``selection``: time windows, segment ids and channel windows
    (:class:`~tyrefit.conditioning.selection.Selection`). ``remove_offsets``: subtract
    the load-cell offsets estimated at free rolling (they are reported either way).
    ``lowpass_hz``: zero-phase low-pass cutoff [Hz] (None: off). ``points_per_curve`` /
    ``average_passes``: bin the sweeps (``average_passes`` alone bins at 50 points).
    ``include_dropped``: keep the rows of dropped segments in ``data``. ``sample_rate``
    [Hz]: builds ``t`` when the measurement has none.
    """
    sigma = _outlier_sigma(outliers, outlier_threshold)
    selection = selection or Selection()
    options = {k: v for k, v in locals().items()
               if k not in ("measurement", "settings", "selection", "sigma")}
    options["tolerances"] = dict(tolerances or {})
    options["settings"] = (settings or SegmentationSettings()).__dict__.copy()
    options["outlier_channels"] = list(outlier_channels) if outlier_channels else None
    options["offset_channels"] = list(offset_channels)
    options["selection"] = selection.as_dict()
    notes: list[str] = []
    rules: dict[str, Any] = {}
    frame = _with_time(measurement, sample_rate, notes)
    frame = _slip_ratio(frame, notes, rules)
    _check_tolerances(tolerances)
    if not 0.0 < min_hold_time < 1e4:
        raise InputError(f"the shortest hold must be a positive time in seconds, not "
                         f"{min_hold_time:g}", hint="e.g. --min-hold 1 (s)")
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
    if dt < MIN_TIME_STEP:
        raise InputError(f"the time step is {dt:.3g} s ({1 / dt:.3g} Hz): faster than any "
                         "rig records", path=measurement.source, column="t",
                         hint="check the unit of the time column (ms or us declared as s?)")
    rate = 1.0 / dt

    levels, index = _levels(work, dt, tolerances or {}, min_hold_time, notes)
    slips = {k: work[k].to_numpy() for k in ("alpha", "kappa", "gamma", "fx", "fz")
             if k in work}
    tread = tread_temperature(work)
    if tread is not None:
        slips["temp"] = tread
    labels, table = segment_run(t, slips, index, {k: v.values for k, v in levels.items()},
                                settings)
    table = _map_rows(table, source_rows, frame.shape[0])
    table["n_dropped"] = _count_in(table, dropped_t)

    check_drop(selection, len(table), source=measurement.source)
    chosen = apply_selection(work, selection, labels, len(table), source=measurement.source)
    table.insert(table.columns.get_loc("n_dropped") + 1, "n_deselected",
                 chosen.per_segment)
    if selection.drop:
        drop = table["id"].isin(selection.drop).to_numpy()
        table.loc[drop, "reason"] = [
            "dropped (--drop): " + r.removeprefix("kept: ").removeprefix("dropped: ")
            for r in table.loc[drop, "reason"]]
        table.loc[drop, "kept"] = False
    _selection_notes(selection, chosen, table, notes, rules)
    work = work.assign(segment=labels, segment_class=class_column(table, labels),
                       **level_columns(table, labels))

    in_kept = table["kept"].to_numpy()[labels] & chosen.rows
    keep = chosen.rows.copy()
    n_outliers = np.zeros(len(table), dtype=np.int64)
    if sigma is not None:
        channels = [c for c in (outlier_channels or FORCE_CHANNELS) if c in work.columns]
        judged = judge_outliers(work, channels, labels, t, window=outlier_window,
                                threshold=sigma)
        mask = judged.any(work.shape[0]) & chosen.rows
        n_outliers = np.bincount(labels[mask], minlength=len(table))
        _outlier_notes(judged, mask, in_kept, sigma, outlier_window, notes, rules)
        keep &= ~mask
    else:
        rules["outliers"] = {"sigma": None, "removed": 0, "channels": {}}
        notes.append("outliers: not judged (outliers off)")
    table.insert(table.columns.get_loc("n_deselected") + 1, "n_outliers", n_outliers)
    table["reason"] = [_annotate(r, d, x, o) for r, d, x, o in
                       zip(table["reason"], table["n_dropped"], table["n_deselected"],
                           n_outliers, strict=True)]
    rules["rows"] = _row_counts(frame.shape[0], dropped_t.size, chosen.rows, keep, in_kept,
                                table, labels)
    if not include_dropped:
        keep &= table["kept"].to_numpy()[labels]
    if not keep.all():
        work = select_rows(work, keep)

    detected = _offsets(work, table, offset_channels)
    offsets: dict[str, Offset] = {}
    if remove_offsets and detected and all(o.load_levels >= 2 for o in detected.values()):
        offsets = detected
        work = subtract_offsets(work, offsets)
    notes.append(_offset_note(detected, offsets, remove_offsets))
    result = ConditionedData(data=work, segments=table, levels=levels,
                             measurement=measurement, sample_rate=rate)
    vertical = spring_rate(result)
    if vertical is not None:
        notes.append(vertical.describe())
    elif (table["kept"] & (table["class"] == "spring_rate")).any():
        notes.append("spring-rate ramps found, but no vertical stiffness: "
                     + ("no rl channel" if "rl" not in work.columns else
                        "too few rows, or RL does not fall with the load"))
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
        notes.append(_binning_note(n_points, average_passes))
    notes.append(_segment_note(table))
    return replace(result, data=work, options=options, notes=notes, offsets=offsets,
                   detected_offsets=detected, vertical=vertical, rules=rules)


#: tread temperature channels (their mean is the tread temperature) [°C]
TREAD_PREFIX = "temp_surface"


def tread_temperature(frame: pd.DataFrame) -> np.ndarray | None:
    """Mean of the tread temperature channels (``temp_surface*``) per row [°C], or None."""
    names = [c for c in frame.columns if str(c).startswith(TREAD_PREFIX)]
    if not names:
        return None
    values = np.column_stack([frame[c].to_numpy(dtype=np.float64) for c in names])
    finite = np.isfinite(values)
    count = finite.sum(axis=1)
    total = np.where(finite, values, 0.0).sum(axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(count > 0, total / np.maximum(count, 1), np.nan)


# --- internals ------------------------------------------------------------------------


def _binning_note(n_points: int, average_passes: bool) -> str:
    return (f"sweeps binned to {n_points} points per curve"
            + (", up and down passes averaged" if average_passes else ", each pass on its own"))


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


def _annotate(reason: str, dropped: int, deselected: int, outliers: int) -> str:
    extra = []
    if dropped:
        extra.append(f"{dropped} rows with missing values dropped")
    if deselected:
        extra.append(f"{deselected} rows outside the selection")
    if outliers:
        extra.append(f"{outliers} outlier rows removed")
    return reason + ("; " + ", ".join(extra) if extra else "")


def _offsets(work: pd.DataFrame, table: pd.DataFrame,
             channels: tuple[str, ...]) -> dict[str, Offset]:
    """Offsets detected at free rolling and on the spring-rate ramps (zero slip)."""
    kept = table.loc[table["kept"]]
    free_ids = kept.loc[kept["class"] == "free_rolling", "id"].to_numpy()
    ramp_ids = kept.loc[kept["class"] == "spring_rate", "id"].to_numpy()
    segment = work["segment"].to_numpy()
    free = np.isin(segment, np.concatenate([free_ids, ramp_ids]))
    loads = int(kept.loc[kept["id"].isin(free_ids), "fz"].dropna().round(6).nunique())
    if ramp_ids.size and np.isin(segment, ramp_ids).any():
        loads = max(loads, 3)
    return detect_offsets(work, free, load_levels=loads, channels=channels)


def _offset_note(detected: dict[str, Offset], removed: dict[str, Offset],
                 asked: bool) -> str:
    if not detected:
        return "offsets: not detected (no free rolling kept)"
    units = {"fx": "N", "fy": "N", "fz": "N"}
    shown = ", ".join(f"{k} {v.value:.4g} {units.get(k, 'N*m')}" for k, v in detected.items())
    one_level = next(iter(detected.values())).load_levels < 2
    if removed:
        return ("load-cell offsets removed (free rolling extrapolated to zero load): "
                + shown)
    if one_level and asked:
        return ("offsets not removed: free rolling at 1 load level; an offset cannot be "
                "told from the tyre's own residual force with fewer than two (readings at "
                f"free rolling: {shown})")
    if one_level:
        return (f"offsets: readings at free rolling {shown} (one load level: offset and "
                "the tyre's own force together, not removable)")
    return (f"offsets at zero load (free rolling extrapolated): {shown} (not removed; "
            "--remove-offsets removes them)")


def _outlier_sigma(outliers: bool | float | str, threshold: float) -> float | None:
    """The σ of the outlier test, or None when outliers are off."""
    if isinstance(outliers, str):
        text = outliers.strip().lower()
        if text in ("off", "none", "no", "false"):
            return None
        if text in ("on", "yes", "true"):
            return float(threshold)
        try:
            outliers = float(text)
        except ValueError:
            raise InputError(f"cannot read outliers '{outliers}'",
                             hint="give 'off' or a threshold in sigma, e.g. 5") from None
    if outliers is True:
        return float(threshold)
    if outliers is False:
        return None
    value = float(outliers)
    if not value > 0:
        raise InputError(f"the outlier threshold must be positive, not {value:g} sigma",
                         hint="give 'off' or a threshold in sigma, e.g. 5")
    return value


def _slip_ratio(frame: pd.DataFrame, notes: list[str], rules: dict[str, Any]
                ) -> pd.DataFrame:
    """``kappa`` from ``sr`` when ``kappa`` is zero throughout and ``sr`` varies."""
    if "kappa" not in frame.columns or "sr" not in frame.columns:
        return frame
    kappa = frame["kappa"].to_numpy(dtype=np.float64)
    sr = frame["sr"].to_numpy(dtype=np.float64)
    finite_sr = sr[np.isfinite(sr)]
    if (np.any(np.abs(kappa[np.isfinite(kappa)]) > 1e-9) or finite_sr.size == 0
            or np.ptp(finite_sr) < 1e-3):
        return frame
    notes.append(f"kappa is zero throughout while sr varies ({finite_sr.min():.3f}.."
                 f"{finite_sr.max():.3f}): kappa taken from sr")
    rules["slip_ratio"] = "kappa from sr (kappa zero throughout)"
    return frame.assign(kappa=sr)


def _selection_notes(selection: Selection, chosen: Any, table: pd.DataFrame,
                     notes: list[str], rules: dict[str, Any]) -> None:
    rules["selection"] = {**selection.as_dict(), "rows_left_out": dict(chosen.left_out),
                          "segments_dropped": list(selection.drop)}
    for rule, count in chosen.left_out.items():
        what = ("outside --keep " + ", ".join(
            f"{'' if lo is None else f'{lo:g}'}:{'' if hi is None else f'{hi:g}'} s"
            for lo, hi in selection.keep)) if rule == "keep" else f"outside --{rule}"
        notes.append(f"selection: {count} rows {what}")
    if selection.drop:
        rows = int(table.loc[table["id"].isin(selection.drop), "n"].sum())
        notes.append(f"selection: segment(s) {', '.join(map(str, selection.drop))} dropped "
                     f"(--drop, {rows} rows)")


def _outlier_notes(judged: OutlierJudgement, mask: np.ndarray, in_kept: np.ndarray,
                   sigma: float, window: int, notes: list[str],
                   rules: dict[str, Any]) -> None:
    n_kept = int(np.count_nonzero(in_kept))
    counts = {name: int(np.count_nonzero(m & in_kept)) for name, m in judged.masks.items()}
    ripple = (f"ripple at {judged.spin_hz:.3g} Hz (spin from {judged.ripple}, 1st and 2nd "
              "harmonic) removed first" if judged.ripple else
              "no spin speed (omega, or vx with rl or re): ripple not removed")
    rules["outliers"] = {"sigma": sigma, "window": window,
                         "removed": int(np.count_nonzero(mask & in_kept)),
                         "removed_all_rows": int(np.count_nonzero(mask)),
                         "rows_judged": n_kept, "channels": counts,
                         "shares": {k: (v / n_kept if n_kept else 0.0)
                                    for k, v in counts.items()},
                         "not_judged": dict(judged.skipped), "ripple": judged.ripple,
                         "spin_hz": judged.spin_hz if judged.ripple else None}
    per_channel = ", ".join(f"{k} {v}" for k, v in counts.items()) or "none"
    notes.append(f"outliers (Hampel, {sigma:g} sigma, {window} samples; {ripple}): "
                 f"{int(np.count_nonzero(mask & in_kept))} of {n_kept} kept rows removed "
                 f"({per_channel})" + ("; not judged: " + "; ".join(
                     f"{k} {v}" for k, v in judged.skipped.items()) if judged.skipped
                     else ""))
    for name, count in counts.items():
        if n_kept and count > OUTLIER_WARNING_SHARE * n_kept:
            notes.append(f"WARNING outliers: {name} has {100 * count / n_kept:.1f} % of "
                         f"its rows removed ({count} of {n_kept}); check the channel, or "
                         "use --outliers off or a larger threshold")


def _row_counts(total: int, missing: int, selected: np.ndarray, keep: np.ndarray,
                in_kept: np.ndarray, table: pd.DataFrame, labels: np.ndarray
                ) -> dict[str, Any]:
    seg_kept = table["kept"].to_numpy()[labels]
    dropped = table.loc[~table["kept"]].groupby("class")["n"].sum()
    return {"total": int(total), "missing": int(missing),
            "deselected": int(np.count_nonzero(~selected)),
            "outliers": int(np.count_nonzero(in_kept & ~keep)),
            "in_dropped_segments": {str(k): int(v) for k, v in dropped.items()},
            "kept": int(np.count_nonzero(keep & seg_kept))}


def _segment_note(table: pd.DataFrame) -> str:
    kept = table.loc[table["kept"]]
    dropped = table.loc[~table["kept"]]
    counts = kept["class"].value_counts()
    text = (f"{len(table)} segments, {len(kept)} kept ("
            + ", ".join(f"{k} {v}" for k, v in counts.items()) + ")")
    if len(dropped):
        by = dropped.groupby("class")["n"].agg(["size", "sum"])
        text += "; dropped: " + ", ".join(f"{k} {int(r['size'])} ({int(r['sum'])} rows)"
                                          for k, r in by.iterrows())
    return text


def _plain_row(row: dict[str, Any]) -> dict[str, Any]:
    out = {}
    for key, value in row.items():
        if isinstance(value, np.generic):
            value = value.item()
        if isinstance(value, float) and not np.isfinite(value):
            value = None
        out[str(key)] = value
    return out

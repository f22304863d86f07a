"""Temperature and pressure of a run: levels, ranges and drift per sweep.

Pure functions on a frame (native channels) and a segment table, or on a
:class:`~tyrefit.conditioning.ConditionedData`. Temperatures are in °C (the glossary
unit), pressures in Pa. The tread temperature of a row is the mean of the tread
channels it carries (:data:`TREAD_CHANNELS`: the glossary's ``temp_surface`` and the
inboard/centre/outboard channels of a TTC-like file). The *drift* of a channel over a
segment is its end value minus its start value, each the median of the first and last
:data:`EDGE_FRACTION` of the segment's samples (so noise does not make a drift).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
import pandas as pd

from tyrefit.conditioning.segments import SWEEP_CLASSES

if TYPE_CHECKING:  # pragma: no cover
    from tyrefit.conditioning import ConditionedData

#: channels measuring the tread temperature [°C]
TREAD_CHANNELS = ("temp_surface", "ttc_tsti", "ttc_tstc", "ttc_tsto")
#: other temperatures shown when present [°C]: ambient air, road surface
OTHER_TEMPERATURES = ("temp_ambient", "ttc_rst")
#: share of a segment's samples at each end whose median is its start / end value
EDGE_FRACTION = 0.1


def temperature_channels(frame: pd.DataFrame) -> list[str]:
    """The temperature channels of ``frame`` that carry a finite value."""
    return [c for c in (*TREAD_CHANNELS, *OTHER_TEMPERATURES)
            if c in frame.columns and np.isfinite(frame[c].to_numpy(dtype=float)).any()]


def tread_temperature(frame: pd.DataFrame) -> np.ndarray | None:
    """Tread temperature of every row [°C]: the mean of its finite tread channels (NaN
    where none is finite; None without a tread channel)."""
    present = [c for c in TREAD_CHANNELS if c in temperature_channels(frame)]
    if not present:
        return None
    values = np.column_stack([frame[c].to_numpy(dtype=float) for c in present])
    finite = np.isfinite(values)
    count = finite.sum(axis=1)
    total = np.where(finite, values, 0.0).sum(axis=1)
    return np.where(count > 0, total / np.maximum(count, 1), np.nan)


def segment_labels(n_rows: int, segments: pd.DataFrame) -> np.ndarray:
    """The segment id of each of ``n_rows`` source rows (-1 outside every segment), from
    the table's ``row_start`` / ``row_stop``."""
    table = segments.sort_values("row_start")
    starts = table["row_start"].to_numpy()
    stops = table["row_stop"].to_numpy()
    rows = np.arange(n_rows)
    k = np.searchsorted(starts, rows, side="right") - 1
    inside = (k >= 0) & (rows < stops[np.maximum(k, 0)])
    return np.where(inside, table["id"].to_numpy()[np.maximum(k, 0)], -1)


def segment_stats(values: np.ndarray, labels: np.ndarray) -> pd.DataFrame:
    """Per segment id (index): min, median, max, start, end and drift (end − start) of
    ``values`` over the rows labelled with it (finite values only)."""
    keep = (labels >= 0) & np.isfinite(values)
    frame = pd.DataFrame({"seg": labels[keep], "v": values[keep]})
    if frame.empty:
        return pd.DataFrame(columns=["min", "median", "max", "start", "end", "drift"])
    groups = frame.groupby("seg")["v"]
    position = groups.cumcount().to_numpy()
    size = groups.transform("size").to_numpy()
    edge = np.maximum(1, np.ceil(EDGE_FRACTION * size))
    out = groups.agg(["min", "median", "max"])
    out["start"] = frame.loc[position < edge].groupby("seg")["v"].median()
    out["end"] = frame.loc[position >= size - edge].groupby("seg")["v"].median()
    out["drift"] = out["end"] - out["start"]
    return out


def pressure_levels(frame: pd.DataFrame, segments: pd.DataFrame,
                    levels: np.ndarray | None = None) -> list[dict[str, Any]]:
    """Per held pressure level [Pa] (``levels``; one entry with level None when there is
    none): the range of ``p`` over the segments held at it, and the drift per sweep —
    the largest end − start of its sweeps (signed) and the sweep it happened in."""
    if "p" not in frame.columns:
        return []
    p = frame["p"].to_numpy(dtype=float)
    labels = segment_labels(p.size, segments)
    stats = segment_stats(p, labels)
    table = segments.set_index("id")
    held = table["p"].to_numpy(dtype=float)
    out = []
    for level in (levels if levels is not None and len(levels) else [None]):
        at = (np.ones(held.size, dtype=bool) if level is None
              else np.isclose(held, level, rtol=1e-9, atol=1e-6))
        ids = table.index[at]
        rows = np.isin(labels, ids) & np.isfinite(p)
        if not rows.any():
            continue
        sweeps = [i for i in ids[table.loc[ids, "class"].isin(SWEEP_CLASSES)]
                  if i in stats.index]
        entry: dict[str, Any] = {"level": None if level is None else float(level),
                                 "min": float(p[rows].min()), "max": float(p[rows].max()),
                                 "sweeps": len(sweeps), "drift_per_sweep": None,
                                 "drift_sweep": None}
        if sweeps:
            drift = stats.loc[sweeps, "drift"]
            worst = drift.abs().idxmax()
            entry["drift_per_sweep"] = float(drift.loc[worst])
            entry["drift_sweep"] = int(worst)
        out.append(entry)
    return out


def temperature_summary(frame: pd.DataFrame, segments: pd.DataFrame) -> dict[str, Any]:
    """Temperatures of a run [°C]: per channel and for the tread (``tread``, the mean of
    the tread channels) the min/median/max over the run; ``sweeps``: per sweep segment
    the tread temperature's min/median/max and drift (end − start)."""
    channels = temperature_channels(frame)
    if not channels:
        return {}
    run = {name: _range(frame[name].to_numpy(dtype=float)) for name in channels}
    tread = tread_temperature(frame)
    out: dict[str, Any] = {"channels": run, "tread": None, "sweeps": []}
    if tread is None:
        return out
    out["tread"] = _range(tread)
    stats = segment_stats(tread, segment_labels(tread.size, segments))
    table = segments.set_index("id")
    sweeps = table.loc[table["class"].isin(SWEEP_CLASSES)]
    for seg, row in sweeps.iterrows():  # one entry per sweep segment, not per sample
        if seg not in stats.index:
            continue
        s = stats.loc[seg]
        out["sweeps"].append({"id": int(seg), "class": str(row["class"]),
                              "start": float(row["start"]), "kept": bool(row["kept"]),
                              "min": float(s["min"]), "median": float(s["median"]),
                              "max": float(s["max"]), "drift": float(s["drift"])})
    return out


def thermal_summary(conditioned: ConditionedData) -> dict[str, Any]:
    """Temperature (:func:`temperature_summary`) and pressure (:func:`pressure_levels`)
    of the measurement behind ``conditioned`` (every row, dropped segments too)."""
    frame = conditioned.measurement.data
    levels = conditioned.levels.get("p")
    return {"temperature": temperature_summary(frame, conditioned.segments),
            "pressure": pressure_levels(frame, conditioned.segments,
                                        None if levels is None else levels.values)}


def _range(values: np.ndarray) -> dict[str, float | None]:
    finite = values[np.isfinite(values)]
    if finite.size == 0:
        return {"min": None, "median": None, "max": None}
    return {"min": float(finite.min()), "median": float(np.median(finite)),
            "max": float(finite.max())}

"""Which data a report shows for each channel, and how they split into panels.

A :class:`View` says against what a channel is plotted and from which conditioned
segments (``fy`` against ``alpha`` from the slip-angle sweeps at free rolling, ``rl``
against ``fz`` at free rolling, ...). :func:`panels` splits a view's points into one
:class:`Panel` per held condition — load, camber, pressure, speed — by the held levels
the conditioning found (the ``*_level`` columns,
:data:`tyrefit.conditioning.levels.LEVEL_COLUMNS`: the one level detector), and gives
every panel the inputs of its model curve: the plotted variable on a fine grid over the
panel's range, every other input at the panel's median. Frames without level columns
(or segments between levels) are grouped by their segments' median conditions at the
detector's resolution (:func:`tyrefit.conditioning.levels.same_level_ids`).
:func:`envelope_panels` does the same for the combined-slip envelopes (Fy
against Fx along the slip-ratio sweeps, one line per slip angle). No plotting here.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from tyrefit.conditioning.levels import (
    DEFAULT_TOLERANCES,
    LEVEL_CHANNELS,
    LEVEL_COLUMNS,
    same_level_ids,
)
from tyrefit.conventions import INPUT_CHANNELS

#: the held conditions that make panels
HELD = LEVEL_CHANNELS
#: two held conditions are one when they differ by less than this [SI] (the level
#: detector's absolute resolution)
CLUSTER_TOLERANCE = {name: absolute for name, (absolute, _) in DEFAULT_TOLERANCES.items()}
#: two slip-ratio sweeps of an envelope share a line when their slip angles differ less
ALPHA_TOLERANCE = math.radians(1.0)
#: points of each model curve
GRID_POINTS = 101
#: most panels of one view (more conditions are thinned evenly, and the page says so)
MAX_PANELS = 36

_DEG = 180.0 / math.pi


@dataclass(frozen=True)
class View:
    """``channel`` against ``x`` from the segments of ``classes`` whose points satisfy
    ``abs_max`` (|channel| limits, SI)."""

    name: str
    channel: str
    x: str
    classes: tuple[str, ...]
    abs_max: Mapping[str, float] = field(default_factory=dict)
    title: str = ""


VIEWS: dict[str, View] = {v.channel: v for v in (
    View("fx_kappa", "fx", "kappa", ("kappa_sweep",), {"alpha": math.radians(0.3)},
         "longitudinal force against slip ratio (pure slip)"),
    View("fy_alpha", "fy", "alpha", ("alpha_sweep",), {"kappa": 0.005},
         "lateral force against slip angle (free rolling)"),
    View("mz_alpha", "mz", "alpha", ("alpha_sweep",), {"kappa": 0.005},
         "aligning moment against slip angle (free rolling)"),
    View("mx_alpha", "mx", "alpha", ("alpha_sweep",), {"kappa": 0.005},
         "overturning moment against slip angle (free rolling)"),
    View("my_kappa", "my", "kappa", ("kappa_sweep",), {"alpha": math.radians(0.3)},
         "rolling-resistance moment against slip ratio"),
    View("rl_fz", "rl", "fz", ("free_rolling",), {}, "loaded radius against load"),
    View("re_fz", "re", "fz", ("free_rolling",), {}, "effective rolling radius against load"),
)}
#: report order of the channels
CHANNEL_ORDER = tuple(VIEWS)

#: display unit and factor (display = SI · factor) of channels
DISPLAY = {"fx": ("N", 1.0), "fy": ("N", 1.0), "fz": ("kN", 1e-3), "mx": ("N·m", 1.0),
           "my": ("N·m", 1.0), "mz": ("N·m", 1.0), "rl": ("mm", 1e3), "re": ("mm", 1e3),
           "alpha": ("deg", _DEG), "kappa": ("-", 1.0), "gamma": ("deg", _DEG),
           "p": ("bar", 1e-5), "vx": ("km/h", 3.6)}
SYMBOL = {"fx": "Fx", "fy": "Fy", "fz": "Fz", "mx": "Mx", "my": "My", "mz": "Mz",
          "rl": "R_l", "re": "R_e", "alpha": "α", "kappa": "κ", "gamma": "γ", "p": "p",
          "vx": "V"}


@dataclass(frozen=True)
class Line:
    """Data points of one curve and the inputs of its model curve."""

    label: str
    rows: pd.DataFrame
    grid: pd.DataFrame


@dataclass(frozen=True)
class Panel:
    """One held condition: its values [SI], its label, and its lines."""

    label: str
    condition: dict[str, float]
    lines: tuple[Line, ...]

    @property
    def rows(self) -> pd.DataFrame:
        """Every data point of the panel."""
        return pd.concat([line.rows for line in self.lines])


def axis_label(channel: str) -> str:
    """``"Fy [N]"``, ``"α [deg]"``."""
    unit, _ = DISPLAY.get(channel, ("", 1.0))
    return f"{SYMBOL.get(channel, channel)} [{unit}]" if unit else SYMBOL.get(channel, channel)


def condition_label(condition: Mapping[str, float]) -> str:
    """``"Fz = 4.00 kN · γ = 1.5° · p = 2.20 bar · V = 40 km/h"`` (held channels only)."""
    parts = []
    for name in HELD:
        if name not in condition:
            continue
        value = condition[name]
        if name == "fz":
            parts.append(f"Fz = {value / 1e3:.3g} kN")
        elif name == "gamma":
            parts.append(f"γ = {value * _DEG:.2g}°" if abs(value * _DEG) >= 0.05 else "γ = 0°")
        elif name == "p":
            parts.append(f"p = {value / 1e5:.3g} bar")
        else:
            parts.append(f"V = {value * 3.6:.3g} km/h")
    return " · ".join(parts)


def view_rows(frame: pd.DataFrame, view: View) -> pd.DataFrame:
    """The conditioned points a view shows (empty when the data have none)."""
    if view.channel not in frame or view.x not in frame or "segment_class" not in frame:
        return frame.iloc[0:0]
    mask = frame["segment_class"].isin(view.classes).to_numpy()
    for name, limit in view.abs_max.items():
        if name in frame:
            mask = mask & (np.abs(frame[name].to_numpy(dtype=float)) <= limit)
    mask = mask & np.isfinite(frame[view.channel].to_numpy(dtype=float))
    return frame.loc[mask]


def clusters(values: np.ndarray, tolerance: float) -> np.ndarray:
    """Cluster ids of 1-D ``values``: sorted values closer than ``tolerance`` to their
    neighbour share a cluster; ids increase with the values."""
    order = np.argsort(values, kind="stable")
    jumps = np.diff(values[order]) > tolerance
    ids = np.empty(values.size, dtype=np.int64)
    ids[order] = np.r_[0, np.cumsum(jumps)] if values.size else []
    return ids


def _segment_conditions(rows: pd.DataFrame, held: Sequence[str]) -> pd.DataFrame:
    """Median held condition of every segment of ``rows`` (one row per segment)."""
    present = [h for h in held if h in rows]
    return rows.groupby("segment")[present].median()


def _condition_keys(rows: pd.DataFrame, held: Sequence[str]
                    ) -> tuple[pd.DataFrame, np.ndarray]:
    """Per segment of ``rows``: its held condition [SI] (the held level where the
    conditioning found one, else the segment's median) and one group id per channel."""
    present = [h for h in held if h in rows]
    level_names = [LEVEL_COLUMNS[h] for h in present if LEVEL_COLUMNS[h] in rows]
    by_segment = rows.groupby("segment")
    table = by_segment[present].median()
    levels = by_segment[level_names].first()
    keys = np.zeros((len(table), len(present)), dtype=np.int64)
    for j, name in enumerate(present):
        level = (levels[LEVEL_COLUMNS[name]].to_numpy(dtype=float)
                 if LEVEL_COLUMNS[name] in levels else np.full(len(table), np.nan))
        held_ids = same_level_ids(level, name)
        loose = held_ids < 0
        median_ids = same_level_ids(np.where(loose, table[name].to_numpy(dtype=float),
                                             np.nan), name)
        keys[:, j] = np.where(loose, held_ids.max(initial=-1) + 1 + median_ids, held_ids)
        table[name] = np.where(loose, table[name].to_numpy(dtype=float), level)
    return table, keys


def _grouped(rows: pd.DataFrame, held: Sequence[str]) -> list[tuple[dict[str, float],
                                                                     pd.DataFrame]]:
    """``rows`` split by held condition → (condition [SI], rows), sorted by condition."""
    if rows.empty:
        return []
    table, keys = _condition_keys(rows, held)
    segment_key = pd.Series(list(map(tuple, keys)), index=table.index)
    out = []
    for key in sorted(set(segment_key)):
        segments = table.index[(segment_key == key).to_numpy()]
        part = rows.loc[rows["segment"].isin(segments)]
        condition = {name: float(table.loc[segments, name].median()) for name in table.columns}
        out.append((condition, part))
    return out


def curve_grid(rows: pd.DataFrame, x: str, points: int = GRID_POINTS) -> pd.DataFrame:
    """Inputs of a model curve through ``rows``: ``x`` on a grid over their range, every
    other input channel they hold at its median (``omega``: estimated by the model)."""
    values = rows[x].to_numpy(dtype=float)
    grid = {x: np.linspace(float(values.min()), float(values.max()), points)}
    for name in INPUT_CHANNELS:
        if name in rows and name not in (x, "omega"):
            grid[name] = np.full(points, float(np.median(rows[name].to_numpy(dtype=float))))
    return pd.DataFrame(grid)


def thinned(items: list, limit: int = MAX_PANELS) -> tuple[list, list]:
    """At most ``limit`` items, evenly spread; and the ones left out."""
    if len(items) <= limit:
        return items, []
    keep = set(np.linspace(0, len(items) - 1, limit).round().astype(int).tolist())
    return ([x for i, x in enumerate(items) if i in keep],
            [x for i, x in enumerate(items) if i not in keep])


def panels(frame: pd.DataFrame, view: View) -> list[Panel]:
    """One panel per held condition of the view's points (excluding the view's own x)."""
    rows = view_rows(frame, view)
    if rows.empty:
        return []
    held = [h for h in HELD if h != view.x]
    out = []
    for condition, part in _grouped(rows, held):
        label = condition_label(condition)
        out.append(Panel(label, condition, (Line(label, part, curve_grid(part, view.x)),)))
    return out


#: the combined-slip envelope: Fy against Fx along the slip-ratio sweeps
ENVELOPE_CLASSES = ("combined", "kappa_sweep")


def envelope_panels(frame: pd.DataFrame) -> list[Panel]:
    """One panel per held condition that has combined-slip sweeps; one line per slip
    angle (the pure slip-ratio sweep at α ≈ 0 included)."""
    if not {"fx", "fy", "kappa", "alpha", "segment_class"} <= set(frame.columns):
        return []
    mask = frame["segment_class"].isin(ENVELOPE_CLASSES).to_numpy()
    rows = frame.loc[mask & np.isfinite(frame["fx"].to_numpy(dtype=float))
                     & np.isfinite(frame["fy"].to_numpy(dtype=float))]
    out = []
    for condition, part in _grouped(rows, HELD):
        if not (part["segment_class"] == "combined").any():
            continue
        alphas = _segment_conditions(part, ("alpha",))["alpha"]
        ids = clusters(alphas.to_numpy(dtype=float), ALPHA_TOLERANCE)
        lines = []
        for cluster in np.unique(ids):
            segments = alphas.index[ids == cluster]
            line_rows = part.loc[part["segment"].isin(segments)]
            alpha = float(alphas.loc[segments].median())
            lines.append(Line(f"α = {alpha * _DEG:.2g}°" if abs(alpha * _DEG) >= 0.05
                              else "α = 0°", line_rows, curve_grid(line_rows, "kappa")))
        out.append(Panel(condition_label(condition), condition, tuple(lines)))
    return out


def held_levels(frame: pd.DataFrame, channel: str) -> list[float]:
    """The held levels of ``channel`` over the segments of ``frame`` [SI], ascending: the
    segments' held levels (or medians) grouped at the level detector's resolution."""
    if frame.empty or channel not in frame or "segment" not in frame:
        return []
    table, _ = _condition_keys(frame, (channel,))
    values = table[channel].to_numpy(dtype=float)
    ids = same_level_ids(values, channel)
    return [float(np.median(values[ids == k])) for k in range(int(ids.max(initial=-1)) + 1)]

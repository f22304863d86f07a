"""Load-cell offsets estimated from the free-rolling segments.

At free rolling a tyre still produces small forces and moments of its own — rolling
resistance, conicity and ply steer, camber thrust — but they vanish with the load,
while a load-cell offset does not. So, per channel, the free-rolling samples are fitted
by least squares with ``y = c0 + c1·Fz (+ c2·Fz² with three or more load levels)
(+ c3·Fz·γ when the camber varies)`` and the intercept ``c0`` is the offset: the reading
the cell would give at zero load. At least two load levels are needed; with one, an
offset cannot be told from the tyre's own residual force and nothing is removed.

Offsets are *reported* always (:func:`detect_offsets`): with one load level the
reading at free rolling (its median) is given for what it is, the offset plus the
tyre's own force there. Spring-rate ramps (zero slip, the load swept) count as many
load levels.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

#: channels corrected by default [N, N*m]
OFFSET_CHANNELS = ("fx", "fy", "mx", "my", "mz")


@dataclass(frozen=True)
class Offset:
    """A load-cell offset: ``value`` [channel unit] from ``n`` free-rolling samples."""

    channel: str
    value: float
    n: int
    load_levels: int
    terms: tuple[str, ...]


def estimate_offsets(
    data: pd.DataFrame,
    free_rolling: np.ndarray,
    *,
    load_levels: int,
    channels: tuple[str, ...] = OFFSET_CHANNELS,
) -> dict[str, Offset]:
    """Offsets of ``channels`` from the rows where ``free_rolling`` is True.

    ``load_levels``: number of distinct held loads among those rows; below two the
    result is empty.
    """
    if load_levels < 2 or "fz" not in data.columns:
        return {}
    rows = data.loc[free_rolling]
    fz = rows["fz"].to_numpy()
    scale = float(np.max(np.abs(fz))) or 1.0
    f = fz / scale
    terms = ["1", "fz"]
    columns = [np.ones_like(f), f]
    if load_levels >= 3:
        terms.append("fz^2")
        columns.append(f * f)
    if "gamma" in rows.columns and np.ptp(rows["gamma"].to_numpy()) > 1e-3:
        terms.append("fz*gamma")
        columns.append(f * rows["gamma"].to_numpy())
    design = np.column_stack(columns)
    out: dict[str, Offset] = {}
    for name in channels:
        if name not in rows.columns:
            continue
        y = rows[name].to_numpy()
        coef, *_ = np.linalg.lstsq(design, y, rcond=None)
        out[name] = Offset(channel=name, value=float(coef[0]), n=int(y.size),
                           load_levels=load_levels, terms=tuple(terms))
    return out


def detect_offsets(
    data: pd.DataFrame,
    free_rolling: np.ndarray,
    *,
    load_levels: int,
    channels: tuple[str, ...] = OFFSET_CHANNELS,
) -> dict[str, Offset]:
    """Offsets of ``channels`` as :func:`estimate_offsets` finds them, or with fewer
    than two load levels the median reading at free rolling (``terms`` ``("median",)``:
    offset and the tyre's own force together, not removable)."""
    if not np.any(free_rolling):
        return {}
    if load_levels >= 2:
        return estimate_offsets(data, free_rolling, load_levels=load_levels,
                                channels=channels)
    rows = data.loc[free_rolling]
    return {name: Offset(channel=name, value=float(np.median(rows[name].to_numpy())),
                         n=int(rows.shape[0]), load_levels=load_levels, terms=("median",))
            for name in channels if name in rows.columns}


def remove_offsets(data: pd.DataFrame, offsets: dict[str, Offset]) -> pd.DataFrame:
    """``data`` with each offset subtracted from its channel."""
    out = data.copy()
    for name, offset in offsets.items():
        out[name] = out[name].to_numpy() - offset.value
    return out

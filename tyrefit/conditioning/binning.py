"""Binning along slip: a chosen number of points per curve, up and down passes averaged.

Each sweep segment (``alpha_sweep``, ``kappa_sweep``, ``combined``, ``camber_sweep``) is
cut into ``points_per_curve`` equal bins of its swept channel (α, κ or γ, from the
segment table's ``swept`` column), and every numeric channel is averaged per bin.

* ``average_passes=True``: the up and down passes share the bins, so each point is the
  mean of both directions — the rate-dependent hysteresis of a quasi-steady sweep
  (``rigs.md`` §7) cancels to first order.
* ``average_passes=False``: each monotonic pass (numbered in the ``pass`` column) is
  binned on its own, so the up and down curves stay apart.

Rows of other classes (free rolling, steps) are passed through unbinned. Binned rows
carry ``n_avg``, the number of samples averaged, and the held-level columns
(:data:`~tyrefit.conditioning.levels.LEVEL_COLUMNS`) of their segment unchanged.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from tyrefit.conditioning.filters import moving_average, window_samples
from tyrefit.conditioning.levels import LEVEL_COLUMNS
from tyrefit.conditioning.segments import SWEEP_CLASSES
from tyrefit.errors import InputError


def pass_numbers(x: np.ndarray, labels: np.ndarray, dt: float) -> np.ndarray:
    """Number the monotonic passes of ``x`` within each segment (0, 1, 2, ...)."""
    smooth = moving_average(x, window_samples(0.5, dt))
    direction = np.sign(np.gradient(smooth)) if smooth.size > 1 else np.zeros_like(smooth)
    d = pd.Series(np.where(direction == 0, np.nan, direction))
    filled = d.groupby(labels).ffill().groupby(labels).bfill().to_numpy()
    previous = pd.Series(filled).groupby(labels).shift().to_numpy()
    turned = np.isfinite(previous) & (filled != previous)
    return pd.Series(turned.astype(np.int64)).groupby(labels).cumsum().to_numpy()


def bin_sweeps(
    data: pd.DataFrame,
    segments: pd.DataFrame,
    *,
    points_per_curve: int,
    average_passes: bool,
    dt: float,
) -> pd.DataFrame:
    """Bin the sweep segments of ``data`` (which has a ``segment`` column)."""
    if points_per_curve < 2:
        raise InputError(f"points per curve must be at least 2, not {points_per_curve}")
    swept_of = segments.set_index("id")["swept"]
    class_of = segments.set_index("id")["class"]
    seg = data["segment"].to_numpy()
    is_sweep = class_of.reindex(seg).isin(SWEEP_CLASSES).to_numpy()
    sweeps, others = data.loc[is_sweep], data.loc[~is_sweep]
    if sweeps.empty:
        return data
    swept = swept_of.reindex(sweeps["segment"].to_numpy()).to_numpy()
    x = np.full(sweeps.shape[0], np.nan)
    for name in ("alpha", "kappa", "gamma"):
        where = swept == name
        if where.any() and name in sweeps.columns:
            x[where] = sweeps[name].to_numpy()[where]
    labels = sweeps["segment"].to_numpy()
    groups = pd.Series(x).groupby(labels)
    lo = groups.transform("min").to_numpy()
    hi = groups.transform("max").to_numpy()
    span = np.where(hi > lo, hi - lo, 1.0)
    bins = np.clip(((x - lo) / span * points_per_curve).astype(np.int64), 0,
                   points_per_curve - 1)
    keys = [sweeps["segment"].to_numpy(), bins]
    if not average_passes:
        keys.insert(1, pass_numbers(x, labels, dt))
    numeric = sweeps.drop(columns=[c for c in ("segment_class", "pass", "n_avg")
                                   if c in sweeps.columns])
    grouped = numeric.groupby(keys, sort=True)
    binned = grouped.mean()
    held = [c for c in LEVEL_COLUMNS.values() if c in numeric.columns]
    binned[held] = grouped[held].first()     # exactly the segment's level, not a mean
    binned["n_avg"] = grouped.size().to_numpy()
    binned = binned.reset_index(drop=True)
    if not average_passes:
        binned["pass"] = grouped.size().index.get_level_values(1).to_numpy()
    binned["segment"] = binned["segment"].astype(np.int64)
    binned["segment_class"] = class_of.reindex(binned["segment"].to_numpy()).to_numpy()
    others = others.assign(n_avg=1)
    out = pd.concat([binned, others], ignore_index=True)
    order = np.argsort(out["segment"].to_numpy(), kind="stable")
    return out.iloc[order].reset_index(drop=True)


@dataclass(frozen=True)
class Binning:
    """How sweeps are binned: ``points_per_curve`` bins along slip, up and down passes
    averaged (``average_passes``) or each on its own, sample step ``dt`` [s]."""

    points_per_curve: int = 50
    average_passes: bool = False
    dt: float = 0.01


def rebin(rows: pd.DataFrame, segments: pd.DataFrame, binning: Binning) -> pd.DataFrame:
    """``rows`` (unbinned conditioned rows of ``segments``) binned as ``binning`` says:
    the same binning again after a channel changed (de-lagged slips)."""
    return bin_sweeps(rows, segments, points_per_curve=binning.points_per_curve,
                      average_passes=binning.average_passes, dt=binning.dt)

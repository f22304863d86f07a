"""Is a run steady or transient? The rate-dependent hysteresis of its sweeps says.

A finite-rate sweep lags through the tyre's relaxation length, so its up and down passes
differ; a quasi-steady sweep's do not. :func:`detect_dynamics` takes the mode a file
records (a virtual rig writes it) or else measures the hysteresis: the median over slip
sweeps of the largest up/down difference of Fy (α sweeps) or Fx (κ sweeps) at the same
binned slip, as a fraction of the sweep's peak. Above :data:`HYSTERESIS_THRESHOLD` the
run is transient. Only passes at similar rates (within :data:`RATE_RATIO`) are compared:
a fast ramp to a sweep's start lags through the lab's filter, not the tyre.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

from tyrefit.conditioning.binning import bin_sweeps

if TYPE_CHECKING:  # pragma: no cover
    from tyrefit.conditioning import ConditionedData

#: up/down difference of a sweep's force, as a fraction of its peak, above which a run
#: without a recorded mode is taken as transient
HYSTERESIS_THRESHOLD = 0.02
#: passes of one segment are compared only when their rates differ by less than this
RATE_RATIO = 2.0
MODES = ("steady", "transient")


@dataclass(frozen=True)
class Dynamics:
    """The mode of a run (``steady`` or ``transient``), where it came from (``recorded``
    in the file, or ``hysteresis``), and the hysteresis measured [fraction of peak]."""

    mode: str
    source: str
    hysteresis: float | None = None

    def describe(self) -> str:
        if self.source == "recorded":
            return f"{self.mode} (recorded in the file)"
        return (f"no recorded mode; up/down sweeps differ by {100 * self.hysteresis:.2f} % "
                f"of peak → {self.mode}")


def detect_dynamics(series: ConditionedData, points_per_curve: int = 40) -> Dynamics:
    """The dynamics of an unbinned conditioned run (see the module doc)."""
    recorded = series.measurement.metadata.get("mode")
    if recorded in MODES:
        return Dynamics(str(recorded), "recorded")
    level = sweep_hysteresis(series, points_per_curve)
    return Dynamics("transient" if level > HYSTERESIS_THRESHOLD else "steady", "hysteresis",
                    level)


def sweep_hysteresis(series: ConditionedData, points_per_curve: int) -> float:
    """Median over slip sweeps of the largest up/down difference of Fy (α sweeps) or Fx
    (κ sweeps) at the same binned slip, as a fraction of the sweep's peak (0 if none)."""
    data, table = series.data, series.segments
    kinds = {"alpha_sweep": "fy", "kappa_sweep": "fx"}
    sweeps = table.loc[table["class"].isin(list(kinds)) & table["kept"]]
    if sweeps.empty:
        return 0.0
    rows = data.loc[data["segment"].isin(sweeps["id"])]
    passes = bin_sweeps(rows, table, points_per_curve=points_per_curve,
                        average_passes=False, dt=1.0 / series.sample_rate)
    passes["bin"] = passes.groupby(["segment", "pass"]).cumcount()
    classes = table.set_index("id")["class"]
    levels = []
    for seg, group in passes.groupby("segment"):
        cls = classes.at[seg]
        channel, swept = kinds[cls], "alpha" if cls == "alpha_sweep" else "kappa"
        if channel not in group or group["pass"].nunique() < 2:
            continue
        peak = max(float(np.max(np.abs(group[channel]))), 1e-9)
        span = float(np.ptp(group[swept]))
        curves = [(*_sorted(g[swept].to_numpy(), g[channel].to_numpy()), _rate(g, swept))
                  for _, g in group.groupby("pass") if len(g) > 3]
        for (xa, ya, ra), (xb, yb, rb) in itertools.pairwise(curves):
            lo, hi = max(xa[0], xb[0]), min(xa[-1], xb[-1])
            if hi - lo < 0.3 * span:
                continue  # the passes hardly overlap
            if max(ra, rb) > RATE_RATIO * min(ra, rb):
                continue  # a fast positioning ramp, not the other pass of a sweep
            grid = np.linspace(lo, hi, points_per_curve)
            diff = np.interp(grid, xa, ya) - np.interp(grid, xb, yb)
            levels.append(float(np.max(np.abs(diff))) / peak)
    return float(np.median(levels)) if levels else 0.0


def _rate(binned: pd.DataFrame, swept: str) -> float:
    """Mean sweep rate of one binned pass: its slip range over its duration."""
    t = binned["t"].to_numpy()
    duration = float(np.ptp(t)) if t.size > 1 else 0.0
    return float(np.ptp(binned[swept].to_numpy())) / duration if duration > 0 else np.inf


def _sorted(x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    order = np.argsort(x)
    return x[order], y[order]

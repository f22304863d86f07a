"""Transient fits: passes, de-lagged slips, contiguous runs and decimated time bases.

A transient fit (finite-rate sweeps) runs in passes (:func:`tyrefit.fit.fitter.fit`):
the steady stages fit the data at the lagged slips the relaxation-length model gives,
and the relaxation terms are fitted on the time series. Every file, and every gap in a
file's time, is its own run: the slip lag restarts from steady state there, as on the rig,
and time series are never joined across files.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from tyrefit.core import TyreModel, as_inputs
from tyrefit.fit.data import FILE_COLUMN, FitData, inputs_from
from tyrefit.fit.plan import FitPlan, Selector, Stage
from tyrefit.params import ParameterSet

#: most passes of a transient fit, and the relative change of the relaxation lengths
#: between passes that ends them
MAX_PASSES = 3
PASS_TOLERANCE = 0.01
#: time base [s] of the decimated series used in transient stages
TRANSIENT_STEP = 0.05
#: a change of slip between two samples larger than this is a step, kept at full rate
JUMP = {"kappa": 0.002, "alpha": np.radians(0.05)}
#: a time step wider than this many median steps starts a new run
GAP_STEPS = 1.5


def relaxation_stage(model: TyreModel, plan: FitPlan) -> Stage | None:
    """The stage that fits every ``relaxation`` parameter of the plan on the series (with
    the bounds the stages that list them give)."""
    names: list[str] = []
    requires: dict[str, list[str]] = {}
    bounds: dict[str, tuple[float, float]] = {}
    for stage in plan.stages:
        for name in stage.relaxation:
            if name in model.spec and name not in names:
                names.append(name)
                if name in stage.bounds:
                    bounds[name] = stage.bounds[name]
        for channel, listed in stage.requires.items():
            requires.setdefault(channel, []).extend(n for n in listed
                                                    if n in stage.relaxation)
    if not names:
        return None
    return Stage(name="relaxation", title="relaxation terms from the time series",
                 channels=("fx", "fy"), vary=tuple(names), transient=True, optional=True,
                 select=Selector(classes=("alpha_sweep", "kappa_sweep", "step")),
                 requires={c: tuple(v) for c, v in requires.items() if v}, bounds=bounds)


def last_relaxation_stage(plan: FitPlan) -> int:
    """Index of the last stage that lists relaxation parameters (pass 1 stops there)."""
    return max((i for i, s in enumerate(plan.stages) if s.relaxation), default=0)


def relaxation_of_fitted(relax: Stage, plan: FitPlan, fitted: set[str]) -> Stage:
    """``relax`` with only the relaxation parameters of the stages in ``fitted`` (a
    cornering run alone says nothing about the longitudinal ones); a stage that comes
    ``after`` every plan stage with relaxation parameters when none was fitted."""
    sources = [s for s in plan.stages if s.relaxation]
    kept = {n for s in sources if s.name in fitted for n in s.relaxation}
    if not kept:
        return relax.with_changes(after=tuple(s.name for s in sources))
    return relax.with_changes(vary=tuple(n for n in relax.vary if n in kept))


def relaxation_lengths(model: TyreModel, data: FitData, params: ParameterSet
                       ) -> dict[str, np.ndarray]:
    """The model's relaxation lengths [m] at the operating points of the binned data."""
    out = model.evaluate(as_inputs(model.neutral_inputs(params), **inputs_from(data.frame)),
                         params)
    return {"sigma_x": out["sigma_x"], "sigma_y": out["sigma_y"]}


def run_bounds(t: np.ndarray, files: np.ndarray | None = None, gap: float | None = None
               ) -> tuple[np.ndarray, np.ndarray]:
    """Start and stop indices of the runs of contiguous samples.

    A new run starts where the time steps by more than ``gap`` [s] (default
    :data:`GAP_STEPS` median steps: dropped transitions between held conditions), where
    time goes backwards, and where the file changes (``files``: a file index per sample).
    """
    if t.size < 2:
        return np.array([0]), np.array([t.size])
    dt = np.diff(t)
    forward = dt[dt > 0]
    step = float(np.median(forward)) if forward.size else 0.0
    limit = gap if gap is not None else GAP_STEPS * step
    new = (dt > limit) | (dt < 0)
    if files is not None:
        new |= np.diff(files) != 0
    starts = np.flatnonzero(np.r_[True, new])
    return starts, np.r_[starts[1:], t.size]


def monotone_time(t: np.ndarray, starts: np.ndarray) -> np.ndarray:
    """``t`` [s] with each run after the first shifted to start where the previous one
    ended: non-decreasing over runs whose clocks restart (several files), as the
    transient evaluation needs; the lag restarts at each run, so the shift changes nothing
    inside a run."""
    if t.size < 2 or starts.size < 2:
        return t
    shift = np.zeros(t.size)
    ends = t[starts[1:] - 1]
    firsts = t[starts[1:]]
    jumps = np.maximum(ends - firsts, 0.0)
    shift[starts[1:]] = jumps
    return t + np.cumsum(shift)


def files_of(series: pd.DataFrame) -> np.ndarray | None:
    """The file index of every sample of ``series`` (None for a single file)."""
    return series[FILE_COLUMN].to_numpy() if FILE_COLUMN in series else None


def decimation(series: pd.DataFrame, t: np.ndarray) -> np.ndarray:
    """Samples kept for transient evaluation: about one per :data:`TRANSIENT_STEP`
    seconds, plus both sides of every jump in the slips, of every gap in time and of
    every change of file."""
    if t.size < 3:
        return np.ones(t.size, dtype=bool)
    starts, _ = run_bounds(t, files_of(series))
    forward = np.diff(t)
    dt = float(np.median(forward[forward > 0])) if np.any(forward > 0) else 1.0
    stride = max(1, round(TRANSIENT_STEP / dt))
    keep = np.zeros(t.size, dtype=bool)
    keep[::stride] = True
    jump = np.zeros(t.size - 1, dtype=bool)
    jump[starts[1:] - 1] = True
    for name, limit in JUMP.items():
        if name in series:
            jump |= np.abs(np.diff(series[name].to_numpy(dtype=float))) > limit
    edge = np.flatnonzero(jump)
    keep[edge] = True
    keep[edge + 1] = True
    keep[[0, -1]] = True
    return keep


def delagged(model: TyreModel, data: FitData, params: ParameterSet) -> FitData:
    """``data`` with the series' slips replaced by the lagged slips of ``params``."""
    from tyrefit.models.transient import evaluate_transient

    series = data.series
    t = series["t"].to_numpy(dtype=float)
    starts = run_bounds(t, files_of(series))[0]
    out = evaluate_transient(model, params, monotone_time(t, starts), restarts=starts,
                             **inputs_from(series))
    return data.rebinned(kappa=out["kappa_lag"], alpha=out["alpha_lag"])

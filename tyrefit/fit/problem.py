"""The residual problem of one fit stage: steady or transient, one ``predict`` each.

:class:`StageProblem` turns a stage's rows into residuals ``(model − data) / scale``,
channel after channel, followed by the penalty residuals that keep the model valid
(shape factors of the Magic Formula, see :mod:`tyrefit.fit.validity`). Steady stages
evaluate the model at the rows' operating points; transient stages evaluate it through
the relaxation-length model on the contiguous runs that hold the rows, on a decimated
time base.
"""

from __future__ import annotations

import inspect
import math
from collections.abc import Callable, Mapping
from functools import lru_cache
from typing import Any

import lmfit
import numpy as np
import pandas as pd

from tyrefit.core import TyreInputs, TyreModel, as_inputs
from tyrefit.fit.data import inputs_from, load_levels
from tyrefit.fit.plan import Stage
from tyrefit.fit.result import ChannelMetrics
from tyrefit.fit.transient import (
    GAP_STEPS,
    TRANSIENT_STEP,
    decimation,
    files_of,
    monotone_time,
    run_bounds,
)
from tyrefit.params import ParameterSet

#: prefix of the internal fraction parameters that keep an ordered pair in order
ORDER_PREFIX = "order__"
#: residual given to a point where the model returns no finite value
NON_FINITE_RESIDUAL = 1e6
#: relative forward-difference step of the Jacobian (scipy's '2-point' default)
JACOBIAN_STEP = float(np.finfo(float).eps) ** 0.5

Penalty = Callable[[ParameterSet], np.ndarray]


def model_options(model: TyreModel, options: Mapping[str, Any] | None = None
                  ) -> dict[str, Any]:
    """The model's evaluation options: defaults updated by ``options``."""
    opts = {name: opt.default for name, opt in model.options.items()}
    opts.update(options or {})
    return opts


def predict_steady(model: TyreModel, params: ParameterSet, rows: pd.DataFrame,
                   channels: tuple[str, ...], options: Mapping[str, Any] | None = None
                   ) -> dict[str, np.ndarray]:
    """``channels`` of ``model`` at the operating points of ``rows`` (glossary input
    columns, ISO-W, SI; omitted inputs take the model's neutral values), evaluated as a
    steady stage of the fit evaluates them (measured wheel speed when given, slip
    referred to the model's own free rolling where the model needs it)."""
    opts = model_options(model, options)
    inputs = as_inputs(model.neutral_inputs(params), **inputs_from(rows))
    out = model.evaluate(at_model_slip(model, params, inputs, opts), params, **opts)
    return {c: out[c] for c in channels}


def at_model_slip(model: TyreModel, params: ParameterSet, inputs: TyreInputs,
                  options: Mapping[str, Any]) -> TyreInputs:
    """Inputs at the model's own slip for models without a longitudinal shift.

    Measured slip is zero at free rolling (zero drive torque: Fx·R_l = My, the lab's
    calibration of R_e), where such a model (``traits.free_rolling_reference``) has
    kappa_free = (My/R_l − Fx)/Kxk < 0 at kappa = 0 (one Newton step); it is evaluated at
    (1 + kappa)(1 + kappa_free) − 1. Other models get ``inputs`` unchanged."""
    if not model.traits.free_rolling_reference:
        return inputs
    free = model.evaluate(inputs.replace(kappa=0.0), params, **options)
    kxk = np.where(free["kxk"] > 0, free["kxk"], np.inf)
    lever = np.where(free["rl"] > 0, free["rl"], np.inf)
    kappa_free = (free["my"] / lever - free["fx"]) / kxk
    return inputs.replace(kappa=(1.0 + inputs.kappa) * (1.0 + kappa_free) - 1.0)


@lru_cache(maxsize=32)
def _takes_outputs(evaluate: Callable[..., Any]) -> bool:
    """Whether a model's ``evaluate`` takes the ``outputs`` argument of the protocol
    (models written before it take only inputs and parameters)."""
    try:
        parameters = inspect.signature(evaluate).parameters
    except (TypeError, ValueError):
        return False
    return "outputs" in parameters or any(
        p.kind is inspect.Parameter.VAR_KEYWORD for p in parameters.values())


def forward_steps(x: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """Forward-difference steps of the variables ``x`` within their bounds, as scipy's
    ``least_squares`` takes them for ``jac="2-point"``: ``sqrt(eps) max(1, |x|)`` with the
    sign of ``x``, reversed where the step would leave the bounds, shrunk to the room
    left where neither direction fits; returned as the representable ``(x + h) - x``."""
    h = JACOBIAN_STEP * np.where(x >= 0.0, 1.0, -1.0) * np.maximum(1.0, np.abs(x))
    lower_room, upper_room = x - lower, upper - x
    moved = x + h
    fitting = np.abs(h) <= np.maximum(lower_room, upper_room)
    h = np.where(((moved < lower) | (moved > upper)) & fitting, -h, h)
    h = np.where(~fitting & (upper_room >= lower_room), upper_room, h)
    h = np.where(~fitting & (upper_room < lower_room), -lower_room, h)
    return (x + h) - x


def channel_metrics(targets: Mapping[str, np.ndarray], predicted: Mapping[str, np.ndarray]
                    ) -> tuple[ChannelMetrics, ...]:
    """RMSE, NRMSE (% of peak |data|) and R² of each channel; non-finite predictions
    count as missing points (their number is the difference to ``n``)."""
    out = []
    for c, y in targets.items():
        r = np.asarray(predicted[c], dtype=float) - y
        ok = np.isfinite(r)
        r, yk = r[ok], y[ok]
        rmse = float(np.sqrt(np.mean(r * r))) if r.size else math.nan
        peak = float(np.max(np.abs(y))) if y.size else 0.0
        ss_tot = float(np.sum((yk - yk.mean()) ** 2)) if yk.size else 0.0
        r2 = 1.0 - float(np.sum(r * r)) / ss_tot if ss_tot > 0 else math.nan
        out.append(ChannelMetrics(c, int(r.size), rmse,
                                  100.0 * rmse / peak if peak > 0 else math.nan, r2, peak))
    return tuple(out)


class StageProblem:
    """Residuals of one stage: (model − data) / scale, channel after channel, then the
    validity penalties."""

    def __init__(self, model: TyreModel, params: ParameterSet, rows: pd.DataFrame,
                 stage: Stage, series: pd.DataFrame | None = None,
                 penalty: Penalty | None = None) -> None:
        self.model = model
        self.params = params
        self.stage = stage
        self.penalty = penalty
        self.options = model_options(model, stage.options)
        if stage.transient:
            rows = self._runs_holding(series, rows)
        self.inputs = as_inputs(model.neutral_inputs(params), **inputs_from(rows))
        self.rows = rows
        self.targets = {c: rows[c].to_numpy(dtype=float) for c in stage.channels}
        self.scales = {c: residual_scale(rows, c, self.targets[c], stage.scale)
                       for c in stage.channels}
        # the model computes only the stage's channels, where it can
        self._outputs = ({"outputs": stage.channels} if _takes_outputs(model.evaluate)
                         else {})
        # one model call per Jacobian: steady stages of a model that evaluates several
        # parameter sets at the same points at once
        self.has_jacobian = (not stage.transient and hasattr(model, "evaluate_sets")
                             and not model.traits.free_rolling_reference
                             and set(stage.vary) <= model.per_point_parameters())

    def _runs_holding(self, series: pd.DataFrame, rows: pd.DataFrame) -> pd.DataFrame:
        """Set up the transient evaluation: the lag runs through every sample of a
        contiguous run (steps included), so the model is evaluated on the whole runs
        that hold the stage's rows, on a decimated time base (exact for inputs linear
        between the kept samples; samples around jumps are kept). Returns the rows that
        lie on the decimated time base."""
        time_all = series["t"].to_numpy(dtype=float)
        kept = np.flatnonzero(decimation(series, time_all))
        time = time_all[kept]
        files = files_of(series)
        starts, stops = run_bounds(time, None if files is None else files[kept],
                                   gap=TRANSIENT_STEP * GAP_STEPS)
        position = np.full(len(series), -1)
        position[kept] = np.arange(kept.size)
        where = position[rows.index.to_numpy()]
        rows = rows.loc[where >= 0]
        where = where[where >= 0]
        runs = [(a, b) for a, b in zip(starts, stops, strict=True)
                if np.any((where >= a) & (where < b))]
        take = np.concatenate([np.arange(a, b) for a, b in runs])
        lengths = np.array([b - a for a, b in runs])
        self.restarts = np.r_[0, np.cumsum(lengths)[:-1]]
        self.run_time = monotone_time(time[take], self.restarts)
        self.run_inputs = inputs_from(series.iloc[kept[take]])
        if "omega" in self.run_inputs and np.isnan(self.run_inputs["omega"]).all():
            self.run_inputs.pop("omega")
        position_in_runs = np.full(kept.size, -1)
        position_in_runs[take] = np.arange(take.size)
        self.where = position_in_runs[where]
        return rows

    def predict(self, params: ParameterSet) -> dict[str, np.ndarray]:
        """The stage's channels predicted at its rows."""
        if not self.stage.transient:
            out = self.model.evaluate(
                at_model_slip(self.model, params, self.inputs, self.options), params,
                **self._outputs, **self.options)
            return {c: out[c] for c in self.stage.channels}
        from tyrefit.models.transient import evaluate_transient

        run_inputs = dict(self.run_inputs)
        if self.model.traits.free_rolling_reference:
            shifted = at_model_slip(
                self.model, params, as_inputs(self.model.neutral_inputs(params), **run_inputs),
                self.options)
            run_inputs["kappa"] = shifted.kappa
        out = evaluate_transient(self.model, params, self.run_time, restarts=self.restarts,
                                 **self._outputs, **run_inputs, **self.options)
        return {c: out[c][self.where] for c in self.stage.channels}

    def values(self, lm_params: lmfit.Parameters) -> ParameterSet:
        """The model parameters of an lmfit parameter set (ordering fractions left out)."""
        return self.params.with_values(**{n: p.value for n, p in lm_params.items()
                                          if not n.startswith(ORDER_PREFIX)})

    def residual(self, lm_params: lmfit.Parameters) -> np.ndarray:
        """Scaled residuals of every channel, then the penalties (finite everywhere)."""
        params = self.values(lm_params)
        pred = self.predict(params)
        parts = [(pred[c] - self.targets[c]) / self.scales[c] for c in self.stage.channels]
        if self.penalty is not None:
            parts.append(self.penalty(params))
        res = np.concatenate(parts)
        return np.where(np.isfinite(res), res, NON_FINITE_RESIDUAL)

    def jacobian(self, lm_params: lmfit.Parameters) -> np.ndarray:
        """Forward-difference Jacobian of :meth:`residual` by the free variables of
        ``lm_params`` (in their order; steps as scipy's ``"2-point"``,
        :func:`forward_steps`), with one model call for every column: the parameter
        sets of the columns at the stage's points (``model.evaluate_sets``, which
        evaluates once what the varied parameters do not change; only where
        :attr:`has_jacobian`). Penalty
        columns are differences of penalties too (of every column at once where the
        penalty has ``sets``, :class:`~tyrefit.fit.validity.StagePenalty`), except where
        every penalty of the point is zero (a valid parameter set: the steps do not
        reach a boundary)."""
        names = [n for n, p in lm_params.items() if p.vary and not p.expr]
        x = np.array([lm_params[n].value for n in names], dtype=float)
        steps = forward_steps(x, np.array([lm_params[n].min for n in names], dtype=float),
                              np.array([lm_params[n].max for n in names], dtype=float))
        base = self.values(lm_params)
        values = base.to_dict()
        changes: list[dict[str, float]] = []
        expressions = [n for n, p in lm_params.items() if p.expr]
        for name, value, step in zip(names, x, steps, strict=True):
            change = {name: value + step} if not name.startswith(ORDER_PREFIX) else {}
            if expressions:  # (an ordered pair: its partner moves with the fraction)
                shifted = lm_params.copy()
                shifted[name].set(value=value + step)
                shifted.update_constraints()
                change.update({n: shifted[n].value for n in expressions
                               if shifted[n].value != values[n]})
            changes.append(change)
        residuals = self._residuals_of_changes(base, values, changes)
        return (residuals[1:] - residuals[0]).T / steps

    def _residuals_of_changes(self, base: ParameterSet, values: dict[str, float],
                              changes: list[dict[str, float]]) -> np.ndarray:
        """Residual vectors (rows) of ``base`` and of ``base`` with each of ``changes``,
        from one model call."""
        n, count = len(self.inputs), len(changes) + 1
        varied = {}
        for name in {k for change in changes for k in change}:
            per_set = np.full(count, values[name])
            for i, change in enumerate(changes, start=1):
                per_set[i] = change.get(name, values[name])
            varied[name] = per_set
        out = self.model.evaluate_sets(self.inputs, base, varied,
                                       outputs=self.stage.channels, **self.options)
        fit = np.concatenate([((np.asarray(out[c]).reshape(count, n) - self.targets[c])
                               / self.scales[c]) for c in self.stage.channels], axis=1)
        if self.penalty is not None:
            first = self.penalty(base)
            penalties = np.broadcast_to(first, (count, first.size))
            if first.any():
                sets = getattr(self.penalty, "sets", None)
                penalties = (np.broadcast_to(sets(base, varied), penalties.shape)
                             if sets is not None else
                             np.array([first] + [self.penalty(base.with_values(**change))
                                                 for change in changes]))
            fit = np.concatenate([fit, penalties], axis=1)
        return np.where(np.isfinite(fit), fit, NON_FINITE_RESIDUAL)

    def metrics(self, params: ParameterSet) -> tuple[ChannelMetrics, ...]:
        """Goodness of fit of each channel on the stage's points."""
        return channel_metrics(self.targets, self.predict(params))


def residual_scale(rows: pd.DataFrame, channel: str, y: np.ndarray,
                   how: str | Mapping[str, float]) -> np.ndarray:
    """Per-point residual scale. ``peak``: each held load level weighs by the channel's
    peak at that load (so light and heavy loads count alike), floored at 5 % of the
    channel's overall peak (a channel a load level hardly excites must not get a huge
    weight)."""
    if isinstance(how, Mapping):
        return np.full(y.shape, float(how.get(channel, 1.0)))
    if how == "none":
        return np.ones_like(y)
    if how == "load":
        return np.maximum(np.abs(rows["fz"].to_numpy(dtype=float)), 1.0)
    ids = load_levels(rows)
    peaks = np.zeros(ids.max() + 1 if ids.size else 1)
    np.maximum.at(peaks, ids, np.abs(y))
    floor = max(0.05 * float(np.max(np.abs(y))) if y.size else 0.0, 1e-9)
    return np.maximum(peaks[ids], floor)

"""``fit(model, data, plan, start) -> FitResult``: the stages of a plan, pass by pass.

Orchestration only: each stage frees its parameter group, keeps every earlier stage's
values and hands its fitted values on. What the stage's data do not excite (a load term
at one held load, a camber term without camber levels, a slip stiffness without a slip
sweep) keeps its start value (:class:`~tyrefit.fit.result.Held`, *not excited*); what
the fit cannot determine (:mod:`tyrefit.fit.statistics`) is reset to its start value and
the stage refitted without it (*not identified*). The residual problems are in
:mod:`tyrefit.fit.problem`, the optimiser calls in :mod:`tyrefit.fit.solve`, the
transient passes in :mod:`tyrefit.fit.transient`.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping
from typing import Any

import lmfit
import numpy as np
from threadpoolctl import threadpool_limits

from tyrefit._version import __version__
from tyrefit.core import TyreModel
from tyrefit.errors import ConfigError, FitError, did_you_mean
from tyrefit.fit.data import FitData, inputs_from
from tyrefit.fit.plan import FitPlan, Stage, for_model
from tyrefit.fit.problem import ORDER_PREFIX, StageProblem, channel_metrics, predict_steady
from tyrefit.fit.qualify import qualify
from tyrefit.fit.result import ChannelMetrics, FitResult, Held, StageResult, VariedParameter
from tyrefit.fit.solve import SolveOutcome, minimise
from tyrefit.fit.statistics import (
    at_bound,
    identifiability,
    noise_level,
    noise_verdict,
    stage_verdict,
)
from tyrefit.fit.transient import (
    MAX_PASSES,
    PASS_TOLERANCE,
    delagged,
    files_of,
    last_relaxation_stage,
    monotone_time,
    relaxation_lengths,
    relaxation_of_fitted,
    relaxation_stage,
    run_bounds,
)
from tyrefit.fit.validity import CONTINUATION, check_fitted, stage_penalty
from tyrefit.params import ParameterSet

DYNAMICS = ("auto", "steady", "transient")
#: BLAS threads during a fit
BLAS_THREADS = 1
#: rounds of "reset what is not identified, refit the rest" per stage
IDENTIFY_ROUNDS = 2
#: relative increase of the stage cost above which parameters set aside only for their
#: correlation are kept fitted after all
COST_TOLERANCE = 0.02
#: a rise of the validity penalties whose result costs more than this many times the
#: violating fit's is run from the stage's start values too (:func:`_keep_valid`)
RISE_TOLERANCE = 1.5

ProgressFn = Callable[[str], None]


def fit(
    model: TyreModel,
    data: FitData,
    plan: FitPlan,
    start: ParameterSet,
    *,
    seed: int = 0,
    dynamics: str = "auto",
    progress: ProgressFn | None = None,
    provenance: Mapping[str, Any] | None = None,
) -> FitResult:
    """Fit ``model`` to ``data`` following ``plan`` from ``start``.

    ``dynamics``: ``"steady"`` fits the steady-state model to the binned, up/down-averaged
    sweeps; ``"transient"`` accounts for relaxation-length dynamics (finite-rate sweeps);
    ``"auto"`` takes ``transient`` when the data's metadata say they are transient.

    Transient fits run in passes. Pass 1 fits the pure-slip stages to the averaged
    sweeps (the slip lag cancels to first order) and then the stages' ``relaxation``
    parameters through the relaxation-length model on the time series (each file and
    each contiguous run of a file its own series). Each later pass replaces the measured
    slips by the lagged slips those relaxation lengths give, rebins, and refits from the
    previous values: the passes before the last only the stages that set the relaxation
    lengths (up to the last one listing ``relaxation`` parameters) and the relaxation
    parameters; the last pass every stage. The last pass is pass :data:`MAX_PASSES`, or
    the one after a pass that changed the relaxation lengths at the data by less than
    :data:`PASS_TOLERANCE` (its de-lagging is then that pass's own).

    Every stage ends with a verdict (fitted, not identified, skipped, failed; see
    :mod:`tyrefit.fit.result`). Stages with no qualifying data are skipped when optional
    and an error (:class:`FitError`) otherwise; a fit in which every stage was skipped
    is an error. A stage that does not converge keeps its start values; the fit fails
    (``FitResult.success`` False) only when a *primary* stage fails.
    """
    plan = for_model(model, plan)
    _check_plan(model, plan, start)
    # one BLAS thread: the trust-region steps factor small Jacobians (hundreds x tens),
    # where a second thread costs 15-40 ms per SVD instead of saving time
    with threadpool_limits(limits=BLAS_THREADS, user_api="blas"):
        return _fit(model, data, plan, start, seed=seed, dynamics=dynamics,
                    progress=progress, provenance=provenance)


def _fit(model: TyreModel, data: FitData, plan: FitPlan, start: ParameterSet, *, seed: int,
         dynamics: str, progress: ProgressFn | None,
         provenance: Mapping[str, Any] | None) -> FitResult:
    if dynamics not in DYNAMICS:
        raise ConfigError(f"dynamics must be one of {', '.join(DYNAMICS)}, not {dynamics!r}")
    dynamic = (dynamics == "transient" or (dynamics == "auto"
               and data.metadata.get("mode") == "transient"))
    if dynamic and (data.series is None or "t" not in data.series):
        raise FitError("a transient fit needs the unbinned time series of the data",
                       hint="give measurements with a time channel, or --dynamics steady")
    rng = np.random.default_rng(seed)
    relax = relaxation_stage(model, plan) if dynamic else None
    passes = MAX_PASSES if relax is not None else 1
    clock = _Clock(progress, passes, time.perf_counter())
    fitting = data
    params = start
    results: list[StageResult] = []
    lengths = relaxation_lengths(model, data, start) if relax is not None else {}
    done: set[str] = set()
    final = relax is None
    pass_number = 0
    for pass_number in range(1, passes + 1):
        final = final or pass_number == passes
        stages = [s for s in plan.stages if not (s.once and s.name in done)]
        if relax is not None:
            if not final:
                # a lag pass: only the stages that set the relaxation lengths
                lag = {s.name for s in plan.stages[:last_relaxation_stage(plan) + 1]}
                stages = [s for s in stages if s.name in lag]
            stages.append(relax)
            if pass_number > 1:
                fitting = delagged(model, data, params)
        results = []
        for index, stage in enumerate(stages):
            clock.stage(pass_number, index, len(stages), stage)
            # transient stages see the measured (kinematic) slips; the others, after
            # pass 1, the de-lagged ones
            source = data if stage.transient else fitting
            if stage is relax:
                stage = relaxation_of_fitted(
                    relax, plan, {r.name for r in results if r.status == "fitted"})
            missing = [r for r in results if r.name in stage.after
                       and r.status in ("skipped", "failed", "not identified")]
            if missing:
                result = StageResult(stage.name, stage.title, "skipped",
                                     f"builds on stage {missing[0].name}, which was "
                                     f"{missing[0].status}", selection=stage.select.describe(),
                                     primary=stage.primary)
            else:
                result, params = _run_stage(model, source, stage, params, start, rng)
            clock.done(result)
            results.append(result)
            done.add(stage.name)
        if all(r.status == "skipped" for r in results):
            raise FitError("no stage of the plan found data to fit: " + "; ".join(
                f"{r.name}: {r.reason}" for r in results),
                hint="check the data with 'tyrefit inspect'")
        if final:
            break
        current = relaxation_lengths(model, data, params)
        # the lengths settled: the next pass's de-lagging is this one's, so it is the last
        final = all(np.max(np.abs(current[k] - lengths[k]) / np.maximum(lengths[k], 1e-6))
                    <= PASS_TOLERANCE for k in current)
        lengths = current
    prov = {"tyrefit_version": __version__, "seed": seed,
            "dynamics": (f"transient ({pass_number} passes, slips de-lagged)" if relax
                         else "steady"),
            "date": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
            "inputs": [dict(s) for s in data.sources], **dict(provenance or {})}
    findings = tuple({"severity": f.severity, "message": f.message,
                      "parameter": f.parameter, "details": dict(f.details)}
                     for f in check_fitted(model, params) if f.severity != "info")
    return FitResult(model=model.name, params=params, start=start, stages=tuple(results),
                     plan=plan.to_dict(), provenance=prov, warnings=tuple(_warnings(results)),
                     headline=headline_metrics(model, params, data, results,
                                               transient=relax is not None),
                     findings=findings)


class _Clock:
    """Progress lines: pass k of N, stage i of M, and an estimate of the time left."""

    def __init__(self, progress: ProgressFn | None, passes: int, t0: float) -> None:
        self.progress, self.passes, self.t0 = progress, passes, t0
        self.finished = 0
        self.total = 0

    def stage(self, pass_number: int, index: int, count: int, stage: Stage) -> None:
        if self.progress is None:
            return
        self.total = max(self.total, self.finished - index + count * (self.passes
                                                                        - pass_number + 1))
        elapsed = time.perf_counter() - self.t0
        left = ""
        if self.finished:
            left = f", about {elapsed / self.finished * (self.total - self.finished):.0f} s left"
        where = f"pass {pass_number}/{self.passes}, " if self.passes > 1 else ""
        self.progress(f"[{where}stage {index + 1}/{count}{left}] {stage.name}: "
                      f"{stage.title or 'no title'}")

    def done(self, result: StageResult) -> None:
        self.finished += 1
        if self.progress is None:
            return
        self.progress(f"  {result.name}: {result.status}"
                      + (f" ({result.reason})" if result.reason else "")
                      + "".join(f", {m.channel} NRMSE {m.nrmse_pct:.2f} %"
                                for m in result.metrics))


def headline_metrics(model: TyreModel, params: ParameterSet, data: FitData,
                     results: list[StageResult], *, transient: bool = False
                     ) -> tuple[ChannelMetrics, ...]:
    """Per channel a fitted stage fits, the error of ``params`` on every kept row of the
    data (the unbinned series when there is one): the figure a user should quote."""
    channels = list(dict.fromkeys(m.channel for r in results if r.status == "fitted"
                                  for m in r.metrics))
    rows = data.series if data.series is not None else data.frame
    channels = [c for c in channels if c in rows]
    if not channels or rows.empty:
        return ()
    if transient and "t" in rows:
        from tyrefit.models.transient import evaluate_transient

        t = rows["t"].to_numpy(dtype=float)
        starts = run_bounds(t, files_of(rows))[0]
        out = evaluate_transient(model, params, monotone_time(t, starts), restarts=starts,
                                 **inputs_from(rows))
        predicted = {c: out[c] for c in channels}
    else:
        predicted = predict_steady(model, params, rows, tuple(channels))
    targets = {}
    for c in channels:
        y = rows[c].to_numpy(dtype=float)
        ok = np.isfinite(y)
        targets[c] = y[ok]
        predicted[c] = np.asarray(predicted[c])[ok]
    return channel_metrics(targets, predicted)


def _run_stage(model: TyreModel, data: FitData, stage: Stage, params: ParameterSet,
               start: ParameterSet, rng: np.random.Generator
               ) -> tuple[StageResult, ParameterSet]:
    """Run one stage from ``params``; returns its result and the parameters after it."""
    t0 = time.perf_counter()
    base = {"name": stage.name, "title": stage.title, "selection": stage.select.describe(),
            "primary": stage.primary}
    q = qualify(stage, data)
    rows, held = q.rows, dict(q.held)
    if q.reason:
        if stage.optional:
            return StageResult(status="skipped", reason=q.reason, held=tuple(held.values()),
                               n_points=len(rows), **base), params
        raise FitError(f"stage '{stage.name}' ({stage.title or 'no title'}): {q.reason}",
                       hint="check the data with 'tyrefit inspect', or drop the stage from "
                       "the plan (--stages)")
    free = [n for n in stage.vary if n not in held]
    base["n_points"] = len(rows)
    base["segments"] = tuple(sorted(set(rows["segment"].astype(int))))
    seeded = params.with_values(**stage.start) if stage.start else params
    problem = StageProblem(model, seeded, rows, stage, data.series)
    noise = {c: noise_level(data.series, base["segments"], c) for c in stage.channels}
    quiet = noise_verdict(problem.targets, noise)
    if quiet:
        # nothing to fit: the data are at the noise level whatever the parameters
        return _not_identified(problem, params, start, free, held, quiet, base, t0)
    outcome = minimise(problem, _lm_parameters(model, stage, seeded, free), stage, rng)
    outcome = _keep_valid(model, stage, rows, problem, outcome, rng)
    if not outcome.success or not np.all(np.isfinite(outcome.residual)):
        if stage.once:
            # a start-value stage: the stages after it refine from wherever it stopped
            return _fitted(problem, outcome, free, seeded, held, None, base, t0,
                           reason=f"start-value stage stopped before converging "
                           f"({outcome.message}); the stages after it refine these values")
        return StageResult(status="failed", reason=f"optimiser did not converge: "
                           f"{outcome.message}; its parameters keep their start values",
                           metrics=problem.metrics(params), held=tuple(held.values()),
                           nfev=outcome.nfev, success=False, message=outcome.message,
                           seconds=time.perf_counter() - t0, raw=outcome.raw, **base), params
    covariance = None
    for round_number in range(1, IDENTIFY_ROUNDS + 1):
        values = {n: float(outcome.params[n].value) for n in free}
        ident = identifiability(_data_residual(problem), values,
                                {n: seeded[n] for n in free}, _bounds(outcome.params, free),
                                jacobian=_data_jacobian(problem, outcome.params))
        covariance = ident.covariance
        dropped = {h.name: h for h in ident.not_identified if h.name in free}
        if not dropped or stage.once:
            break
        trial = _refit(problem, model, stage, seeded, outcome, [n for n in free
                                                               if n not in dropped], rng)
        soft = [n for n, h in dropped.items() if h.detail.get("test") == "correlation"]
        if soft and trial is not None and trial.cost > (1.0 + COST_TOLERANCE) * outcome.cost:
            # setting the correlated ones aside costs the fit: they stay fitted (and
            # their correlation is reported)
            dropped = {n: h for n, h in dropped.items() if n not in soft}
            trial = (_refit(problem, model, stage, seeded, outcome,
                            [n for n in free if n not in dropped], rng) if dropped else None)
            if trial is None:
                break
        held.update(dropped)
        free = [n for n in free if n not in dropped]
        if trial is None:
            return StageResult(status="not identified", reason="the data determine none of "
                               "the stage's parameters; they keep their start values",
                               held=tuple(held.values()), metrics=problem.metrics(seeded),
                               nfev=outcome.nfev, message=outcome.message,
                               seconds=time.perf_counter() - t0, **base), params
        outcome = _keep_valid(model, stage, rows, problem, trial, rng)
        if round_number == IDENTIFY_ROUNDS:
            covariance = identifiability(
                _data_residual(problem), {n: float(outcome.params[n].value) for n in free},
                {n: seeded[n] for n in free}, _bounds(outcome.params, free),
                judge=False, jacobian=_data_jacobian(problem, outcome.params)).covariance
    fitted = problem.values(outcome.params)
    metrics = problem.metrics(fitted)
    verdict = stage_verdict(metrics, problem.targets, noise)
    if verdict:
        return _not_identified(problem, params, start, free, held, verdict, base, t0,
                               outcome, metrics)
    return _fitted(problem, outcome, free, seeded, held, covariance, base, t0, metrics=metrics)


def _not_identified(problem: StageProblem, params: ParameterSet, start: ParameterSet,
                    free: list[str], held: dict[str, Held], verdict: str, base: dict,
                    t0: float, outcome: SolveOutcome | None = None,
                    metrics: tuple[ChannelMetrics, ...] | None = None
                    ) -> tuple[StageResult, ParameterSet]:
    """A stage not identified as a whole (``verdict``: why): its ``free`` parameters keep
    the fit's start values; ``outcome``: the fit that was judged (None: none was run)."""
    reverted = {n: start[n] for n in free}
    held.update({n: Held(n, "not identified", f"the stage is not identified: {verdict}",
                         detail={"test": "stage"}) for n in free})
    if metrics is None:
        metrics = problem.metrics(problem.params)
    fit = ({"nfev": outcome.nfev, "message": outcome.message, "raw": outcome.raw}
           if outcome is not None else {})
    return StageResult(status="not identified", reason=verdict + "; its parameters keep "
                       "the fit's start values", metrics=metrics, held=tuple(held.values()),
                       seconds=time.perf_counter() - t0, **fit, **base
                       ), params.with_values(**reverted)


def _fitted(problem: StageProblem, outcome: SolveOutcome, free: list[str],
            seeded: ParameterSet, held: dict[str, Held], covariance, base: dict, t0: float,
            reason: str = "", metrics: tuple[ChannelMetrics, ...] | None = None
            ) -> tuple[StageResult, ParameterSet]:
    fitted = problem.values(outcome.params)
    if metrics is None:
        metrics = problem.metrics(fitted)
    stderr = (dict(zip(covariance.names, covariance.stderr(), strict=True))
              if covariance is not None else {})
    varied = tuple(
        VariedParameter(n, fitted[n],
                        float(stderr[n]) if np.isfinite(stderr.get(n, np.nan)) else None,
                        seeded[n], (outcome.params[n].min, outcome.params[n].max),
                        at_bound(fitted[n], outcome.params[n].min, outcome.params[n].max)
                        or _order_at_limit(outcome.params, n))
        for n in free)
    result = StageResult(status="fitted", reason=reason, metrics=metrics,
                         varied=varied, held=tuple(held.values()), covariance=covariance,
                         nfev=outcome.nfev, success=outcome.success, message=outcome.message,
                         seconds=time.perf_counter() - t0, raw=outcome.raw, **base)
    return result, fitted


def _keep_valid(model: TyreModel, stage: Stage, rows, problem: StageProblem,
                outcome: SolveOutcome, rng: np.random.Generator) -> SolveOutcome:
    """``outcome``, or, when its parameters fail the check of a written file in one of
    the stage's parameters, the stage refitted from it with the validity penalties of
    :func:`~tyrefit.fit.validity.stage_penalty` at rising weights (from the start, or at
    full weight at once, they trap the optimiser far from the data). The problem keeps
    the full-weight penalty for later refits. The rise stops at the first weight whose
    result meets every condition.

    A rise from a fit far outside the conditions can end trapped far from the data too
    (a multistart's pick among equal fits, E = 757 where the data hardly tell E: Mz
    NRMSE 2.5 % instead of 0.3 %): when its result costs more than
    :data:`RISE_TOLERANCE` times ``outcome``, the rise from the stage's start values is
    run as well, and the lower cost with the full-weight penalties wins."""
    if stage.transient:
        return outcome
    penalty = stage_penalty(model, stage.name, stage.channels, rows)
    params = problem.values(outcome.params)
    # the penalty grid samples the nominal condition the check grades as errors: where
    # every penalty is zero the (slower) check is skipped; the check of the final
    # result still runs on the whole grid
    if (penalty is None or not np.any(penalty(params) > 0)
            or not _invalid(model, params, stage.vary)):
        return outcome
    risen = _rise(model, stage, rows, problem, outcome.params, rng)
    problem.penalty = penalty
    if _cost(problem, risen) > RISE_TOLERANCE * outcome.cost:
        free = [n for n in outcome.params if not n.startswith(ORDER_PREFIX)]
        start = _lm_parameters(model, stage, problem.params, free)
        again = _rise(model, stage, rows, problem, start, rng)
        problem.penalty = penalty
        if _cost(problem, again) < _cost(problem, risen):
            risen = again
    return risen


def _rise(model: TyreModel, stage: Stage, rows, problem: StageProblem,
          lm_params: lmfit.Parameters, rng: np.random.Generator) -> SolveOutcome:
    """The stage fitted from ``lm_params`` with the validity penalties at the rising
    weights of :data:`~tyrefit.fit.validity.CONTINUATION`, each fit from the previous
    one's result, up to the first weight whose result meets every condition (the
    penalties and their gradient are then zero at any weight: the higher weights would
    end where this one did). Leaves the last weight's penalty on ``problem``."""
    outcome = None
    for weight in CONTINUATION:
        problem.penalty = stage_penalty(model, stage.name, stage.channels, rows,
                                        weight=weight)
        outcome = minimise(problem, lm_params, stage, rng)
        lm_params = outcome.params
        if not np.any(problem.penalty(problem.values(outcome.params)) > 0):
            break
    return outcome


def _cost(problem: StageProblem, outcome: SolveOutcome) -> float:
    """The sum of squares of ``problem``'s residuals (with its penalties) at
    ``outcome``."""
    residual = problem.residual(outcome.params)
    return float(residual @ residual)


def _invalid(model: TyreModel, params: ParameterSet, names: tuple[str, ...]) -> bool:
    """Whether ``params`` fail the check of a written file (an error finding) in one of
    ``names`` (a finding about another stage's parameter is not this stage's to fix)."""
    return any(f.severity == "error" and (f.parameter is None or f.parameter in names)
               for f in check_fitted(model, params))


def _data_residual(problem: StageProblem):
    """The stage's residual without the validity penalties (an active constraint pins a
    combination of parameters: judged with it, that combination would look collinear)."""
    def residual(lm_params: lmfit.Parameters) -> np.ndarray:
        saved, problem.penalty = problem.penalty, None
        try:
            return problem.residual(lm_params)
        finally:
            problem.penalty = saved

    return residual


def _data_jacobian(problem: StageProblem, lm_params: lmfit.Parameters):
    """The residual without the penalties and its one-call Jacobian by the model
    parameters (``problem.jacobian``, steps within the bounds of ``lm_params``), for
    :func:`~tyrefit.fit.statistics.identifiability`; None where the problem has no
    one-call Jacobian."""
    if not problem.has_jacobian:
        return None

    def jacobian(values: Mapping[str, float]) -> tuple[np.ndarray, np.ndarray]:
        plain = lmfit.Parameters()
        for name, value in values.items():
            p = lm_params[name]
            # an ordered pair's member is judged as a parameter of its own (its bound
            # at the partner's value)
            plain.add(name, value=float(value), min=min(p.min, value), max=max(p.max, value))
        saved, problem.penalty = problem.penalty, None
        try:
            return problem.residual(plain), problem.jacobian(plain)
        finally:
            problem.penalty = saved

    return jacobian


def _bounds(lm_params: lmfit.Parameters, names: list[str]) -> dict[str, tuple[float, float]]:
    return {n: (lm_params[n].min, lm_params[n].max) for n in names}


def _refit(problem: StageProblem, model: TyreModel, stage: Stage, seeded: ParameterSet,
           outcome: SolveOutcome, free: list[str], rng: np.random.Generator
           ) -> SolveOutcome | None:
    """The stage refitted with only ``free`` varied, the others at their start values;
    None when nothing is left to vary. Two starts: the stage's start values (the fitted
    values of the rest compensated for the ones set aside and may sit far off) and
    ``outcome``'s values; the lower cost wins."""
    if not free:
        return None
    clean = minimise(problem, _lm_parameters(model, stage, seeded, free), stage, rng)
    lm_params = _lm_parameters(model, stage, seeded, free)
    for name in free:
        if not lm_params[name].expr:
            lm_params[name].set(value=float(outcome.params[name].value))
    warm = minimise(problem, lm_params, stage, rng)
    return min((clean, warm), key=lambda o: (not o.success, o.cost))


def _lm_parameters(model: TyreModel, stage: Stage, seeded: ParameterSet, free: list[str]
                   ) -> lmfit.Parameters:
    lm_params = lmfit.Parameters()
    for name in free:
        lo, hi = stage.bounds.get(name, model.spec[name].bounds)
        value = seeded[name]
        if not lo <= value <= hi:
            raise FitError(f"stage '{stage.name}': start value {name} = {value:g} lies outside "
                           f"its bounds [{lo:g}, {hi:g}]",
                           hint="widen the bounds in the plan or change the start file")
        lm_params.add(name, value=value, min=lo, max=hi)
    for low, high in stage.ordered:
        _order(lm_params, low, high, seeded, stage.name)
    return lm_params



def _check_plan(model: TyreModel, plan: FitPlan, start: ParameterSet) -> None:
    for stage in plan.stages:
        for name in (*stage.vary, *stage.start, *stage.bounds,
                     *(n for pair in stage.ordered for n in pair)):
            if name not in model.spec:
                raise ConfigError(f"stage '{stage.name}': model {model.name} has no "
                                  f"parameter '{name}'", hint=did_you_mean(name, model.spec))
        for name, value in stage.start.items():
            lo, hi = stage.bounds.get(name, model.spec[name].bounds)
            if not lo <= value <= hi:
                raise FitError(f"stage '{stage.name}': start value {name} = {value:g} lies "
                               f"outside its bounds [{lo:g}, {hi:g}]")
    if start.spec is not model.spec:
        missing = [n for n in model.spec if n not in start]
        if missing:
            raise FitError(f"the start parameters are not for model {model.name} "
                           f"(missing {missing[0]})",
                           hint="give a start file of the same model version")


def _order(lm_params: lmfit.Parameters, low: str, high: str, params: ParameterSet,
           stage: str) -> None:
    """Keep ``low <= high`` during the fit (for example UMIN <= UMAX): with both free,
    ``low`` becomes ``lo + f (high - lo)`` with the fraction ``f`` in [0, 1] the fitted
    parameter; with one free, its bound moves to the other's value."""
    if params[low] > params[high] + 1e-9 * max(abs(params[high]), 1.0):
        raise FitError(f"stage '{stage}': start values {low} = {params[low]:g} > "
                       f"{high} = {params[high]:g}, but the plan orders {low} <= {high}",
                       hint="change the start file")
    if low in lm_params and high in lm_params:
        p = lm_params[low]
        lo = p.min if math.isfinite(p.min) else min(p.value, 0.0)
        span = lm_params[high].value - lo
        fraction = (p.value - lo) / span if span > 0 else 1.0
        lm_params.add(f"{ORDER_PREFIX}{low}", value=min(max(fraction, 0.0), 1.0),
                      min=0.0, max=1.0)
        # min(): the fraction 1 must not give a low one rounding above high
        p.set(expr=f"min({high}, {lo!r} + {ORDER_PREFIX}{low} * ({high} - {lo!r}))")
    elif low in lm_params:
        lm_params[low].set(max=min(lm_params[low].max, params[high]))
    elif high in lm_params:
        lm_params[high].set(min=max(lm_params[high].min, params[low]))


def _order_at_limit(lm_params: lmfit.Parameters, name: str) -> bool:
    """Whether ``name`` of an ordered pair ended at its lower bound or at its partner."""
    fraction = lm_params.get(f"{ORDER_PREFIX}{name}")
    return fraction is not None and at_bound(fraction.value, 0.0, 1.0)


def _warnings(results: list[StageResult]) -> list[str]:
    """What a user must know, one line per stage and kind."""
    out = []
    for s in results:
        if s.status in ("failed", "not identified"):
            out.append(f"stage {s.name} {s.status}: {s.reason}")
        if s.status == "skipped":
            out.append(f"stage {s.name} was skipped, its parameters keep their start "
                       f"values: {s.reason}")
        groups: dict[str, list[str]] = {}
        for h in s.held:
            if s.status != "not identified" or h.detail.get("test") != "stage":
                key = (f"not excited ({h.channel} not varied)" if h.kind == "not excited"
                       else f"not identified ({h.detail.get('test', 'fit')})")
                groups.setdefault(key, []).append(h.name)
        for key, names in groups.items():
            out.append(f"stage {s.name}: kept at start, {key}: {', '.join(names)}")
        bound = [p.name for p in s.varied if p.at_bound]
        if bound:
            out.append(f"stage {s.name}: ended at a bound: {', '.join(bound)}")
        if s.strong_correlations:
            out.append(f"stage {s.name}: {len(s.strong_correlations)} parameter pairs "
                       "correlated above 0.95")
    return out

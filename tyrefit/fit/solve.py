"""The optimiser calls of a stage: lmfit least squares, multistart and global search.

:func:`minimise` returns a :class:`SolveOutcome`, tyrefit's own typed record of the run;
lmfit's ``MinimizerResult`` is kept as ``raw`` and never edited.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, replace
from typing import Any, Protocol

import lmfit
import numpy as np

from tyrefit.errors import ConfigError
from tyrefit.fit.plan import Stage

#: robust-loss scale on residuals normalised by the channel peak (5 % of peak)
F_SCALE = 0.05
#: relative change of the cost (ftol) and of the parameters (xtol) that ends a least-squares
#: run: tighter only crawls along flat directions (unidentifiable parameter combinations)
TOLERANCE = 1e-6
#: least-squares restarts from the previous result, while the cost drops by > RESTART_GAIN
RESTARTS = 5
RESTART_GAIN = 1e-3
#: relative cost decrease per chunk of evaluations below which a run is called stalled
STALL = 5e-3


class Residual(Protocol):
    """A stage's residuals; a problem whose ``has_jacobian`` is True also gives their
    Jacobian by the free variables, ``jacobian(lm_params)`` (then used instead of
    scipy's finite differences of ``residual``)."""

    def residual(self, lm_params: lmfit.Parameters) -> np.ndarray: ...


@dataclass(frozen=True)
class SolveOutcome:
    """One optimiser run: the parameters it ended at and how it ended.

    ``success``: converged (or ``stalled``: accepted because the cost no longer fell,
    a flat direction).
    """

    params: lmfit.Parameters
    success: bool
    message: str
    nfev: int
    residual: np.ndarray
    stalled: bool = False
    raw: Any = None

    @property
    def cost(self) -> float:
        return float(np.sum(np.asarray(self.residual) ** 2))

    @classmethod
    def of(cls, result: Any) -> SolveOutcome:
        return cls(params=result.params, success=bool(result.success),
                   message=str(result.message), nfev=int(result.nfev),
                   residual=np.asarray(result.residual, dtype=float), raw=result)


def minimise(problem: Residual, lm_params: lmfit.Parameters, stage: Stage,
             rng: np.random.Generator) -> SolveOutcome:
    """Run the stage's method from ``lm_params``."""
    kws: dict[str, Any] = {}
    if stage.max_nfev:
        kws["max_nfev"] = stage.max_nfev
    if stage.method == "differential_evolution":
        unbounded = [n for n, p in lm_params.items() if not p.expr
                     and not (math.isfinite(p.min) and math.isfinite(p.max))]
        if unbounded:
            raise ConfigError(f"stage '{stage.name}': differential_evolution needs finite "
                              f"bounds for every varied parameter ({unbounded[0]} has none)")
        first = lmfit.minimize(problem.residual, lm_params, method="differential_evolution",
                               seed=int(rng.integers(2**31)), **kws)
        return polish(problem, first.params, stage)
    best = polish(problem, lm_params, stage)
    if stage.method == "multistart":
        for _ in range(max(stage.starts - 1, 0)):
            candidate = polish(problem, perturbed(lm_params, rng), stage)
            # a converged candidate beats a failed one; then the lower cost wins
            if (candidate.success, -candidate.cost) > (best.success, -best.cost):
                best = candidate
    return best


def polish(problem: Residual, lm_params: lmfit.Parameters, stage: Stage) -> SolveOutcome:
    """Least squares in chunks of the evaluation budget, restarted from its own result.

    A restart helps when the trust region collapsed on the first steps from a poor start
    (``ftol`` met by tiny steps far from the minimum); a run that ends on ``gtol`` (the
    gradient vanishes) is not restarted. A run that keeps hitting its
    chunk limit while the cost falls by less than :data:`STALL` per chunk is crawling
    along a flat direction (an unidentifiable parameter combination): it is accepted as
    ``stalled``, and its message says so.
    """
    kws: dict[str, Any] = {"loss": stage.loss, "ftol": TOLERANCE, "xtol": TOLERANCE}
    if stage.loss != "linear":
        kws["f_scale"] = F_SCALE
    budget = stage.max_nfev or 200 * (len(lm_params) + 1)
    chunk = max(budget // 10, 50 * (len(lm_params) + 1), 2)
    start_cost = float(np.sum(problem.residual(lm_params) ** 2))
    # the Jacobian at the end of a run (scipy computes it after the last accepted step)
    # is the first one of the restart from there
    last: dict[tuple[float, ...], np.ndarray] = {}

    def run(params: lmfit.Parameters, limit: int) -> SolveOutcome:
        with warnings.catch_warnings():
            # lmfit's own uncertainties (not used: tyrefit.fit.statistics judges the result
            # in the model's parameters) take square roots of negative variances on a
            # near-singular problem
            warnings.filterwarnings("ignore", category=RuntimeWarning, module="lmfit")
            return least_squares(params, limit)

    def least_squares(params: lmfit.Parameters, limit: int) -> SolveOutcome:
        if not getattr(problem, "has_jacobian", False):
            return SolveOutcome.of(lmfit.minimize(problem.residual, params,
                                                  method="least_squares", max_nfev=limit,
                                                  **kws))
        # one call per Jacobian; the budget still counts the residual evaluations the
        # finite differences would have made (a Jacobian as one per variable)
        columns = sum(1 for p in params.values() if p.vary and not p.expr)
        calls = [0]

        def jacobian(lm_params: lmfit.Parameters) -> np.ndarray:
            calls[0] += 1
            x = tuple(p.value for p in lm_params.values() if p.vary and not p.expr)
            if x not in last:
                last.clear()
                last[x] = problem.jacobian(lm_params)
            return last[x].copy()  # (scipy scales it in place for robust losses)

        outcome = SolveOutcome.of(lmfit.minimize(
            problem.residual, params, method="least_squares", jac=jacobian,
            max_nfev=max(limit // (columns + 1), 2), **kws))
        return replace(outcome, nfev=outcome.nfev + columns * calls[0])

    result = run(lm_params, min(chunk, budget))
    nfev = result.nfev + 1
    restarts = 0
    if result.success and "gtol" in result.message:
        # ended where the gradient vanishes, not on collapsed steps: a restart from there
        # only confirms it
        return replace(result, nfev=nfev)
    if (chunk < budget and not result.success
            and 1.0 - result.cost / max(start_cost, 1e-300) < STALL):
        # a warm start (a later pass of a transient fit) already at the bottom of a flat
        # valley: the first chunk is the stretch that shows it
        return _stalled(result, result.nfev, budget)
    while nfev < budget:
        again = run(result.params, min(chunk, budget - nfev))
        nfev += again.nfev
        gain = 1.0 - again.cost / max(result.cost, 1e-300)
        stalled = not result.success and not again.success and gain < STALL
        result = again if again.cost <= result.cost or again.success else result
        if stalled:
            return _stalled(result, again.nfev, nfev)
        if result.success:
            restarts += 1
            if gain < RESTART_GAIN or restarts > RESTARTS:
                break
    return replace(result, nfev=nfev)


def _stalled(result: SolveOutcome, evaluations: int, nfev: int) -> SolveOutcome:
    return replace(result, success=True, stalled=True, nfev=nfev,
                   message=(f"stalled: the cost fell by less than {STALL:g} over the last "
                            f"{evaluations} evaluations (a flat direction: correlated or "
                            "unidentifiable parameters)"))


def perturbed(lm_params: lmfit.Parameters, rng: np.random.Generator) -> lmfit.Parameters:
    """A random start within the bounds (half the value's size around it when unbounded)."""
    trial = lm_params.copy()
    for p in trial.values():
        if p.expr:
            continue
        if math.isfinite(p.min) and math.isfinite(p.max):
            value = rng.uniform(p.min, p.max)
        else:
            spread = 0.5 * abs(p.value) if p.value != 0 else 0.1
            value = p.value + spread * rng.standard_normal()
            value = min(max(value, p.min), p.max)
        p.set(value=value)
    return trial

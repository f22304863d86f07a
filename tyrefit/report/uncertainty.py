"""Uncertainty of fitted curves from the parameter covariance.

Each fitted stage has a covariance of its fitted parameters: the one the result keeps
(``covariance``: names and matrix, :class:`tyrefit.fit.result.Covariance`), or for results
written before it was kept, the one rebuilt from the standard errors and correlations
(``C_ij = r_ij σ_i σ_j``, ``r`` = 0 for pairs it does not list). Stages are fitted one
after the other, so the covariance of the whole fit is taken block-diagonal, one block
per stage; a parameter that a later stage fits again takes its block from that later
stage.

A curve ``y(x; p)`` then has the linearised variance ``σ_y² = J C Jᵀ`` (first-order
propagation, the rule of lmfit's ``ModelResult.eval_uncertainty``), with the Jacobian
``J = ∂y/∂p`` by central finite differences of :data:`STEP` standard errors, one-sided
at a bound. The band drawn is ``y ± 1.96 σ_y`` (95 % if the linearisation
holds).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from tyrefit.errors import ParameterError
from tyrefit.params import ParameterSet

#: finite-difference step as a fraction of the parameter's standard error
STEP = 1e-5
#: half-width of the band in standard deviations (95 % two-sided)
Z95 = 1.959963984540054


@dataclass(frozen=True)
class Covariance:
    """Covariance ``matrix`` [unit_i·unit_j] of the parameters ``names`` of one stage."""

    stage: str
    names: tuple[str, ...]
    matrix: np.ndarray

    @property
    def stderr(self) -> np.ndarray:
        return np.sqrt(np.maximum(np.diag(self.matrix), 0.0))


def from_stage_dict(stage: Mapping[str, Any]) -> Covariance | None:
    """From a stage of a result JSON: its ``covariance``, else ``parameters[].stderr``
    and ``correlations``."""
    kept = stage.get("covariance")
    if kept:
        matrix = np.array([[np.nan if x is None else float(x) for x in row]
                           for row in kept["matrix"]], dtype=float)
        if matrix.size and np.all(np.isfinite(matrix)):
            return Covariance(str(stage["name"]), tuple(kept["names"]), matrix)
    params = stage.get("parameters") or {}
    names = [n for n, p in params.items() if p.get("stderr") is not None]
    if not names:
        return None
    sd = np.array([float(params[n]["stderr"]) for n in names])
    index = {n: i for i, n in enumerate(names)}
    corr = np.eye(len(names))
    for a, b, r in stage.get("correlations") or ():
        if a in index and b in index:
            corr[index[a], index[b]] = corr[index[b], index[a]] = float(r)
    return Covariance(str(stage["name"]), tuple(names), corr * np.outer(sd, sd))


def fit_covariances(stages: Sequence[Mapping[str, Any]]) -> list[Covariance]:
    """The covariance blocks of a fit: one per fitted stage, later stages superseding
    earlier ones for the parameters they fit again."""
    blocks = []
    for stage in stages:
        if stage.get("status") != "fitted":
            continue
        cov = from_stage_dict(stage)
        if cov is not None:
            blocks.append(cov)
    out: list[Covariance] = []
    seen: set[str] = set()
    for cov in reversed(blocks):
        keep = [i for i, n in enumerate(cov.names) if n not in seen]
        if keep:
            out.append(Covariance(cov.stage, tuple(cov.names[i] for i in keep),
                                  cov.matrix[np.ix_(keep, keep)]))
        seen |= set(cov.names)
    return out[::-1]


def jacobian(evaluate: Callable[[ParameterSet], Mapping[str, np.ndarray]],
             params: ParameterSet, names: Sequence[str], stderr: np.ndarray,
             channels: Sequence[str]) -> dict[str, np.ndarray]:
    """``∂y/∂p`` [channel unit / parameter unit] of ``evaluate(params)[channel]`` for the
    parameters ``names`` (points × parameters), by central differences of
    ``STEP · stderr`` (one-sided at a bound); zero where the standard error is zero."""
    n = len(next(iter(evaluate(params).values()))) if channels else 0
    out = {c: np.zeros((n, len(names))) for c in channels}
    for j, (name, sigma) in enumerate(zip(names, stderr, strict=True)):
        if not sigma > 0:
            continue
        value = params[name]
        lo, hi = params.spec[name].bounds
        h = max(STEP * float(sigma), 1e-9 * abs(value))
        up, plus = _step(evaluate, params, name, min(value + h, hi))
        down, minus = _step(evaluate, params, name, max(value - h, lo))
        if not up > down:
            continue
        for c in channels:
            out[c][:, j] = (plus[c] - minus[c]) / (up - down)
    return out


def _step(evaluate: Callable[[ParameterSet], Mapping[str, np.ndarray]],
          params: ParameterSet, name: str, value: float
          ) -> tuple[float, Mapping[str, np.ndarray]]:
    """``(value, evaluate(params with name = value))``; a step the model refuses (an
    ordered pair such as UMIN <= UMAX crossed) falls back to the parameter's own value,
    so the difference becomes one-sided."""
    try:
        return value, evaluate(params.with_values(**{name: value}))
    except ParameterError:
        return params[name], evaluate(params)


def curve_sigma(evaluate: Callable[[ParameterSet], Mapping[str, np.ndarray]],
                params: ParameterSet, covariances: Sequence[Covariance],
                channels: Sequence[str]) -> dict[str, np.ndarray]:
    """Standard deviation of each channel of ``evaluate(params)`` from the covariance
    blocks (``σ² = Σ_blocks J C Jᵀ``; module docstring)."""
    base = evaluate(params)
    variance = {c: np.zeros_like(np.asarray(base[c], dtype=float)) for c in channels}
    for cov in covariances:
        jac = jacobian(evaluate, params, cov.names, cov.stderr, channels)
        for c in channels:
            variance[c] += np.einsum("ij,jk,ik->i", jac[c], cov.matrix, jac[c])
    return {c: np.sqrt(np.maximum(v, 0.0)) for c, v in variance.items()}

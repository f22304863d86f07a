"""Statistics of a fitted stage: covariance, correlations and identifiability.

The covariance of the varied parameters is ``(JᵀJ)⁻¹ χ²/(N − n)`` (as lmfit computes it),
from the Jacobian of the stage's residuals at the result. A parameter is *not identified*
when the data cannot determine it: its standard error exceeds
:data:`STDERR_RATIO` × max(|value|, |start|, :data:`STDERR_FLOOR`), it is the less
determined member of a pair correlated beyond :data:`CORRELATION_LIMIT`, or it leads a
direction of the scaled Jacobian whose singular value is below :data:`SINGULAR` of the
largest (a degenerate direction); parameters are set aside one at a time, worst first
(:func:`identifiability`). A stage whose fit explains
less than :data:`MIN_R2` of the variance of its data, or whose signal is at the noise
level of the measurement, is not identified as a whole.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import lmfit
import numpy as np
import pandas as pd

from tyrefit.fit.problem import ORDER_PREFIX
from tyrefit.fit.result import ChannelMetrics, Covariance, Held

STDERR_RATIO = 10.0
STDERR_FLOOR = 0.01
CORRELATION_LIMIT = 0.99
SINGULAR = 1e-7
MIN_R2 = 0.5
#: the data's spread must exceed this many times the noise of one sample
SIGNAL_TO_NOISE = 2.0
#: relative finite-difference step of the Jacobian (scipy's forward step)
JACOBIAN_STEP = 1.5e-8


def moved(lm_params: lmfit.Parameters, name: str, relative: float
          ) -> tuple[lmfit.Parameters, float]:
    """A copy with ``name`` moved by a small step (down at its upper bound), expression
    parameters updated; and the step."""
    value = lm_params[name].value
    step = relative * max(abs(value), 1.0)
    if value + step > lm_params[name].max:
        step = -step
    out = lm_params.copy()
    out[name].set(value=value + step)
    out.update_constraints()
    return out, step


def variables(lm_params: lmfit.Parameters) -> list[str]:
    """The free variables of an lmfit parameter set (no expressions)."""
    return [n for n, p in lm_params.items() if p.vary and not p.expr]


def jacobian(residual, lm_params: lmfit.Parameters, names: Sequence[str],
             base: np.ndarray | None = None) -> np.ndarray:
    """Forward-difference Jacobian of ``residual`` by the variables ``names``."""
    base = residual(lm_params) if base is None else base
    jac = np.empty((base.size, len(names)))
    for j, name in enumerate(names):
        shifted, step = moved(lm_params, name, JACOBIAN_STEP)
        jac[:, j] = (residual(shifted) - base) / step
    return jac


def variable_covariance(jac: np.ndarray, residual: np.ndarray) -> np.ndarray | None:
    """``(JᵀJ)⁻¹ χ²/(N − n)``, or None when it does not exist (a singular J)."""
    dof = residual.size - jac.shape[1]
    if jac.shape[1] == 0 or dof <= 0:
        return None
    try:
        covar = np.linalg.inv(jac.T @ jac) * float(residual @ residual) / dof
    except np.linalg.LinAlgError:
        return None
    return covar if np.all(np.isfinite(covar)) else None


def parameter_covariance(lm_params: lmfit.Parameters, var_names: Sequence[str],
                         covar: np.ndarray, names: Sequence[str]) -> Covariance:
    """Covariance of the model parameters ``names`` from the covariance of the fit's
    variables, mapped through the Jacobian of the parameters by the variables (an
    ordered pair's ``low`` is an expression of a fraction and its partner)."""
    jac = np.zeros((len(names), len(var_names)))
    for j, var in enumerate(var_names):
        shifted, step = moved(lm_params, var, 1e-7)
        jac[:, j] = [(shifted[n].value - lm_params[n].value) / step for n in names]
    return Covariance(tuple(names), jac @ np.asarray(covar, dtype=float) @ jac.T)


@dataclass(frozen=True)
class Identifiability:
    """What the Jacobian at a stage's result says: the covariance of its parameters and
    the parameters the data do not determine (with the reason)."""

    covariance: Covariance | None
    not_identified: tuple[Held, ...]


def identifiability(residual, lm_params: lmfit.Parameters, names: Sequence[str],
                    starts: dict[str, float], covar: np.ndarray | None = None,
                    var_names: Sequence[str] = ()) -> Identifiability:
    """Covariance and not-identified parameters of a stage result (see the module doc).

    ``names``: the stage's free model parameters; ``starts``: their start values;
    ``covar``/``var_names``: lmfit's covariance of the variables when it has one.

    Parameters are judged one at a time, worst first, on the Jacobian at the result:
    the worst offender (a member of a degenerate direction, else the largest standard
    error relative to its size, else the less determined member of a pair correlated
    beyond :data:`CORRELATION_LIMIT`) is set aside and the others judged again with it
    fixed (the covariance of the rest given it), until every remaining parameter passes.
    Returns the covariance of all ``names`` when none is set aside."""
    var_names = list(var_names) or variables(lm_params)
    base = residual(lm_params)
    jac = jacobian(residual, lm_params, var_names, base)
    dof = base.size - len(var_names)
    scale2 = float(base @ base) / dof if dof > 0 else math.nan
    model_name = {v: v.removeprefix(ORDER_PREFIX) for v in var_names}
    size = np.array([max(abs(lm_params[v].value),
                         0.0 if v.startswith(ORDER_PREFIX) else abs(starts.get(v, 0.0)),
                         STDERR_FLOOR) for v in var_names])
    info = (jac * size).T @ (jac * size)    # information of the relative parameters
    remaining = list(range(len(var_names)))
    held: dict[str, Held] = {}
    while remaining and math.isfinite(scale2):
        worst = _worst(info[np.ix_(remaining, remaining)], scale2)
        if worst is None:
            break
        index, test, detail, reason = worst
        name = model_name[var_names[remaining[index]]]
        if "partner" in detail:
            detail["partner"] = model_name[var_names[remaining[detail["partner"]]]]
            reason = reason.format(partner=detail["partner"])
        held[name] = Held(name, "not identified", reason, detail={"test": test, **detail})
        del remaining[index]
    if held:
        return Identifiability(None, tuple(held.values()))
    if covar is None:
        covar = variable_covariance(jac, base)
    cov = (parameter_covariance(lm_params, var_names, covar, names)
           if covar is not None else None)
    return Identifiability(cov, ())


def _worst(info: np.ndarray, scale2: float) -> tuple[int, str, dict, str] | None:
    """The worst-determined relative parameter of an information matrix ``JᵀJ`` (in
    units of each parameter's size), or None when all pass."""
    w, v = np.linalg.eigh(info)
    if w[-1] <= 0:
        return 0, "singular", {}, "the data do not depend on it"
    if w[0] < SINGULAR ** 2 * w[-1]:
        return (int(np.argmax(np.abs(v[:, 0]))), "singular", {},
                "the data cannot tell it from a change of the other parameters (a "
                "degenerate direction of the Jacobian)")
    cov = np.linalg.inv(info) * scale2
    relative = np.sqrt(np.clip(np.diag(cov), 0.0, None))
    worst = int(np.argmax(relative))
    if relative[worst] > STDERR_RATIO:
        return (worst, "stderr", {"relative_stderr": float(relative[worst])},
                f"standard error {relative[worst]:.3g} times its size (more than "
                f"{STDERR_RATIO:g})")
    r = cov / np.outer(relative, relative)
    np.fill_diagonal(r, 0.0)
    i, k = np.unravel_index(int(np.argmax(np.abs(r))), r.shape)
    if abs(r[i, k]) > CORRELATION_LIMIT:
        worse, partner = (i, k) if relative[i] >= relative[k] else (k, i)
        return (int(worse), "correlation", {"partner": int(partner), "r": float(r[i, k])},
                f"correlated {r[i, k]:+.4f} with {{partner}}: the data determine only "
                "their combination")
    return None


def noise_level(series: pd.DataFrame | None, segments: Sequence[int], channel: str
                ) -> float | None:
    """Noise of one sample of ``channel`` [SI] in ``segments`` of the unbinned series:
    the robust spread of the sample-to-sample differences over √2 (None without data)."""
    if series is None or channel not in series or "segment" not in series:
        return None
    rows = series.loc[series["segment"].isin(list(segments))]
    if len(rows) < 10:
        return None
    steps = np.concatenate([np.diff(g[channel].to_numpy(dtype=float))
                            for _, g in rows.groupby("segment", sort=False) if len(g) > 1])
    steps = steps[np.isfinite(steps)]
    if steps.size < 10:
        return None
    return float(1.4826 * np.median(np.abs(steps - np.median(steps))) / math.sqrt(2.0))


def stage_verdict(metrics: Sequence[ChannelMetrics], targets: dict[str, np.ndarray],
                  noise: dict[str, float | None]) -> str:
    """Why a fitted stage is not identified as a whole ("" when it is identified)."""
    reasons = []
    for m in metrics:
        y = targets.get(m.channel)
        spread = float(np.std(y)) if y is not None and y.size else 0.0
        level = noise.get(m.channel)
        if level is not None and spread < SIGNAL_TO_NOISE * level:
            reasons.append(f"{m.channel} varies by {spread:.3g} (standard deviation), not "
                           f"above the noise of one sample ({level:.3g})")
        elif math.isfinite(m.r2) and m.r2 < MIN_R2:
            reasons.append(f"{m.channel}: the fit explains {100 * max(m.r2, 0.0):.1f} % of "
                           f"the data's variance (R² = {m.r2:.3f} < {MIN_R2:g})")
    return "; ".join(reasons) if len(reasons) == len(metrics) and reasons else ""


def at_bound(value: float, lo: float, hi: float) -> bool:
    """Whether ``value`` sits on one of its bounds (within 1e-6 of the span)."""
    span = (hi - lo) if math.isfinite(hi - lo) else max(abs(value), 1.0)
    return (math.isfinite(lo) and value - lo < 1e-6 * span) or (
        math.isfinite(hi) and hi - value < 1e-6 * span)


def _finite(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None

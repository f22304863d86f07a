"""Statistics of a fitted stage: covariance, correlations and identifiability.

The covariance of the varied parameters is ``(JᵀJ)⁻¹ χ²/(N − n)`` (as lmfit computes it),
from the Jacobian of the stage's residuals at the result. A parameter is *not identified*
when the data cannot determine it: its standard error exceeds
:data:`STDERR_RATIO` × max(|value|, |start|, :data:`STDERR_FLOOR`), it is the less
determined member of a pair correlated beyond :data:`CORRELATION_LIMIT`, or it belongs
to a direction of the scaled Jacobian whose singular value is below :data:`SINGULAR`
of the largest (an exactly degenerate group: every member). A stage whose fit explains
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

from tyrefit.fit.result import ChannelMetrics, Covariance, Held

STDERR_RATIO = 10.0
STDERR_FLOOR = 0.01
CORRELATION_LIMIT = 0.99
SINGULAR = 1e-7
#: share of a singular vector that names a parameter as a member of a degenerate group
MEMBER_SHARE = 0.2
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

    A degenerate direction of the scaled Jacobian names one parameter, its largest
    member (the others then determine the combination): when there is one, only those
    are returned, and the caller refits before the covariance is judged."""
    var_names = list(var_names) or variables(lm_params)
    base = residual(lm_params)
    jac = jacobian(residual, lm_params, var_names, base)
    values = {n: float(lm_params[n].value) for n in names}
    typical = np.array([max(abs(lm_params[v].value), STDERR_FLOOR) for v in var_names])
    degenerate = [(var_names[i], [var_names[k] for k in partners])
                  for i, partners in _degenerate(jac * typical) if var_names[i] in values]
    if degenerate:
        return Identifiability(None, tuple(
            Held(name, "not identified", "the data cannot tell it from "
                 + (", ".join(partners) if partners else "a change of the other parameters")
                 + " (a degenerate direction of the Jacobian)",
                 detail={"test": "singular", "partners": partners})
            for name, partners in degenerate))
    if covar is None:
        covar = variable_covariance(jac, base)
    if covar is None:
        return Identifiability(None, ())
    cov = parameter_covariance(lm_params, var_names, covar, names)
    held: dict[str, Held] = {}
    relative = {}
    for name, err in zip(names, cov.stderr(), strict=True):
        size = max(abs(values[name]), abs(starts.get(name, 0.0)), STDERR_FLOOR)
        relative[name] = err / size if math.isfinite(err) else math.inf
        if relative[name] > STDERR_RATIO:
            held[name] = Held(name, "not identified",
                              f"standard error {err:.3g} is more than {STDERR_RATIO:g} times "
                              f"its size {size:.3g}",
                              detail={"test": "stderr", "stderr": _finite(err),
                                      "size": size})
    for a, b, r in sorted(cov.correlations(), key=lambda c: -abs(c[2])):
        if abs(r) <= CORRELATION_LIMIT or a in held or b in held:
            continue
        worse, partner = (a, b) if relative[a] >= relative[b] else (b, a)
        held[worse] = Held(worse, "not identified",
                           f"correlated {r:+.4f} with {partner}: the data determine only "
                           "their combination",
                           detail={"test": "correlation", "partner": partner, "r": r})
    return Identifiability(cov, tuple(held.values()))


def _degenerate(jac: np.ndarray) -> list[tuple[int, list[int]]]:
    """For each direction whose singular value is below :data:`SINGULAR` of the
    largest: its largest member and the other members (share above
    :data:`MEMBER_SHARE`)."""
    if jac.size == 0 or not np.all(np.isfinite(jac)):
        return []
    _, s, vt = np.linalg.svd(jac, full_matrices=False)
    if s.size == 0 or s[0] <= 0:
        return [(0, [])]
    out: list[tuple[int, list[int]]] = []
    taken: set[int] = set()
    for value, vector in zip(s, vt, strict=True):
        if value >= SINGULAR * s[0]:
            continue
        share = np.abs(vector)
        share[list(taken)] = 0.0
        lead = int(np.argmax(share))
        if share[lead] <= 0:
            continue
        taken.add(lead)
        out.append((lead, [int(k) for k in np.flatnonzero(share > MEMBER_SHARE)
                           if k != lead]))
    return out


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

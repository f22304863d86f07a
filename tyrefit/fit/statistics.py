"""Statistics of a fitted stage: covariance, correlations and identifiability.

The covariance of the varied parameters is ``(JᵀJ)⁻¹ χ²/(N − n)`` (as lmfit computes it),
from the Jacobian of the stage's residuals at the result. A parameter is *not identified*
when the data cannot determine it: its standard error exceeds
:data:`STDERR_RATIO` × max(|value|, |start|, :data:`STDERR_FLOOR`), it is the less
member of a pair correlated beyond :data:`CORRELATION_LIMIT` whose start value costs the
fit least, or it leads a
direction of the scaled Jacobian whose singular value is below :data:`SINGULAR` of the
largest (a degenerate direction); parameters are set aside one at a time, worst first
(:func:`identifiability`). A stage whose fit explains
less than :data:`MIN_R2` of the variance of its data, or whose signal is at the noise
level of the measurement, is not identified as a whole.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import lmfit
import numpy as np
import pandas as pd

from tyrefit.errors import TyrefitError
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


#: the residual and its Jacobian at parameter values (by name, in their order)
Jacobian = Callable[[Mapping[str, float]], tuple[np.ndarray, np.ndarray]]


@dataclass(frozen=True)
class Identifiability:
    """What the Jacobian at a stage's result says: the covariance of its parameters and
    the parameters the data do not determine (with the reason)."""

    covariance: Covariance | None
    not_identified: tuple[Held, ...]


def identifiability(residual: Callable[[lmfit.Parameters], np.ndarray],
                    values: Mapping[str, float], starts: Mapping[str, float],
                    bounds: Mapping[str, tuple[float, float]], *, judge: bool = True,
                    jacobian: Jacobian | None = None) -> Identifiability:
    """Covariance and not-identified parameters of a stage result (see the module doc).

    ``residual``: the stage's residual function of an lmfit parameter set; ``values``:
    the fitted values of the stage's free model parameters; ``starts``: their start
    values; ``bounds``: their bounds (finite-difference steps stay inside); ``judge``
    False: the covariance only, nobody set aside; ``jacobian``: the residual and its
    Jacobian by ``values`` in one go (a problem's one-call Jacobian), instead of one
    ``residual`` call per parameter. Judged in the
    model's parameters (not lmfit's variables: an ordered pair's fraction is no
    parameter).

    Parameters are judged one at a time, worst first, on the Jacobian at the result:
    the worst offender (a member of a degenerate direction, else the largest standard
    error relative to its size, else the less determined member of a pair correlated
    beyond :data:`CORRELATION_LIMIT`, the one whose start value costs the fit least) is
    set aside and the others judged again with it
    fixed (the covariance of the rest given it), until every remaining parameter passes.
    Returns the covariance when none is set aside."""
    names = list(values)
    base, jac = (jacobian(values) if jacobian is not None
                 else _differences(residual, values, bounds))
    dof = base.size - len(names)
    scale2 = float(base @ base) / dof if dof > 0 else math.nan
    size = np.array([max(abs(values[n]), abs(starts.get(n, 0.0)), STDERR_FLOOR)
                     for n in names])
    info = (jac * size).T @ (jac * size)    # information of the relative parameters
    moved = np.array([values[n] - starts.get(n, values[n]) for n in names]) / size
    remaining = list(range(len(names)))
    held: dict[str, Held] = {}
    while judge and remaining and math.isfinite(scale2):
        worst = _worst(info[np.ix_(remaining, remaining)], scale2, moved[remaining])
        if worst is None:
            break
        index, test, detail, reason = worst
        name = names[remaining[index]]
        if "partner" in detail:
            detail["partner"] = names[remaining[detail["partner"]]]
            reason = reason.format(partner=detail["partner"])
        held[name] = Held(name, "not identified", reason, detail={"test": test, **detail})
        del remaining[index]
    if held or not math.isfinite(scale2):
        return Identifiability(None, tuple(held.values()))
    covar = variable_covariance(jac, base)
    return Identifiability(None if covar is None else Covariance(tuple(names), covar), ())


def _differences(residual: Callable[[lmfit.Parameters], np.ndarray],
                 values: Mapping[str, float], bounds: Mapping[str, tuple[float, float]]
                 ) -> tuple[np.ndarray, np.ndarray]:
    """The residual at ``values`` and its forward-difference Jacobian, one ``residual``
    call per parameter (steps inside the upper bounds)."""
    names = list(values)
    lm_params = lmfit.Parameters()   # one set, its values changed (a new set is slow)
    for name, value in values.items():
        lm_params.add(name, value=float(value))

    def at(name: str | None = None, step: float = 0.0) -> np.ndarray:
        for other in names:
            lm_params[other].value = float(values[other])
        if name is not None:
            lm_params[name].value = float(values[name]) + step
        return residual(lm_params)

    base = at()
    jac = np.empty((base.size, len(names)))
    for j, name in enumerate(names):
        step = JACOBIAN_STEP * max(abs(values[name]), 1.0)
        if values[name] + step > bounds.get(name, (-math.inf, math.inf))[1]:
            step = -step
        try:
            shifted = at(name, step)
        except TyrefitError:
            # the model refuses the step (an ordered partner at the same value): step back
            step = -step
            shifted = at(name, step)
        jac[:, j] = (shifted - base) / step
    return base, jac


def _worst(info: np.ndarray, scale2: float, moved: np.ndarray
           ) -> tuple[int, str, dict, str] | None:
    """The worst-determined relative parameter of an information matrix ``JᵀJ`` (in
    units of each parameter's size), or None when all pass. Of a correlated pair, the
    member set aside is the one whose return to its start value (``moved``: fitted
    minus start, relative) costs the fit least, ``moved² / variance``."""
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
        cost = moved ** 2 / np.maximum(relative ** 2, 1e-300)
        worse, partner = (i, k) if cost[i] <= cost[k] else (k, i)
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


def _at_noise(channel: str, y: np.ndarray | None, level: float | None) -> str:
    """Why ``channel``'s data ``y`` are at the noise ``level`` of one sample ("" when
    they are not)."""
    spread = float(np.std(y)) if y is not None and y.size else 0.0
    if level is not None and spread < SIGNAL_TO_NOISE * level:
        return (f"{channel} varies by {spread:.3g} (standard deviation), not above the "
                f"noise of one sample ({level:.3g})")
    return ""


def noise_verdict(targets: Mapping[str, np.ndarray], noise: Mapping[str, float | None]
                  ) -> str:
    """Why a stage is not identified before any fit: every channel's data at the noise
    level ("" otherwise; the same test as :func:`stage_verdict`'s, which needs no fit)."""
    reasons = [_at_noise(c, y, noise.get(c)) for c, y in targets.items()]
    return "; ".join(reasons) if reasons and all(reasons) else ""


def stage_verdict(metrics: Sequence[ChannelMetrics], targets: dict[str, np.ndarray],
                  noise: dict[str, float | None]) -> str:
    """Why a fitted stage is not identified as a whole ("" when it is identified)."""
    reasons = []
    for m in metrics:
        quiet = _at_noise(m.channel, targets.get(m.channel), noise.get(m.channel))
        if quiet:
            reasons.append(quiet)
        elif math.isfinite(m.r2) and m.r2 < MIN_R2:
            reasons.append(f"{m.channel}: the fit explains {100 * max(m.r2, 0.0):.1f} % of "
                           f"the data's variance (R² = {m.r2:.3f} < {MIN_R2:g})")
    return "; ".join(reasons) if len(reasons) == len(metrics) and reasons else ""


def at_bound(value: float, lo: float, hi: float) -> bool:
    """Whether ``value`` sits on one of its bounds (within 1e-6 of the span)."""
    span = (hi - lo) if math.isfinite(hi - lo) else max(abs(value), 1.0)
    return (math.isfinite(lo) and value - lo < 1e-6 * span) or (
        math.isfinite(hi) and hi - value < 1e-6 * span)

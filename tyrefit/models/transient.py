"""Relaxation-length dynamics for any registered tyre model (``rigs.md`` §6).

**Slip lag** (default, deflection form): the carcass deflections ``u``, ``v`` lag the
kinematic slips over the rolled distance ``s``::

    du/ds + u/σ_x = κ,          κ' = u/σ_x
    dv/ds + v/σ_y = tan α,      tan α' = v/σ_y

(``σ_x dκ'/dt + |V_x| κ' = -V_sx`` for constant σ; Pacejka / MF, Chrono's transient
Fiala); the model's steady-state forces are then evaluated at ``(κ', α')``.
**Force lag** (option): ``σ dF/ds + F = F_ss(κ, α)`` for ``fx`` (σ_x), ``fy`` and ``mz``
(σ_y), ``τ = σ/|V|`` in time.

Design for speed — the model is never called per time step:

1. one vectorised model call at the kinematic slips gives the relaxation lengths
   ``sigma_x``, ``sigma_y`` (so σ is taken at the **kinematic operating point**, not at
   the lagged one — exact for models whose σ does not depend on slip: Gim, brush,
   Fiala, Sakai; a first-order approximation for the Magic Formula);
2. the linear lag is solved exactly over each sample interval with an exponential
   integrator: speed and σ held at their value at the start of the interval (zero-order
   hold, so the result is exact for piecewise-constant speed), the input linear between
   samples (first-order hold); the resulting recurrence ``y[k+1] = a[k] y[k] + c[k]`` is
   evaluated for all samples at once by an associative (Hillis–Steele) prefix scan
   (``log2 n`` vectorised passes; only products of ``a`` in [0, 1] appear, so nothing can
   overflow, however long the programme);
3. one vectorised model call at the lagged slips.

Low speed (``rigs.md`` §6 guard): the relaxation rate uses ``max(|V_x|, v_low)`` so that
the state keeps relaxing toward the input, with time constant ``σ/v_low``, at standstill
(instead of freezing); the integrator itself is unconditionally stable. ``v_low = 0``
gives the pure equations (frozen deflection at standstill).

Initial state: steady state at ``t[0]`` (``u = σ_x κ``, ``v = σ_y tan α``) unless
``kappa0``/``alpha0`` are given.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from tyrefit.conventions import INPUT_CHANNELS
from tyrefit.core import (
    TyreInputs,
    TyreModel,
    TyreOutputs,
    as_inputs,
    resolve_options,
    select_outputs,
)
from tyrefit.errors import InputError
from tyrefit.params import ParameterSet

#: default low-speed guard [m/s]: the relaxation rate never uses a speed below this
V_LOW = 0.1

#: relaxation lengths below this [m] are treated as "no lag" (instantaneous response)
_SIGMA_MIN = 1.0e-9

LAGS = ("slip", "force")


def _as_series(name: str, value: Any, n: int) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    try:
        return np.broadcast_to(arr, (n,)).astype(float)
    except ValueError:
        raise InputError(f"'{name}' has {arr.size} values for {n} time samples") from None


def time_steps(t: Any) -> np.ndarray:
    """Sample intervals [s] of a non-decreasing time vector (error otherwise)."""
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or t.size == 0:
        raise InputError("t must be a non-empty 1-D array of times [s]")
    if not np.all(np.isfinite(t)):
        raise InputError("t has non-finite values")
    dt = np.diff(t)
    if np.any(dt < 0.0):
        i = int(np.flatnonzero(dt < 0.0)[0])
        raise InputError(f"t decreases at sample {i + 1} ({t[i]:g} s → {t[i + 1]:g} s)",
                         hint="transient evaluation needs time in increasing order")
    return dt


def linear_recurrence(a: np.ndarray, c: np.ndarray, y0: float) -> np.ndarray:
    """All states of ``y[k+1] = a[k] y[k] + c[k]``, ``y[0] = y0`` (length ``len(a)+1``).

    Associative prefix scan (Hillis & Steele 1986) of the affine maps ``y → a y + c``:
    ``ceil(log2 n)`` vectorised passes, exact up to round-off, no over/underflow issues
    for ``0 <= a <= 1``.
    """
    big_a = np.array(a, dtype=float)
    big_c = np.array(c, dtype=float)
    m = big_a.shape[0]
    d = 1
    while d < m:
        big_c[d:] = big_a[d:] * big_c[:-d] + big_c[d:]
        big_a[d:] = big_a[d:] * big_a[:-d]
        d *= 2
    out = np.empty(m + 1)
    out[0] = y0
    out[1:] = big_a * y0 + big_c
    return out


def lag_in_distance(
    t: Any,
    vx: Any,
    target: Any,
    sigma: Any,
    *,
    scale: Any = 1.0,
    y0: float | None = None,
    v_low: float = V_LOW,
    restarts: np.ndarray | None = None,
) -> np.ndarray:
    """Solve ``σ dy/ds + y = scale·x`` over the rolled distance ``ds = max(|vx|, v_low) dt``.

    ``t`` [s] non-decreasing; ``vx`` [m/s], ``target`` ``x``, ``sigma`` [m] and ``scale``
    per sample (scalars broadcast). Exact for speed, σ and ``scale`` held over each
    interval (zero-order hold) and ``x`` linear between samples (first-order hold)::

        h = ds/σ,  y[k+1] = e^{-h} y[k]
                   + scale[k] [(1 - e^{-h}) x[k] + (1 - (1 - e^{-h})/h)(x[k+1] - x[k])]

    ``y0`` defaults to ``scale[0]·x[0]`` (steady state). ``σ = 0`` gives ``y = scale·x``.
    ``restarts``: sample indices (> 0) where the lag starts afresh from the steady state
    ``scale·x`` (independent runs solved in the same scan).
    """
    dt = time_steps(t)
    n = dt.size + 1
    x = _as_series("target", target, n)
    raw = _as_series("sigma", sigma, n)
    sig = np.maximum(raw, _SIGMA_MIN)
    gain_scale = _as_series("scale", scale, n)
    speed = np.maximum(np.abs(_as_series("vx", vx, n)), v_low)
    h = speed[:-1] * dt / sig[:-1]
    decay = np.exp(-h)
    gain = -np.expm1(-h)
    ramp = 1.0 - np.divide(gain, h, out=np.ones_like(h), where=h > 0.0)
    c = gain_scale[:-1] * (gain * x[:-1] + ramp * np.diff(x))
    if restarts is not None and len(restarts):
        into = np.asarray(restarts, dtype=int) - 1  # the intervals that end at a restart
        decay[into] = 0.0
        c[into] = gain_scale[into + 1] * x[into + 1]
    y = linear_recurrence(decay, c, gain_scale[0] * x[0] if y0 is None else float(y0))
    return np.where(raw <= _SIGMA_MIN, gain_scale * x, y)


def relax_slips(
    t: Any,
    vx: Any,
    kappa: Any,
    alpha: Any,
    sigma_x: Any,
    sigma_y: Any,
    *,
    v_low: float = V_LOW,
    kappa0: float | None = None,
    alpha0: float | None = None,
    restarts: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Lagged slips ``(kappa', alpha')`` of the deflection-form slip lag (``rigs.md`` §6).

    ``t`` [s], ``vx`` [m/s], ``kappa`` [-], ``alpha`` [rad], ``sigma_x``, ``sigma_y`` [m]
    per sample. The deflections ``u = σ_x κ'`` and ``v = σ_y tan α'`` obey
    ``du/ds + u/σ_x = κ`` and ``dv/ds + v/σ_y = tan α``. ``kappa0``/``alpha0``: initial
    lagged slips (default: the kinematic values at ``t[0]``); ``restarts``: sample
    indices (> 0) where independent runs start from their steady state.
    """
    n = time_steps(t).size + 1
    sx = np.maximum(_as_series("sigma_x", sigma_x, n), _SIGMA_MIN)
    sy = np.maximum(_as_series("sigma_y", sigma_y, n), _SIGMA_MIN)
    k = _as_series("kappa", kappa, n)
    tan_a = np.tan(_as_series("alpha", alpha, n))
    u0 = None if kappa0 is None else sx[0] * kappa0
    v0 = None if alpha0 is None else sy[0] * np.tan(alpha0)
    u = lag_in_distance(t, vx, k, sx, scale=sx, y0=u0, v_low=v_low, restarts=restarts)
    v = lag_in_distance(t, vx, tan_a, sy, scale=sy, y0=v0, v_low=v_low, restarts=restarts)
    return u / sx, np.arctan(v / sy)


def _split(model: TyreModel, kwargs: dict[str, Any]) -> tuple[dict[str, Any], dict[str, Any]]:
    inputs = {k: v for k, v in kwargs.items() if k in INPUT_CHANNELS}
    options = {k: v for k, v in kwargs.items() if k not in INPUT_CHANNELS}
    return inputs, resolve_options(model, options)


def _relaxation_lengths(
    model: TyreModel, steady: TyreOutputs, sigma_x: Any, sigma_y: Any
) -> tuple[np.ndarray, np.ndarray]:
    out = []
    for name, given in (("sigma_x", sigma_x), ("sigma_y", sigma_y)):
        if given is not None:
            out.append(np.asarray(given, dtype=float))
        elif name in steady:
            out.append(steady[name])
        else:
            raise InputError(
                f"model {model.name} does not report '{name}'",
                hint=f"pass {name}=... (relaxation length [m]) to evaluate_transient",
            )
    return out[0], out[1]


def evaluate_transient(
    model: TyreModel,
    params: ParameterSet,
    t: Any,
    *,
    lag: str = "slip",
    v_low: float = V_LOW,
    sigma_x: Any = None,
    sigma_y: Any = None,
    kappa0: float | None = None,
    alpha0: float | None = None,
    restarts: Any = None,
    outputs: Sequence[str] | None = None,
    **inputs_and_options: Any,
) -> TyreOutputs:
    """Time series of forces and moments with relaxation, for any model.

    ``t`` [s] non-decreasing; keyword inputs are the model inputs (``fz``, ``kappa``,
    ``alpha``, ``gamma``, ``vx``, ... as arrays over ``t`` or scalars) and the model's
    evaluation options. ``lag="slip"`` (default) lags the slips (outputs at the lagged
    slips, plus ``kappa_lag``, ``alpha_lag``); ``"force"`` lags ``fx`` (σ_x), ``fy`` and
    ``mz`` (σ_y) of the steady-state outputs. ``sigma_x``/``sigma_y`` [m] override the
    model's relaxation lengths. ``restarts``: indices of samples where the lag starts
    afresh from the steady state (several independent runs in one call; ``kappa0`` and
    ``alpha0`` then apply to the first run only). ``outputs``: the channels wanted (the
    model is asked for just those, and for the relaxation lengths and wheel spin at the
    kinematic slips; the slip lags are always returned). Two model calls in total,
    whatever the length of ``t``.
    """
    if lag not in LAGS:
        raise InputError(f"lag must be one of {', '.join(LAGS)}, not {lag!r}")
    n = time_steps(t).size + 1
    values, options = _split(model, inputs_and_options)
    inputs = as_inputs(model.neutral_inputs(params),
                       **{k: _as_series(k, v, n) for k, v in values.items()
                          if v is not None})
    if len(inputs) != n:
        inputs = inputs.take(np.zeros(n, dtype=int))
    if outputs is not None:
        outputs = (outputs,) if isinstance(outputs, str) else tuple(outputs)
        kinematic = [name for name, given in (("sigma_x", sigma_x), ("sigma_y", sigma_y))
                     if given is None]
        kinematic.append("omega")
        if lag == "force":
            kinematic.extend(name for name in outputs if name not in kinematic)
        options["outputs"] = tuple(kinematic)
    steady = model.evaluate(inputs, params, **options)
    s_x, s_y = (np.broadcast_to(np.asarray(v, dtype=float), (n,))
                for v in _relaxation_lengths(model, steady, sigma_x, sigma_y))
    diagnostics = dict(steady.diagnostics)
    diagnostics.update(lag=lag, sigma_at="kinematic slips", v_low=v_low)
    t = np.asarray(t, dtype=float)
    starts = _starts(n, restarts)
    if lag == "force":
        data = dict(steady)
        for name, sig in (("fx", s_x), ("fy", s_y), ("mz", s_y)):
            if name in data:
                data[name] = lag_in_distance(t, inputs.vx, steady[name], sig, v_low=v_low,
                                             restarts=starts)
        return select_outputs(TyreOutputs(data, diagnostics), outputs)
    kappa_lag, alpha_lag = relax_slips(t, inputs.vx, inputs.kappa, inputs.alpha, s_x, s_y,
                                       v_low=v_low, kappa0=kappa0, alpha0=alpha0,
                                       restarts=starts)
    lagged = _lagged_inputs(inputs, steady, kappa_lag, alpha_lag)
    if outputs is not None:
        options["outputs"] = outputs
    out = model.evaluate(lagged, params, **options)
    data = dict(out)
    data["kappa_lag"] = kappa_lag
    data["alpha_lag"] = alpha_lag
    diagnostics.update(out.diagnostics)
    return TyreOutputs(data, diagnostics)


def _starts(n: int, restarts: Any) -> np.ndarray:
    """The sample indices (> 0, < n) where the independent runs that ``restarts`` marks
    begin after the first (none if None)."""
    if restarts is None:
        return np.zeros(0, dtype=int)
    starts = np.unique(np.asarray(restarts, dtype=int))
    return starts[(starts > 0) & (starts < n)]


def _lagged_inputs(
    inputs: TyreInputs, steady: TyreOutputs, kappa_lag: np.ndarray, alpha_lag: np.ndarray
) -> TyreInputs:
    """Inputs at the lagged slips; the wheel spin stays that of the kinematic state."""
    changes: dict[str, np.ndarray] = {"kappa": kappa_lag, "alpha": alpha_lag}
    if "omega" in steady:
        changes["omega"] = np.where(inputs.omega_given, inputs.omega, steady["omega"])
    return inputs.replace(**changes)

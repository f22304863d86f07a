"""Overturning moment Mx and rolling-resistance moment My of the Magic Formula.

Mx: TNO MF-Tyre equation manual form with QSX1-QSX14 (Besselink et al. 2010, draft
eq. 49; Pacejka 2012 (4.E69) lacks QSX12-QSX14). My: Besselink et al. (2010) eq. (A48)
for MF 6.x, which is negative for forward rolling in ISO-W (the book's (4.E70) is not);
MF 5.2: the TNO equation manual form. Both use the low-load reductions, low-speed
fading and sign rules MFeval found by comparing with the TNO solver.
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np

from tyrefit.models.mf import trig
from tyrefit.models.mf.conditions import Terms, times
from tyrefit.models.mf.poly import is_zero, linear, scaled


def _low_load(fz: np.ndarray, fzmin: float, power: int) -> np.ndarray:
    """``fz (fz/FZMIN)^power`` below FZMIN, ``fz`` above (MFeval: found empirically)."""
    if fzmin <= 0.0:
        return fz
    ratio = np.minimum(fz / fzmin, 1.0)
    return fz * ratio * ratio if power == 2 else fz * ratio


def overturning_moment(fz: np.ndarray, fy: np.ndarray, gamma: np.ndarray, t: Terms,
                       P: SimpleNamespace) -> np.ndarray:
    """Overturning moment Mx [N*m] (TNO equation manual; Besselink 2010 draft eq. 49).

    ``fz`` [N] is the load of the force formulas, reduced as ``fz (fz/FZMIN)^2`` below
    FZMIN; ``fy`` [N] the combined lateral force; ``gamma`` [rad].
    """
    R0, fz0 = P.UNLOADED_RADIUS, P.FNOMIN
    fz = _low_load(fz, P.FZMIN, 2)
    inner = scaled(linear(P.QSX2, P.QSX2 * P.PPMX1, t.dpi), gamma)
    np.subtract(linear(P.QSX1 * P.LVMX, P.QSX3 / fz0, fy), inner, out=inner)
    if not is_zero(P.QSX4) and not (is_zero(P.QSX7) and is_zero(P.QSX8)):
        # QSX4 cos(QSX5 atan((QSX6 Fz/Fz0)^2)) sin(QSX7 gamma + QSX8 atan(QSX9 Fy/Fz0)),
        # both through the tangent of the half angle
        half = (P.QSX9 / fz0) * fy
        np.arctan(half, out=half)
        half *= 0.5 * P.QSX8
        half += (0.5 * P.QSX7) * gamma
        shape = trig.sin_half(np.tan(half, out=half))
        half = (P.QSX6 / fz0) * fz
        half *= half
        np.arctan(half, out=half)
        half *= 0.5 * P.QSX5
        shape *= trig.cos_half(np.tan(half, out=half))
        shape *= P.QSX4
        inner += shape
    if not is_zero(P.QSX10):
        term = (P.QSX11 / fz0) * fz
        np.arctan(term, out=term)
        term *= P.QSX10
        term *= gamma
        inner += term
    mx = inner
    mx *= fz
    mx *= R0 * P.LMX
    if not (is_zero(P.QSX12) and is_zero(P.QSX13) and is_zero(P.QSX14)):
        r = R0 * P.LMX
        mx += scaled(linear(P.QSX13 * r, P.QSX14 * r, t.abs_gamma), fy)
        if not is_zero(P.QSX12):
            term = fz * gamma
            term *= t.abs_gamma
            term *= P.QSX12 * r
            mx -= term
    return mx


def _near_wheel_lock(kappa: np.ndarray, speed: np.ndarray, vxlow: float) -> bool:
    """Whether any point needs the rolling-resistance rules near kappa = -1 below:
    ``kappa <= VXLOW/|Vx| - 1`` or ``kappa < -VXLOW - VXLOW/|Vx|`` (the second bound
    is ``-1 - VXLOW - high`` with ``high = VXLOW/|Vx| - 1``). The per-point bounds are
    monotonic in |Vx|, so comparing the smallest slip with the largest bounds (or a
    standstill) decides without a pass per bound."""
    if not speed.size:
        return False
    smallest = float(speed.min())
    if smallest <= 0.0:
        return True
    high = vxlow / smallest - 1.0
    low = -1.0 - vxlow - (vxlow / float(speed.max()) - 1.0)
    return float(kappa.min()) <= max(high, low)


def rolling_resistance(fz: np.ndarray, fx: np.ndarray, kappa: np.ndarray, vx: np.ndarray,
                       speed: np.ndarray, direction: np.ndarray | None,
                       gamma2: np.ndarray, p: np.ndarray, P: SimpleNamespace,
                       version: str) -> np.ndarray:
    """Rolling-resistance moment My [N*m] ((A48) for MF 6.x, TNO manual for MF 5.2).

    ``fz`` [N] is the input load (not capped at FZMAX), reduced as ``fz (fz/FZMIN)``
    below FZMIN; ``kappa`` the input slip; ``vx`` [m/s], ``speed`` = |vx|, with
    ``direction`` -1 where vx is negative (None: nowhere); ``gamma2`` the squared
    camber; ``p`` [Pa]. My changes sign for Vx < 0 and, through the wheel spin, for
    kappa below -1; near kappa = -1 it passes smoothly through zero (MFeval's low-speed
    rule), and it is zero at Vx = 0.
    """
    R0, fz0, v0 = P.UNLOADED_RADIUS, P.FNOMIN, P.LONGVL
    fz = _low_load(fz, P.FZMIN, 1)
    v_n2 = vx * vx
    v_n2 *= 1.0 / (v0 * v0)
    v_n2 *= v_n2
    base = (P.QSY2 / fz0) * fx
    base += P.QSY1
    base += (P.QSY3 / v0) * speed
    v_n2 *= P.QSY4
    base += v_n2
    if version == "52":
        my = base
        my *= fz
        my *= -R0 * P.LMY
    else:
        if not (is_zero(P.QSY5) and is_zero(P.QSY6)):
            base += linear(P.QSY5, P.QSY6 / fz0, fz) * gamma2
        # (Fz/Fz0)^QSY7 (p/p0)^QSY8 as one exponential (0 at Fz = 0 for QSY7 > 0)
        exponent = _log_power(fz * (1.0 / fz0), P.QSY7)
        exponent += _log_power(p * (1.0 / P.NOMPRES), P.QSY8)
        my = base
        my *= np.exp(exponent, out=exponent)
        my *= -R0 * fz0 * P.LMY  # (A48)
    my = times(my, direction)
    if not _near_wheel_lock(kappa, speed, P.VXLOW):
        return my
    moving = speed > 0.0
    high = np.full_like(speed, np.inf)
    np.divide(P.VXLOW, speed, out=high, where=moving)
    high -= 1.0  # kappa where the spin speed reaches VXLOW ...
    low = -1.0 - P.VXLOW - high  # ... and its mirror below kappa = -1
    near = moving & (kappa >= low) & (kappa <= high)
    if near.any():
        idx = np.flatnonzero(near)
        # linear from 0 at kappa = -1 to pi/2 at kappa = high, through a sine
        my[idx] *= np.sin(0.5 * np.pi * (kappa[idx] + 1.0) / (high[idx] + 1.0))
    return my * (moving * (1.0 - 2.0 * (kappa < low)))


def _log_power(x: np.ndarray, exponent: np.ndarray | float) -> np.ndarray:
    """``exponent log(x)`` for x >= 0 (``x ** exponent`` = exp of it; x = 0 gives
    -inf times the exponent, so 0 for a positive exponent and 1 for a zero one)."""
    if is_zero(exponent):
        return np.zeros_like(x)
    value = np.maximum(x, 1e-300)
    np.log(value, out=value)
    value *= exponent
    return value

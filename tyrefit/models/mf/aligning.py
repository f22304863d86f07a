"""Aligning moment Mz of the Magic Formula: pneumatic trail and residual torque.

Pacejka (2012) (4.E31)-(4.E47) for the pure-slip factors and (4.E71)-(4.E78) for
combined slip, with the choices MFeval documents where the book and the papers differ
(its ``doc/changesEquations.html``), kept here for agreement with it and, through it,
with the TNO solver:

* ``Dt`` from Besselink et al. (2010) eq. (A60): ``(1 + QDZ3 gamma + QDZ4 gamma^2)``,
  not the book's ``QDZ3 |gamma|`` (4.E43), and without the book's ``sign(Vx)``;
* ``Bt`` from (A58) with ``QBZ4 gamma``, not the book's misprinted ``QBZ6`` (4.E40);
* the equivalent slips from (A54)-(A55), ``atan(sqrt(tan^2 alpha + (Kxk/Kya)^2 kappa^2))``,
  and the moment arm ``s`` from (A56) with ``FNOMIN`` (not ``LFZO FNOMIN``);
* the trail ``t`` multiplied by ``LFZO`` (MFeval: found in TNO's solver);
* MF 5.2 (TNO equation manual): ``Mz = -t (Fy - S_Vyk) + Mzr + s Fx``.

The loads of the trail and residual torque are floored at FZMIN with the limit checks
(``fz_floor``), as in MFeval.
"""

from __future__ import annotations

from dataclasses import dataclass
from types import SimpleNamespace

import numpy as np

from tyrefit.models.mf import trig
from tyrefit.models.mf.conditions import Terms, times
from tyrefit.models.mf.forces import LateralPure, nonzero
from tyrefit.models.mf.poly import capped, is_zero, linear, quadratic, scaled
from tyrefit.models.mf.trig import magic_curve
from tyrefit.models.mf.turnslip import TurnSlip


@dataclass(frozen=True, slots=True)
class AligningFactors:
    """Pure-slip factors of Mz: trail ``bt``, ``ct``, ``dt`` [m], ``et`` at the trail
    slip ``alpha_t`` [rad]; residual torque ``br``, ``cr`` (None: 1), ``dr`` [N*m] at
    ``alpha_r`` [rad]; and ``kya_p`` = K_ya + eps sign(K_ya) [N/rad]."""

    alpha_t: np.ndarray
    bt: np.ndarray
    ct: float
    dt: np.ndarray
    et: np.ndarray
    alpha_r: np.ndarray
    br: np.ndarray
    cr: np.ndarray | None
    dr: np.ndarray
    kya_p: np.ndarray


def aligning_factors(fz: np.ndarray, gamma: np.ndarray, t: Terms, lateral: LateralPure,
                     P: SimpleNamespace, *, cap_e: bool = True, ts: TurnSlip | None = None,
                     spin: tuple[np.ndarray, np.ndarray] | None = None) -> AligningFactors:
    """Trail and residual-torque factors (4.E34)-(4.E47), (A58), (A60).

    ``fz`` [N] is the (floored) load of the moment formulas, ``gamma`` [rad] the camber,
    ``t`` the shared terms, ``lateral`` the pure lateral force at this camber. With turn
    slip, ``ts`` gives zeta_2, zeta_5, zeta_6 and ``spin`` = (zeta_7, zeta_8) from
    :func:`~tyrefit.models.mf.turnslip.residual_spin`.
    """
    R0 = P.UNLOADED_RADIUS
    dfz, gamma_s = t.dfz, t.gamma_s
    kya_p = nonzero(lateral.kya)  # (4.E39)
    alpha_r = lateral.svy / kya_p
    alpha_r += lateral.shy
    alpha_r += t.alpha_s  # (4.E37)-(4.E38)
    alpha_t = scaled(linear(P.QHZ3, P.QHZ4, dfz), gamma_s)
    alpha_t += linear(P.QHZ1, P.QHZ2, dfz)  # S_Ht (4.E35)
    alpha_t += t.alpha_s  # (4.E34)
    dt_scale = R0 / (P.LFZO * P.FNOMIN) * P.LTR
    dt = scaled(linear(P.QDZ1 * dt_scale, P.QDZ2 * dt_scale, dfz),
                linear(1.0, -P.PPZ1, t.dpi), quadratic(1.0, P.QDZ3, P.QDZ4, gamma),
                fz)  # (A60)
    bt_scale = P.LKY / P.LMUY
    bt_camber = linear(1.0, P.QBZ4, gamma)
    if not is_zero(P.QBZ5):
        bt_camber = P.QBZ5 * t.abs_gamma + bt_camber
    bt = scaled(quadratic(P.QBZ1 * bt_scale, P.QBZ2 * bt_scale, P.QBZ3 * bt_scale, dfz),
                bt_camber)  # (A58)
    ct = P.QCZ1  # (4.E41)
    et = bt * (ct * alpha_t)
    np.arctan(et, out=et)
    et = scaled(et, linear(P.QEZ4 * (2.0 / np.pi), P.QEZ5 * (2.0 / np.pi), gamma_s))
    et += 1.0
    et = scaled(et, quadratic(P.QEZ1, P.QEZ2, P.QEZ3, dfz))  # (4.E44)
    if cap_e:
        et = capped(et)
    br = (P.QBZ10 * lateral.cy) * lateral.by
    br += P.QBZ9 * P.LKY / P.LMUY  # (4.E45)
    dr_scale = R0 * P.LMUY
    residual_part = linear(P.QDZ6 * P.LRES * dr_scale, P.QDZ7 * P.LRES * dr_scale, dfz)
    cr = None
    if ts is None:
        dr = scaled(linear(P.QDZ10 * P.LKZC * dr_scale, P.QDZ11 * P.LKZC * dr_scale, dfz),
                    t.abs_gamma_s)
        dr += scaled(linear(P.QDZ8 * P.LKZC * dr_scale, P.QDZ9 * P.LKZC * dr_scale, dfz),
                     linear(1.0, P.PPZ2, t.dpi))
        dr *= gamma_s
        dr += residual_part  # camber part + residual part
    else:
        dt *= ts.zeta5
        br *= ts.zeta6
        dr = residual_part * ts.zeta2  # zeta_0 = 0 removes the camber part
    dr = times(scaled(dr, fz, t.cos_alpha_s), t.sign_vx)  # (4.E47)
    if spin is not None:
        cr, zeta8 = spin  # (4.E46): Cr = zeta_7
        dr += zeta8
        dr -= 1.0
    return AligningFactors(alpha_t, bt, ct, dt, et, alpha_r, br, cr, dr, kya_p)


@dataclass(frozen=True, slots=True)
class AligningMoment:
    """Combined-slip aligning moment ``mz`` [N*m], pneumatic trail ``trail`` [m] and
    residual torque ``mzr`` [N*m]."""

    mz: np.ndarray
    trail: np.ndarray
    mzr: np.ndarray


def _equivalent_slip(alpha: np.ndarray, k2: np.ndarray) -> np.ndarray:
    """``atan(sqrt(tan^2 alpha + k2)) sign(alpha)``: (A54)-(A55) with
    ``k2 = (Kxk/Kya kappa)^2``."""
    value = np.tan(alpha)
    value *= value
    value += k2
    np.sqrt(value, out=value)
    np.arctan(value, out=value)
    value *= np.sign(alpha)
    return value


def aligning_moment(f: AligningFactors, kappa: np.ndarray, kxk: np.ndarray, fx: np.ndarray,
                    fy: np.ndarray, fy_arm: np.ndarray, gamma: np.ndarray, dfz: np.ndarray,
                    cos_alpha_prime: np.ndarray, P: SimpleNamespace, *,
                    fade: np.ndarray | None = None) -> AligningMoment:
    """Combined-slip aligning moment (4.E71)-(4.E78) with (A54)-(A56).

    ``fy_arm`` [N] is the lateral force the trail acts on: ``G_yk Fy0(gamma = 0)`` for
    MF 6.x (4.E74), ``Fy - S_Vyk`` for MF 5.2. ``cos_alpha_prime`` = Vx/Vc (4.E6).
    """
    arm = P.UNLOADED_RADIUS * P.LS
    k2 = kxk / f.kya_p
    k2 *= kappa
    k2 *= k2
    alpha_r_eq = _equivalent_slip(f.alpha_r, k2)  # (A54)
    alpha_t_eq = _equivalent_slip(f.alpha_t, k2)  # (A55)
    s = scaled(linear(P.SSZ3 * arm, P.SSZ4 * arm, dfz), gamma)
    s += linear(P.SSZ1 * arm, P.SSZ2 * arm / P.FNOMIN, fy)  # (A56)
    x = alpha_r_eq
    x *= f.br
    if f.cr is None:  # (4.E75); Cr = 1 and cos(atan(x)) = 1/sqrt(1 + x^2)
        x *= x
        x += 1.0
        np.sqrt(x, out=x)
        mzr = np.divide(f.dr, x, out=x)
    else:
        mzr = f.dr * trig.cos(f.cr * np.arctan(x))
    trail = magic_curve(f.bt, f.ct, f.et, alpha_t_eq).cos()
    trail *= f.dt
    trail *= cos_alpha_prime
    if P.LFZO != 1.0:
        trail *= P.LFZO  # (4.E73)
    if fade is not None:
        trail *= fade
        mzr *= fade
    mz = s
    mz *= fx
    mz += mzr
    mz -= trail * fy_arm  # (4.E71)-(4.E72)
    return AligningMoment(mz, trail, mzr)

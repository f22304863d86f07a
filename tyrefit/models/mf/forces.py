"""Longitudinal and lateral forces of the Magic Formula: pure slip and combined slip.

Equation numbers refer to Pacejka, *Tire and Vehicle Dynamics*, 3rd ed. (2012),
appendix 3 / section 4.3.2 (``4.E9`` ... ``4.E67``), with the pressure terms of
Besselink, Schmeitz and Pacejka (2010). MF 5.2 branches follow the TNO MF-Tyre
equation manual as MFeval implements them. Loads in N, slips in - and rad.

Conventions shared with MFeval: ``eps = 1e-6`` keeps the B factors finite at zero load
(4.E6a); the friction decay with slip speed (``LMUV``, 4.E7) is off and the digressive
friction factor uses ``A_mu = 1`` (4.E8: MFeval's comparison with TNO), so the primed and
starred friction scalings equal ``LMUX`` and ``LMUY``. Scale factors are folded into
the coefficients they multiply. Factors that do not depend on the operating point
(for example a zero pressure coefficient) may be floats rather than arrays.
"""

from __future__ import annotations

from dataclasses import dataclass
from types import SimpleNamespace

import numpy as np

from tyrefit.models.mf import trig
from tyrefit.models.mf.conditions import Terms, times
from tyrefit.models.mf.poly import (
    capped,
    is_zero,
    linear,
    product,
    quadratic,
    quotient,
    scaled,
)
from tyrefit.models.mf.trig import cos_atan, magic_curve
from tyrefit.models.mf.turnslip import TurnSlip, lateral_shift

EPS = 1e-6
"""Small number of (4.E6a) that keeps divisions finite at zero load or stiffness."""


def nonzero(x: np.ndarray) -> np.ndarray:
    """``x + eps sign(x)``: a divisor kept away from zero (4.E6a; any sign at x = 0)."""
    return x + np.copysign(EPS, x)


def _ratio_to_nonzero(num: np.ndarray, den: np.ndarray) -> np.ndarray:
    """``num / (den + eps sign(den))`` (4.E16, 4.E26); ``den`` is a new array (reused)."""
    den += np.copysign(EPS, den)
    return np.divide(num, den, out=den)


@dataclass(frozen=True, slots=True)
class LongitudinalPure:
    """Pure longitudinal slip: force ``fx0`` [N], friction ``mux`` [-], slip stiffness
    ``kxk`` [N], the factors ``bx``, ``cx``, ``dx`` [N], ``ex`` and the shifts ``shx``
    [-], ``svx`` [N]."""

    fx0: np.ndarray
    mux: np.ndarray | float
    kxk: np.ndarray
    bx: np.ndarray
    cx: float
    dx: np.ndarray
    ex: np.ndarray | float
    shx: np.ndarray | float
    svx: np.ndarray


def longitudinal_pure(fz: np.ndarray, kappa: np.ndarray, direction: np.ndarray | None,
                      t: Terms, P: SimpleNamespace, *, fade: np.ndarray | None = None,
                      zeta1: np.ndarray | None = None, cap_e: bool = True) -> LongitudinalPure:
    """Pure longitudinal force Fx0 (4.E9)-(4.E18) with the pressure terms PPX1-PPX4.

    ``direction`` is -1 where Vx < 0 (Fx0 changes sign) and +1 elsewhere (None: +1
    everywhere); ``fade`` scales the shifts at low speed; ``zeta1`` is the turn-slip
    factor (4.105); ``cap_e`` limits Ex to 1 (limit checks).
    """
    dfz, dpi = t.dfz, t.dpi
    cx = P.PCX1 * P.LCX  # (4.E11)
    mux = scaled(linear(P.PDX1 * P.LMUX, P.PDX2 * P.LMUX, dfz),
                 quadratic(1.0, P.PPX3, P.PPX4, dpi),
                 linear(1.0, -P.PDX3, t.gamma2))  # (4.E13)
    dx = product(mux, fz, 1.0 if zeta1 is None else zeta1)  # (4.E12)
    growth = 1.0
    if not is_zero(P.PKX3):
        growth = P.PKX3 * dfz
        np.exp(growth, out=growth)
    kxk = scaled(linear(P.PKX1 * P.LKX, P.PKX2 * P.LKX, dfz), fz, growth,
                 quadratic(1.0, P.PPX1, P.PPX2, dpi))  # (4.E15)
    bx = _ratio_to_nonzero(kxk, cx * dx)  # (4.E16)
    shx = linear(P.PHX1 * P.LHX, P.PHX2 * P.LHX, dfz)  # (4.E17)
    svx = scaled(linear(P.PVX1 * P.LVX * P.LMUX, P.PVX2 * P.LVX * P.LMUX, dfz), fz,
                 1.0 if zeta1 is None else zeta1)  # (4.E18)
    if fade is not None:
        shx = shx * fade
        svx *= fade
    kappa_x = kappa + shx  # (4.E10)
    ex = quadratic(P.PEX1 * P.LEX, P.PEX2 * P.LEX, P.PEX3 * P.LEX, dfz)  # (4.E14)
    if not is_zero(P.PEX4):
        sign = np.sign(kappa_x)
        sign *= -P.PEX4
        sign += 1.0
        ex = scaled(ex, sign)
    if cap_e:
        ex = capped(ex)  # Ex <= 1
    fx0 = magic_curve(bx, cx, ex, kappa_x).sin()
    fx0 *= dx
    fx0 += svx
    return LongitudinalPure(times(fx0, direction), mux, kxk, bx, cx, dx, ex, shx,
                            svx)  # (4.E9)


@dataclass(frozen=True, slots=True)
class LateralBase:
    """The camber-free parts of Fy0 at a load and pressure, shared by the evaluations
    at the camber of the operating point and at zero camber (for Mz): the cornering
    stiffness scale and load ratio of (4.E25), the camber stiffness ``kyg0`` [N/rad]
    (4.E30; None where no formula needs it: MF 5.2 without turn slip), the shifts
    ``shy`` [rad], ``svy`` [N], the friction ``muy`` [-] (4.E23), ``dy`` [N] (4.E22) and
    the curvature ``ey`` (4.E24) without their camber terms, and the turn-slip factors.
    """

    fz: np.ndarray
    kya_scale: np.ndarray | float
    kya_ratio: np.ndarray
    kyg0: np.ndarray | None
    shy: np.ndarray | float
    svy: np.ndarray
    muy: np.ndarray | float
    dy: np.ndarray
    ey: np.ndarray | float
    ts: TurnSlip | None


def camber_stiffness(fz: np.ndarray, t: Terms, P: SimpleNamespace,
                     version: str) -> np.ndarray:
    """Camber stiffness K_yg0 = dFy0/dgamma at alpha = gamma = 0 [N/rad].

    MF 6.x: (4.E30). MF 5.2 (TNO equation manual):
    ``(PHY3 K_ya0 + Fz (PVY3 + PVY4 dfz)) LKYC`` with ``K_ya0`` without pressure terms.
    """
    if version == "52":
        fz0p = P.LFZO * P.FNOMIN
        kya0 = P.PKY1 * fz0p * trig.sin(P.PKY4 * np.arctan(fz / (P.PKY2 * fz0p))) * P.LKYC
        return (P.PHY3 * kya0 + fz * (P.PVY3 + P.PVY4 * t.dfz)) * P.LKYC
    return scaled(linear(P.PKY6 * P.LKYC, P.PKY7 * P.LKYC, t.dfz), fz,
                  linear(1.0, P.PPY5, t.dpi))  # (4.E30)


def lateral_base(fz: np.ndarray, t: Terms, P: SimpleNamespace, version: str,
                 ts: TurnSlip | None = None) -> LateralBase:
    """The camber-free parts of the pure lateral force (see :class:`LateralBase`)."""
    fz0p = P.LFZO * P.FNOMIN  # (4.E1)
    kya_scale = scaled(linear(1.0, P.PPY1, t.dpi), P.PKY1 * fz0p * P.LKY,
                       1.0 if ts is None else ts.zeta3)
    kya_ratio = quotient(fz, linear(fz0p, P.PPY2 * fz0p, t.dpi))
    kyg0 = camber_stiffness(fz, t, P, version) if version != "52" or ts else None
    shy = linear(P.PHY1 * P.LHY, P.PHY2 * P.LHY, t.dfz)
    svy = scaled(linear(P.PVY1 * P.LVY * P.LMUY, P.PVY2 * P.LVY * P.LMUY, t.dfz), fz,
                 1.0 if ts is None else ts.zeta2)
    muy = scaled(linear(P.PDY1 * P.LMUY, P.PDY2 * P.LMUY, t.dfz),
                 quadratic(1.0, P.PPY3, P.PPY4, t.dpi))
    dy = product(muy, fz, 1.0 if ts is None else ts.zeta2)
    ey = linear(P.PEY1 * P.LEY, P.PEY2 * P.LEY, t.dfz)
    return LateralBase(fz, kya_scale, kya_ratio, kyg0, shy, svy, muy, dy, ey, ts)


def _load_ratio(ratio: np.ndarray, den: np.ndarray | float) -> np.ndarray | float:
    """``ratio / den`` of 4.E25; where ``den`` is zero (PKY2 = 0 in some files) the
    limit atan(±inf) = ±pi/2 takes over, without a division warning (0 where ``ratio``
    is 0)."""
    if not isinstance(den, np.ndarray):
        if den != 0.0:
            return ratio / den
        den = np.zeros(np.shape(ratio))
    zero = den == 0.0
    if not zero.any():  # (into den, unless it is a coefficient given per point)
        return quotient(ratio, den) if den.flags.writeable else ratio / den
    out = np.divide(ratio, den, out=np.empty(np.shape(den)), where=~zero)
    out[zero] = np.where(np.broadcast_to(ratio, zero.shape)[zero] == 0.0, 0.0,
                         np.copysign(np.inf, np.broadcast_to(ratio, zero.shape)[zero]))
    return out


def cornering_stiffness(base: LateralBase, t: Terms | None, P: SimpleNamespace) -> np.ndarray:
    """Cornering stiffness K_ya = dFy0/dalpha at alpha = 0 [N/rad] (4.E25) at the
    starred camber of ``t`` (None: zero camber, K_ya0)."""
    if t is None:  # the same operations as below at zero camber, to the last bit
        return scaled(trig.sin_of_atan(P.PKY4, _load_ratio(base.kya_ratio, P.PKY2)),
                      base.kya_scale)
    ratio = _load_ratio(base.kya_ratio, linear(P.PKY2, P.PKY5, t.gamma_s2))
    return scaled(trig.sin_of_atan(P.PKY4, ratio), linear(1.0, -P.PKY3, t.abs_gamma_s),
                  base.kya_scale)


@dataclass(frozen=True, slots=True)
class LateralPure:
    """Pure side slip: force ``fy0`` [N], friction ``muy`` [-], cornering stiffness
    ``kya`` [N/rad], the factors ``by``, ``cy``, ``dy`` [N], ``ey``, the shifts ``shy``
    [rad] and ``svy`` [N], and ``slope`` = dFy0/dalpha* [N/rad] at the operating point
    (None unless asked for)."""

    fy0: np.ndarray
    muy: np.ndarray | float
    kya: np.ndarray
    by: np.ndarray
    cy: float
    dy: np.ndarray
    ey: np.ndarray | float
    shy: np.ndarray | float
    svy: np.ndarray
    slope: np.ndarray | None


def lateral_pure(base: LateralBase, t: Terms, P: SimpleNamespace, version: str, *,
                 camber: bool = True, direction: np.ndarray | None = None,
                 fade: np.ndarray | None = None, cap_e: bool = True,
                 slope: bool = False) -> LateralPure:
    """Pure lateral force Fy0 (4.E19)-(4.E30) at the starred slip and camber of ``t``
    (``camber`` False: at zero camber, for the aligning moment).

    MF 5.2 uses the camber shift ``PHY3 gamma LKYC`` of the TNO equation manual instead
    of the camber-stiffness form of (4.E27). ``direction`` (-1 where Vx < 0) flips Fy0
    with the alpha-star option. With turn slip (``base.ts``) the shift has zeta_0 = 0
    and zeta_4 (4.84). ``slope``: also dFy0/dalpha* (analytic; the sign switch of Ey is
    a step and contributes nothing).
    """
    ts = base.ts
    kya = cornering_stiffness(base, t if camber else None, P)
    shy, svy, muy, dy, ey = base.shy, base.svy, base.muy, base.dy, base.ey
    svyg = None
    gamma_s = t.gamma_s
    if camber:
        svyg = scaled(linear(P.PVY3 * P.LKYC * P.LMUY, P.PVY4 * P.LKYC * P.LMUY, t.dfz),
                      base.fz, gamma_s, 1.0 if ts is None else ts.zeta2)  # (4.E28)
        svy = svy + svyg  # (4.E29)
        if version == "52":
            shy = shy + P.PHY3 * P.LKYC * gamma_s
        elif ts is None:
            shift = base.kyg0 * gamma_s
            shift -= svyg
            shift /= nonzero(kya)
            shift += shy
            shy = shift  # (4.E27)
        camber_mu = linear(1.0, -P.PDY3, t.gamma_s2)
        muy = product(muy, camber_mu)
        dy = product(dy, camber_mu)
    if ts is not None and version != "52":
        kya0 = cornering_stiffness(base, None, P) if camber else kya
        zeta4 = lateral_shift(ts, kya, kya0, base.kyg0, svyg, t.dfz, t.sign_vx, P,
                              cap_e=cap_e)
        shy = shy + zeta4 - 1.0  # (4.E27) with zeta_0 = 0
    if fade is not None:
        shy = shy * fade
        svy = svy * fade
    alpha_y = t.alpha_s + shy  # (4.E20)
    cy = P.PCY1 * P.LCY  # (4.E21)
    ey_factor = np.copysign(1.0, alpha_y)  # sign(alpha_y), then the factor of (4.E24)
    if camber:
        ey_factor *= linear(P.PEY3, P.PEY4, gamma_s)
        np.subtract(linear(1.0, P.PEY5, t.gamma_s2), ey_factor, out=ey_factor)
    else:
        ey_factor *= -P.PEY3
        ey_factor += 1.0
    ey_factor *= ey
    ey = capped(ey_factor) if cap_e else ey_factor
    by = _ratio_to_nonzero(kya, cy * dy)  # (4.E26)
    curve = magic_curve(by, cy, ey, alpha_y)
    dfy0 = None
    if slope:
        sine, dfy0 = curve.sin_cos()
        dfy0 *= dy
        dfy0 *= curve.angle_slope()
        dfy0 *= curve.psi_slope_x()
        dfy0 = times(dfy0, direction)
    else:
        sine = curve.sin()
    fy0 = sine
    fy0 *= dy
    fy0 += svy  # (4.E19)
    return LateralPure(times(fy0, direction), muy, kya, by, cy, dy, ey, shy, svy, dfy0)


@dataclass(frozen=True, slots=True)
class LongitudinalWeight:
    """Combined-slip weighting G_xa [-] of Fx (4.E51) with its factors ``bxa``
    (4.E54), ``cxa`` (4.E55) and ``exa`` (4.E56)."""

    gxa: np.ndarray
    bxa: np.ndarray
    cxa: float
    exa: np.ndarray | float


def longitudinal_weight(kappa: np.ndarray, t: Terms, P: SimpleNamespace, *,
                        cap_e: bool = True) -> LongitudinalWeight:
    """Combined-slip weighting G_xa of Fx (4.E51)-(4.E57): Fx = G_xa Fx0."""
    cxa = P.RCX1  # (4.E55)
    exa = linear(P.REX1, P.REX2, t.dfz)  # (4.E56)
    if cap_e:
        exa = capped(exa)
    bxa = scaled(cos_atan(P.RBX2 * kappa),
                 linear(P.RBX1 * P.LXAL, P.RBX3 * P.LXAL, t.gamma_s2))  # (4.E54)
    shxa = P.RHX1  # (4.E57)
    g = magic_curve(bxa, cxa, exa, t.alpha_s + shxa).cos()  # (4.E51), (4.E53)
    if not is_zero(shxa):
        g /= magic_curve(bxa, cxa, exa, shxa).cos()  # (4.E52)
    return LongitudinalWeight(g, bxa, cxa, exa)


@dataclass(frozen=True, slots=True)
class LateralWeight:
    """Combined-slip G_yk [-] of Fy (4.E59) and the kappa-induced side force S_Vyk [N]
    (4.E66), the factors ``byk`` (4.E62) and ``eyk`` (4.E64), and (when asked for) the
    slopes dG_yk/dalpha* [1/rad] and dS_Vyk/dalpha* [N/rad]."""

    gyk: np.ndarray
    svyk: np.ndarray
    byk: np.ndarray
    eyk: np.ndarray | float
    gyk_slope: np.ndarray | None
    svyk_slope: np.ndarray | None


def lateral_weight(kappa: np.ndarray, fz: np.ndarray, muy: np.ndarray | float, t: Terms,
                   P: SimpleNamespace, *, fade: np.ndarray | None = None,
                   zeta2: np.ndarray | None = None, cap_e: bool = True,
                   slope: bool = False) -> LateralWeight:
    """Combined-slip weighting G_yk and kappa-induced side force S_Vyk (4.E58)-(4.E67):
    Fy = G_yk Fy0 + S_Vyk. ``slope``: also their derivatives with respect to alpha*
    at fixed load, camber and slip (the spin and its zeta factors held fixed)."""
    alpha_s, dfz = t.alpha_s, t.dfz
    v = P.RVY4 * alpha_s
    v2 = v * v
    v2 += 1.0
    cos_v = np.sqrt(v2)
    np.divide(1.0, cos_v, out=cos_v)  # cos(atan(RVY4 alpha))
    dvyk = P.RVY3 * P.LVYKA * t.gamma_s
    dvyk += linear(P.RVY1 * P.LVYKA, P.RVY2 * P.LVYKA, dfz)
    svyk = scaled(dvyk, muy, fz, cos_v, 1.0 if zeta2 is None else zeta2)  # (4.E67)
    svyk *= trig.sin_of_atan(P.RVY5, P.RVY6 * kappa)  # (4.E66)
    if fade is not None:
        svyk *= fade
    shyk = linear(P.RHY1, P.RHY2, dfz)  # (4.E65)
    eyk = linear(P.REY1, P.REY2, dfz)  # (4.E64)
    if cap_e:
        eyk = capped(eyk)
    cyk = P.RCY1  # (4.E63)
    u = alpha_s - P.RBY3
    u *= P.RBY2
    u2 = u * u
    u2 += 1.0
    byk = np.sqrt(u2)
    np.divide(1.0, byk, out=byk)  # cos(atan(u))
    byk = scaled(byk, linear(P.RBY1 * P.LYKA, P.RBY4 * P.LYKA, t.gamma_s2))  # (4.E62)
    numerator = magic_curve(byk, cyk, eyk, kappa + shyk)  # (4.E61)
    denominator = magic_curve(byk, cyk, eyk, shyk)  # (4.E60)
    gyk_slope = svyk_slope = None
    if slope:
        sin_num, gyk = numerator.sin_cos()
        sin_den, cos_den = denominator.sin_cos()
        gyk /= cos_den  # (4.E59)
        # dG/dalpha = (G sin_den dangle_den/dB - sin_num dangle_num/dB) / cos_den
        # * dByk/dalpha, with dByk/dalpha = -RBY2 Byk u / (1 + u^2)
        gyk_slope = denominator.angle_slope_b()
        gyk_slope *= sin_den
        gyk_slope *= gyk
        sin_num *= numerator.angle_slope_b()
        gyk_slope -= sin_num
        gyk_slope /= cos_den
        gyk_slope *= byk
        gyk_slope *= u
        gyk_slope /= u2
        gyk_slope *= -P.RBY2
        # dS_Vyk/dalpha = S_Vyk dcos(atan v)/dalpha / cos(atan v) = -RVY4 S_Vyk v / (1 + v^2)
        svyk_slope = svyk * v
        svyk_slope /= v2
        svyk_slope *= -P.RVY4
    else:
        gyk = numerator.cos()
        gyk /= denominator.cos()  # (4.E59)
    return LateralWeight(gyk, svyk, byk, eyk, gyk_slope, svyk_slope)


def lateral_slope(pure: LateralPure, weight: LateralWeight) -> np.ndarray:
    """Instantaneous cornering stiffness dFy/dalpha* [N/rad] of the combined lateral
    force Fy = G_yk Fy0 + S_Vyk, analytic, at the operating point, from the slopes of
    :func:`lateral_pure` and :func:`lateral_weight` (both called with ``slope=True``).

    Held fixed: the load, camber and longitudinal slip, and with turn slip the spin and
    its zeta factors (the spin depends on alpha through the camber spin and, with the
    limit checks, phit cos(alpha); that dependence is not differentiated). Multiply by
    dalpha*/dalpha for the alpha-star option.
    """
    value = weight.gyk_slope * pure.fy0
    value += weight.gyk * pure.slope
    value += weight.svyk_slope
    return value

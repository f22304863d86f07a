"""Radii, vertical stiffness, contact patch and relaxation of the Magic Formula.

Besselink, Schmeitz and Pacejka (2010), "An improved Magic Formula/Swift tyre model
that can handle inflation pressure changes", Vehicle System Dynamics 48(S1), eqs. (1)-(19)
for MF 6.1 (free and effective rolling radius, vertical load-deflection, contact patch,
carcass stiffness, relaxation lengths); the MF-Tyre/MF-Swift 6.2 equation manual for the
MF 6.2 vertical force with camber and lateral-force effects; the TNO MF-Tyre 5.2
equation manual for the MF 5.2 contact length and relaxation lengths. The numerical
treatment (deflection root, secant iteration, bottoming) follows MFeval.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import SimpleNamespace

import numpy as np

from tyrefit.models.mf.conditions import Terms
from tyrefit.models.mf.poly import is_array, is_zero, linear, quadratic

RE_TOLERANCE = 1e-8
"""Convergence of the omega estimate: the last Newton step of R_e [m]. Newton's method
converges quadratically here (error after a step s <= 3 B s^2 / R_e^4, about 1e-16 m)."""
MAX_ITERATIONS = 100


def _divide(num: np.ndarray | float, den: np.ndarray | float) -> np.ndarray:
    """``num / den``, NaN where ``den`` is 0 (an undefined quantity, without a warning)."""
    if not is_array(den):
        if den != 0.0:
            return num / den
        return np.full(np.shape(num), np.nan)
    if den.all():
        return num / den
    num = np.broadcast_to(num, np.shape(den))
    out = np.full(np.shape(den), np.nan)
    return np.divide(num, den, out=out, where=den != 0.0)


def _as_array(value: np.ndarray | float, shape: tuple[int, ...]) -> np.ndarray:
    """``value`` as an array of ``shape`` (a float is repeated)."""
    return value if is_array(value) else np.full(shape, float(value))


def free_radius(omega: np.ndarray, P: SimpleNamespace) -> np.ndarray:
    """Free (centrifugally grown) radius R_omega [m], Besselink (2010) eq. (1)."""
    R0 = P.UNLOADED_RADIUS
    radius = omega * omega
    radius *= R0 * P.Q_V1 * (R0 / P.LONGVL) ** 2
    radius += R0 * P.Q_RE0
    return radius


def nominal_vertical_stiffness(dpi: np.ndarray, P: SimpleNamespace) -> np.ndarray | float:
    """Vertical stiffness at the pressure, Cz = Cz0 (1 + PFZ1 dpi) [N/m], eq. (5)."""
    return linear(P.VERTICAL_STIFFNESS, P.VERTICAL_STIFFNESS * P.PFZ1, dpi)


def linear_load_term(P: SimpleNamespace) -> float | np.ndarray:
    """Q_FZ1: the file's value, or derived from VERTICAL_STIFFNESS when it is 0,
    ``sqrt((Cz0 R0 / Fz0)^2 - 4 Q_FZ2)`` (rearranged eq. 4). NaN when undefined.
    (An array with coefficients given per point.)"""
    if not is_array(P.Q_FZ1) and P.Q_FZ1 != 0.0:
        return P.Q_FZ1
    square = (P.VERTICAL_STIFFNESS * P.UNLOADED_RADIUS / P.FNOMIN) ** 2 - 4.0 * P.Q_FZ2
    if not is_array(square) and not is_array(P.Q_FZ1):
        return math.sqrt(square) if square >= 0.0 else math.nan
    derived = np.sqrt(np.where(square >= 0.0, square, np.nan))
    return np.where(np.not_equal(P.Q_FZ1, 0.0), P.Q_FZ1, derived)


@dataclass(frozen=True, slots=True)
class RollingRadius:
    """Effective rolling radius ``re`` [m], free radius ``romega`` [m], the wheel spin
    ``omega`` [rad/s] (given or estimated) and ``converged`` (estimate converged, True
    where omega was given)."""

    re: np.ndarray
    romega: np.ndarray
    omega: np.ndarray
    converged: np.ndarray


def rolling_radius(fz: np.ndarray, kappa: np.ndarray, vx: np.ndarray, omega: np.ndarray,
                   cz: np.ndarray | float, P: SimpleNamespace) -> RollingRadius:
    """Effective rolling radius R_e = R_omega - (Fz0/Cz)(DREFF atan(BREFF Fz/Fz0) +
    FREFF Fz/Fz0), Besselink (2010) eq. (7), with Fz the input load [N] and ``cz`` the
    vertical stiffness at the pressure (:func:`nominal_vertical_stiffness`) [N/m].

    Where ``omega`` is NaN it is estimated from ``omega = Vx (1 + kappa) / R_e``
    (Pacejka 2012, eq. 2.5), as in MFeval, but solved for every point: MFeval iterates
    R_e -> omega -> R_e from 0.965 R0 and stops when any point of the call has
    converged. Here R_e = A + B / R_e^2 (A = R0 Q_RE0 - offset, B = R0 Q_V1 (R0 Vx
    (1 + kappa) / V0)^2) is solved by one fixed-point step from R_e = A and Newton's
    method, which converges monotonically for B >= 0, to a step below
    :data:`RE_TOLERANCE`.
    """
    fz_n = fz * (1.0 / P.FNOMIN)
    offset = np.arctan(P.BREFF * fz_n)
    offset *= P.DREFF
    fz_n *= P.FREFF
    offset += fz_n
    offset *= _divide(P.FNOMIN, cz)
    unknown = np.isnan(omega)
    converged = np.ones(omega.shape, dtype=bool)
    if unknown.all():
        spin_speed = kappa + 1.0
        spin_speed *= vx
        omega, converged = _estimate_spin(spin_speed, offset, P)
    elif unknown.any():
        omega = omega.copy()
        idx = np.flatnonzero(unknown)
        omega[idx], converged[idx] = _estimate_spin(vx[idx] * (1.0 + kappa[idx]), offset[idx], P)
    romega = free_radius(omega, P)
    return RollingRadius(romega - offset, romega, omega, converged)


def _estimate_spin(spin_speed: np.ndarray, offset: np.ndarray,
                   P: SimpleNamespace) -> tuple[np.ndarray, np.ndarray]:
    """Wheel spin omega = spin_speed / R_e [rad/s] with R_e = R_omega(omega) - offset,
    by Newton's method on R_e - A - B/R_e^2 = 0; also the mask of converged points."""
    R0 = P.UNLOADED_RADIUS
    undefined = np.less_equal(P.Q_RE0, 0.0)  # no positive free radius: no estimate
    if undefined.all():
        return np.full(spin_speed.shape, np.nan), np.ones(spin_speed.shape, dtype=bool)
    a = R0 * (np.where(undefined, 1.0, P.Q_RE0) if undefined.any() else P.Q_RE0) - offset
    b = spin_speed * spin_speed
    b *= R0 * P.Q_V1 * (R0 / P.LONGVL) ** 2
    b2 = b + b
    re = b / (a * a)
    re += a  # one fixed-point step from the B = 0 root, then Newton
    for _ in range(MAX_ITERATIONS):
        re2 = re * re
        step = re - a
        step -= b / re2
        re2 *= re
        np.divide(b2, re2, out=re2)
        re2 += 1.0
        step /= re2
        re -= step
        # NaN (an undefined radius) counts as converged: iterating cannot change it
        np.abs(step, out=step)
        if not np.fmax.reduce(step, initial=0.0) > RE_TOLERANCE:
            break
    omega = spin_speed / re
    if undefined.any():  # (Q_RE0 given per point)
        omega[undefined] = np.nan
    return omega, ~(step > RE_TOLERANCE)


@dataclass(frozen=True, slots=True)
class LoadedRadius:
    """Loaded radius ``rl`` [m], vertical deflection ``rho`` [m], vertical stiffness
    ``cz`` = Fz/rho [N/m] and ``converged`` (the MF 6.2 solver met its tolerance)."""

    rl: np.ndarray
    rho: np.ndarray
    cz: np.ndarray
    converged: np.ndarray


def _stiffness(fz: np.ndarray, rho: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """MFeval's rho (1e-6 m at zero load) and Cz = Fz / rho."""
    unloaded = fz == 0.0
    if unloaded.any():
        rho = np.where(unloaded, 1e-6, rho)
    return rho, _divide(fz, rho)


def loaded_radius_61(fz: np.ndarray, fx: np.ndarray, fy: np.ndarray, omega: np.ndarray,
                     romega: np.ndarray, dpi: np.ndarray, P: SimpleNamespace) -> LoadedRadius:
    """MF 5.2/6.1 loaded radius from the load-deflection relation, Pacejka (2012)
    (A3.3) / Besselink (2010) eq. (4):

    ``Fz = (1 + Q_V2 R0 |omega|/V0 - (Q_FCX Fx/Fz0)^2 - (Q_FCY Fy/Fz0)^2)(1 + PFZ1 dpi)
    (Q_FZ1 rho/R0 + Q_FZ2 (rho/R0)^2) Fz0``, solved for rho (positive root), and
    R_l = R_omega - rho. ``fz`` [N] is the (floored, with limits) load.
    """
    R0, fz0 = P.UNLOADED_RADIUS, P.FNOMIN
    a, b = P.Q_FZ2, linear_load_term(P)
    external = np.abs(omega)
    external *= P.Q_V2 * R0 / P.LONGVL
    external += 1.0
    for force, coefficient in ((fx, P.Q_FCX), (fy, P.Q_FCY)):
        if not is_zero(coefficient):
            square = force * force
            square *= (coefficient / fz0) ** 2
            external -= square
    external *= linear(fz0, P.PFZ1 * fz0, dpi)
    c = _divide(fz, external)
    disc = (4.0 * a) * c
    disc += b * b
    if not (disc >= 0.0).all():
        disc = np.where(disc >= 0.0, disc, np.nan)
    root = np.sqrt(disc, out=disc)
    root += b
    x = _divide(c + c, root)  # = (-b + sqrt(b^2 + 4 a c)) / (2 a), also for a = 0
    x *= R0
    rho = np.maximum(x, 0.0, out=x)
    rl = romega - rho
    np.maximum(rl, 0.0, out=rl)
    rho, cz = _stiffness(fz, rho)
    return LoadedRadius(rl, rho, cz, np.ones(fz.shape, dtype=bool))


def vertical_force_62(rl: np.ndarray, gamma: np.ndarray, omega: np.ndarray,
                      romega: np.ndarray, dpi: np.ndarray, fx: np.ndarray, fy: np.ndarray,
                      P: SimpleNamespace) -> tuple[np.ndarray, np.ndarray]:
    """MF 6.2 vertical force [N] and deflection [m] at loaded radius ``rl`` [m] (MF-Tyre/
    MF-Swift 6.2 equation manual): deflection from the free radius plus the camber
    deflection (Q_CAM1-3), and the correction for speed, Fx and the lateral force less
    its camber-induced part (Q_FYS1-3, Q_FCY2)."""
    R0, fz0 = P.UNLOADED_RADIUS, P.FNOMIN
    r = rl / romega
    sfyg = (P.Q_FYS1 + P.Q_FYS2 * r + P.Q_FYS3 * r * r) * gamma
    rho_free = np.maximum(romega - rl, 0.0)
    tread = (1.075 - 0.5 * P.ASPECT_RATIO) * P.WIDTH
    num = P.Q_CAM1 * rl + P.Q_CAM2 * rl * rl
    den = P.Q_CAM1 * romega + P.Q_CAM2 * romega * romega
    # ((Q_CAM1 Rl + Q_CAM2 Rl^2) gamma)^2 / ((Q_CAM1 Rw + Q_CAM2 Rw^2) gamma)^2: the
    # gamma^2 cancels; MFeval's 0/0 at gamma = 0 (or Q_CAM1 = Q_CAM2 = 0) becomes 0
    shape = np.where(den != 0.0, num, 0.0) / np.where(den != 0.0, den, 1.0)
    abs_g = np.abs(gamma)
    rho_gamma = np.where((gamma != 0.0) & (den != 0.0),
                         shape * shape * (tread / 8.0) * np.abs(np.tan(gamma))
                         - P.Q_CAM3 * rho_free * abs_g, 0.0)
    rho = np.maximum(rho_free + rho_gamma, 1e-12)
    fx_n = P.Q_FCX * fx / fz0
    fy_n = (rho / R0) ** P.Q_FCY2 * (P.Q_FCY * (fy - sfyg) / fz0)
    correction = ((1.0 + P.Q_V2 * (R0 / P.LONGVL) * np.abs(omega) - fx_n * fx_n - fy_n * fy_n)
                  * (1.0 + P.PFZ1 * dpi))
    rho_n = rho / R0
    return correction * (linear_load_term(P) * rho_n + P.Q_FZ2 * rho_n * rho_n) * fz0, rho


SECANT_STEPS = 18
"""Secant steps of the MF 6.2 loaded-radius solver (MFeval 4.3.1: calls 3 to 20)."""


def loaded_radius_62(fz_free: np.ndarray, fz: np.ndarray, gamma: np.ndarray,
                     fx: np.ndarray, fy: np.ndarray, omega: np.ndarray, romega: np.ndarray,
                     dpi: np.ndarray, P: SimpleNamespace) -> LoadedRadius:
    """MF 6.2 loaded radius: the root of ``vertical_force_62(rl) = fz_free``.

    MFeval 4.3.1's secant method (by N. K.): start from 0.95 R0 and R0, keep the better
    of the two previous points, stop each point once |dFz| <= 1e-6 FNOMIN (about 2e-8 m
    of radius), at most :data:`SECANT_STEPS` steps. Each point iterates on its own.
    Below the smallest load the camber deflection allows (the MF 6.2 load-deflection
    curve has a minimum near R_omega when gamma != 0) there is no root and the result is
    where the iteration ends, as in MFeval. Cz = fz / rho with ``fz`` the load of the
    force formulas.
    """
    R0 = P.UNLOADED_RADIUS
    tol = 1e-6 * P.FNOMIN

    def residual(rl: np.ndarray, i: np.ndarray) -> np.ndarray:
        force = vertical_force_62(rl, gamma[i], omega[i], romega[i], dpi[i], fx[i], fy[i], P)
        return force[0] - fz_free[i]

    n = fz_free.shape[0]
    everywhere = np.arange(n)
    x0 = np.full(n, 0.95 * R0)
    x1 = np.full(n, R0)
    y0 = residual(x0, everywhere)
    y1 = residual(x1, everywhere)
    rl = x1.copy()
    active = everywhere
    for _ in range(SECANT_STEPS):
        slope = y1 - y0
        safe = np.where(slope != 0.0, slope, 1.0)
        x = np.where(slope != 0.0, x1 - (x1 - x0) / safe * y1, x1)
        y = residual(x, active)
        rl[active] = x
        keep = np.abs(y) > tol
        if not keep.any():
            active = active[keep]
            break
        best = np.abs(y1) < np.abs(y0)
        x0 = np.where(best, x1, x0)[keep]
        y0 = np.where(best, y1, y0)[keep]
        x1, y1 = x[keep], y[keep]
        active = active[keep]
    converged = np.ones(n, dtype=bool)
    converged[active] = False
    rho = vertical_force_62(rl, gamma, omega, romega, dpi, fx, fy, P)[1]
    rho, cz = _stiffness(fz, rho)
    return LoadedRadius(rl, rho, cz, converged)


def contact_patch(fz: np.ndarray, cz: np.ndarray | float, P: SimpleNamespace,
                  version: str) -> tuple[np.ndarray, np.ndarray]:
    """Contact-patch length 2a [m] and width 2b [m].

    MF 6.x: Besselink (2010) eqs. (9)-(10). MF 5.2 (TNO equation manual):
    ``a = R0 (Q_A2 Fz/Fz0 + Q_A1 sqrt(Fz/Fz0))``, ``b = WIDTH/2``, with MFeval's estimate
    of Q_A1, Q_A2 from R0 Cz0/Fz0 when both are 0. ``fz`` [N] is the input load, limited
    where the approximate loaded radius reaches the rim plus BOTTOM_OFFST (bottoming);
    ``cz`` the vertical stiffness at the pressure (:func:`nominal_vertical_stiffness`).
    """
    R0 = P.UNLOADED_RADIUS
    free_height = R0 - (P.RIM_RADIUS + P.BOTTOM_OFFST)
    deflection = _divide(fz, cz)
    bottomed = deflection > free_height
    if bottomed.any():
        fz = np.where(bottomed, free_height * cz, fz)
        deflection = _divide(fz, cz)
    if version == "52":
        qa1, qa2 = P.Q_A1, P.Q_A2
        if qa1 == 0.0 and qa2 == 0.0 and P.VERTICAL_STIFFNESS > 0.0:
            y = math.log10(R0 * P.VERTICAL_STIFFNESS / P.FNOMIN)
            qa1 = -0.0388 * y**3 + 0.2509 * y**2 - 0.6283 * y + 0.6279
            qa2 = 1.693 * qa1**2
        fz_n = fz * (1.0 / P.FNOMIN)
        length = (2.0 * R0 * qa2) * fz_n
        length += (2.0 * R0 * qa1) * np.sqrt(fz_n)
        return length, np.full(fz.shape, P.WIDTH)
    x = deflection
    x *= 1.0 / R0
    length = np.sqrt(x)
    length *= 2.0 * R0 * P.Q_RA1
    length += (2.0 * R0 * P.Q_RA2) * x  # (9)
    width = np.cbrt(x)
    width *= 2.0 * P.WIDTH * P.Q_RB1
    width += (2.0 * P.WIDTH * P.Q_RB2) * x  # (10)
    return length, width


@dataclass(frozen=True, slots=True)
class Relaxation:
    """Carcass stiffnesses ``cx``, ``cy`` [N/m] and relaxation lengths ``sigma_x``,
    ``sigma_y`` [m]."""

    cx: np.ndarray
    cy: np.ndarray
    sigma_x: np.ndarray
    sigma_y: np.ndarray


def relaxation(fz: np.ndarray, t: Terms, kxk: np.ndarray, kya: np.ndarray,
               P: SimpleNamespace, version: str) -> Relaxation:
    """Carcass stiffness, Besselink (2010) eqs. (17)-(18), and relaxation lengths:
    MF 6.x sigma = |K/C| (eq. 19); MF 5.2 from PTX1-3, PTY1-2 (TNO equation manual)."""
    dfz = t.dfz
    c0 = P.LONGITUDINAL_STIFFNESS
    cx = quadratic(c0, P.PCFX1 * c0, P.PCFX2 * c0, dfz) * linear(1.0, P.PCFX3, t.dpi)  # (17)
    c0 = P.LATERAL_STIFFNESS
    cy = quadratic(c0, P.PCFY1 * c0, P.PCFY2 * c0, dfz) * linear(1.0, P.PCFY3, t.dpi)  # (18)
    if version == "52":
        R0 = P.UNLOADED_RADIUS
        sigma_x = ((P.PTX1 + P.PTX2 * dfz) * np.exp(-P.PTX3 * dfz) * P.LSGKP * R0
                   * fz / P.FNOMIN)
        # sin(2 atan(Fz/(PTY2 Fz0'))) written with atan2: the same for any sign of PTY2,
        # and 0 (not 0/0) when PTY2 = 0
        angle = np.arctan2(fz, P.PTY2 * P.LFZO * P.FNOMIN)
        sigma_y = (P.PTY1 * np.sin(2.0 * angle) * (1.0 - P.PKY3 * t.abs_gamma)
                   * R0 * P.LFZO * P.LSGAL)
    else:
        sigma_x = np.abs(_divide(kxk, cx))  # (19)
        sigma_y = np.abs(_divide(kya, cy))
    return Relaxation(_as_array(cx, fz.shape), _as_array(cy, fz.shape), sigma_x, sigma_y)

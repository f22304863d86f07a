"""One evaluation of the steady-state Magic Formula: inputs → all outputs.

The composition follows MFeval's ``Solver.fullSteadyState`` (conditions → pure slip →
combined slip → moments → radii and extras), with version switches ``"52"``, ``"61"``,
``"62"`` and the options turn slip, alpha-star and limit checks. Every function here
works on 1-D float64 arrays of equal length.

Each output is handed to ``emit`` as soon as it is known and intermediate results are
released (``del``) once no later equation needs them: the arrays alive at a time then
stay few, which keeps a block of points in the processor cache (see
:mod:`tyrefit.models.mf.model`).
"""

from __future__ import annotations

from collections.abc import Callable
from functools import lru_cache

import numpy as np

from tyrefit.models.mf.aligning import aligning_factors, aligning_moment
from tyrefit.models.mf.conditions import Conditions, Terms, prepare, shared_terms, times
from tyrefit.models.mf.forces import (
    LateralPure,
    LateralWeight,
    lateral_base,
    lateral_pure,
    lateral_slope,
    lateral_weight,
    longitudinal_pure,
    longitudinal_weight,
)
from tyrefit.models.mf.moments import overturning_moment, rolling_resistance
from tyrefit.models.mf.poly import is_array
from tyrefit.models.mf.radii import (
    contact_patch,
    loaded_radius_61,
    loaded_radius_62,
    nominal_vertical_stiffness,
    relaxation,
    rolling_radius,
)
from tyrefit.models.mf.turnslip import residual_spin, turn_slip

#: output channels, in MFeval's column order
OUTPUTS = ("fx", "fy", "fz", "mx", "my", "mz", "kappa", "alpha", "gamma", "phit", "vx", "p",
           "re", "rho", "contact_length", "trail", "mux", "muy", "omega", "rl",
           "contact_width", "mzr", "cx", "cy", "cz", "kya", "sigma_x", "sigma_y", "kya_inst",
           "kxk")

Emit = Callable[[str, np.ndarray], None]
"""Receiver of one output array by name."""

#: the inputs passed on as outputs (possibly clipped or scaled at low speed)
PASSED_ON = ("fz", "kappa", "alpha", "gamma", "phit", "vx", "p")

#: the outputs each part of the evaluation is needed for
_NEEDED_FOR: dict[str, frozenset[str]] = {
    "rolling": frozenset({"re", "omega", "rho", "rl", "cz"}),
    "patch": frozenset({"contact_length", "contact_width"}),
    "longitudinal": frozenset({"fx", "mux", "kxk", "mz", "trail", "mzr", "my", "rho", "rl",
                               "cz", "cx", "cy", "sigma_x", "sigma_y"}),
    "lateral": frozenset({"fy", "muy", "kya", "kya_inst", "mz", "trail", "mzr", "mx", "rho",
                          "rl", "cz", "cx", "cy", "sigma_x", "sigma_y"}),
    "relaxation": frozenset({"cx", "cy", "sigma_x", "sigma_y"}),
    "fx": frozenset({"fx", "mz", "trail", "mzr", "my", "rho", "rl", "cz"}),
    "fy": frozenset({"fy", "kya_inst", "mz", "trail", "mzr", "mx", "rho", "rl", "cz"}),
    "slope": frozenset({"kya_inst"}),
    "mz": frozenset({"mz", "trail", "mzr"}),
    "mx": frozenset({"mx"}),
    "my": frozenset({"my"}),
    "radius": frozenset({"rho", "rl", "cz"}),
}


@lru_cache(maxsize=64)
def parts_for(outputs: frozenset[str] | None) -> frozenset[str]:
    """The parts of the evaluation (keys of ``_NEEDED_FOR``) that ``outputs`` need
    (None: every output)."""
    if outputs is None:
        return frozenset(_NEEDED_FOR)
    return frozenset(part for part, names in _NEEDED_FOR.items() if names & outputs)


def _friction(mu: np.ndarray | float, loaded: np.ndarray | None, n: int) -> np.ndarray:
    """A friction coefficient output: an array of ``n`` points, zero where unloaded
    (``loaded`` None: every point is loaded)."""
    mu = mu if is_array(mu) else np.full(n, float(mu))
    return times(mu, loaded)


def evaluate_arrays(fz: np.ndarray, kappa: np.ndarray, alpha: np.ndarray, gamma: np.ndarray,
                    phit: np.ndarray, vx: np.ndarray, p: np.ndarray, omega: np.ndarray,
                    P, version: str, *, turn_slip_on: bool = False,
                    alpha_star: bool = False, limits: bool = True, emit: Emit | None = None,
                    outputs: frozenset[str] | None = None,
                    prepared: tuple[Conditions, Terms] | None = None,
                    ) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
    """Evaluate the Magic Formula ``version`` at the operating points.

    Inputs in ISO-W and SI: ``fz`` [N], ``kappa`` [-], ``alpha`` [rad], ``gamma`` [rad],
    ``phit`` [1/m], ``vx`` [m/s], ``p`` [Pa], ``omega`` [rad/s] (NaN: estimate). ``P``
    holds the coefficients by ``.tir`` name. ``outputs``: the channels wanted (None:
    :data:`OUTPUTS`); only the equations they need run, and each is the same, to the
    last bit, as in the full evaluation. Returns the outputs (the wanted ones, the
    inputs passed on (:data:`PASSED_ON`) and possibly a few that came with them; an
    empty dict when every output went to ``emit(name, array)`` instead) and per-point
    diagnostics: ``clipped`` masks (a dict), ``low_speed``, and where the radii were
    evaluated ``omega_converged`` and ``rl_converged``. An output may be an input array
    itself (an input passed on unchanged). ``prepared``: the :func:`prepare` and
    :func:`shared_terms` of these inputs and coefficients, when the caller has them.
    """
    out: dict[str, np.ndarray] = {}
    put = out.__setitem__ if emit is None else emit
    want = parts_for(outputs)
    wanted = frozenset(OUTPUTS) if outputs is None else outputs
    n = fz.shape[0]
    if prepared is None:
        c = prepare(fz, kappa, alpha, gamma, phit, vx, p, P, limits=limits)
        t = shared_terms(c, P, alpha_star=alpha_star)
    else:
        c, t = prepared
    for name, value in (("fz", c.fz_free), ("kappa", c.kappa_out), ("alpha", c.alpha_out),
                        ("gamma", gamma), ("phit", c.phit), ("vx", vx), ("p", c.p)):
        put(name, value)
    diagnostics: dict[str, np.ndarray] = {"clipped": c.clipped, "low_speed": c.low_speed}

    rr = None
    if "rolling" in want or "patch" in want or turn_slip_on:
        cz_nominal = nominal_vertical_stiffness(t.dpi, P)
        if "rolling" in want or turn_slip_on:
            rr = rolling_radius(c.fz_free, c.kappa_free, c.vx, omega, cz_nominal, P)
            put("re", rr.re)
            put("omega", rr.omega)
            diagnostics["omega_converged"] = rr.converged
        if "patch" in want:
            length, width = contact_patch(c.fz_free, cz_nominal, P, version)
            put("contact_length", length)
            put("contact_width", width)
            del length, width
        del cz_nominal
    ts = turn_slip(c, t, rr.omega, P) if turn_slip_on else None
    fy_direction = c.direction if alpha_star else None
    fade = c.fade
    loaded = c.fz != 0.0  # MFeval: zero friction coefficients at zero load
    loaded = loaded if not loaded.all() else None

    fx0 = kxk = None
    if "longitudinal" in want:
        lon = longitudinal_pure(c.fz, c.kappa, c.direction, t, P, fade=fade,
                                zeta1=None if ts is None else ts.zeta1, cap_e=limits)
        fx0, kxk = lon.fx0, lon.kxk
        if "mux" in wanted:
            put("mux", _friction(lon.mux, loaded, n))
        put("kxk", kxk)
        del lon

    fx = fy = None
    if "lateral" in want:
        base = lateral_base(c.fz, t, P, version, ts)
        lat = lateral_pure(base, t, P, version, direction=fy_direction, fade=fade,
                           cap_e=limits, slope="slope" in want)
        put("kya", lat.kya)
        if "muy" in wanted:
            put("muy", _friction(np.abs(lat.muy) if limits else lat.muy, loaded, n))
        if "relaxation" in want:
            rel = relaxation(c.fz, t, kxk, lat.kya, P, version)
            for name, value in (("cx", rel.cx), ("cy", rel.cy), ("sigma_x", rel.sigma_x),
                                ("sigma_y", rel.sigma_y)):
                put(name, value)
            del rel
        fy0_flat = None
        if "mz" in want:
            if version != "52" and t.gamma_s.any():  # (4.E74) needs Fy0 at zero camber
                fy0_flat = lateral_pure(base, t, P, version, camber=False,
                                        direction=fy_direction, fade=fade, cap_e=limits).fy0
            else:  # (equal to Fy0 at zero camber, to the last bit)
                fy0_flat = lat.fy0
        del base

    if "fx" in want:
        fx = longitudinal_weight(c.kappa, t, P, cap_e=limits).gxa
        fx *= fx0
        put("fx", fx)
    del fx0
    if "fy" in want:
        wy = lateral_weight(c.kappa, c.fz, lat.muy, t, P, fade=fade,
                            zeta2=None if ts is None else ts.zeta2, cap_e=limits,
                            slope="slope" in want)
        fy = wy.gyk * lat.fy0
        fy += wy.svyk  # (4.E58)
        put("fy", fy)
        if "slope" in want:
            put("kya_inst", _instantaneous_stiffness(lat, wy, c, t, alpha_star, limits))

    if "mz" in want:
        fz_m = c.fz_floor
        if limits and fz_m is not c.fz and loaded is not None:
            fz_m = fz_m * loaded
        spin = None
        if ts is not None:
            spin = residual_spin(ts, fz_m, t.dfz, c.gamma, c.phit, lat.muy, wy.gyk, P)
        af = aligning_factors(fz_m, c.gamma, t, lat, P, cap_e=limits, ts=ts, spin=spin)
        del spin
        # cos(alpha') = Vcx / (Vc + eps), Vc = |Vcx| sqrt(1 + tan^2 alpha) (4.E6)-(4.E6a)
        cos_alpha_prime = c.speed * t.sec_alpha
        cos_alpha_prime += 1e-6
        np.divide(c.vx, cos_alpha_prime, out=cos_alpha_prime)
        fy_arm = fy - wy.svyk if version == "52" else wy.gyk * fy0_flat  # (4.E74)
        am = aligning_moment(af, c.kappa, kxk, fx, fy, fy_arm, c.gamma, t.dfz,
                             cos_alpha_prime, P, fade=fade)
        put("mz", am.mz)
        put("trail", am.trail)
        put("mzr", am.mzr)
        del am, af, fy_arm, cos_alpha_prime
    if "lateral" in want:
        del lat, fy0_flat
    if "fy" in want:
        del wy
    del kxk

    if "mx" in want:
        put("mx", overturning_moment(c.fz, fy, c.gamma, t, P))
    if "my" in want:
        put("my", rolling_resistance(c.fz_free, fx, c.kappa_free, c.vx, c.speed, c.direction,
                                     t.gamma2, c.p, P, version))
    if "radius" in want:
        if version == "62":
            lr = loaded_radius_62(c.fz_free, c.fz, c.gamma, fx, fy, rr.omega, rr.romega,
                                  t.dpi, P)
        else:
            lr = loaded_radius_61(c.fz_floor, fx, fy, rr.omega, rr.romega, t.dpi, P)
        put("rho", lr.rho)
        put("rl", lr.rl)
        put("cz", lr.cz)
        diagnostics["rl_converged"] = lr.converged
    return out, diagnostics


def _instantaneous_stiffness(lat: LateralPure, wy: LateralWeight, c: Conditions, t: Terms,
                             alpha_star: bool, limits: bool) -> np.ndarray:
    """``kya_inst`` = dFy/dalpha [N/rad] at the operating point (zero where the slip
    angle was clipped)."""
    kya_inst = lateral_slope(lat, wy)
    if alpha_star:
        kya_inst *= t.sec_alpha * t.sec_alpha
        kya_inst = times(kya_inst, t.sign_vx)
    if limits and c.clipped["alpha"].any():
        kya_inst *= ~c.clipped["alpha"]
    return kya_inst

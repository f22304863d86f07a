"""One evaluation of the steady-state Magic Formula: inputs → all outputs.

The composition follows MFeval's ``Solver.fullSteadyState`` (conditions → pure slip →
combined slip → moments → radii and extras), with version switches ``"52"``, ``"61"``,
``"62"`` and the options turn slip, alpha-star and limit checks. Every function here
works on 1-D float64 arrays of equal length.

Each output is handed to ``emit`` as soon as it is known and intermediate results are
released (``del``) once no later equation needs them: the arrays alive at a time then
stay few, which keeps a chunk of points in the processor cache (see
:mod:`tyrefit.models.mf.model`).
"""

from __future__ import annotations

from collections.abc import Callable
from functools import lru_cache
from types import SimpleNamespace

import numpy as np

from tyrefit.models.mf.aligning import AligningMoment, aligning_factors, aligning_moment
from tyrefit.models.mf.conditions import Conditions, Terms, prepare, shared_terms, times
from tyrefit.models.mf.forces import (
    LateralBase,
    LateralPure,
    LateralWeight,
    LongitudinalPure,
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
    LoadedRadius,
    RollingRadius,
    contact_patch,
    loaded_radius_61,
    loaded_radius_62,
    nominal_vertical_stiffness,
    relaxation,
    rolling_radius,
)
from tyrefit.models.mf.turnslip import TurnSlip, residual_spin, turn_slip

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


class _Reader:
    """The coefficients ``P`` with a record of the names read."""

    def __init__(self, P: SimpleNamespace):
        self._P = P
        self.read: set[str] = set()

    def __getattr__(self, name: str) -> object:
        self.read.add(name)
        return getattr(self._P, name)


def _length(value: object) -> int | None:
    """The number of points of a part's result (None: a value for every point)."""
    if isinstance(value, np.ndarray):
        return value.shape[0]
    if isinstance(value, _Repeated):
        return value._points
    if isinstance(value, tuple | list):
        lengths = [n for n in map(_length, value) if n is not None]
        return lengths[0] if lengths else None
    if hasattr(value, "__dataclass_fields__"):
        return _length([getattr(value, f) for f in value.__dataclass_fields__])
    return None


class _Repeated:
    """A record (conditions, terms, a part's result) whose per-point arrays are repeated
    once per parameter set when first read (:meth:`_Parts.repeat`)."""

    def __init__(self, record: object, parts: _Parts):
        self._record, self._parts = record, parts
        self._points = parts.n * parts.sets

    def __getattr__(self, name: str) -> object:
        value = self._parts.repeat(getattr(self._record, name))
        setattr(self, name, value)
        return value


class _Parts:
    """Runs the parts of one evaluation: ``fn(P, c, t, *deps)``.

    With ``sets`` = 1, a plain call. With ``sets`` > 1 the coefficients ``varied`` are
    per-point arrays of ``sets`` x n values (set after set) and the conditions ``c``,
    ``t`` are of the n points: a part whose inputs are of the n points and that reads
    no varied coefficient runs once on the n points (its value is the same for every
    set); the others run on the points repeated once per set (each array repeated once,
    when first read, so that arrays that are one keep being one).
    """

    def __init__(self, P: SimpleNamespace, c: Conditions, t: Terms, sets: int,
                 varied: frozenset[str], base: SimpleNamespace | None):
        self.P, self.c, self.t, self.sets, self.varied, self.base = P, c, t, sets, varied, base
        self.n = c.fz.shape[0]
        self._copies: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        self._repeated: tuple[_Repeated, _Repeated] | None = None

    def repeat(self, value: object) -> object:
        """``value`` of the n points for every set (arrays, dicts and tuples of them,
        records); other values unchanged."""
        if isinstance(value, np.ndarray):
            if value.shape[0] != self.n:
                return value
            hit = self._copies.get(id(value))
            if hit is None or hit[0] is not value:
                hit = self._copies[id(value)] = (value, np.tile(value, self.sets))
            return hit[1]
        if isinstance(value, dict):
            return {k: self.repeat(v) for k, v in value.items()}
        if isinstance(value, tuple):
            return tuple(self.repeat(v) for v in value)
        if hasattr(value, "__dataclass_fields__"):
            return _Repeated(value, self)
        return value

    def run(self, fn: Callable[..., object], *deps: object) -> object:
        if self.sets == 1:
            return fn(self.P, self.c, self.t, *deps)
        if all(_length(d) in (None, self.n) for d in deps):
            reader = _Reader(self.base)
            value = fn(reader, self.c, self.t, *deps)
            if not reader.read & self.varied:
                return value
        if self._repeated is None:
            self._repeated = (_Repeated(self.c, self), _Repeated(self.t, self))
        c, t = self._repeated
        deps = tuple(self.repeat(d) if _length(d) == self.n else d for d in deps)
        return fn(self.P, c, t, *deps)


def evaluate_arrays(fz: np.ndarray, kappa: np.ndarray, alpha: np.ndarray, gamma: np.ndarray,
                    phit: np.ndarray, vx: np.ndarray, p: np.ndarray, omega: np.ndarray,
                    P, version: str, *, turn_slip_on: bool = False,
                    alpha_star: bool = False, limits: bool = True, emit: Emit | None = None,
                    outputs: frozenset[str] | None = None,
                    prepared: tuple[Conditions, Terms] | None = None,
                    sets: int = 1, base: SimpleNamespace | None = None,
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

    ``sets`` > 1: ``sets`` parameter sets at the same points; ``P`` then holds the
    coefficients that differ between them as arrays of ``sets`` x n values (set after
    set) and ``base`` the coefficients of one of them (floats). Parts that read no such
    coefficient are evaluated once (:class:`_Parts`); outputs are of n points (the same
    for every set) or of ``sets`` x n. Outputs and diagnostics equal, to the last bit,
    those of the points repeated with ``P``'s arrays as per-point coefficients.
    """
    out: dict[str, np.ndarray] = {}
    put = out.__setitem__ if emit is None else emit
    want = parts_for(outputs)
    wanted = frozenset(OUTPUTS) if outputs is None else outputs
    if prepared is None:
        c = prepare(fz, kappa, alpha, gamma, phit, vx, p, P if base is None else base,
                    limits=limits)
        t = shared_terms(c, P if base is None else base, alpha_star=alpha_star)
    else:
        c, t = prepared
    for name, value in (("fz", c.fz_free), ("kappa", c.kappa_out), ("alpha", c.alpha_out),
                        ("gamma", gamma), ("phit", c.phit), ("vx", vx), ("p", c.p)):
        put(name, value)
    diagnostics: dict[str, np.ndarray] = {"clipped": c.clipped, "low_speed": c.low_speed}
    varied = frozenset(k for k, v in vars(P).items() if isinstance(v, np.ndarray)) \
        if sets > 1 else frozenset()
    run = _Parts(P, c, t, sets, varied, base).run

    rr = ts = None
    if "rolling" in want or "patch" in want or turn_slip_on:
        cz_nominal = run(lambda P, c, t: nominal_vertical_stiffness(t.dpi, P))
        if "rolling" in want or turn_slip_on:
            rr = run(lambda P, c, t, omega, cz: rolling_radius(
                c.fz_free, c.kappa_free, c.vx, omega, cz, P), omega, cz_nominal)
            put("re", rr.re)
            put("omega", rr.omega)
            diagnostics["omega_converged"] = rr.converged
        if "patch" in want:
            length, width = run(lambda P, c, t, cz: contact_patch(c.fz_free, cz, P, version),
                                cz_nominal)
            put("contact_length", length)
            put("contact_width", width)
            del length, width
        del cz_nominal
    if turn_slip_on:
        ts = run(lambda P, c, t, rr: turn_slip(c, t, rr.omega, P), rr)

    lon = None
    if "longitudinal" in want:
        lon = run(lambda P, c, t, ts: longitudinal_pure(
            c.fz, c.kappa, c.direction, t, P, fade=c.fade,
            zeta1=None if ts is None else ts.zeta1, cap_e=limits), ts)
        if "mux" in wanted:
            put("mux", run(lambda P, c, t, lon: _friction(lon.mux, _loaded(c), len(c.fz)),
                           lon))
        put("kxk", lon.kxk)

    fx = fy = lat = wy = fy0_flat = None
    if "lateral" in want:
        base_y = run(lambda P, c, t, ts: lateral_base(c.fz, t, P, version, ts), ts)
        lat = run(lambda P, c, t, base_y: lateral_pure(
            base_y, t, P, version, direction=c.direction if alpha_star else None,
            fade=c.fade, cap_e=limits, slope="slope" in want), base_y)
        put("kya", lat.kya)
        if "muy" in wanted:
            put("muy", run(lambda P, c, t, lat: _friction(
                np.abs(lat.muy) if limits else lat.muy, _loaded(c), len(c.fz)), lat))
        if "relaxation" in want:
            rel = run(lambda P, c, t, lon, lat: relaxation(c.fz, t, lon.kxk, lat.kya, P,
                                                           version), lon, lat)
            for name, value in (("cx", rel.cx), ("cy", rel.cy), ("sigma_x", rel.sigma_x),
                                ("sigma_y", rel.sigma_y)):
                put(name, value)
            del rel
        if "mz" in want:
            fy0_flat = run(lambda P, c, t, base_y, lat: _flat_lateral_force(
                base_y, lat, c, t, P, version, alpha_star, limits), base_y, lat)
        del base_y

    if "fx" in want:
        fx = run(lambda P, c, t, lon: _longitudinal_force(lon, c, t, P, limits), lon)
        put("fx", fx)
    if "fy" in want:
        wy = run(lambda P, c, t, lat, ts: lateral_weight(
            c.kappa, c.fz, lat.muy, t, P, fade=c.fade, zeta2=None if ts is None else ts.zeta2,
            cap_e=limits, slope="slope" in want), lat, ts)
        fy = run(lambda P, c, t, lat, wy: _lateral_force(lat, wy), lat, wy)
        put("fy", fy)
        if "slope" in want:
            put("kya_inst", run(lambda P, c, t, lat, wy: _instantaneous_stiffness(
                lat, wy, c, t, alpha_star, limits), lat, wy))

    if "mz" in want:
        am = run(lambda P, c, t, *parts: _aligning(c, t, P, version, limits, *parts),
                 lon, lat, wy, ts, fx, fy, fy0_flat)
        put("mz", am.mz)
        put("trail", am.trail)
        put("mzr", am.mzr)
        del am
    del lon, lat, wy, fy0_flat, ts

    if "mx" in want:
        put("mx", run(lambda P, c, t, fy: overturning_moment(c.fz, fy, c.gamma, t, P), fy))
    if "my" in want:
        put("my", run(lambda P, c, t, fx: rolling_resistance(
            c.fz_free, fx, c.kappa_free, c.vx, c.speed, c.direction, t.gamma2, c.p, P,
            version), fx))
    if "radius" in want:
        lr = run(lambda P, c, t, fx, fy, rr: _loaded_radius(c, t, P, version, fx, fy, rr),
                 fx, fy, rr)
        put("rho", lr.rho)
        put("rl", lr.rl)
        put("cz", lr.cz)
        diagnostics["rl_converged"] = lr.converged
    return out, diagnostics


def _loaded(c: Conditions) -> np.ndarray | None:
    """Mask of the loaded points (MFeval: zero friction coefficients at zero load);
    None when every point is loaded."""
    loaded = c.fz != 0.0
    return loaded if not loaded.all() else None


def _flat_lateral_force(base: LateralBase, lat: LateralPure, c: Conditions, t: Terms,
                        P: SimpleNamespace, version: str, alpha_star: bool,
                        limits: bool) -> np.ndarray:
    """Fy0 at zero camber, for the aligning moment (4.E74)."""
    if version != "52" and t.gamma_s.any():
        return lateral_pure(base, t, P, version, camber=False,
                            direction=c.direction if alpha_star else None, fade=c.fade,
                            cap_e=limits).fy0
    return lat.fy0  # (equal to Fy0 at zero camber, to the last bit)


def _longitudinal_force(lon: LongitudinalPure, c: Conditions, t: Terms, P: SimpleNamespace,
                        limits: bool) -> np.ndarray:
    """Combined-slip Fx = G_xa Fx0 [N] (4.E50)."""
    fx = longitudinal_weight(c.kappa, t, P, cap_e=limits).gxa
    fx *= lon.fx0
    return fx


def _lateral_force(lat: LateralPure, wy: LateralWeight) -> np.ndarray:
    """Combined-slip Fy = G_yk Fy0 + S_Vyk [N] (4.E58)."""
    fy = wy.gyk * lat.fy0
    fy += wy.svyk
    return fy


def _aligning(c: Conditions, t: Terms, P: SimpleNamespace, version: str, limits: bool,
              lon: LongitudinalPure, lat: LateralPure, wy: LateralWeight,
              ts: TurnSlip | None, fx: np.ndarray, fy: np.ndarray,
              fy0_flat: np.ndarray) -> AligningMoment:
    """The combined-slip aligning moment, trail and residual torque."""
    fz_m = c.fz_floor
    loaded = _loaded(c)
    if limits and fz_m is not c.fz and loaded is not None:
        fz_m = fz_m * loaded
    spin = None
    if ts is not None:
        spin = residual_spin(ts, fz_m, t.dfz, c.gamma, c.phit, lat.muy, wy.gyk, P)
    af = aligning_factors(fz_m, c.gamma, t, lat, P, cap_e=limits, ts=ts, spin=spin)
    # cos(alpha') = Vcx / (Vc + eps), Vc = |Vcx| sqrt(1 + tan^2 alpha) (4.E6)-(4.E6a)
    cos_alpha_prime = c.speed * t.sec_alpha
    cos_alpha_prime += 1e-6
    np.divide(c.vx, cos_alpha_prime, out=cos_alpha_prime)
    fy_arm = fy - wy.svyk if version == "52" else wy.gyk * fy0_flat  # (4.E74)
    return aligning_moment(af, c.kappa, lon.kxk, fx, fy, fy_arm, c.gamma, t.dfz,
                           cos_alpha_prime, P, fade=c.fade)


def _loaded_radius(c: Conditions, t: Terms, P: SimpleNamespace, version: str,
                   fx: np.ndarray, fy: np.ndarray, rr: RollingRadius) -> LoadedRadius:
    """Loaded radius, deflection and vertical stiffness (MF 6.2 or MF 5.2/6.1)."""
    if version == "62":
        return loaded_radius_62(c.fz_free, c.fz, c.gamma, fx, fy, rr.omega, rr.romega, t.dpi,
                                P)
    return loaded_radius_61(c.fz_floor, fx, fy, rr.omega, rr.romega, t.dpi, P)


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

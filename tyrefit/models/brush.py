"""Brush (Fromm), Fiala (Adams/Chrono form) and Sakai tyre models, and the brush core.

The **brush core** (:func:`parabolic_brush`, :func:`uniform_brush`) gives the closed-form
forces and aligning moments of a rigid-carcass brush with an adhesion zone at the front
and a sliding zone at the rear, in the *magnitude frame* of ``gim.md`` §2 (slips and
forces ≥ 0, signs applied afterwards by :func:`tyrefit.models.contact.to_iso`). It is
shared by all models here and by the Gim model (:mod:`tyrefit.models.gim`):

* ``brush``: theoretical slips ``σ_x = κ/(1+κ)``, ``σ_y = -tan α/(1+κ)``, constant
  friction ``MU``, parabolic (default) or uniform pressure (``brush_fiala.md`` §1);
* ``sakai``: the brush with static friction ``MU_STATIC`` at the adhesion limit and
  dynamic friction ``MU_DYNAMIC`` in the sliding zone (``brush_fiala.md`` §3 [R]);
* ``fiala``: the Adams/Chrono "Fiala" laws (``brush_fiala.md`` §2 [S]): friction falling
  from UMAX to UMIN with ``sqrt(κ² + tan² α)``, the uniform-pressure brush in κ for Fx,
  the parabolic brush in ``tan α`` for Fy and Mz, no Fx–Fy coupling except through the
  friction, no camber; option ``mz_length`` chooses the contact half-length (default,
  brush theory) or the Adams WIDTH quirk as the Mz length scale.

Contact half-length (brush, Sakai, Fiala ``mz_length="half_length"``): from the
deflection under load, like Gim: ``δ = Fz/k_z``, ``a = sqrt(2 ρ δ)`` (``rigs.md`` §2,
``ρ`` the effective contact radius on a drum), times ``CONTACT_LENGTH_SCALE`` for brush
and Sakai (real patches are about 0.7 of the geometric chord, ``rigs.md`` §2). In these
models the contact length enters only the aligning moment and the trail: the slip
stiffnesses are parameters.

Camber and turn slip are not modelled by these three (the Adams Fiala ignores camber);
``gamma`` and ``phit`` are accepted and ignored, ``mx = 0``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from tyrefit.core import (
    ModelOption,
    ModelTraits,
    TyreInputs,
    TyreOutputs,
    resolve_options,
    select_outputs,
)
from tyrefit.errors import ParameterError
from tyrefit.models.contact import (
    CONTACT_LENGTH_OPTION,
    ISOForces,
    PhysicalModel,
    contact_length,
    effective_rolling_radius,
    loaded,
    norm2,
    option_dict,
    physical_outputs,
    sign_or,
    smooth_sign,
    to_iso,
    wheel_spin,
)
from tyrefit.params import ParameterSet, ParameterSpec, ParamTable

# --------------------------------------------------------------------------------------
# brush core
# --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class BrushResult:
    """Magnitude-frame result of the brush core.

    ``f_xi``, ``f_eta`` [N] force components along ``e_xi`` and ``e_eta``; ``tz1`` [N·m]
    aligning moment of the lateral stress (positive = aligning, forward rolling);
    ``tz2`` [N·m] moment of the longitudinal stress on the laterally deflected tread
    (``T_zsα``/``T_zsγ`` of RecurDyn), to be added with the sign of κ; ``adhesion`` the
    normalised adhesion length ``l_n`` in [0, 1] (1 = no sliding).
    """

    f_xi: np.ndarray
    f_eta: np.ndarray
    tz1: np.ndarray
    tz2: np.ndarray
    adhesion: np.ndarray


def _unit(x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Components of the unit vector along (x, y); (0, 0) for a zero vector.

    Vectors shorter than 1e-150 (where ``x²`` could underflow) give components of
    magnitude below 1 that are not normalised; they only ever multiply a vanishing
    sliding load, so this costs nothing and avoids a ``np.where``.
    """
    inv = 1.0 / np.maximum(norm2(x, y), 1.0e-150)
    return x * inv, y * inv


def _fraction(num: np.ndarray, den: np.ndarray) -> np.ndarray:
    """``min(num/den, 1)`` for ``num >= 0`` without overflow: 1 where ``den <= num``
    (including ``den <= 0``, no root inside the contact), 0 where ``num = 0``."""
    num = np.maximum(num, 0.0)  # the branch np.where discards may be negative
    return num / np.maximum(np.maximum(den, num), 1.0e-300)


def _sliding_direction(
    stress: tuple[np.ndarray, np.ndarray],
    slip: tuple[np.ndarray, np.ndarray] | None,
) -> tuple[np.ndarray, np.ndarray]:
    """``(cos θ, sin θ)`` of the sliding stress: the adhesion-stress direction at the
    transition point, or the slip direction if ``slip`` is given (and not zero)."""
    cos_t, sin_t = _unit(*stress)
    if slip is None:
        return cos_t, sin_t
    cos_s, sin_s = _unit(*slip)
    has_slip = (cos_s != 0.0) | (sin_s != 0.0)
    return np.where(has_slip, cos_s, cos_t), np.where(has_slip, sin_s, sin_t)


def parabolic_brush(
    kx: np.ndarray,
    ky: np.ndarray,
    fz: np.ndarray,
    length: np.ndarray,
    c_alpha: float,
    mu_adhesion: np.ndarray | float,
    mu_sliding: np.ndarray | float,
    g: np.ndarray | float = 0.0,
    slip: tuple[np.ndarray, np.ndarray] | None = None,
) -> BrushResult:
    """Brush with parabolic pressure ``q_z = (6 Fz/l) ξ(1-ξ)`` (``gim.md`` §§8–9 [D]).

    ``kx = C_s S_s`` and ``ky = C_α S_α`` [N] are the slip stiffnesses times the slip
    magnitudes (≥ 0); ``fz`` [N] > 0; ``length`` = contact length ``l`` [m];
    ``c_alpha`` [N/rad] the lateral slip stiffness (tread deflection = stress/k_y,
    ``k_y = 2 C_α/l²``); ``mu_adhesion`` bounds the adhesion stress (``l_n``),
    ``mu_sliding`` is the friction of the sliding zone (equal except in Sakai's model);
    ``g`` [N] the camber amplitude ``G`` along ``e_eta`` (Gim §9 [R]; 0 for no camber):
    the adhesion lateral stress is ``k_y l ξ [S_α + (G/C_α)(1-ξ)]``.

    The adhesion zone ends at ``u_c = 1 - l_n`` (``u = 1 - ξ``), the root of
    ``P u² + b u - A² = 0`` with ``P = 9 μ² Fz² - G²``, ``b = -2 ky G``,
    ``A² = kx² + ky²`` (computed in the cancellation-free form for each sign of ``b``);
    full sliding when the leading-edge stress ``kx² + (ky + G)²`` reaches ``(3 μ Fz)²``.
    The sliding stress has the direction of the adhesion stress at the transition, or
    of ``slip`` (magnitude-frame slip vector) if given (``gim.md`` §14 item 3).
    """
    lim = 3.0 * mu_adhesion * fz
    a2 = kx * kx + ky * ky
    lead = kx * kx + (ky + g) ** 2
    full = lead >= lim * lim
    p = lim * lim - g * g
    b = -2.0 * ky * g
    sq = np.sqrt(np.maximum(b * b + 4.0 * p * a2, 0.0))
    u_c = np.where(b >= 0.0, _fraction(2.0 * a2, b + sq), _fraction(sq - b, 2.0 * p))
    u_c = np.maximum(u_c, full)
    ln = 1.0 - u_c
    cos_t, sin_t = _sliding_direction((kx, ky + g * u_c), slip)

    ln2 = ln * ln
    ln3 = ln2 * ln
    slide_load = 1.0 - 3.0 * ln2 + 2.0 * ln3
    tail = ln2 * (1.0 - ln) ** 2
    f_slide = mu_sliding * fz
    f_xi = kx * ln2 + f_slide * cos_t * slide_load
    f_eta = ky * ln2 + g * ln2 * (1.0 - 2.0 * ln / 3.0) + f_slide * sin_t * slide_load
    tz1 = length * (ky * ln2 * (2.0 * ln / 3.0 - 0.5) - 0.5 * g * tail
                    + 1.5 * f_slide * sin_t * tail)
    tz2 = (2.0 * kx * length / c_alpha) * (ky * ln3 / 3.0 + g * (ln3 / 3.0 - ln3 * ln / 4.0)) \
        + 18.0 * f_slide * f_slide * cos_t * sin_t * (length / c_alpha) \
        * (1.0 / 30.0 - ln3 / 3.0 + ln3 * ln / 2.0 - ln3 * ln2 / 5.0)
    return BrushResult(f_xi, f_eta, tz1, tz2, ln)


def uniform_brush(
    kx: np.ndarray,
    ky: np.ndarray,
    fz: np.ndarray,
    length: np.ndarray,
    c_alpha: float,
    mu_adhesion: np.ndarray | float,
    mu_sliding: np.ndarray | float,
    slip: tuple[np.ndarray, np.ndarray] | None = None,
) -> BrushResult:
    """Brush with uniform pressure ``q_z = Fz/l`` (``brush_fiala.md`` §1 [D]), no camber.

    Arguments as :func:`parabolic_brush`. The adhesion stress ``(2/l) ξ A`` reaches
    ``μ Fz/l`` at ``l_n = μ Fz/(2A)``; full sliding is approached only asymptotically.
    Pure slip: ``F = C σ`` for ``σ ≤ μFz/(2C)``, else ``μFz - (μFz)²/(4Cσ)`` — the
    Adams/Chrono Fiala longitudinal law.
    """
    lim = mu_adhesion * fz
    a = norm2(kx, ky)
    ln = lim / (2.0 * np.maximum(a, 0.5 * lim))
    cos_t, sin_t = _sliding_direction((kx, ky), slip)
    ln2 = ln * ln
    f_slide = mu_sliding * fz
    f_xi = kx * ln2 + f_slide * cos_t * (1.0 - ln)
    f_eta = ky * ln2 + f_slide * sin_t * (1.0 - ln)
    tz1 = length * (ky * ln2 * (2.0 * ln / 3.0 - 0.5) + 0.5 * f_slide * sin_t * ln * (1.0 - ln))
    tz2 = 2.0 * kx * ky * length * ln2 * ln / (3.0 * c_alpha) \
        + f_slide * f_slide * cos_t * sin_t * length * (1.0 - ln) / (2.0 * c_alpha)
    return BrushResult(f_xi, f_eta, tz1, tz2, ln)


def brush_trail(res: BrushResult, length: np.ndarray, vx: np.ndarray) -> np.ndarray:
    """Pneumatic trail [m] of the lateral stress: ``T_z1/F_eta`` (``l/6`` at zero slip,
    both pressure laws), negative for backward travel."""
    ok = res.f_eta > 1.0e-9
    trail = np.where(ok, res.tz1 / np.where(ok, res.f_eta, 1.0), length / 6.0)
    return trail * (1.0 - 2.0 * (vx < 0.0))


def theoretical_slips(kappa: np.ndarray, alpha: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Magnitudes of the theoretical slips ``|κ|/(1+κ)`` and ``|tan α|/(1+κ)``
    (``brush_fiala.md`` §1). For ``κ ≤ -1`` (rolling speed ≤ 0) the slips are taken as
    very large (full sliding) in the direction of ``(κ, -tan α)``."""
    den = np.maximum(1.0 + kappa, 1.0e-9)
    return np.abs(kappa) / den, np.abs(np.tan(alpha)) / den


# --------------------------------------------------------------------------------------
# parameters
# --------------------------------------------------------------------------------------

_RELAXATION_DOC = "relaxation length (rolled distance to 63 % after a step in slip)"


def _brush_spec(friction_rows: tuple[tuple[Any, ...], ...]) -> ParameterSpec:
    tables = (
        ParamTable("geometry", "dimension", (
            ("UNLOADED_RADIUS", 0.316, "m", (0.05, 1.5), "free tyre radius R0"),
            ("CONTACT_LENGTH_SCALE", 1.0, "-", (0.2, 2.0),
             "contact half-length a = scale * sqrt(2 rho delta); about 0.7 for real patches"),
        )),
        ParamTable("vertical", "vertical", (
            ("VERTICAL_STIFFNESS", 2.2e5, "N/m", (1.0e4, 1.0e7),
             "vertical stiffness k_z: deflection delta = Fz/k_z"),
        )),
        ParamTable("stiffness", "slip_stiffness", (
            ("CSLIP", 8.0e4, "N", (1.0e2, 1.0e8), "longitudinal slip stiffness C_x = dFx/dkappa"),
            ("CALPHA", 6.0e4, "N/rad", (1.0e2, 1.0e8),
             "cornering stiffness C_y = -dFy/dalpha (ISO-W kya = -C_y)"),
        )),
        ParamTable("friction", "friction", friction_rows),
        ParamTable("rolling", "rolling", (
            ("ROLLING_RESISTANCE", 0.003, "m", (0.0, 0.05),
             "rolling-resistance lever e: My = -e Fz sign(omega) (about f_r * R_l)"),
        )),
        ParamTable("relaxation", "relaxation", (
            ("REL_LEN_LON", 0.15, "m", (0.0, 5.0), "longitudinal " + _RELAXATION_DOC),
            ("REL_LEN_LAT", 0.40, "m", (0.0, 5.0), "lateral " + _RELAXATION_DOC),
        )),
        ParamTable("reference", "vertical", (
            ("FNOMIN", 4000.0, "N", (1.0, 1.0e6), "nominal load (used when fz is omitted)"),
        )),
    )
    return ParameterSpec(p for t in tables for p in t.params())


BRUSH_SPEC = _brush_spec((
    ("MU", 0.9, "-", (0.01, 3.0), "friction coefficient (adhesion limit and sliding)"),
))

SAKAI_SPEC = _brush_spec((
    ("MU_STATIC", 1.0, "-", (0.01, 3.0), "static friction: limit of the adhesion stress"),
    ("MU_DYNAMIC", 0.8, "-", (0.01, 3.0), "dynamic friction of the sliding zone (<= MU_STATIC)"),
))

_FIALA_ROWS_DIMENSION = (
    ("UNLOADED_RADIUS", 0.316, "m", (0.05, 1.5), "free tyre radius R0"),
    ("WIDTH", 0.205, "m", (0.02, 2.0),
     "section width; the Adams Mz length scale with mz_length='width'"),
)
_FIALA_ROWS_PARAMETER = (
    ("VERTICAL_STIFFNESS", 2.2e5, "N/m", (1.0e4, 1.0e7), "vertical stiffness k_z"),
    ("VERTICAL_DAMPING", 300.0, "N*s/m", (0.0, 1.0e6),
     "vertical damping c_z (position control: contact.normal_force)"),
    ("ROLLING_RESISTANCE", 0.003, "m", (0.0, 0.05),
     "longitudinal shift of the load centre e: My = -e Fz sign(omega)"),
    ("CSLIP", 8.0e4, "N", (1.0e2, 1.0e8), "longitudinal slip stiffness dFx/dkappa"),
    ("CALPHA", 6.0e4, "N/rad", (1.0e2, 1.0e8), "cornering stiffness -dFy/dalpha"),
    ("UMIN", 0.75, "-", (0.01, 3.0), "friction at full slip sqrt(kappa^2 + tan^2 alpha) >= 1"),
    ("UMAX", 1.0, "-", (0.01, 3.0), "friction at zero slip"),
    ("RELAX_LENGTH_X", 0.15, "m", (0.0, 5.0), "longitudinal " + _RELAXATION_DOC),
    ("RELAX_LENGTH_Y", 0.40, "m", (0.0, 5.0), "lateral " + _RELAXATION_DOC),
    ("FNOMIN", 4000.0, "N", (1.0, 1.0e6), "nominal load (used when fz is omitted)"),
)
_FIALA_GROUPS = {
    "UNLOADED_RADIUS": "geometry", "WIDTH": "geometry", "VERTICAL_STIFFNESS": "vertical",
    "VERTICAL_DAMPING": "vertical", "ROLLING_RESISTANCE": "rolling", "CSLIP": "stiffness",
    "CALPHA": "stiffness", "UMIN": "friction", "UMAX": "friction",
    "RELAX_LENGTH_X": "relaxation", "RELAX_LENGTH_Y": "relaxation", "FNOMIN": "reference",
}


def _fiala_spec() -> ParameterSpec:
    params = [
        *ParamTable("", "DIMENSION", _FIALA_ROWS_DIMENSION).params(),
        *ParamTable("", "PARAMETER", _FIALA_ROWS_PARAMETER).params(),
    ]
    return ParameterSpec(
        (replace(p, group=_FIALA_GROUPS[p.name]) for p in params),
        aliases={"REL_LEN_LON": "RELAX_LENGTH_X", "REL_LEN_LAT": "RELAX_LENGTH_Y",
                 "RLENX": "RELAX_LENGTH_X", "RLENY": "RELAX_LENGTH_Y"},
    )


FIALA_SPEC = _fiala_spec()


def check_friction_order(params: ParameterSet, low: str, high: str) -> None:
    """Raise :class:`ParameterError` unless ``params[low] <= params[high]``."""
    if params[low] > params[high]:
        raise ParameterError(
            f"{low} = {params[low]:g} is larger than {high} = {params[high]:g}",
            hint=f"the friction of the sliding/full-slip state ({low}) must not exceed "
            f"{high}",
        )


# --------------------------------------------------------------------------------------
# models
# --------------------------------------------------------------------------------------

_PRESSURE = ModelOption("pressure", "parabolic", ("parabolic", "uniform"),
                        "contact-pressure distribution along the contact length")
_DIRECTION_SLIP = ModelOption(
    "sliding_direction", "slip", ("slip", "stress"),
    "direction of the sliding stress: slip velocity (isotropic brush texts) or adhesion "
    "stress at the transition point (Gim); they differ only when CSLIP != CALPHA",
)
_MZ_FX_TERM = ModelOption(
    "mz_fx_term", True, (True, False),
    "add the moment of Fx acting on the laterally deflected tread (gim.md §8 T_z2)",
)
_MZ_LENGTH = ModelOption(
    "mz_length", "half_length", ("half_length", "width"),
    "Mz length scale: contact half-length a (brush theory) or WIDTH (Adams/Chrono quirk)",
)

_BRUSH_REFERENCES = (
    "Fromm brush model as in H. B. Pacejka, Tire and Vehicle Dynamics, ch. 3 (brush model)",
    "tyrefit docs/models/brush_fiala.md §1 (closed forms, derived and checked numerically)",
)


@dataclass(frozen=True, eq=False)
class BrushModel(PhysicalModel):
    """Rigid-carcass brush; ``friction = (adhesion key, sliding key)`` of the spec.

    Outputs ``mux = muy`` = the adhesion-limit friction (``MU``; Sakai ``MU_STATIC``),
    the coefficient that bounds ``|F|/Fz``.
    """

    friction: tuple[str, str] = ("MU", "MU")

    def evaluate(self, inputs: TyreInputs, params: ParameterSet,
                 outputs: Sequence[str] | None = None, **options: Any) -> TyreOutputs:
        """Steady-state forces and moments (``brush_fiala.md`` §§1, 3), ISO-W, SI."""
        opts = resolve_options(self, options)
        adhesion_key, sliding_key = self.friction
        if adhesion_key != sliding_key:
            check_friction_order(params, sliding_key, adhesion_key)
        mu_a, mu_s = params[adhesion_key], params[sliding_key]
        r0 = params["UNLOADED_RADIUS"]
        k_z = params["VERTICAL_STIFFNESS"]
        c_x, c_y = params["CSLIP"], params["CALPHA"]
        mask, fz = loaded(inputs.fz)
        deflection = np.maximum(inputs.fz, 0.0) / k_z
        length = params["CONTACT_LENGTH_SCALE"] * contact_length(
            r0, deflection, inputs.curvature, opts["contact_length"])
        s_x, s_y = theoretical_slips(inputs.kappa, inputs.alpha)
        kx, ky = c_x * s_x, c_y * s_y
        slip = (s_x, s_y) if opts["sliding_direction"] == "slip" else None
        if opts["pressure"] == "uniform":
            res = uniform_brush(kx, ky, fz, length, c_y, mu_a, mu_s, slip=slip)
        else:
            res = parabolic_brush(kx, ky, fz, length, c_y, mu_a, mu_s, slip=slip)
        tz2 = res.tz2 if opts["mz_fx_term"] else np.zeros_like(res.tz2)
        sign_x = np.sign(inputs.kappa)
        forces = to_iso(res.f_xi, res.f_eta, res.tz1, tz2, sign_x,
                        sign_or(-inputs.alpha, -1.0), inputs.vx)
        return select_outputs(_assemble(
            self, params, inputs, mask, fz, forces, deflection, length,
            mu=np.zeros_like(fz) + mu_a, trail=brush_trail(res, length, inputs.vx),
            sigma=(params["REL_LEN_LON"], params["REL_LEN_LAT"]),
            adhesion=res.adhesion), outputs)


def _assemble(
    model: PhysicalModel, params: ParameterSet, inputs: TyreInputs, mask: np.ndarray,
    fz: np.ndarray, forces: ISOForces, deflection: np.ndarray, length: np.ndarray, *,
    mu: np.ndarray, trail: np.ndarray, sigma: tuple[float, float], adhesion: np.ndarray,
) -> TyreOutputs:
    """Common output assembly of the brush family (disc tyre: ``mx = 0``)."""
    r0 = params["UNLOADED_RADIUS"]
    re = effective_rolling_radius(r0, deflection)
    omega = wheel_spin(inputs.omega, inputs.vx, inputs.kappa, re)
    my = -params["ROLLING_RESISTANCE"] * fz * smooth_sign(omega * re)
    data = physical_outputs(
        mask=mask, fz=fz, forces=forces, mx=np.zeros_like(fz), my=my, deflection=deflection,
        r0=r0, length=length, omega=omega, sigma=sigma, mu=mu,
        stiffness=(params["CSLIP"], params["CALPHA"]), trail=trail,
        k_z=params["VERTICAL_STIFFNESS"],
    )
    return TyreOutputs(data, diagnostics={"model_variant": model.variant,
                                          "adhesion_fraction": np.where(mask, adhesion, 1.0)})


@dataclass(frozen=True, eq=False)
class FialaModel(PhysicalModel):
    """The Adams/Chrono Fiala tyre (``brush_fiala.md`` §2)."""

    def evaluate(self, inputs: TyreInputs, params: ParameterSet,
                 outputs: Sequence[str] | None = None, **options: Any) -> TyreOutputs:
        """Steady-state Fiala forces and moments, ISO-W, SI (``brush_fiala.md`` §2 [S])."""
        opts = resolve_options(self, options)
        check_friction_order(params, "UMIN", "UMAX")
        r0 = params["UNLOADED_RADIUS"]
        k_z = params["VERTICAL_STIFFNESS"]
        c_x, c_y = params["CSLIP"], params["CALPHA"]
        mask, fz = loaded(inputs.fz)
        deflection = np.maximum(inputs.fz, 0.0) / k_z
        length = contact_length(r0, deflection, inputs.curvature, opts["contact_length"])
        mz_length = length if opts["mz_length"] == "half_length" \
            else np.zeros_like(fz) + 2.0 * params["WIDTH"]
        tan_a = np.tan(inputs.alpha)
        u = fiala_friction(inputs.kappa, tan_a, params["UMAX"], params["UMIN"])
        zero = np.zeros_like(fz)
        lon = uniform_brush(c_x * np.abs(inputs.kappa), zero, fz, length, c_y, u, u)
        lat = parabolic_brush(zero, c_y * np.abs(tan_a), fz, mz_length, c_y, u, u)
        forces = to_iso(lon.f_xi, lat.f_eta, lat.tz1, zero, np.sign(inputs.kappa),
                        sign_or(-inputs.alpha, -1.0), inputs.vx)
        return select_outputs(_assemble(
            self, params, inputs, mask, fz, forces, deflection, length, mu=u,
            trail=brush_trail(lat, mz_length, inputs.vx),
            sigma=(params["RELAX_LENGTH_X"], params["RELAX_LENGTH_Y"]),
            adhesion=np.minimum(lon.adhesion, lat.adhesion)), outputs)


def fiala_friction(
    kappa: np.ndarray, tan_alpha: np.ndarray, u_max: float, u_min: float
) -> np.ndarray:
    """Adams/Chrono Fiala friction ``U = UMAX - (UMAX - UMIN) min(1, sqrt(κ² + tan² α))``
    (``brush_fiala.md`` §2 [S: Chrono ChFialaTire])."""
    return u_max - (u_max - u_min) * np.minimum(1.0, norm2(kappa, tan_alpha))


#: start recipe (:class:`tyrefit.fit.starts.StartRecipe` values) of the brush family
_BRUSH_START = {"cornering": ("CALPHA",), "longitudinal": ("CSLIP",),
                "vertical_stiffness": "VERTICAL_STIFFNESS"}

BRUSH = BrushModel(
    ModelTraits(
        name="brush",
        title="Brush (Fromm) model, rigid carcass, parabolic or uniform pressure",
        family="brush",
        spec=BRUSH_SPEC,
        references=_BRUSH_REFERENCES,
        variant="tyrefit-brush-v1",
        file_format="toml",
        uses_curvature=True,
        free_rolling_reference=True,
        friction=("MU",),
        start={**_BRUSH_START, "lateral_friction": ("MU",)},
    ),
    options=option_dict(_PRESSURE, _DIRECTION_SLIP, _MZ_FX_TERM, CONTACT_LENGTH_OPTION),
)

SAKAI = BrushModel(
    ModelTraits(
        name="sakai",
        title="Sakai brush model: static friction in adhesion, dynamic friction in sliding",
        family="brush",
        spec=SAKAI_SPEC,
        references=(
            "Sakai (1990), analytical single-row brush solutions, as cited by H. B. Pacejka, "
            "Tire and Vehicle Dynamics §3.3",
            "tyrefit docs/models/brush_fiala.md §3 (reconstruction [R])",
        ),
        variant="tyrefit-sakai-v1",
        file_format="toml",
        uses_curvature=True,
        free_rolling_reference=True,
        friction=("MU_STATIC", "MU_DYNAMIC"),
        start={**_BRUSH_START, "lateral_friction": ("MU_STATIC", "MU_DYNAMIC")},
    ),
    options=option_dict(_PRESSURE, _DIRECTION_SLIP, _MZ_FX_TERM, CONTACT_LENGTH_OPTION),
    friction=("MU_STATIC", "MU_DYNAMIC"),
)


FIALA = FialaModel(
    ModelTraits(
        name="fiala",
        title="Fiala tyre, Adams/Chrono form (uniform-pressure Fx, parabolic Fy/Mz)",
        family="brush",
        spec=FIALA_SPEC,
        references=(
            "E. Fiala, Seitenkräfte am rollenden Luftreifen, VDI-Z. 96 (1954)",
            "Project Chrono, ChFialaTire.cpp (Adams transient Fiala port)",
            "Altair MotionSolve, Fiala tire property file and force calculation",
            "tyrefit docs/models/brush_fiala.md §2",
        ),
        variant="tyrefit-fiala-v1",
        file_format="tir",
        tir_formats=("FIALA",),
        uses_curvature=True,
        free_rolling_reference=True,
        friction=("UMAX", "UMIN"),
        start={**_BRUSH_START, "lateral_friction": ("UMAX", "UMIN"), "geometry": ("WIDTH",)},
        plan="fiala.toml",
    ),
    options=option_dict(_MZ_LENGTH, CONTACT_LENGTH_OPTION),
)

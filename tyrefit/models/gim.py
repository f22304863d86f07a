"""Gim / University of Arizona (UA) analytical tyre model, variant ``tyrefit-gim-v1``.

Equations of ``docs/models/gim.md`` (§ numbers below), after G. Gim, *Vehicle dynamic
simulation with a comprehensive model for pneumatic tires*, PhD thesis, University of
Arizona (1988), and Gim & Nikravesh, IJVD 11–12 (1990–91), as documented by the MSC Adams
"UA-Tire" and RecurDyn "UA tire" help pages. The thesis itself could not be read: the
pure- and combined-slip core is the parabolic-pressure brush derived from the documented
structure (§8 [D], it reduces exactly to Fiala); the camber treatment (§9) is a
reconstruction [R] — hence the variant label.

Pipeline (ISO-W in, ISO-W out):

1. load control: ``δ = Fz/k_z``; contact length ``l = sqrt(8 ρ δ)`` (or the chord),
   ``ρ`` the effective contact radius (drum: ``1/ρ = 1/R1 + curvature``) (§5);
2. Gim slips from ISO κ and α: braking ``S_s = -κ``, ``S_α = |tan α|``; traction
   ``S_s = κ/(1+κ)``, ``S_α = |tan α|/(1+κ)`` (§6);
3. camber amplitude ``G`` along ``e_η`` (§9 [R]): ``3 C_γ sin γ`` (``camber_mode=
   "stiffness"``) or ``C_α l sin γ/(2 R1)`` (``"geometric"``), signed positive when camber
   thrust and slip-angle force point the same way;
4. friction ``μ = UMAX - (UMAX - UMIN) min(1, S_c)``, ``S_c = sqrt(S_s² + S_αγ²)``,
   ``S_αγ = |S_α + G/C_α|`` (§7 [R]);
5. the parabolic brush core (:func:`tyrefit.models.brush.parabolic_brush`): adhesion /
   sliding split, ``F_ξ``, ``F_η``, ``T_z1``, ``T_z2`` (§§8–9);
6. signs (§12), ``Mx = y_P Fz`` with the torus contact point ``y_P = -(R2 - δ) tan γ``,
   ``Mz`` reported at C (``- y_P Fx``) or at P, ``My = -e Fz sign(Ω)`` (§10).

Deviation from ``gim.md`` §10, on the better-founded form in the sources:
``ROLLING_RESISTANCE`` is a **length** ``e`` [m] and ``My = -e·Fz·sign(Ω)``, as in the
Adams property files (the key is documented there as a longitudinal shift of the load
centre), RecurDyn (``T_y = ∓K Fz``) and Chrono (``My = -RR Fz sgn ω``); the spec's
``f_r·R_l`` is the same lever written with a dimensionless ``f_r`` (``e ≈ f_r R_l``).
The sign is faded to zero below a rolling speed of 0.125–0.5 m/s (Chrono).

Not modelled: turn slip (``phit`` ignored), load dependence of the stiffnesses, speed
dependence of friction. Relaxation: ``REL_LEN_LON``/``REL_LEN_LAT`` are reported as
``sigma_x``/``sigma_y``; the dynamics live in :mod:`tyrefit.models.transient`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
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
from tyrefit.models.brush import brush_trail, check_friction_order, parabolic_brush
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

VARIANT = "tyrefit-gim-v1"

_RELAX = "relaxation length (rolled distance to 63 % after a step in slip)"

GIM_SPEC = ParameterSpec(
    [
        *ParamTable("geometry", "DIMENSION", (
            ("UNLOADED_RADIUS", 0.316, "m", (0.05, 1.5), "free tyre radius R1"),
            ("CARCASS_RADIUS", 0.10, "m", (0.0, 1.0),
             "section radius R2 of the toroidal carcass (< R1; 0 = disc tyre)"),
        )).params(),
        *ParamTable("vertical", "PARAMETER", (
            ("VERTICAL_STIFFNESS", 2.2e5, "N/m", (1.0e4, 1.0e7),
             "radial stiffness k_z: deflection delta = Fz/k_z"),
            ("VERTICAL_DAMPING", 300.0, "N*s/m", (0.0, 1.0e6),
             "radial damping c_z (position control: contact.normal_force)"),
        )).params(),
        *ParamTable("rolling", "PARAMETER", (
            ("ROLLING_RESISTANCE", 0.003, "m", (0.0, 0.05),
             "rolling-resistance lever e (longitudinal shift of the load centre): "
             "My = -e Fz sign(omega); e = f_r R_l"),
        )).params(),
        *ParamTable("stiffness", "PARAMETER", (
            ("CSLIP", 8.0e4, "N", (1.0e2, 1.0e8), "longitudinal slip stiffness C_s = dFx/dkappa"),
            ("CALPHA", 6.0e4, "N/rad", (1.0e2, 1.0e8),
             "cornering stiffness C_alpha = -dFy/dalpha (ISO-W kya = -C_alpha)"),
            ("CGAMMA", 3.0e3, "N/rad", (0.0, 1.0e7),
             "camber stiffness C_gamma (camber_mode='stiffness')"),
        )).params(),
        *ParamTable("friction", "PARAMETER", (
            ("UMIN", 0.75, "-", (0.01, 3.0), "friction at full slip (S_c >= 1), <= UMAX"),
            ("UMAX", 1.0, "-", (0.01, 3.0), "friction at zero slip"),
        )).params(),
        *ParamTable("relaxation", "PARAMETER", (
            ("REL_LEN_LON", 0.15, "m", (0.0, 5.0), "longitudinal " + _RELAX),
            ("REL_LEN_LAT", 0.40, "m", (0.0, 5.0), "lateral " + _RELAX),
        )).params(),
        *ParamTable("reference", "PARAMETER", (
            ("FNOMIN", 4000.0, "N", (1.0, 1.0e6), "nominal load (used when fz is omitted)"),
        )).params(),
    ],
    aliases={"R1": "UNLOADED_RADIUS", "R2": "CARCASS_RADIUS", "CNORMAL": "VERTICAL_STIFFNESS",
             "U0": "UMAX", "U1": "UMIN",
             "RELAX_LENGTH_X": "REL_LEN_LON", "RELAX_LENGTH_Y": "REL_LEN_LAT"},
)


def gim_slips(
    kappa: np.ndarray, alpha: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Gim's slip magnitudes ``(S_s, S_α)`` from ISO κ and α (``gim.md`` §6 [S]).

    Sliding speeds are normalised by the larger of the travel and the rolling speed:
    braking (κ < 0) ``S_s = -κ``, ``S_α = |tan α|``; traction (κ > 0)
    ``S_s = κ/(1+κ)``, ``S_α = |tan α|/(1+κ)``.
    """
    den = 1.0 + np.maximum(kappa, 0.0)
    return np.abs(kappa) / den, np.abs(np.tan(alpha)) / den


def camber_amplitude(
    gamma: np.ndarray, side_y: np.ndarray, length: np.ndarray, params: ParameterSet,
    mode: str,
) -> np.ndarray:
    """Camber amplitude ``G`` [N] projected on ``e_η`` (``gim.md`` §9 [R]).

    ``stiffness`` mode: ``3 C_γ sin γ`` (full-adhesion camber thrust exactly
    ``C_γ sin γ``); ``geometric`` mode: ``C_α l sin γ/(2 R1)`` (the leading-edge slope of
    the tread path of a leaning wheel, RecurDyn's ``S_αγ``). The thrust points to the
    side the top leans to (ISO-W −y for γ > 0), so ``G = -amp·sin γ·(e_η·ŷ)``.
    """
    if mode == "geometric":
        amp = params["CALPHA"] * length / (2.0 * params["UNLOADED_RADIUS"])
    else:
        amp = 3.0 * params["CGAMMA"]
    return -amp * np.sin(gamma) * side_y


def gim_friction(s_c: np.ndarray, u_max: float, u_min: float) -> np.ndarray:
    """Friction falling linearly with the comprehensive slip ``S_c = sqrt(S_s² + S_αγ²)``
    (``gim.md`` §7 [R]): ``μ = UMAX - (UMAX - UMIN) min(1, S_c)``."""
    return u_max - (u_max - u_min) * np.minimum(1.0, s_c)


def check_gim_params(params: ParameterSet) -> None:
    """Cross-parameter rules: ``UMIN <= UMAX`` and ``CARCASS_RADIUS < UNLOADED_RADIUS``."""
    check_friction_order(params, "UMIN", "UMAX")
    if params["CARCASS_RADIUS"] >= params["UNLOADED_RADIUS"]:
        raise ParameterError(
            f"CARCASS_RADIUS = {params['CARCASS_RADIUS']:g} m is not smaller than "
            f"UNLOADED_RADIUS = {params['UNLOADED_RADIUS']:g} m",
            hint="R2 is the section radius of the toroid; typically about half the width",
        )


@dataclass(frozen=True, eq=False)
class GimModel(PhysicalModel):
    """The Gim / UA tyre model object (registered as ``gim``)."""

    def evaluate(self, inputs: TyreInputs, params: ParameterSet,
                 outputs: Sequence[str] | None = None, **options: Any) -> TyreOutputs:
        """Steady-state forces and moments, ISO-W, SI (``gim.md`` §§5–12)."""
        opts = resolve_options(self, options)
        check_gim_params(params)
        r1, r2 = params["UNLOADED_RADIUS"], params["CARCASS_RADIUS"]
        c_s, c_a = params["CSLIP"], params["CALPHA"]
        k_z = params["VERTICAL_STIFFNESS"]
        mask, fz = loaded(inputs.fz)
        deflection = np.maximum(inputs.fz, 0.0) / k_z
        length = contact_length(r1, deflection, inputs.curvature, opts["contact_length"])

        s_s, s_a = gim_slips(inputs.kappa, inputs.alpha)
        side_y = sign_or(-inputs.alpha, -inputs.gamma)
        g = camber_amplitude(inputs.gamma, side_y, length, params, opts["camber_mode"])
        lateral_slip = s_a + g / c_a
        s_c = norm2(s_s, lateral_slip)
        mu = gim_friction(s_c, params["UMAX"], params["UMIN"])
        slip = (s_s, lateral_slip) if opts["sliding_direction"] == "slip" else None
        res = parabolic_brush(c_s * s_s, c_a * s_a, fz, length, c_a, mu, mu, g=g, slip=slip)
        forces = to_iso(res.f_xi, res.f_eta, res.tz1, res.tz2, np.sign(inputs.kappa),
                        side_y, inputs.vx)

        y_p = -(r2 - deflection) * np.tan(inputs.gamma)
        mz = forces.mz - y_p * forces.fx if opts["report_at"] == "C" else forces.mz
        re = effective_rolling_radius(r1, deflection)
        omega = wheel_spin(inputs.omega, inputs.vx, inputs.kappa, re)
        my = -params["ROLLING_RESISTANCE"] * fz * smooth_sign(omega * re)
        data = physical_outputs(
            mask=mask, fz=fz, forces=ISOForces(forces.fx, forces.fy, mz), mx=y_p * fz,
            my=my, deflection=deflection, r0=r1, length=length, omega=omega,
            sigma=(params["REL_LEN_LON"], params["REL_LEN_LAT"]), mu=mu,
            stiffness=(c_s, c_a),
            trail=brush_trail(res, length, inputs.vx), k_z=k_z,
        )
        return select_outputs(TyreOutputs(data, diagnostics={
            "model_variant": self.variant,
            "adhesion_fraction": np.where(mask, res.adhesion, 1.0),
            "comprehensive_slip": s_c,
        }), outputs)


GIM = GimModel(
    ModelTraits(
        name="gim",
        title="Gim / University of Arizona analytical tyre model",
        family="analytical",
        spec=GIM_SPEC,
        references=(
            "G. Gim, Vehicle dynamic simulation with a comprehensive model for pneumatic "
            "tires, PhD thesis, University of Arizona (1988)",
            "G. Gim, P. E. Nikravesh, An analytical model of pneumatic tyres for vehicle "
            "dynamic simulations, Int. J. Vehicle Design 11(6) 589-618; 12(1) 19-39; 12 "
            "217-228 (1990-91)",
            "MSC Adams, Using the UA-Tire model; RecurDyn help, UA tire (41.2)",
            "tyrefit docs/models/gim.md (variant tyrefit-gim-v1: camber [R])",
        ),
        variant=VARIANT,
        file_format="tir",
        tir_formats=("UATIRE", "UA_TIRE", "UA-TIRE", "UA"),
        uses_curvature=True,
        free_rolling_reference=True,
        friction=("UMAX", "UMIN"),
        start={"cornering": ("CALPHA",), "longitudinal": ("CSLIP",),
               "lateral_friction": ("UMAX", "UMIN"), "vertical_stiffness": "VERTICAL_STIFFNESS",
               "geometry": ("CARCASS_RADIUS",), "radius_scaled": ("CARCASS_RADIUS",)},
        plan="gim.toml",
    ),
    options=option_dict(
        ModelOption("camber_mode", "stiffness", ("stiffness", "geometric"),
                    "camber amplitude from CGAMMA, or from the leaning-wheel geometry "
                    "(C_gamma = C_alpha l/(6 R1))"),
        CONTACT_LENGTH_OPTION,
        ModelOption("sliding_direction", "stress", ("stress", "slip"),
                    "sliding stress along the adhesion stress at the transition point "
                    "(continuous) or along the slip vector"),
        ModelOption("report_at", "C", ("C", "P"),
                    "aligning moment about the contact centre C (adds -y_P Fx, the moment "
                    "of Fx acting at the torus contact point P) or about P; Mx = y_P Fz "
                    "in both (gim.md §12)"),
    ),
)

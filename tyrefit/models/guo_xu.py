"""Guo–Xu analytical combined-slip tyre model with flexible carcass and camber.

Model variant ``tyrefit-gx-v2`` of ``docs/models/guo_xu.md``: a brush model with the UniTire
3-parameter pressure law (§3), anisotropic tread stiffness, the dynamic friction law
``μ_d(V_s)`` of the Xu & Guo presentation (§0a, §4), sliding along the slip direction
(§0a), carcass translation / bending / twist / longitudinal translation with the
``x_c·Fy`` moment term and the effective carcass camber (§5), camber kinematics with the
rolling-radius part of the tyre-width effect (§6), closed form without sliding (§7) and the
general case with the transition point (§8). Parts marked [R] in the spec are reconstructions
(the 2014 paper's full text was not readable) — they are implemented as written there.

Modelling choices of this implementation (see also the module docstrings of
``guo_xu_pressure``, ``guo_xu_friction``, ``guo_xu_patch``, ``guo_xu_carcass``):

* Slips (§2): ``S_x = κ/(1 + κ)``, ``S_y = −tan α/(1 + κ)``; the sliding speed of a row is
  ``|V_x|·|(κ + (1 + κ) c_w, −tan α + (1 + κ) θ)|``, so a locked wheel (``κ ≤ −1 + 1e-9``)
  is evaluated as full sliding straight from the sliding velocity, never through ``1/V_r``.
  ``phit`` (turn slip) and ``p`` (inflation pressure) are not used by this model.
* Contact size: ``a = A0 (Fz/FNOMIN)^QA / sqrt(1 + R0·curvature)`` and
  ``b = B0 (Fz/FNOMIN)^QB``. The load law is §3's power law (TM700 exponent 0.468 as
  default); the curvature factor is the first-order effect of the effective contact radius
  at equal deflection (rigs.md §2: ``a ∝ sqrt(ρ δ)``, ``1/ρ = 1/R0 + curvature``).
  The tread stiffnesses per area ``k = C/(4 A0² B0)`` are material constants, so the slip
  stiffnesses scale as ``C(Fz) = 4 a² b k``. The pressure-centre offset scales with the
  contact length, ``x_e = X_E·a/A0`` (``B`` is then one constant, checked with the
  parameters).
* Outputs: ``re`` is the parameter ``RE`` (load independent); ``rl = R0 − Fz/CZ``;
  ``My = −Fz·x_e·sign(Ω)`` (§9); ``Mx = Fz·(y0 + y_P)`` with ``y0 = Fy/K_cy`` and
  ``y_P = −max(R2 − δ, 0) tan γ`` (gim.md §5; 0 with the default ``R2 = 0``); ``kxk = C_x``
  and ``kya = −C_y,eff`` (§7) at the point's load, free rolling, ``γ = 0``;
  ``sigma_x = C_x/K_cx``, ``sigma_y = C_y,eff/K_cy`` (§9, rigs.md §6); ``trail = −Mz/Fy``
  (the small-slip trail where ``|Fy| < 1e-6 Fz``); ``mux``, ``muy`` the sliding-friction
  law at the sliding speed of the contact centre.
* Zero or negative load: no contact — all forces and moments are 0, the contact size 0,
  ``rl = R0`` (``fz`` is reported as 0).
* Stiffness parameters may be ``inf`` (rigid: that compliance is switched off).
* The mechanics are those of forward rolling; ``vx < 0`` is evaluated with ``|V_x|`` (the
  slips are defined with ``|V_x|``) and only the sign of ``My`` follows ``Ω``.
* Width rows: Gauss–Legendre nodes across the width, 4 by default (within 1e-4·Fz of the
  converged value over loads 0.5–8 kN, α ±20°, κ ±1, γ ±10°); one row, exact, when nothing
  varies across the width (no camber and no camber compliance, uniform width pressure).
* Diagnostics: ``converged`` and ``iterations`` (patch evaluations) per point, the scaled
  ``residual`` of the carcass fixed point, the ``adhesion_fraction`` of the contact
  length, ``variant`` and ``width_rows``.

Known limits of §8's rule "one transition per row, the first crossing from the leading
edge": with ``λ < 0`` the leading edge is the weakest point, so a row goes from partial to
full sliding at once when the leading-edge ratio reaches 1 (a jump in the forces); with
strongly shoulder-loaded pressure (``λ ≳ 3``) the first crossing can jump inside the patch.
Where such a jump lies on the carcass fixed point there is no solution: the point is
reported with ``converged = False``. No source gave a better-founded form of any [R] part
than the spec's; none was changed.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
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
from tyrefit.errors import InputError
from tyrefit.models.guo_xu_carcass import Carcass, small_slip_stiffness, solve_in_chunks
from tyrefit.models.guo_xu_friction import FRICTION_LAWS, FRICTION_LOGS, FrictionLaw
from tyrefit.models.guo_xu_patch import PatchPoints, PatchSettings
from tyrefit.models.guo_xu_pressure import PressureLaw, check_pressure_shape, width_law
from tyrefit.params import Param, ParameterSet, ParameterSpec

VARIANT = "tyrefit-gx-v2"
INF = math.inf


@dataclass(frozen=True)
class StiffnessParam(Param):
    """A stiffness that may be ``inf``: rigid, the compliance it stands for is off."""

    def check(self, value: float) -> None:
        if value == INF:
            return
        super().check(value)


def _p(name, default, unit, bounds, group, doc, cls=Param) -> Param:
    return cls(name, default, unit, bounds, group, group, doc)


def _k(name, default, unit, lower, group, doc) -> Param:
    return _p(name, default, unit, (lower, INF), group, doc + " (inf = rigid)", StiffnessParam)


class GuoXuSpec(ParameterSpec):
    """The Guo–Xu parameter table; :meth:`make` also checks the joint pressure-law limits."""

    def make(self, values=None, **kwargs) -> ParameterSet:  # type: ignore[override]
        params = super().make(values, **kwargs)
        check_parameters(params)
        return params


SPEC = GuoXuSpec([
    # operating reference
    _p("FNOMIN", 4000.0, "N", (100.0, 1e5), "operating",
       "nominal load: A0, B0, CX, CY and X_E are given at this load"),
    _p("LONGVL", 20.0, "m/s", (0.1, 150.0), "operating", "reference speed (neutral vx)"),
    # geometry
    _p("R0", 0.316, "m", (0.1, 2.0), "geometry", "unloaded radius"),
    _p("CZ", 2.2e5, "N/m", (1e4, 1e8), "geometry", "vertical stiffness (loaded radius)"),
    _p("A0", 0.075, "m", (0.01, 0.3), "geometry", "contact half-length a at FNOMIN"),
    _p("QA", 0.468, "-", (0.0, 1.0), "geometry", "load exponent of a (a ~ Fz^QA)"),
    _p("B0", 0.08, "m", (0.01, 0.5), "geometry", "contact half-width b at FNOMIN"),
    _p("QB", 0.0, "-", (0.0, 1.0), "geometry", "load exponent of b (b ~ Fz^QB)"),
    _p("R2", 0.0, "m", (0.0, 0.5), "geometry",
       "crown radius for the contact-point shift in Mx (0 = off)"),
    # pressure distribution
    _p("N_P", 2.0, "-", (0.5, 10.0), "pressure",
       "pressure shape n along the length (1 parabolic, large = uniform)"),
    _p("LAMBDA_P", 0.0, "-", (-1.0, 20.0), "pressure",
       "centre-vs-shoulder redistribution lambda (> -1)"),
    _p("N_W", 2.0, "-", (0.5, 10.0), "pressure",
       "pressure shape across the width (width_pressure = 'shaped')"),
    _p("LAMBDA_W", 0.0, "-", (-1.0, 20.0), "pressure",
       "redistribution across the width (width_pressure = 'shaped')"),
    # rolling
    _p("RE", 0.305, "m", (0.1, 2.0), "rolling", "effective rolling radius R_e"),
    _p("X_E", 0.003, "m", (-0.05, 0.05), "rolling",
       "pressure-centre offset x_e at FNOMIN (rolling-resistance lever, scales with a)"),
    # tread
    _p("CX", 8e4, "N", (1e3, 1e7), "tread", "longitudinal slip stiffness 4 a^2 b k_x at FNOMIN"),
    _p("CY", 6e4, "N", (1e3, 1e7), "tread",
       "rigid-carcass cornering stiffness 4 a^2 b k_y at FNOMIN"),
    # carcass
    _k("KCY", 1.5e5, "N/m", 5e4, "carcass", "lateral translational carcass stiffness"),
    _k("KCTHETA", 8e3, "N*m/rad", 1e3, "carcass", "carcass twist stiffness"),
    _k("KCX", 4e5, "N/m", 1e5, "carcass", "longitudinal carcass stiffness"),
    _k("KCB", INF, "N/m", 1e6, "carcass", "in-contact lateral bending stiffness"),
    # camber
    _p("EPS_GAMMA", 0.5, "-", (0.0, 1.0), "camber", "camber spin reduction epsilon_gamma"),
    _k("KCGAMMA", INF, "N/rad", 1e4, "camber", "carcass camber stiffness (gamma_c feedback)"),
    _p("CQ_W", 0.0, "-", (-0.9, 0.9), "camber",
       "width-effect hook: row load ~ 1 + CQ_W w sin(gamma_c) (0 = off)"),
    _p("CA_W", 0.0, "-", (-0.9, 0.9), "camber",
       "width-effect hook: row half-length ~ 1 + CA_W w sin(gamma_c) (0 = off)"),
    # friction
    _p("MU_M", 1.1, "-", (0.05, 5.0), "friction",
       "peak friction (savkoor_n), low-speed value (exponential, treadsim, constant)"),
    _p("MU_S", 0.8, "-", (0.05, 5.0), "friction", "friction at high sliding speed"),
    _p("V_SM", 3.0, "m/s", (1e-3, 100.0), "friction", "Savkoor speed scale V_sm"),
    _p("H_SAV", 1.5, "-", (0.01, 20.0), "friction", "Savkoor bell width h"),
    _p("N_SAV", 0.8, "-", (0.0, 1.0), "friction", "Savkoor low-speed term N"),
    _p("V_C", 5.0, "m/s", (1e-3, 100.0), "friction", "decay speed of the exponential law"),
    _p("A_MU", 0.05, "s/m", (0.0, 10.0), "friction", "speed coefficient of the treadsim law"),
    _p("MU_Y_RATIO", 1.0, "-", (0.2, 5.0), "friction", "lateral / longitudinal friction"),
])

OPTIONS: dict[str, ModelOption] = {o.name: o for o in (
    ModelOption("sliding_direction", "slip", ("slip", "stress"),
                "sliding stress along the slip direction (presentation) or along the "
                "adhesion stress at the transition point (continuous)"),
    ModelOption("friction_law", "savkoor_n", FRICTION_LAWS,
                "savkoor_n: modified Savkoor mu_d(V_s) (default); constant: MU_M; "
                "exponential: MU_S + (MU_M - MU_S) exp(-V_s/V_C); treadsim: MU_M/(1 + A_MU V_s)"),
    ModelOption("friction_log", "log10", FRICTION_LOGS, "logarithm of the Savkoor law"),
    ModelOption("adhesion_friction", "sliding", ("sliding", "peak"),
                "adhesion limit: the row's sliding friction (default) or the law's peak "
                "(Sakai-type split)"),
    ModelOption("xc_moment", True, (True, False),
                "include the x_c*Fy moment of the longitudinal carcass shift (v2)"),
    ModelOption("width_rows", 4, (),
                "Gauss-Legendre rows across the width (one is used automatically when "
                "nothing varies across the width; 4 rows: < 1e-4 Fz from the converged "
                "value over the default range)"),
    ModelOption("width_pressure", "uniform", ("uniform", "shaped"),
                "pressure across the width: uniform, or the N_W/LAMBDA_W family"),
    ModelOption("tol", 1e-9, (), "carcass residual tolerance (|dFy| < tol Fz, "
                "|dMz| < tol Fz a)"),
    ModelOption("max_iter", 50, (), "most patch evaluations per point in the carcass solve"),
)}

REFERENCES = (
    "N. Xu, K. Guo, X. Zhang, H. R. Karimi, An analytical tire model with flexible carcass "
    "for combined slips, Mathematical Problems in Engineering 2014, 397538.",
    "N. Xu, K. Guo, Tire force and moment properties for combined slip conditions "
    "considering camber effect (presentation, Jilin University ASCL).",
    "K. Guo, D. Lu, UniTire: unified tire model for vehicle dynamic simulation, Vehicle "
    "System Dynamics 45 suppl. (2007) 79-99 (pressure distribution).",
    "A. R. Savkoor, On the friction of rubber, Wear 8 (1965) 222-237 (friction law base form).",
    "Q. Liu, D. Lu, Y. Ma, D. Xia, A novel numerical method for theoretical tire model "
    "simulation, Machines 10 (2022) 801 (relaxed iteration).",
    "tyrefit docs/models/guo_xu.md (variant tyrefit-gx-v2).",
)


def _inv(k: float) -> float:
    return 0.0 if k == INF else 1.0 / k


def check_parameters(params: Mapping[str, float]) -> float:
    """Joint parameter checks (pressure law positivity, guo_xu.md §3) → ``B``."""
    check_pressure_shape(params["N_W"], params["LAMBDA_W"], 0.0, ("N_W", "LAMBDA_W", "X_E"))
    return check_pressure_shape(params["N_P"], params["LAMBDA_P"],
                                params["X_E"] / params["A0"], ("N_P", "LAMBDA_P", "X_E"))


def _check_options(opts: Mapping[str, Any]) -> None:
    tol, max_iter, rows = opts["tol"], opts["max_iter"], opts["width_rows"]
    if not (isinstance(rows, int) and 1 <= rows <= 64):
        raise InputError(f"option 'width_rows' of model guo_xu must be an integer in 1..64, "
                         f"not {rows!r}")
    if not (isinstance(tol, (int, float)) and 0 < tol < 1):
        raise InputError(f"option 'tol' of model guo_xu must be in (0, 1), not {tol!r}")
    if not (isinstance(max_iter, int) and max_iter >= 1):
        raise InputError(f"option 'max_iter' of model guo_xu must be an integer >= 1, "
                         f"not {max_iter!r}")


def _check_inputs(inputs: TyreInputs, r0: float) -> None:
    for name, values in inputs.as_dict().items():
        bad = np.isinf(values) if name == "omega" else ~np.isfinite(values)
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise InputError(f"input '{name}' has a non-finite value ({values[i]}) at point {i}",
                             hint="remove or fill NaN/inf operating points before evaluating")
    if np.any(np.abs(inputs.alpha) >= 0.5 * np.pi):
        raise InputError("slip angle must lie strictly between -90 and 90 degrees")
    if np.any(1.0 + r0 * inputs.curvature <= 0.0):
        raise InputError("surface curvature too negative: the tyre does not fit inside the drum",
                         hint=f"inner-drum curvature must be > -1/R0 = {-1.0 / r0:.4g} 1/m")


def settings_from(params: ParameterSet, opts: Mapping[str, Any], rows: int) -> PatchSettings:
    """The per-evaluation constants of the patch problem."""
    b_coef = check_parameters(params)
    shaped = opts["width_pressure"] == "shaped"
    w, weight, eta_w = width_law(rows, params["N_W"] if shaped else None, params["LAMBDA_W"])
    friction = FrictionLaw(
        law=opts["friction_law"], mu_m=params["MU_M"], mu_s=params["MU_S"],
        v_sm=params["V_SM"], h=params["H_SAV"], n=params["N_SAV"], v_c=params["V_C"],
        a_mu=params["A_MU"], ratio_y=params["MU_Y_RATIO"], log=opts["friction_log"])
    return PatchSettings(
        pressure=PressureLaw(params["N_P"], params["LAMBDA_P"], b_coef), friction=friction,
        w=w[:, None], weight=weight[:, None], eta_w=eta_w[:, None], re=params["RE"],
        eps_gamma=params["EPS_GAMMA"], c_q=params["CQ_W"], c_a=params["CA_W"],
        kcb_inv=_inv(params["KCB"]), kcg_inv=_inv(params["KCGAMMA"]),
        sliding=opts["sliding_direction"], adhesion_peak=opts["adhesion_friction"] == "peak")


def carcass_from(params: ParameterSet, opts: Mapping[str, Any]) -> Carcass:
    """Carcass compliances; ``xc_moment = False`` drops the ``x_c·Fy`` term."""
    return Carcass(kcy_inv=_inv(params["KCY"]), kcth_inv=_inv(params["KCTHETA"]),
                   kcx_inv=_inv(params["KCX"]) if opts["xc_moment"] else 0.0,
                   kcb_inv=_inv(params["KCB"]), kcg_inv=_inv(params["KCGAMMA"]))


def contact_size(fz: np.ndarray, curvature: np.ndarray, params: ParameterSet
                 ) -> tuple[np.ndarray, np.ndarray]:
    """Contact half-length ``a`` and half-width ``b`` [m] (0 without load).

    ``a = A0 (Fz/FNOMIN)^QA / sqrt(1 + R0·curvature)``, ``b = B0 (Fz/FNOMIN)^QB``.
    """
    ratio = np.maximum(fz, 0.0) / params["FNOMIN"]
    a = params["A0"] * ratio ** params["QA"] / np.sqrt(1.0 + params["R0"] * curvature)
    b = params["B0"] * ratio ** params["QB"]
    return a, b


def _rows_needed(inputs: TyreInputs, params: ParameterSet, opts: Mapping[str, Any]) -> int:
    """One row is exact when nothing varies across the width (§8)."""
    uniform = opts["width_pressure"] == "uniform"
    no_camber = not np.any(inputs.gamma) and params["KCGAMMA"] == INF
    if uniform and (no_camber or (params["EPS_GAMMA"] == 1.0 and not params["CQ_W"]
                    and not params["CA_W"])):
        return 1
    return int(opts["width_rows"])


TRAITS = ModelTraits(
    name="guo_xu",
    title="Guo-Xu analytical combined-slip model with flexible carcass and camber",
    family="analytical",
    spec=SPEC,
    references=REFERENCES,
    variant=VARIANT,
    file_format="toml",
    uses_curvature=True,
    free_rolling_reference=True,
    friction=("MU_M", "MU_S"),
    start={"radius": "R0", "speed": "LONGVL", "cornering": ("CY",), "longitudinal": ("CX",),
           "lateral_friction": ("MU_M", "MU_S"), "vertical_stiffness": "CZ",
           "required": ("FNOMIN", "R0"), "geometry": ("B0",), "radius_scaled": ("RE",)},
    plan="guo_xu.toml",
)


class GuoXuModel:
    """The Guo–Xu model object (protocol :class:`tyrefit.core.TyreModel`)."""

    traits = TRAITS
    name = TRAITS.name
    title = TRAITS.title
    variant = TRAITS.variant
    spec = TRAITS.spec
    references = TRAITS.references
    options = OPTIONS

    def default_params(self) -> ParameterSet:
        """Passenger-car defaults (guo_xu.md §5, §11)."""
        return self.spec.make()

    def neutral_inputs(self, params: ParameterSet) -> dict[str, float]:
        """Nominal load and reference speed for omitted inputs."""
        return {"fz": params["FNOMIN"], "vx": params["LONGVL"]}

    def evaluate(self, inputs: TyreInputs, params: ParameterSet,
                 outputs: Sequence[str] | None = None, **options: Any) -> TyreOutputs:
        """Steady-state forces and moments (ISO-W, SI) at every operating point."""
        opts = resolve_options(self, options)
        _check_options(opts)
        _check_inputs(inputs, params["R0"])
        rows = _rows_needed(inputs, params, opts)
        st = settings_from(params, opts, rows)
        cc = carcass_from(params, opts)
        n = len(inputs)
        fz = np.maximum(inputs.fz, 0.0)
        loaded = fz > 0
        a, b = contact_size(fz, inputs.curvature, params)
        k_area = 4.0 * params["A0"] ** 2 * params["B0"]
        kx, ky = params["CX"] / k_area, params["CY"] / k_area
        cx_point = 4.0 * a * a * b * kx          # slip stiffnesses at the point's load [N]
        cy_point = 4.0 * a * a * b * ky
        cy_eff, trail0 = small_slip_stiffness(np.where(loaded, a, 1.0), np.where(loaded, b, 1.0),
                                              cx_point, cy_point, st, cc)

        fx, fy, mz = np.zeros(n), np.zeros(n), np.zeros(n)
        converged = np.ones(n, dtype=bool)
        iterations = np.zeros(n, dtype=np.int64)
        residual = np.zeros(n)
        adhesion = np.ones(n)
        idx = np.flatnonzero(loaded)
        if idx.size:
            pts = PatchPoints.build(fz[idx], a[idx], b[idx], kx, ky, inputs.kappa[idx],
                                    np.tan(inputs.alpha[idx]), np.abs(inputs.vx[idx]),
                                    inputs.gamma[idx])
            peak_mu = st.friction.peak * max(1.0, params["MU_Y_RATIO"])
            sol = solve_in_chunks(pts, st, cc, peak_mu=peak_mu, tol=float(opts["tol"]),
                                  max_iter=int(opts["max_iter"]))
            fx[idx], fy[idx], mz[idx] = sol.fx, sol.fy, sol.mz
            converged[idx], iterations[idx], residual[idx] = (
                sol.converged, sol.iterations, sol.residual)
            # share of the contact length in adhesion, averaged over the width rows
            adhesion[idx] = np.sum(st.weight * (1.0 - sol.uc), axis=0) / 4.0

        deflection = fz / params["CZ"]
        y_p = -np.maximum(params["R2"] - deflection, 0.0) * np.tan(inputs.gamma)
        spin = inputs.vx * (1.0 + inputs.kappa) / params["RE"]
        omega = np.where(inputs.omega_given, inputs.omega, spin)
        x_e = params["X_E"] * a / params["A0"]
        with_force = np.abs(fy) > 1e-6 * fz
        trail = np.where(with_force, -mz / np.where(with_force, fy, 1.0), trail0)
        mu_x = st.friction(np.abs(inputs.vx) * np.sqrt(inputs.kappa**2 + np.tan(inputs.alpha)**2))
        data = {
            "fx": fx, "fy": fy, "fz": fz,
            "mx": fz * (fy * _inv(params["KCY"]) + y_p),
            "my": -fz * x_e * np.sign(omega), "mz": mz,
            "rl": params["R0"] - deflection, "re": np.full(n, params["RE"]), "omega": omega,
            "contact_length": 2.0 * a, "contact_width": 2.0 * b,
            "trail": np.where(loaded, trail, 0.0),
            "kxk": cx_point, "kya": np.where(loaded, -cy_eff, 0.0),
            "sigma_x": cx_point * _inv(params["KCX"]),
            "sigma_y": np.where(loaded, cy_eff, 0.0) * _inv(params["KCY"]),
            "mux": mu_x, "muy": params["MU_Y_RATIO"] * mu_x,
        }
        diagnostics = {"converged": converged, "iterations": iterations,
                       "residual": residual, "adhesion_fraction": adhesion,
                       "variant": VARIANT, "width_rows": rows}
        return select_outputs(TyreOutputs(data, diagnostics), outputs)


GUO_XU = GuoXuModel()

__all__ = ["GUO_XU", "SPEC", "VARIANT", "GuoXuModel", "check_parameters"]

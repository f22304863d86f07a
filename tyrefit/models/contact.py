"""Contact geometry and small helpers shared by the physical tyre models.

Used by :mod:`tyrefit.models.gim` and :mod:`tyrefit.models.brush`: the vertical model
(deflection under load control, spring-damper force for position control), the contact
length from deflection and surface curvature (``rigs.md`` §2), the effective rolling
radius, the wheel spin, the low-speed fade of the rolling-resistance sign, and the base
class that gives every physical model its protocol attributes.

All functions take and return 1-D float64 arrays (scalars broadcast), ISO-W, SI.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from tyrefit.core import FromTraits, ModelOption, ModelTraits
from tyrefit.errors import InputError
from tyrefit.params import ParameterSet

#: speed used for an omitted ``vx`` [m/s] (60 km/h); the steady-state forces of the
#: physical models do not depend on speed, only the rolling-resistance fade does.
NOMINAL_SPEED = 16.7

#: rolling speeds [m/s] between which the rolling-resistance moment fades in (Chrono Fiala)
MY_FADE_SPEEDS = (0.125, 0.5)

CONTACT_LENGTH_OPTION = ModelOption(
    "contact_length", "sqrt8", ("sqrt8", "chord"),
    "contact length from deflection: l = sqrt(8 rho delta) (UA/RecurDyn) or the exact "
    "chord l = 2 sqrt(2 rho delta - delta^2)",
)


def loaded(fz: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(mask, fz_safe)``: points with ``fz > 0`` and a load safe to divide by [N].

    Zero or negative load means the tyre is off the ground: every physical model returns
    zero forces and moments there; ``fz_safe`` is 1 N at those points so that no
    division by zero happens on the way.
    """
    mask = fz > 0.0
    return mask, np.where(mask, fz, 1.0)


def norm2(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Euclidean norm ``sqrt(x² + y²)`` (much faster than ``np.hypot``; the arguments
    here are forces [N] and slips, far from the float64 overflow range)."""
    return np.sqrt(x * x + y * y)


def effective_contact_radius(r0: float, curvature: np.ndarray) -> np.ndarray:
    """Effective radius ``rho`` [m] of the contact: ``1/rho = 1/R0 + curvature``.

    ``curvature`` [1/m] is 0 on a flat road, +1/R_d outside a drum and -1/R_d inside a
    drum (``rigs.md`` §2). An inside drum smaller than the tyre has no contact: error.
    """
    factor = 1.0 + r0 * curvature
    if np.any(factor <= 0.0):
        i = int(np.flatnonzero(factor <= 0.0)[0])
        raise InputError(
            f"surface curvature {curvature[i]:g} 1/m at point {i} is impossible for a tyre "
            f"of radius {r0:g} m (an inside drum must be larger than the tyre)",
            hint="curvature is +1/R_d outside a drum and -1/R_d inside one",
        )
    return r0 / factor


def contact_length(
    r0: float, deflection: np.ndarray, curvature: np.ndarray, mode: str = "sqrt8"
) -> np.ndarray:
    """Contact length ``l = 2a`` [m] from the deflection ``delta`` [m].

    ``mode="sqrt8"``: ``l = sqrt(8 rho delta)`` (RecurDyn UA eq. 41.21 note, ``gim.md``
    §5); ``"chord"``: the exact chord ``l = 2 sqrt(2 rho delta - delta^2)``; ``rho`` is
    the effective contact radius of :func:`effective_contact_radius`.
    """
    rho = effective_contact_radius(r0, curvature)
    d = np.maximum(deflection, 0.0)
    if mode == "chord":
        return 2.0 * np.sqrt(np.maximum(2.0 * rho * d - d * d, 0.0))
    return np.sqrt(8.0 * rho * d)


def deflection_from_height(
    height: np.ndarray, gamma: np.ndarray, r1: float, r2: float = 0.0
) -> np.ndarray:
    """Radial deflection [m] of a toroidal tyre whose wheel centre is ``height`` above
    the road: ``delta = R2 + (R1 - R2) cos(gamma) - h`` (``gim.md`` §5 [D]); ``r2 = 0``
    is a disc tyre. Negative values mean no contact."""
    return r2 + (r1 - r2) * np.cos(gamma) - height


def smoothstep(x: np.ndarray) -> np.ndarray:
    """Cubic step 0 → 1 over ``x`` in [0, 1]: ``3x² - 2x³`` (clipped outside)."""
    u = np.clip(x, 0.0, 1.0)
    return u * u * (3.0 - 2.0 * u)


def normal_force(
    deflection: np.ndarray,
    deflection_rate: np.ndarray,
    k_z: float,
    c_z: float,
    ramp: float = 1.0e-3,
) -> np.ndarray:
    """Normal load [N] of the spring-damper tyre for position control (``gim.md`` §5).

    ``Fz = max(0, k_z delta + c_z delta_dot * smoothstep(delta/ramp))``: the damping term
    is faded in over the first ``ramp`` [m] of deflection (RecurDyn uses a step function
    of the penetration) so that the force does not jump at first contact; no contact
    (``delta <= 0``) gives 0. ``deflection_rate`` > 0 means compressing.
    """
    d = np.asarray(deflection, dtype=float)
    spring = k_z * np.maximum(d, 0.0)
    damper = c_z * np.asarray(deflection_rate, dtype=float) * smoothstep(d / ramp)
    return np.where(d > 0.0, np.maximum(spring + damper, 0.0), 0.0)


def effective_rolling_radius(r0: float, deflection: np.ndarray) -> np.ndarray:
    """Effective rolling radius [m]: ``R_e = R0 - delta/3``, the radial-tyre
    approximation of ``basics.md`` (between the loaded and the free radius)."""
    return r0 - deflection / 3.0


def wheel_spin(
    omega: np.ndarray, vx: np.ndarray, kappa: np.ndarray, re: np.ndarray
) -> np.ndarray:
    """Wheel spin [rad/s]: the given ``omega``, or ``vx (1 + kappa)/R_e`` where it is NaN
    (the ISO-W definition ``kappa = (omega R_e - vx)/|vx|`` for forward travel)."""
    estimate = vx * (1.0 + kappa) / re
    return np.where(np.isnan(omega), estimate, omega)


def smooth_sign(speed: np.ndarray, fade: tuple[float, float] = MY_FADE_SPEEDS) -> np.ndarray:
    """``sign(speed)`` faded to 0 below ``fade[0]`` with a smooth step up to ``fade[1]``.

    Used for the rolling-resistance moment ``My = -e Fz sign(omega)``, which otherwise
    jumps at standstill (Chrono ``ChFialaTire`` fades it in over |V| 0.125–0.5 m/s with a
    sine step; here the cubic :func:`smoothstep`, equally C¹ and cheaper).
    """
    v0, v1 = fade
    return np.sign(speed) * smoothstep((np.abs(speed) - v0) / (v1 - v0))


def sign_or(x: np.ndarray, fallback: np.ndarray) -> np.ndarray:
    """``sign(x)``, and ``sign(fallback)`` where ``x == 0``."""
    return np.sign(x) + (x == 0.0) * np.sign(fallback)


@dataclass(frozen=True)
class ISOForces:
    """Forces and moments at C from magnitude-frame brush results (``gim.md`` §12)."""

    fx: np.ndarray
    fy: np.ndarray
    mz: np.ndarray


def to_iso(
    f_xi: np.ndarray,
    f_eta: np.ndarray,
    tz1: np.ndarray,
    tz2: np.ndarray,
    sign_x: np.ndarray,
    side_y: np.ndarray,
    vx: np.ndarray,
) -> ISOForces:
    """Signs of a magnitude-frame result in ISO-W (``gim.md`` §12).

    ``f_xi``, ``f_eta`` [N] are force magnitudes along ``e_xi = sign_x·x`` and ``e_eta``
    with ``side_y = e_eta·y`` (±1); ``tz1`` [N·m] is the aligning moment of the lateral
    stress, ``tz2`` [N·m] that of the longitudinal stress on the laterally deflected tread.
    ``Fx = sign_x F_xi``, ``Fy = side_y F_eta``,
    ``Mz = -side_y (s_r T_z1 + sign_x T_z2)``, where ``s_r = -1`` for backward travel
    (``vx < 0``): the contact is then entered at its rear, so the lateral-stress
    resultant lies ahead of C and the aligning part changes sign.
    """
    rolling = 1.0 - 2.0 * (vx < 0.0)
    return ISOForces(
        fx=sign_x * f_xi,
        fy=side_y * f_eta,
        mz=-side_y * (rolling * tz1 + sign_x * tz2),
    )


@dataclass(frozen=True, eq=False)
class PhysicalModel(FromTraits):
    """Protocol attributes shared by the physical models (Gim, brush, Fiala, Sakai).

    ``traits`` says what the model is; ``name``, ``title``, ``spec``, ``references`` and
    ``variant`` are read from it. Subclasses implement ``evaluate`` (and may add fields
    after these); ``neutral_inputs`` gives the nominal load ``FNOMIN`` and
    :data:`NOMINAL_SPEED` for omitted inputs.
    """

    traits: ModelTraits
    options: Mapping[str, ModelOption] = field(default_factory=dict)

    def neutral_inputs(self, params: ParameterSet) -> dict[str, float]:
        """Values for omitted inputs: ``fz = FNOMIN``, ``vx`` = 16.7 m/s, others 0."""
        return {"fz": params["FNOMIN"], "vx": NOMINAL_SPEED}

    def default_params(self) -> ParameterSet:
        """The passenger-car default parameter set (the spec defaults)."""
        return self.spec.make()

    def __repr__(self) -> str:
        return f"<tyre model {self.name}: {self.title} ({self.variant})>"


def option_dict(*opts: ModelOption) -> dict[str, ModelOption]:
    """Options by name (for ``PhysicalModel.options``)."""
    return {o.name: o for o in opts}


def physical_outputs(
    *,
    mask: np.ndarray,
    fz: np.ndarray,
    forces: ISOForces,
    mx: np.ndarray,
    my: np.ndarray,
    deflection: np.ndarray,
    r0: float,
    length: np.ndarray,
    omega: np.ndarray,
    sigma: tuple[float, float],
    mu: np.ndarray,
    stiffness: tuple[float, float],
    trail: np.ndarray,
    k_z: float,
) -> dict[str, np.ndarray]:
    """The output channels every physical model returns (zero load → zero forces).

    ``stiffness = (C_x, C_y)`` are the small-slip stiffnesses: ``kxk = C_x`` and
    ``kya = -C_y`` (ISO-W: ``Fy ≈ -C_y alpha``) where the tyre is loaded, 0 elsewhere.
    ``sigma = (sigma_x, sigma_y)`` are the relaxation lengths [m]; ``trail`` [m] is set
    to 0 off the ground.
    """
    n = fz.shape[0]
    zero = np.zeros(n)
    ground = mask.astype(np.float64)

    def on_ground(x: np.ndarray) -> np.ndarray:
        return x * ground

    return {
        "fx": on_ground(forces.fx),
        "fy": on_ground(forces.fy),
        "fz": on_ground(fz),
        "mx": on_ground(mx),
        "my": on_ground(my),
        "mz": on_ground(forces.mz),
        "rl": r0 - deflection,
        "re": effective_rolling_radius(r0, deflection),
        "rho": deflection,
        "contact_length": length,
        "sigma_x": zero + sigma[0],
        "sigma_y": zero + sigma[1],
        "omega": omega,
        "mux": zero + mu,
        "muy": zero + mu,
        "kxk": stiffness[0] * ground,
        "kya": -stiffness[1] * ground,
        "trail": on_ground(trail),
        "cz": zero + k_z,
    }

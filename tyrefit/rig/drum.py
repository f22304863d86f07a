"""The drum rig surface: a tyre running on the outside or the inside of a drum.

Geometry (rigs.md §2). A drum of radius ``R_d`` gives the surface curvature
``c = +1/R_d`` (tyre outside the drum) or ``c = -1/R_d`` (inside). The contact behaves
like that of a tyre of *effective radius* ``ρ`` on a flat road, ``1/ρ = 1/R0 + c``, so at
equal deflection the contact half-length changes by::

    a_drum / a_flat = sqrt(ρ / R0) = 1 / sqrt(1 + R0·c)

(0.8543 for R0 = 0.316 m on the 1.707 m SAE drum, 0.8717 on ISO 28580's 2.0 m drum).

How the rig uses it — exactly this, for every model:

1. **Models with a contact length** (``model.traits.uses_curvature``: Gim, brush, Fiala,
   Sakai, Guo–Xu) receive the
   curvature as their ``curvature`` input and compute their own contact geometry from ρ.
   The rig does not touch their parameters.
2. **Models without one** (the Magic Formula) get a documented *first-order* correction
   through their scaling factors, from the rigid-carcass brush theory at equal
   deflection (rigs.md §2 table, §3.2), with ``r = a_drum/a_flat``:

   ==========  ========  ==========================================================
   factor      × by      why
   ==========  ========  ==========================================================
   ``LKY``     ``r²``    brush cornering stiffness ``C_Fα = 2 c_py a²``
   ``LKX``     ``r²``    brush longitudinal slip stiffness ``C_Fκ = 2 c_px a²``
   ``LTR``     ``r``     pneumatic trail ``t ≈ a/3`` (so the aligning stiffness ∝ a³)
   ``LSGKP``   ``r²``    relaxation length ``σ = C/K_carcass`` of MF 5.2 (where the
   ``LSGAL``   ``r²``    file has these factors; MF 6.x derives σ from K itself)
   ==========  ========  ==========================================================

   Friction, camber stiffness, residual torque, Mx and the vertical behaviour are left
   as they are. These are upper bounds (the carcass compliance and the larger deflection
   under load control dilute the effect, rigs.md §2) — a model estimate, not a standard
   correction: fit drum data as drum data (mf_fitting.md §4).
3. **Rolling resistance, every model** (rigs.md §3.1). No model derives hysteresis loss
   from curvature, so the rig applies the empirical square-root law: the free-rolling
   resistance measured by the drum torque is ``Fr_drum = Fr_flat·sqrt(1 + R0·c)``. On a
   drum the normal pressure acts through the drum centre, so the torque balance of the
   free wheel is ``R_l·Fx = My·(1 + c·R_l)`` (:func:`tyrefit.rig.kinematics.drive_torque`);
   the rig therefore multiplies the model's ``my`` by
   ``sqrt(1 + R0·c)/(1 + c·R_l)`` (:func:`tyrefit.rig.surface.my_factor`), which makes
   the drum-torque reading follow the square-root law exactly. The spindle (wheel-centre) force then
   reads ``Fr/(1 + R_l/R_d)`` — the spindle-force factor of ISO 28580 / SAE J1269
   (:func:`spindle_force_factor`, 1.3515 for R_l = 0.30 m on the 1.707 m drum).

As ``R_d → ∞`` every factor tends to 1 and the drum rig gives the flat-track result.
Default drum: the 1.707 m (``R_d = 0.8534 m``) SAE J1269/J2452 drum; the ISO 28580 /
UN R117 reference drum is 2.0 m (``R_d = 1.0 m``), see :func:`drum_to_drum_factor`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from tyrefit.core import TyreModel
from tyrefit.errors import ConfigError
from tyrefit.rig.surface import SurfaceContact, rolling_resistance_ratio
from tyrefit.tyre import Tyre

#: Magic Formula scaling factors of the first-order drum correction → exponent of r
MF_CONTACT_SCALING: tuple[tuple[str, int], ...] = (
    ("LKY", 2), ("LKX", 2), ("LTR", 1), ("LSGKP", 2), ("LSGAL", 2))

SIDES = ("outside", "inside")


def surface_curvature(radius: float, side: str) -> float:
    """Curvature under the tyre [1/m]: ``+1/R_d`` outside the drum, ``-1/R_d`` inside."""
    return (1.0 if side == "outside" else -1.0) / radius


def effective_contact_radius(r0: float, curvature: float) -> float:
    """``ρ`` [m] with ``1/ρ = 1/R0 + curvature`` (rigs.md §2)."""
    return r0 / (1.0 + r0 * curvature)


def contact_length_ratio(r0: float, curvature: float) -> float:
    """``a_drum/a_flat = sqrt(ρ/R0)`` at equal deflection [-] (rigs.md §2)."""
    return 1.0 / math.sqrt(1.0 + r0 * curvature)


def flat_equivalent_rolling_resistance(fr_drum, drum_radius: float, tyre_radius: float):
    """``Fr_flat = Fr_drum·sqrt(R_d/(R_d + r_T))`` [N] for an outside drum (rigs.md §3.1)."""
    return fr_drum * math.sqrt(drum_radius / (drum_radius + tyre_radius))


def drum_to_drum_factor(r1: float, r2: float, tyre_radius: float) -> float:
    """``K = sqrt[(R1/R2)(R2 + r_T)/(R1 + r_T)]``: ``Fr(R2) = K·Fr(R1)`` [-] (ISO 28580
    drum correction as given in rigs.md §3.1; 1.707 m → 2.0 m: K = 0.9800)."""
    return math.sqrt((r1 / r2) * (r2 + tyre_radius) / (r1 + tyre_radius))


def spindle_force_factor(loaded_radius, drum_radius: float):
    """``Fr = F_t·(1 + r_L/R_d)``: the factor from the spindle force to the rolling
    resistance on an outside drum [-] (rigs.md §3.1 moment balance; 1.3515 for
    r_L = 0.30 m, R_d = 0.8534 m)."""
    return 1.0 + np.asarray(loaded_radius, dtype=float) / drum_radius


def uses_curvature(model: TyreModel) -> bool:
    """Whether ``model`` computes its contact from the surface curvature itself."""
    return model.traits.uses_curvature


def correct_for_drum(tyre: Tyre, r0: float, curvature: float) -> tuple[Tyre, list[str]]:
    """The first-order contact-length correction (module docstring, item 2) → (tyre, notes).

    Models with ``uses_curvature`` are returned unchanged. Others need the Magic Formula
    scaling factors; a model with neither is an error.
    """
    if uses_curvature(tyre.model) or curvature == 0.0:
        return tyre, []
    present = [(n, e) for n, e in MF_CONTACT_SCALING if n in tyre.params]
    if not present:
        raise ConfigError(
            f"model '{tyre.model.name}' neither uses the surface curvature nor has the "
            "Magic Formula scaling factors of the drum correction "
            f"({', '.join(n for n, _ in MF_CONTACT_SCALING)})",
            hint="run it on the flat track, or declare uses_curvature in the model's traits "
            "if it computes its contact from the curvature input")
    r = contact_length_ratio(r0, curvature)
    changes = {n: tyre.params[n] * r**e for n, e in present}
    note = ("note: drum correction (first order, contact-length ratio a_drum/a_flat = "
            f"{r:.4f}): " + ", ".join(f"{n} x {r**e:.4f}" for n, e in present))
    return tyre.with_params(**changes), [note]


@dataclass(frozen=True)
class Drum:
    """Drum surface geometry: ``radius`` [m] and ``side`` (``outside``/``inside``)."""

    radius: float
    side: str = "outside"

    kind = "drum"

    def __post_init__(self) -> None:
        if not (self.radius > 0 and math.isfinite(self.radius)):
            raise ConfigError(f"the drum radius must be positive, not {self.radius:g} m",
                              hint="radius = '0.8534 m' (the 1.707 m SAE drum)")
        if self.side not in SIDES:
            raise ConfigError(f"drum side must be 'outside' or 'inside', not '{self.side}'")

    @property
    def curvature(self) -> float:
        """Surface curvature under the tyre [1/m]."""
        return surface_curvature(self.radius, self.side)

    def prepare(self, tyre: Tyre) -> SurfaceContact:
        """The tyre on this drum: corrected where needed (module docstring)."""
        r0 = tyre.free_radius()
        if self.side == "inside" and self.radius <= r0:
            raise ConfigError(
                f"an inside drum of radius {self.radius:g} m is smaller than the tyre "
                f"(free radius {r0:g} m)", hint="use a larger drum or side = 'outside'")
        corrected, notes = correct_for_drum(tyre, r0, self.curvature)
        ratio = rolling_resistance_ratio(r0, self.curvature)
        notes.append(f"note: drum rolling resistance: Fr_drum/Fr_flat = sqrt(1 + R0/R_d) = "
                     f"{ratio:.4f} (square-root law, R0 = {r0:.4g} m)" if self.side ==
                     "outside" else f"note: inside drum rolling resistance: Fr_drum/Fr_flat = "
                     f"sqrt(1 - R0/R_d) = {ratio:.4f} (R0 = {r0:.4g} m)")
        return SurfaceContact(corrected, self.curvature, r0, tuple(notes))

    def describe(self) -> dict[str, Any]:
        """Settings for the metadata of a rig file."""
        return {"type": self.kind, "radius": self.radius, "side": self.side,
                "curvature": self.curvature}

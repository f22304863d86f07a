"""Surface friction of a rig: which tyre parameters a friction scale multiplies.

A rig surface (abrasive paper on a belt, a steel or textured drum) grips differently
from the road the tyre was characterised on; ``[surface] friction_scale`` in a rig file
says by how much (rigs.md §3.2: keep μ scale factors per surface). Every model names the
parameters that hold its friction in ``traits.friction`` (the Magic Formula ``LMUX``,
``LMUY``; Gim and Fiala ``UMAX``, ``UMIN``; brush ``MU``; Sakai ``MU_STATIC``,
``MU_DYNAMIC``; Guo–Xu ``MU_M``, ``MU_S``); the scale multiplies them.

A scale of 1 changes nothing and works with any model; any other scale needs the model to
name its friction parameters (a model without them is an error rather than silently
unscaled).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from tyrefit import models
from tyrefit.errors import ConfigError
from tyrefit.tyre import Tyre


def friction_models() -> list[str]:
    """The registered models that name their friction parameters (for error hints)."""
    return [name for name in models.available() if models.get(name).traits.friction]


def scale_friction(tyre: Tyre, scale: float) -> Tyre:
    """``tyre`` with its friction parameters (``traits.friction``) multiplied by
    ``scale`` [-]."""
    if scale == 1.0:
        return tyre
    names = tyre.model.traits.friction
    if not names:
        raise ConfigError(
            f"the rig surface has friction_scale = {scale:g}, but tyrefit does not know "
            f"which parameters of model '{tyre.model.name}' hold its friction",
            hint="set [surface] friction_scale = 1 for this model (models with a friction "
            "entry: " + ", ".join(friction_models()) + ")")
    return tyre.with_params(**{n: tyre.params[n] * scale for n in names})


@dataclass(frozen=True)
class SurfaceContact:
    """A tyre made ready for a rig surface.

    ``tyre``: with the friction scale and (on a drum, for models without a contact
    length) the first-order drum correction applied; ``curvature`` [1/m] to pass as the
    model input; ``free_radius`` [m] of the tyre (NaN on a flat surface, where it is not
    needed); ``notes``: what was changed.
    """

    tyre: Tyre
    curvature: float = 0.0
    free_radius: float = math.nan
    notes: tuple[str, ...] = ()

    def my_factor(self, loaded_radius: np.ndarray) -> np.ndarray:
        """Factor on the model's rolling-resistance moment [-] (1 on a flat surface;
        :func:`my_factor` on a drum)."""
        rl = np.asarray(loaded_radius, dtype=float)
        if self.curvature == 0.0:
            return np.ones_like(rl)
        return my_factor(self.free_radius, self.curvature, rl)


def rolling_resistance_ratio(r0: float, curvature: float) -> float:
    """``Fr_drum/Fr_flat = sqrt(1 + R0·c)`` [-] (rigs.md §3.1; 1.414 for R_d = R0)."""
    return math.sqrt(1.0 + r0 * curvature)


def my_factor(r0: float, curvature: float, loaded_radius):
    """Factor on the model's ``my`` on a drum, ``sqrt(1 + R0·c)/(1 + c·R_l)`` [-], so that
    the free-rolling drum torque follows the square-root law (module docstring, item 3)."""
    return rolling_resistance_ratio(r0, curvature) / (
        1.0 + curvature * np.asarray(loaded_radius, dtype=float))

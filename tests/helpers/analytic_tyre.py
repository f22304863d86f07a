"""A tiny analytic tyre model for the rig tests (registered only inside tests).

``tanh`` saturation of linear slip stiffnesses, a linear vertical spring, constant
relaxation lengths, a rolling-resistance moment; with ``uses_curvature`` the slip
stiffnesses follow the drum contact length at equal deflection (``∝ a² ∝ 1/(1+R0 c)``).
ISO-W, SI. Not a physical model: a stand-in with known, exact answers.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator
from dataclasses import dataclass, field

import numpy as np

from tyrefit import models
from tyrefit.core import ModelTraits, TyreInputs, TyreOutputs, range_parameters
from tyrefit.params import Param, ParameterSet, ParameterSpec
from tyrefit.tyre import Tyre

SPEC = ParameterSpec([
    Param("FNOMIN", 4000.0, "N", (1.0, 1e5)),
    Param("UNLOADED_RADIUS", 0.316, "m", (0.1, 2.0)),
    Param("CZ", 2.0e5, "N/m", (1e3, 1e7)),
    Param("KX", 8.0e4, "N", (1.0, 1e7), doc="longitudinal slip stiffness at FNOMIN"),
    Param("KY", 6.0e4, "N/rad", (1.0, 1e7), doc="cornering stiffness at FNOMIN"),
    Param("CGAMMA", 4.0e3, "N/rad", (0.0, 1e6), doc="camber stiffness at FNOMIN"),
    Param("MU", 1.0, "-", (0.01, 10.0)),
    Param("TRAIL", 0.03, "m", (0.0, 0.2)),
    Param("RR", 0.01, "-", (0.0, 0.1), doc="rolling-resistance coefficient"),
    Param("FX0", 0.0, "N", (-1e3, 1e3), doc="Fx at zero slip, at FNOMIN"),
    Param("SIGMA", 0.4, "m", (0.0, 5.0), doc="relaxation length"),
    Param("LONGVL", 16.7, "m/s", (0.1, 100.0)),
    Param("INFLPRES", 2.2e5, "Pa", (1e4, 1e7)),
    Param("FZMIN", 100.0, "N", (0.0, 1e5)),
    Param("FZMAX", 1.0e4, "N", (0.0, 1e5)),
    Param("ALPMIN", -0.25, "rad", (-2.0, 0.0)),
    Param("ALPMAX", 0.25, "rad", (0.0, 2.0)),
])


@dataclass(frozen=True, eq=False)
class AnalyticTyre:
    """The analytic test model (see the module docstring)."""

    name: str = "rigtest"
    title: str = "analytic rig-test tyre"
    spec: ParameterSpec = field(default_factory=lambda: SPEC)
    references: tuple[str, ...] = ()
    options: dict = field(default_factory=dict)
    uses_curvature: bool = True

    @property
    def traits(self) -> ModelTraits:
        return ModelTraits(name=self.name, title=self.title, family="test", spec=self.spec,
                           uses_curvature=self.uses_curvature,
                           valid_ranges=range_parameters(self.spec))

    def neutral_inputs(self, params: ParameterSet) -> dict[str, float]:
        return {"fz": params["FNOMIN"], "vx": params["LONGVL"], "p": params["INFLPRES"]}

    def evaluate(self, inputs: TyreInputs, params: ParameterSet, **options) -> TyreOutputs:
        fz = inputs.fz
        r0 = params["UNLOADED_RADIUS"]
        load = fz / params["FNOMIN"]
        ratio = 1.0 / (1.0 + r0 * inputs.curvature) if self.uses_curvature else 1.0
        deflection = fz / params["CZ"]
        rl = r0 - deflection
        re = r0 - deflection / 3.0
        grip = np.maximum(params["MU"] * fz, 1e-9)
        kx = params["KX"] * load * ratio
        ky = params["KY"] * load * ratio
        sx = kx * inputs.kappa / grip
        sy = ky * inputs.alpha / grip
        fx = grip * np.tanh(sx) + params["FX0"] * load
        fy = -grip * np.tanh(sy) - params["CGAMMA"] * load * inputs.gamma
        mz = params["TRAIL"] * np.sqrt(ratio) * grip * np.tanh(sy) / np.cosh(sy) ** 2
        omega = np.where(inputs.omega_given, inputs.omega,
                         inputs.vx * (1.0 + inputs.kappa) / re)
        n = len(inputs)
        return TyreOutputs({
            "fx": fx, "fy": fy, "fz": fz, "mx": -0.02 * r0 * fy, "my": -params["RR"] * fz * rl,
            "mz": mz, "rl": rl, "re": re, "omega": omega,
            "sigma_x": np.full(n, params["SIGMA"]), "sigma_y": np.full(n, params["SIGMA"]),
            "kxk": kx, "kya": -ky, "cz": np.full(n, params["CZ"]),
        })


@contextlib.contextmanager
def registered(**changes) -> Iterator[Tyre]:
    """Register the analytic model for the duration of a test; yields a :class:`Tyre`."""
    uses_curvature = changes.pop("uses_curvature", True)
    model = AnalyticTyre(uses_curvature=uses_curvature)
    models.register(model)
    try:
        yield Tyre(model, SPEC.make(changes), source=None)
    finally:
        models.unregister(model.name)

"""The public face of a tyre: a model bound to a parameter set."""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from tyrefit import models
from tyrefit.conventions import INPUT_CHANNELS
from tyrefit.core import TyreInputs, TyreModel, TyreOutputs, as_inputs, resolve_options
from tyrefit.errors import InputError, did_you_mean
from tyrefit.io.input_files import require_file
from tyrefit.params import ParameterSet


class Tyre:
    """A :class:`~tyrefit.core.TyreModel` with its :class:`~tyrefit.params.ParameterSet`.

    >>> tyre = load("mf61")                                   # doctest: +SKIP
    >>> out = tyre.evaluate(fz=4000, alpha=np.radians([-5, 0, 5]))  # doctest: +SKIP
    >>> out.fy                                                # doctest: +SKIP
    """

    def __init__(self, model: TyreModel, params: ParameterSet, source: str | None = None):
        self.model = model
        self.params = params
        self.source = source

    @property
    def name(self) -> str:
        """The model name (``mf61``, ``gim``, ...)."""
        return self.model.name

    def __repr__(self) -> str:
        where = f" from {self.source}" if self.source else ""
        return f"Tyre({self.model.name}{where})"

    def neutral_inputs(self) -> dict[str, float]:
        """Values used for omitted inputs (zero slips, nominal speed and pressure)."""
        return self.model.neutral_inputs(self.params)

    def inputs(self, **values: Any) -> TyreInputs:
        """Broadcast keyword arrays to :class:`TyreInputs` with this tyre's neutral values."""
        return as_inputs(self.neutral_inputs(), **values)

    def evaluate(
        self,
        *,
        fz: Any = None,
        kappa: Any = None,
        alpha: Any = None,
        gamma: Any = None,
        phit: Any = None,
        vx: Any = None,
        p: Any = None,
        omega: Any = None,
        curvature: Any = None,
        outputs: Sequence[str] | None = None,
        **options: Any,
    ) -> TyreOutputs:
        """Evaluate at operating points (ISO-W, SI, radians; arrays broadcast).

        ``fz`` [N] (default: the nominal load), ``kappa`` [-], ``alpha`` [rad],
        ``gamma`` [rad], ``phit`` [1/m], ``vx`` [m/s], ``p`` [Pa], ``omega`` [rad/s]
        (None: estimated), ``curvature`` [1/m] of the surface. Keyword ``options`` are
        the model's evaluation options (``turn_slip``, ``alpha_star``, ``limits`` for the
        Magic Formula; see ``tyrefit models show NAME``). ``outputs``: the channels
        wanted (default all; the model computes only what they need where it can).
        """
        for key in options:
            if key not in self.model.options and did_you_mean(key, INPUT_CHANNELS):
                raise InputError(f"unknown input '{key}'",
                                 hint=did_you_mean(key, INPUT_CHANNELS))
        inputs = self.inputs(fz=fz, kappa=kappa, alpha=alpha, gamma=gamma, phit=phit,
                             vx=vx, p=p, omega=omega, curvature=curvature)
        return self.evaluate_inputs(inputs, outputs=outputs, **options)

    def evaluate_inputs(self, inputs: TyreInputs, outputs: Sequence[str] | None = None,
                        **options: Any) -> TyreOutputs:
        """Evaluate prepared :class:`TyreInputs` (``outputs``: the channels wanted)."""
        opts = resolve_options(self.model, options)
        if outputs is not None:
            opts["outputs"] = outputs
        return self.model.evaluate(inputs, self.params, **opts)

    def free_radius(self) -> float:
        """The free (unloaded) radius [m]: ``UNLOADED_RADIUS`` or ``R0`` of the
        parameters, else the loaded radius at a vanishing load."""
        for name in ("UNLOADED_RADIUS", "R0"):
            value = self.params.get(name)
            if value is not None:
                return float(value)
        fz_small = 1e-3 * float(self.neutral_inputs().get("fz", 4000.0))
        return float(self.evaluate(fz=fz_small)["rl"][0])

    def with_params(self, **changes: float) -> Tyre:
        """A copy with some parameter values changed (strict names, bounds checked)."""
        return Tyre(self.model, self.params.with_values(**changes), self.source)

    def save(self, path: str | Path, *, overwrite: bool = False, **kwargs: Any) -> Path:
        """Write the tyre's property file (``.tir`` or ``.toml``, by the model)."""
        from tyrefit.io.property_files import write_property_file

        return write_property_file(path, self.model, self.params, overwrite=overwrite,
                                   **kwargs)


def load(source: str | Path) -> Tyre:
    """Load a tyre from a property file, or a model name with its default parameters.

    ``load("mf61")`` gives the bundled default MF 6.1 tyre; ``load("gim")`` the Gim model
    with passenger-car defaults; ``load("path/to/file.tir")`` any supported file.
    """
    text = str(source)
    path = Path(text)
    if not os.path.lexists(text) and models.is_model_name(text):
        model = models.get(text)
        return Tyre(model, default_params(model), source=model.name)
    if not os.path.lexists(text):
        hint = "give a property file path or a model name: " + ", ".join(models.available())
        raise InputError(f"no such tyre file or model '{text}'", hint=hint)
    require_file(path, "a tyre property file")
    from tyrefit.io.property_files import read_property_file

    model, params = read_property_file(path)
    return Tyre(model, params, source=str(path))


def default_params(model: TyreModel) -> ParameterSet:
    """The model's default parameter set (passenger car).

    Models with a bundled default property file (``model.traits.default_file``, a name
    under ``data/tyres/``) load it; the others build their spec defaults.
    """
    default_file = model.traits.default_file
    if default_file:
        from tyrefit.io.property_files import read_property_file
        from tyrefit.resources import tyres_dir

        _, params = read_property_file(tyres_dir() / default_file)
        return params
    return model.spec.make()

"""tyrefit: a command-line tyre test rig and parameter-identification toolkit.

Everything inside is ISO-W (TYDEX W-axis), SI units, angles in radians.

>>> import tyrefit
>>> tyre = tyrefit.load("mf61")                  # bundled default MF 6.1 tyre
>>> out = tyre.evaluate(fz=4000.0, alpha=0.05)
>>> out.fy.shape                                  # outputs are 1-D arrays
(1,)
>>> bool(out.fy[0] < 0)                           # positive slip angle, negative Fy
True
"""

from __future__ import annotations

from tyrefit._version import __version__
from tyrefit.core import TyreInputs, TyreOutputs, as_inputs
from tyrefit.errors import TyrefitError
from tyrefit.params import Param, ParameterSet, ParameterSpec
from tyrefit.tyre import Tyre, load

__all__ = [
    "Param",
    "ParameterSet",
    "ParameterSpec",
    "Tyre",
    "TyreInputs",
    "TyreOutputs",
    "TyrefitError",
    "__version__",
    "as_inputs",
    "load",
]

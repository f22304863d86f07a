"""Magic Formula 5.2 / 6.1 / 6.2 tyre models (steady state, ISO-W, SI).

``MF52``, ``MF61`` and ``MF62`` are the model objects of the registry; the physics lives
in pure functions: :mod:`.forces` (Fx, Fy), :mod:`.aligning` (Mz), :mod:`.moments`
(Mx, My), :mod:`.radii` (radii, contact patch, relaxation), :mod:`.turnslip`, composed
by :func:`.core.evaluate_arrays`. :mod:`.parameters` holds the parameter tables and
:mod:`.checks` the coefficient checks. For fitting, ``MF61.pure_slip_coefficients``
gives the pure-slip B, C, D, E, shifts and stiffnesses at given loads.
"""

from tyrefit.models.mf.checks import check_coefficients
from tyrefit.models.mf.core import OUTPUTS, evaluate_arrays
from tyrefit.models.mf.model import MagicFormula, coefficients
from tyrefit.models.mf.models import MF52, MF61, MF62
from tyrefit.models.mf.parameters import SPEC_52, SPEC_61, SPEC_62, SPECS, make_spec

__all__ = ["MF52", "MF61", "MF62", "OUTPUTS", "SPECS", "SPEC_52", "SPEC_61", "SPEC_62",
           "MagicFormula", "check_coefficients", "coefficients", "evaluate_arrays",
           "make_spec"]

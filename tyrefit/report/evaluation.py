"""Model outputs at measured operating points, evaluated exactly as the fitter does.

The fitter (:mod:`tyrefit.fit.fitter`) evaluates a model at the measured inputs with the
measured wheel speed when there is one, and evaluates models whose slip is referred to
free rolling (``free_rolling_reference``: Gim, Fiala, Guo–Xu) at their own slip. A report
that compared data with the model any other way would show residuals the fit never saw,
so the report goes through the fitter's own prediction
(:func:`tyrefit.fit.problem.predict_steady`).
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np
import pandas as pd

from tyrefit.core import TyreModel, as_inputs
from tyrefit.fit.problem import predict_steady
from tyrefit.params import ParameterSet


def output_channels(model: TyreModel, params: ParameterSet) -> set[str]:
    """The output channels ``model`` provides."""
    return set(model.evaluate(as_inputs(model.neutral_inputs(params)), params))


def predict(model: TyreModel, params: ParameterSet, rows: pd.DataFrame,
            channels: Iterable[str]) -> dict[str, np.ndarray]:
    """``channels`` of ``model`` with ``params`` at the operating points of ``rows``
    (glossary input columns, ISO-W, SI; omitted inputs take the model's neutral values),
    as the fitter evaluates a steady stage."""
    channels = tuple(channels)
    if rows.empty:
        return {c: np.empty(0) for c in channels}
    return predict_steady(model, params, rows, channels)

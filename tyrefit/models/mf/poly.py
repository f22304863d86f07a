"""Polynomials in the normalised load, pressure and camber of the Magic Formula.

Most Magic Formula factors are products of low-order polynomials such as
``PDX1 + PDX2 dfz`` (4.E13) or ``1 + PPX3 dpi + PPX4 dpi^2`` (Besselink et al. 2010).
These helpers evaluate them by Horner's rule with one array pass per coefficient and
return the constant term alone (a float) when the higher coefficients are zero, so an
unused pressure or camber term costs nothing. Values are 1-D float64 arrays or floats
(Python or NumPy scalars; :func:`is_array` tells them apart).

A coefficient may also be an array: one value per point (the evaluation of many
parameter sets at once, :meth:`~tyrefit.models.mf.model.MagicFormula.evaluate_varied`).
The helpers then never return the coefficient array itself, so that no in-place
operation of a caller can change it; :func:`is_zero` tells whether a coefficient of
either kind vanishes everywhere.
"""

from __future__ import annotations

import numpy as np


def is_array(value: object) -> bool:
    """Whether ``value`` is an array (per point) rather than a float (for all points)."""
    return isinstance(value, np.ndarray)


def is_zero(c: np.ndarray | float) -> bool:
    """Whether the coefficient ``c`` (a float, or an array of values per point) is 0
    everywhere."""
    if isinstance(c, np.ndarray):
        return not c.any()
    return c == 0.0


def linear(c0: float, c1: float, x: np.ndarray) -> np.ndarray | float:
    """``c0 + c1 x`` (``c0`` when ``c1`` is 0: the float, or a copy of an array)."""
    if is_zero(c1):
        return c0.copy() if isinstance(c0, np.ndarray) else c0
    value = c1 * x
    value += c0
    return value


def quadratic(c0: float, c1: float, c2: float, x: np.ndarray) -> np.ndarray | float:
    """``c0 + c1 x + c2 x^2`` by Horner's rule (the float ``c0`` when c1 = c2 = 0)."""
    if is_zero(c2):
        return linear(c0, c1, x)
    value = c2 * x
    value += c1
    value *= x
    value += c0
    return value


def product(*factors: np.ndarray | float) -> np.ndarray | float:
    """The product of array and float factors: the floats are multiplied first, then
    one array pass per array factor (into a new array; the factors are not modified)."""
    scale = 1.0
    arrays = []
    for factor in factors:
        if isinstance(factor, np.ndarray):
            arrays.append(factor)
        else:
            scale *= float(factor)
    if not arrays:
        return scale
    if len(arrays) == 1:
        return arrays[0] * scale
    value = np.multiply(arrays[0], arrays[1])
    return scaled(value, *arrays[2:], scale)


def scaled(target: np.ndarray | float, *factors: np.ndarray | float) -> np.ndarray | float:
    """``target`` times the factors, multiplied into ``target`` itself when it is an
    array (one the caller owns: a new intermediate result); a float ``target`` gives
    :func:`product`. Float factors are multiplied first and a total of 1 is skipped."""
    if not isinstance(target, np.ndarray):
        return product(target, *factors)
    scale = 1.0
    for factor in factors:
        if isinstance(factor, np.ndarray):
            target *= factor
        else:
            scale *= float(factor)
    if scale != 1.0:
        target *= scale
    return target


def quotient(num: np.ndarray | float, den: np.ndarray | float) -> np.ndarray | float:
    """``num / den``, written into ``den`` when it is an array (one the caller owns)."""
    if not isinstance(den, np.ndarray):
        return num / den
    return np.divide(num, den, out=den)


def capped(values: np.ndarray | float, limit: float = 1.0) -> np.ndarray | float:
    """``min(values, limit)``, in place when ``values`` is an array the caller owns."""
    if not isinstance(values, np.ndarray):
        return min(float(values), limit)
    return np.minimum(values, limit, out=values)

"""Unit parsing and conversion to SI (one table for the whole toolkit).

>>> to_si(5.0, "deg")
0.08726646259971647
>>> parse_quantity("2.2 bar")
(220000.0, 'pressure')

Units are matched case-sensitively first, then case-insensitively, with common lab
spellings (``kph``, ``N-m``, ``deg C``). Unknown units raise :class:`InputError` with a
suggestion.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

import numpy as np

from tyrefit.errors import InputError, did_you_mean


@dataclass(frozen=True)
class Unit:
    """A unit: its dimension, and ``si = value * factor + offset``."""

    symbol: str
    dimension: str
    factor: float
    offset: float = 0.0


_DEG = math.pi / 180.0
_UNITS: tuple[tuple[tuple[str, ...], str, float, float], ...] = (
    # (spellings, dimension, factor, offset)
    (("rad", "radian", "radians"), "angle", 1.0, 0.0),
    (("deg", "degree", "degrees", "°"), "angle", _DEG, 0.0),
    (("N", "newton", "Newton", "newtons"), "force", 1.0, 0.0),
    (("kN", "kilonewton"), "force", 1e3, 0.0),
    (("lbf", "lb", "lbs"), "force", 4.4482216152605, 0.0),
    (("Pa", "pascal"), "pressure", 1.0, 0.0),
    (("kPa",), "pressure", 1e3, 0.0),
    (("MPa",), "pressure", 1e6, 0.0),
    (("bar",), "pressure", 1e5, 0.0),
    (("psi",), "pressure", 6894.757293168361, 0.0),
    (("m/s", "mps", "meter/sec", "m s-1"), "speed", 1.0, 0.0),
    (("km/h", "kph", "kmh", "km/hr"), "speed", 1.0 / 3.6, 0.0),
    (("mph",), "speed", 0.44704, 0.0),
    (("m", "meter", "metre", "meters", "metres"), "length", 1.0, 0.0),
    (("mm", "millimeter", "millimetre"), "length", 1e-3, 0.0),
    (("cm", "centimeter", "centimetre"), "length", 1e-2, 0.0),
    (("in", "inch"), "length", 0.0254, 0.0),
    (("N*m", "Nm", "N-m", "N.m", "N·m", "newton*meter"), "moment", 1.0, 0.0),
    (("N*mm", "Nmm", "N-mm"), "moment", 1e-3, 0.0),
    (("kNm", "kN*m", "kN-m"), "moment", 1e3, 0.0),
    (("lbf-ft", "ft-lb", "ft-lbs", "lbf*ft"), "moment", 1.3558179483314004, 0.0),
    (("s", "sec", "second", "seconds"), "time", 1.0, 0.0),
    (("ms",), "time", 1e-3, 0.0),
    (("min",), "time", 60.0, 0.0),
    (("Hz",), "frequency", 1.0, 0.0),
    (("rad/s", "rad s-1"), "angular_speed", 1.0, 0.0),
    (("deg/s", "deg s-1"), "angular_speed", _DEG, 0.0),
    (("rpm", "1/min"), "angular_speed", 2.0 * math.pi / 60.0, 0.0),
    (("1/m", "rad/m"), "curvature", 1.0, 0.0),
    (("N/m",), "stiffness", 1.0, 0.0),
    (("kN/m",), "stiffness", 1e3, 0.0),
    (("N/mm",), "stiffness", 1e3, 0.0),
    (("N*s/m", "Ns/m", "N-s/m"), "damping", 1.0, 0.0),
    (("N/rad",), "force_per_angle", 1.0, 0.0),
    (("N/deg",), "force_per_angle", 1.0 / _DEG, 0.0),
    (("N*m/rad", "Nm/rad", "N-m/rad"), "moment_per_angle", 1.0, 0.0),
    (("N*m/deg", "Nm/deg", "N-m/deg"), "moment_per_angle", 1.0 / _DEG, 0.0),
    (("kg",), "mass", 1.0, 0.0),
    (("kg*m^2", "kgm2", "kg m2", "kg*m2"), "inertia", 1.0, 0.0),
    (("degC", "deg C", "°C", "C", "celsius"), "temperature", 1.0, 0.0),
    (("K", "kelvin"), "temperature", 1.0, -273.15),
    (("degF", "deg F", "°F", "F", "fahrenheit"), "temperature", 5.0 / 9.0, -160.0 / 9.0),
    (("-", "", "1", "none", "ratio", "unitless", "[-]"), "dimensionless", 1.0, 0.0),
    (("%", "percent"), "dimensionless", 0.01, 0.0),
    (("m/s^2", "m/s2"), "acceleration", 1.0, 0.0),
    (("g",), "acceleration", 9.80665, 0.0),
)

UNITS: dict[str, Unit] = {}
for _spellings, _dim, _factor, _offset in _UNITS:
    for _s in _spellings:
        UNITS[_s] = Unit(_spellings[0], _dim, _factor, _offset)
_UNITS_LOWER = {k.lower(): v for k, v in UNITS.items()}

#: the SI unit symbol used internally for each dimension
SI_SYMBOL = {
    "angle": "rad", "force": "N", "pressure": "Pa", "speed": "m/s", "length": "m",
    "moment": "N*m", "time": "s", "frequency": "Hz", "angular_speed": "rad/s",
    "curvature": "1/m", "stiffness": "N/m", "damping": "N*s/m", "force_per_angle": "N/rad",
    "moment_per_angle": "N*m/rad",
    "mass": "kg", "inertia": "kg*m^2", "temperature": "degC", "dimensionless": "-",
    "acceleration": "m/s^2",
}


def get_unit(symbol: str) -> Unit:
    """Look a unit up by any accepted spelling; raise :class:`InputError` if unknown."""
    key = symbol.strip().strip("[]()").strip()
    if key in UNITS:
        return UNITS[key]
    if key.lower() in _UNITS_LOWER:
        return _UNITS_LOWER[key.lower()]
    raise InputError(
        f"unknown unit '{symbol}'",
        hint=did_you_mean(key, UNITS) or "accepted units: " + ", ".join(sorted(
            {u.symbol for u in UNITS.values()} - {""})),
    )


def to_si(value, unit: str, dimension: str | None = None):
    """Convert ``value`` (scalar or array) given in ``unit`` to SI.

    If ``dimension`` is given, the unit must have it (``to_si(3, "kPa", "force")`` fails).
    """
    u = get_unit(unit)
    _check_dimension(u, unit, dimension)
    if isinstance(value, (list, tuple)):
        value = np.asarray(value, dtype=float)
    return value * u.factor + u.offset


def from_si(value, unit: str, dimension: str | None = None):
    """Convert an SI ``value`` (scalar or array) to ``unit``."""
    u = get_unit(unit)
    _check_dimension(u, unit, dimension)
    if isinstance(value, (list, tuple)):
        value = np.asarray(value, dtype=float)
    return (value - u.offset) / u.factor


def _check_dimension(u: Unit, unit: str, dimension: str | None) -> None:
    if dimension is not None and u.dimension != dimension:
        raise InputError(
            f"unit '{unit}' is a {u.dimension.replace('_', ' ')} unit, expected a "
            f"{dimension.replace('_', ' ')} unit (for example '{SI_SYMBOL[dimension]}')"
        )


_QUANTITY = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*(.*?)\s*$")


def parse_quantity(text: str, dimension: str | None = None) -> tuple[float, str]:
    """Parse ``"5 deg"``, ``"4kN"``, ``"2.2 bar"`` → (SI value, dimension).

    A bare number is dimensionless unless ``dimension`` is given, in which case it is
    taken as already in SI.
    """
    m = _QUANTITY.match(str(text))
    if not m:
        raise InputError(
            f"cannot read a quantity from '{text}'",
            hint="write a number and a unit, for example '5 deg', '4 kN', '2.2 bar'",
        )
    number = float(m.group(1))
    unit = m.group(2)
    if not unit:
        return number, dimension or "dimensionless"
    u = get_unit(unit)
    _check_dimension(u, unit, dimension)
    return number * u.factor + u.offset, u.dimension


_RANGE = re.compile(
    r"^\s*(?P<start>[-+]?[\d.eE+-]+)\s*:\s*(?P<stop>[-+]?[\d.eE+-]+)\s*"
    r"(?::\s*(?P<step>[-+]?[\d.eE+-]+))?\s*(?P<unit>[^\d\s:,][^:,]*)?$"
)


def parse_values(text: str, dimension: str | None = None) -> np.ndarray:
    """Parse a value list or range into SI: ``"-15:15:1 deg"`` (start:stop:step, stop
    included when it lies on the grid), ``"-5,0,5 deg"``, ``"4 kN"``.

    A bare number is taken as SI when ``dimension`` is given (``"0.1"`` rad for angles).
    """
    text = str(text).strip()
    m = _RANGE.match(text)
    if m:
        unit = (m.group("unit") or "").strip()
        try:
            start, stop = float(m.group("start")), float(m.group("stop"))
            step = float(m.group("step")) if m.group("step") else None
        except ValueError:
            raise InputError(f"cannot read the range '{text}'",
                             hint="write start:stop:step unit, e.g. '-12:12:1 deg'") from None
        if not all(math.isfinite(x) for x in (start, stop, step or 0.0)) or not math.isfinite(
                (stop - start) / step if step else 0.0):
            raise InputError(f"range '{text}' is not finite",
                             hint="write finite start, stop and step values")
        if step is None:
            raise InputError(f"range '{text}' has no step",
                             hint="write start:stop:step unit, e.g. '-12:12:1 deg'")
        if step == 0 or (stop - start) * step < 0:
            raise InputError(f"range '{text}' never reaches its stop value",
                             hint="the step must be non-zero and point from start to stop")
        count = math.floor((stop - start) / step + 1e-9) + 1
        if count > 10_000_000:
            raise InputError(f"range '{text}' has {count} values; that is too many")
        values = start + step * np.arange(count)
        return _convert_list(values, unit, dimension, text)
    parts = [p.strip() for p in text.split(",")]
    if not parts or not parts[-1]:
        raise InputError(f"cannot read values from '{text}'")
    last = _QUANTITY.match(parts[-1])
    unit = last.group(2) if last else ""
    numbers = []
    for part in parts:
        q = _QUANTITY.match(part)
        if not q or (q.group(2) and q.group(2) != unit):
            raise InputError(
                f"cannot read '{part}' in '{text}'",
                hint="write numbers separated by commas with one unit at the end, "
                "e.g. '-5,0,5 deg'",
            )
        numbers.append(float(q.group(1)))
    if not all(math.isfinite(x) for x in numbers):
        raise InputError(f"'{text}' is not a finite number",
                         hint="give finite values (no inf or nan)")
    return _convert_list(np.asarray(numbers), unit, dimension, text)


def _convert_list(values: np.ndarray, unit: str, dimension: str | None, text: str):
    if not unit:
        return values.astype(float)
    u = get_unit(unit)
    _check_dimension(u, unit, dimension)
    return values * u.factor + u.offset

"""The ``[UNITS]`` section of a ``.tir`` file: base units and conversion factors to SI.

A TeimOrbit file declares base units (``LENGTH``, ``FORCE``, ``ANGLE``, ``MASS``,
``TIME`` and optionally ``PRESSURE``); every dimensional parameter is written in units
derived from them (a speed in LENGTH/TIME, a stiffness in FORCE/LENGTH, a pressure in
PRESSURE or, when not declared, FORCE/LENGTH²). Which parameters carry which dimension
comes from the model's :class:`~tyrefit.params.ParameterSpec` (``Param.unit``, an SI
expression such as ``"N/m"``); coefficients (unit ``"-"``) are dimensionless and never
scaled. ``file value × factor(unit) = SI value``.

Spellings follow the ADAMS/TeimOrbit conventions (``'meter'``, ``'mm'``, ``'inch'``,
``'newton'``, ``'pound_force'``, ``'radians'``, ``'deg'``, ``'kg'``, ``'slug'``,
``'second'``, ``'milli'``, ``'pascal'``, ``'kpa'``, ``'bar'``, ``'psi'``, ``'N/mm^2'``
...), case-insensitive, plurals accepted (``'meters'``, ``'Newtons'``, ``'secs'``).
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from dataclasses import dataclass, field

from tyrefit.errors import PropertyFileError, did_you_mean
from tyrefit.io.tir.document import TirDocument

BASE_DIMENSIONS = ("length", "force", "angle", "mass", "time", "pressure")

#: spelling (lower case) → SI factor, per base dimension
SPELLINGS: dict[str, dict[str, float]] = {
    "length": {"meter": 1.0, "meters": 1.0, "metre": 1.0, "m": 1.0, "mm": 1e-3,
               "millimeter": 1e-3, "millimetre": 1e-3, "cm": 1e-2, "centimeter": 1e-2,
               "km": 1e3, "kilometer": 1e3, "inch": 0.0254, "in": 0.0254,
               "foot": 0.3048, "ft": 0.3048, "mile": 1609.344},
    "force": {"newton": 1.0, "n": 1.0, "kn": 1e3, "knewton": 1e3, "kilonewton": 1e3,
              "pound_force": 4.4482216152605, "lbf": 4.4482216152605,
              "lb": 4.4482216152605, "pound": 4.4482216152605,
              "kpound_force": 4448.2216152605, "dyne": 1e-5,
              "ounce_force": 0.27801385095378125, "kg_force": 9.80665, "kgf": 9.80665},
    "angle": {"radian": 1.0, "radians": 1.0, "rad": 1.0, "deg": math.pi / 180.0,
              "degree": math.pi / 180.0, "degrees": math.pi / 180.0},
    "mass": {"kg": 1.0, "kilogram": 1.0, "gram": 1e-3, "g": 1e-3,
             "pound_mass": 0.45359237, "lbm": 0.45359237, "kpound_mass": 453.59237,
             "slug": 14.593902937206364, "ounce_mass": 0.028349523125, "tonne": 1e3},
    "time": {"second": 1.0, "seconds": 1.0, "sec": 1.0, "s": 1.0, "milli": 1e-3,
             "millisecond": 1e-3, "ms": 1e-3, "min": 60.0, "minute": 60.0,
             "hour": 3600.0, "h": 3600.0},
    "pressure": {"pascal": 1.0, "pa": 1.0, "kpascal": 1e3, "kpa": 1e3, "mpa": 1e6,
                 "bar": 1e5, "mbar": 100.0, "psi": 6894.757293168361,
                 "ksi": 6894757.293168361, "atm": 101325.0, "kilopascal": 1e3,
                 "megapascal": 1e6, "n/m^2": 1.0, "n/m2": 1.0, "n/m**2": 1.0,
                 "n/mm^2": 1e6, "n/mm2": 1e6, "n/mm**2": 1e6},
}

#: the SI spelling written in new files
SI_SPELLING = {"length": "meter", "force": "newton", "angle": "radians", "mass": "kg",
               "time": "second"}

#: SI symbols of spec units → exponents of the base dimensions
_SYMBOLS: dict[str, dict[str, int]] = {
    "m": {"length": 1}, "N": {"force": 1}, "rad": {"angle": 1}, "kg": {"mass": 1},
    "s": {"time": 1}, "Pa": {"pressure": 1}, "Hz": {"time": -1},
    "Nm": {"force": 1, "length": 1},
}
_DIMENSIONLESS = {"", "-", "1", "[-]"}
_FACTOR_TOKEN = re.compile(r"([A-Za-z]+)(?:\^?(-?\d+))?$")


def unit_dimensions(unit: str) -> dict[str, int]:
    """Base-dimension exponents of an SI unit expression (``"N*s/m"`` → force¹ time¹
    length⁻¹); raises ``ValueError`` for a symbol that is not SI."""
    unit = unit.strip()
    if unit in _DIMENSIONLESS:
        return {}
    exponents: dict[str, int] = {}
    for position, part in enumerate(unit.split("/")):
        sign = 1 if position == 0 else -1
        for token in re.split(r"[*·.\s]+", part.strip()):
            if token in ("", "1"):
                continue
            m = _FACTOR_TOKEN.match(token)
            if not m or m.group(1) not in _SYMBOLS:
                raise ValueError(f"cannot convert unit {unit!r}: {token!r} is not an SI "
                                 "symbol tyrefit's .tir reader knows")
            power = int(m.group(2) or 1) * sign
            for dim, exp in _SYMBOLS[m.group(1)].items():
                exponents[dim] = exponents.get(dim, 0) + exp * power
    return {d: e for d, e in exponents.items() if e}


@dataclass(frozen=True)
class UnitSystem:
    """Base-unit SI factors of one file (``pressure`` None: FORCE/LENGTH²)."""

    length: float = 1.0
    force: float = 1.0
    angle: float = 1.0
    mass: float = 1.0
    time: float = 1.0
    pressure: float | None = None
    declared: Mapping[str, str] = field(default_factory=dict, compare=False)

    @property
    def is_si(self) -> bool:
        """True when every factor is 1 (no conversion needed)."""
        return all(self.base(d) == 1.0 for d in BASE_DIMENSIONS)

    def base(self, dimension: str) -> float:
        """SI factor of one base dimension."""
        if dimension == "pressure" and self.pressure is None:
            return self.force / self.length**2
        return getattr(self, dimension)

    def factor(self, unit: str) -> float:
        """SI factor for a value whose SI unit is ``unit``: SI = file value × factor."""
        out = 1.0
        for dim, exp in unit_dimensions(unit).items():
            out *= self.base(dim) ** exp
        return out


SI = UnitSystem()


def unit_factor(table: Mapping[str, float], spelling: str) -> float | None:
    """SI factor of ``spelling`` in one dimension's table: case-insensitive, a plural
    (``'meters'``, ``'Newtons'``, ``'degs'``) read as its singular; None if unknown."""
    key = spelling.strip().lower()
    if key in table:
        return table[key]
    if key.endswith("s") and key[:-1] in table:
        return table[key[:-1]]
    return None


def read_units(entries: Mapping[str, object], *, source: str | None = None,
               lines: Mapping[str, int] | None = None) -> UnitSystem:
    """Build the :class:`UnitSystem` of a file from its ``[UNITS]`` entries.

    ``entries`` maps upper-case keys (``LENGTH``, ``FORCE``, ...) to their values;
    unknown keys are ignored, unknown spellings raise :class:`PropertyFileError`.
    """
    factors: dict[str, float] = {}
    declared: dict[str, str] = {}
    for key, value in entries.items():
        dim = key.lower()
        if dim not in SPELLINGS:
            continue
        spelling = str(value).strip()
        table = SPELLINGS[dim]
        factor = unit_factor(table, spelling)
        if factor is None:
            raise PropertyFileError(
                f"unknown {dim} unit {spelling!r} in [UNITS]", path=source,
                line=(lines or {}).get(key), column=key,
                hint=did_you_mean(spelling.lower(), table)
                or "known: " + ", ".join(sorted(table)),
            )
        factors[dim] = factor
        declared[key] = spelling
    return UnitSystem(**factors, declared=declared)


def document_units(doc: TirDocument) -> UnitSystem:
    """The :class:`UnitSystem` of a parsed document (its ``[UNITS]`` section)."""
    entries = doc.section_entries("UNITS")
    return read_units({k: line.value for k, line in entries.items()}, source=doc.source,
                      lines={k: line.number for k, line in entries.items()})

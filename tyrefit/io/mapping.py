"""Any other CSV, described by a small TOML mapping file.

A mapping says which column is which glossary channel, in which unit, in which sign
convention, for which tyre side, and gives the constants the file does not carry::

    # my_lab.toml
    [file]
    delimiter = ";"          # optional: detected from the header line (tab , ; blank)
    header_line = 1          # 1-based line with the column names
    units_line = 2           # optional: a line of units under the names
    data_line = 3            # optional: first data line (default: after names/units)
    decimal = ","            # optional: decimal comma
    comment = "#"            # optional: comment lines to skip
    convention = "SAE"       # sign convention of the file (default ISO-W)
    side = "left"            # tyre side (right tyres are mirrored to the left)
    sample_rate = "100 Hz"   # only if the file has no time column

    [constants]              # nominal values, and channels held constant in the run
    NOMPRES = "2.2 bar"      # or nominal_pressure; also FNOMIN / nominal_load,
    FNOMIN = "4 kN"          # UNLOADED_RADIUS, RIM_RADIUS / rim_radius, RIM_WIDTH,
    LONGVL = "60 km/h"       # LONGVL / speed
    p = "2.2 bar"            # a glossary name: fills that channel if no column has it

    [columns]                # file column → channel (glossary name or "x_" extra)
    "Time"  = { channel = "t", unit = "s" }
    "Load"  = { channel = "fz", unit = "kN" }
    "Slip"  = { channel = "alpha", unit = "deg", invert = true }   # extra sign flip
    "Fy"    = "fy"           # short form: unit from the units line (or "-" if none)

Columns not listed are ignored (and named in a note). A unit must come from the mapping
or from the units line — never guessed; when both give one they must agree.
"""

from __future__ import annotations

import re
import tomllib
from pathlib import Path
from typing import Any

import numpy as np

from tyrefit.conventions import GLOSSARY, convention_name
from tyrefit.errors import InputError, TyrefitError, did_you_mean
from tyrefit.io.measurement import Measurement, SourceChannel, build_measurement
from tyrefit.io.tabular import (
    check_readable,
    head_lines,
    locate_row,
    read_numeric_block,
    sniff_delimiter,
    split_cells,
)
from tyrefit.units import get_unit, parse_quantity

_FILE_KEYS = ("delimiter", "header_line", "units_line", "data_line", "decimal", "comment",
              "convention", "side", "sample_rate")
_COLUMN_KEYS = ("channel", "unit", "invert")
#: nominal constant → (metadata key, dimension); friendly aliases below
NOMINALS = {"FNOMIN": "force", "NOMPRES": "pressure", "LONGVL": "speed",
            "UNLOADED_RADIUS": "length", "RIM_RADIUS": "length", "RIM_WIDTH": "length"}
_NOMINAL_ALIASES = {"nominal_load": "FNOMIN", "nominal_pressure": "NOMPRES",
                    "speed": "LONGVL", "unloaded_radius": "UNLOADED_RADIUS",
                    "rim_radius": "RIM_RADIUS", "rim_width": "RIM_WIDTH"}
_SECTIONS = ("file", "constants", "columns")
#: header lines beyond this are not plausible (a typo, not a layout)
MAX_HEADER_LINE = 1000


def _line_number(value: Any, smallest: int) -> str | None:
    if isinstance(value, bool) or not isinstance(value, int):
        return "must be a whole number (a line number, 1 = the first line)"
    if not smallest <= value <= MAX_HEADER_LINE:
        return f"must lie between {smallest} and {MAX_HEADER_LINE}"
    return None


def _text(choices: tuple[str, ...] | None = None, length: int | None = None):
    def check(value: Any) -> str | None:
        if not isinstance(value, str):
            return "must be text in quotes"
        if choices is not None and value.lower() not in choices:
            return "must be one of " + ", ".join(repr(c) for c in choices)
        if length is not None and len(value) != length:
            return f"must be {length} character" + ("s" if length > 1 else "")
        if not value:
            return "must not be empty"
        return None
    return check


#: type and range of each [file] option → a problem text, or None when valid
_FILE_CHECKS = {
    "header_line": lambda v: _line_number(v, 1),
    "units_line": lambda v: _line_number(v, 0),
    "data_line": lambda v: _line_number(v, 1),
    "delimiter": _text(length=1),
    "decimal": _text((".", ",")),
    "comment": _text(),
    "convention": _text(),
    "side": _text(("left", "right")),
    "sample_rate": lambda v: None if isinstance(v, str) or (
        isinstance(v, int | float) and not isinstance(v, bool)) else
    "must be a rate such as \"100 Hz\"",
}


def load_mapping(path: Path) -> dict[str, Any]:
    """Read and validate a mapping file → {"file": ..., "constants": ..., "columns": ...}."""
    check_readable(path)
    try:
        text = path.read_bytes().decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = path.read_bytes()[:exc.start].count(b"\n") + 1
        raise InputError("the mapping file is not UTF-8 text", path=path, line=line,
                         hint="save the mapping file as UTF-8") from None
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        line = _toml_line(str(exc))
        raise InputError(f"invalid TOML: {exc}", path=path, line=line) from None
    for key in raw:
        if key not in _SECTIONS:
            raise InputError(f"unknown section [{key}]", path=path, line=_find(text, key),
                             hint=did_you_mean(key, _SECTIONS) or "use [file], [constants],"
                             " [columns]")
    for key in _SECTIONS:
        if key in raw and not isinstance(raw[key], dict):
            raise InputError(f"'{key}' must be a section [{key}], not a value",
                             path=path, line=_find(text, key),
                             hint=f"write [{key}] on a line of its own, then its entries")
    file_opts = dict(raw.get("file", {}))
    for key, value in file_opts.items():
        if key not in _FILE_KEYS:
            raise InputError(f"unknown key '{key}' in [file]", path=path,
                             line=_find(text, key), hint=did_you_mean(key, _FILE_KEYS))
        problem = _FILE_CHECKS.get(key, lambda v: None)(value)
        if problem:
            raise InputError(f"[file] {key} = {value!r}: {problem}", path=path,
                             line=_find(text, key))
    columns = raw.get("columns")
    if not columns:
        raise InputError("the mapping has no [columns] section", path=path,
                         hint='add lines such as "Fz" = { channel = "fz", unit = "N" }')
    parsed_columns = {}
    for source, spec in columns.items():
        parsed_columns[source] = _column_spec(source, spec, path, text)
    constants, channels = _constants(raw.get("constants", {}), path, text)
    return {"file": file_opts, "columns": parsed_columns, "nominal": constants,
            "constant_channels": channels}


def read_mapped(path: Path, mapping_path: Path, *, convention: str | None = None,
                side: str | None = None) -> Measurement:
    """Read ``path`` as described by the mapping file ``mapping_path``."""
    mapping = load_mapping(mapping_path)
    opts = mapping["file"]
    head = check_readable(path)
    header_line = int(opts.get("header_line", 1))
    units_line = int(opts.get("units_line", 0))
    lines = head_lines(head, max(header_line, units_line) + 1)
    needed = max(header_line, units_line)
    if len(lines) < needed:
        raise InputError(f"the file has fewer than {needed} lines", path=path,
                         hint="check header_line and units_line in the mapping, and "
                         "whether the file is complete")
    delimiter = opts.get("delimiter") or sniff_delimiter(lines[header_line - 1])
    names = split_cells(lines[header_line - 1], delimiter)
    file_units = (split_cells(lines[units_line - 1], delimiter) if units_line else [])
    data_line = int(opts.get("data_line", max(header_line, units_line) + 1))
    notes: list[str] = [f"mapping {mapping_path.name}"]
    for source in mapping["columns"]:
        if source not in names:
            raise InputError(
                f"the mapping names column '{source}', which the file does not have",
                path=path, line=header_line, column=source,
                hint=did_you_mean(source, names) or "columns: " + ", ".join(names))
    ignored = [n for n in names if n not in mapping["columns"] and n]
    if ignored:
        notes.append("columns not in the mapping ignored: " + ", ".join(ignored))
    table = read_numeric_block(path, names, first_line=data_line, delimiter=delimiter,
                               decimal=opts.get("decimal", "."), comment=opts.get("comment"),
                               only=frozenset(mapping["columns"]))
    notes.extend(table.notes)
    channels: list[SourceChannel] = []
    for source, spec in mapping["columns"].items():
        unit = _unit(source, spec, names, file_units, path, mapping_path, units_line)
        channels.append(SourceChannel(source=source, name=spec["channel"], unit=unit,
                                      values=table.columns[source], invert=spec["invert"]))
    channels.extend(_filled_constants(mapping["constant_channels"], channels, table.n_rows,
                                      notes))
    channels.extend(_time_from_rate(opts, channels, table.n_rows, notes, mapping_path))
    if convention is not None:
        conv, origin = convention, "given"
    elif "convention" in opts:
        conv, origin = convention_name(str(opts["convention"])), "from the mapping"
    else:
        conv, origin = "ISO-W", "mapping default"
    metadata: dict[str, Any] = {"mapping": mapping_path.name}
    if mapping["nominal"]:
        metadata["nominal"] = mapping["nominal"]
    comment = opts.get("comment")
    return build_measurement(
        channels, path=path, fmt="mapped", convention=conv, convention_origin=origin,
        side=side if side is not None else opts.get("side"), notes=notes,
        metadata=metadata, line_of=lambda row: locate_row(path, data_line, row, comment))


# --- internals ------------------------------------------------------------------------


def _column_spec(source: str, spec: Any, path: Path, text: str) -> dict[str, Any]:
    line = _find(text, source)
    if isinstance(spec, str):
        spec = {"channel": spec}
    if not isinstance(spec, dict):
        raise InputError(f"column '{source}': expected a channel name or a table",
                         path=path, line=line,
                         hint=f'"{source}" = {{ channel = "fz", unit = "N" }}')
    for key in spec:
        if key not in _COLUMN_KEYS:
            raise InputError(f"column '{source}': unknown key '{key}'", path=path, line=line,
                             hint=did_you_mean(key, _COLUMN_KEYS) or "use channel, unit, "
                             "invert")
    channel = spec.get("channel")
    if not isinstance(channel, str):
        raise InputError(f"column '{source}' has no channel", path=path, line=line,
                         hint='add channel = "fz" (a glossary name or an "x_" extra)')
    if channel not in GLOSSARY and not channel.startswith("x_"):
        raise InputError(f"column '{source}': unknown channel '{channel}'", path=path,
                         line=line, hint=did_you_mean(channel, GLOSSARY)
                         or "use a glossary name (tyrefit.conventions.GLOSSARY) or 'x_...'")
    unit = spec.get("unit")
    if unit is not None:
        try:
            found = get_unit(str(unit))
        except TyrefitError as exc:
            raise exc.located(path=path, line=line, column=source) from None
        expected = GLOSSARY[channel].dimension if channel in GLOSSARY else None
        if expected is not None and found.dimension != expected:
            raise InputError(
                f"unit '{unit}' is a {found.dimension.replace('_', ' ')} "
                f"unit, but channel '{channel}' ({GLOSSARY[channel].meaning}) needs a "
                f"{expected.replace('_', ' ')} unit", path=path, line=line, column=source,
                hint=f"write the unit of the column, e.g. unit = \"{GLOSSARY[channel].unit}\", "
                "or map the column to another channel")
    return {"channel": channel, "unit": None if unit is None else str(unit),
            "invert": bool(spec.get("invert", False)), "line": line}


def _constants(raw: dict[str, Any], path: Path, text: str
               ) -> tuple[dict[str, float], dict[str, tuple[float, str]]]:
    nominal: dict[str, float] = {}
    channels: dict[str, tuple[float, str]] = {}
    for key, value in raw.items():
        line = _find(text, key)
        name = _NOMINAL_ALIASES.get(key, key)
        if name in NOMINALS:
            nominal[name] = _quantity(value, NOMINALS[name], path, line, key)
        elif key in GLOSSARY:
            channels[key] = (_quantity(value, GLOSSARY[key].dimension, path, line, key),
                             str(value))
        else:
            raise InputError(
                f"unknown constant '{key}'", path=path, line=line,
                hint=did_you_mean(key, [*NOMINALS, *_NOMINAL_ALIASES, *GLOSSARY])
                or "use a nominal value (FNOMIN, NOMPRES, LONGVL, UNLOADED_RADIUS, "
                "RIM_RADIUS, RIM_WIDTH) or a glossary channel")
    return nominal, channels


def _quantity(value: Any, dimension: str, path: Path, line: int | None, key: str) -> float:
    if isinstance(value, (int, float)) and dimension != "dimensionless":
        raise InputError(f"constant '{key}' needs a unit", path=path, line=line, column=key,
                         hint=f'write it as a string with a unit, e.g. {key} = "2.2 bar"')
    try:
        si, _ = parse_quantity(str(value), dimension)
    except TyrefitError as exc:
        raise exc.located(path=path, line=line, column=key) from None
    return si


def _unit(source: str, spec: dict[str, Any], names: list[str], file_units: list[str],
          path: Path, mapping_path: Path, units_line: int) -> str:
    index = names.index(source)
    in_file = file_units[index] if index < len(file_units) else ""
    mapped = spec["unit"]
    if mapped is not None and in_file and get_unit(mapped) != _unit_or_none(in_file):
        raise InputError(
            f"column '{source}': the mapping says '{mapped}' but the units line says "
            f"'{in_file}'", path=path, line=units_line, column=source,
            hint=f"correct one of them ({mapping_path.name} or the file)")
    unit = mapped if mapped is not None else in_file
    if unit:
        return unit
    if GLOSSARY.get(spec["channel"]) is not None and (
            GLOSSARY[spec["channel"]].dimension != "dimensionless"):
        raise InputError(
            f"'{source}' ({spec['channel']}) has no unit (the file has no units "
            "line for it)", path=mapping_path, line=spec["line"], column=source,
            hint=f"add unit = \"{GLOSSARY[spec['channel']].unit}\" (or the file's unit) to "
            f"its line in {mapping_path.name}")
    return "-"


def _unit_or_none(text: str):
    try:
        return get_unit(text)
    except TyrefitError:
        return None


def _filled_constants(constants: dict[str, tuple[float, str]], channels: list[SourceChannel],
                      n: int, notes: list[str]) -> list[SourceChannel]:
    present = {c.name for c in channels}
    out = []
    for name, (si, text) in constants.items():
        if name in present:
            notes.append(f"constant {name} = {text} ignored: the file has a {name} column")
            continue
        out.append(SourceChannel(source=f"constant {name}", name=name,
                                 unit=GLOSSARY[name].unit, values=np.full(n, si)))
        notes.append(f"{name} = {text} for every row (constant from the mapping)")
    return out


def _time_from_rate(opts: dict[str, Any], channels: list[SourceChannel], n: int,
                    notes: list[str], mapping_path: Path) -> list[SourceChannel]:
    if any(c.name == "t" for c in channels):
        return []
    if "sample_rate" not in opts:
        return []
    try:
        rate, _ = parse_quantity(str(opts["sample_rate"]), "frequency")
    except TyrefitError as exc:
        raise exc.located(path=mapping_path, column="sample_rate") from None
    if rate <= 0:
        raise InputError("sample_rate must be positive", path=mapping_path,
                         column="sample_rate")
    notes.append(f"t = row / {rate:g} Hz (no time column; sample_rate from the mapping)")
    return [SourceChannel(source="sample_rate", name="t", unit="s",
                          values=np.arange(n, dtype=np.float64) / rate)]


def _find(text: str, key: str) -> int | None:
    k = re.escape(key)
    pattern = re.compile(rf'^\s*(?:"{k}"|{k})\s*=|^\s*\[{k}\]', re.MULTILINE)
    m = pattern.search(text)
    return text.count("\n", 0, m.start()) + 1 if m else None


def _toml_line(message: str) -> int | None:
    m = re.search(r"line (\d+)", message)
    return int(m.group(1)) if m else None

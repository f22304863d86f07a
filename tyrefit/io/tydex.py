"""TYDEX 1.3 measurement files (``.tdx``): read and write.

A TYDEX file is a sequence of keyword blocks::

    **HEADER            RELEASE / MEASID / SUPPLIER / DATE / CLCKTIME lines
    **COMMENTS          free text (tyrefit writes "convention: ..." and "side: ..." here)
    **CONSTANTS         name (10) description (30) unit (10) value
    **MEASURCHANNELS    name (10) description (30) unit (10) factor  offset  offset
    **MEASURDATA        one whitespace-separated row per sample, channels in order
    **END

The TYDEX W-axis system is tyrefit's internal frame (ISO-W), so no sign changes are
needed unless ``--convention`` (or a tyrefit COMMENTS line) says otherwise.

Channel names: RUNTIME, LONGVEL, WHROTSPD, SLIPANGL, LONGSLIP, INCLANGL, INFLPRES, FX (or
FXW), FYW, FZW, MXW, MZW are the names used by a published TYDEX importer for flat-track
data (teasit magic-formula-tyre-library, ``+tydex/+parsers``); MYW follows their pattern.
LOADRADI and EFFRADIU (loaded and effective rolling radius) are tyrefit's choice, not
checked against the TYDEX 1.3 keyword list. Other channels are written with their
glossary name in capitals and read back by it; unknown channels are kept as
``tydex_<name>``.

Channel scaling [A, assumed from the column layout of the TYDEX 1.3 manual, which could
not be read]: physical value = (file value − measurement offset) · factor + physical
offset. tyrefit writes factor 1 and offsets 0, so its own files do not depend on it.
Description cells may hold blanks; channel lines are therefore split into tokens (name
first, the three numbers — or the factor alone, as many exporters write — last, the unit
before them) and read by the fixed columns only when that fails. Lines starting with
``!`` (the rule and heading lines of the manual's examples) are comments.

**MEASURDATA is read blank-separated, or as fixed-width fields (``%10f``-style writers
let wide numbers touch) when the first rows all have one length that splits into one
number per channel. Forces and moments given only in the C (wheel centre) or H (hub)
axis systems (FXH, FZC, ...) are kept as extras with a note: tyrefit does not guess the
axis transformation. The TYDEX 1.3 tyre constants OVALLDIA, RIMDIAME and RIMWIDTH give
the nominal UNLOADED_RADIUS, RIM_RADIUS and RIM_WIDTH when those are not given directly.
"""

from __future__ import annotations

import datetime as _dt
import re
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from tyrefit._version import __version__
from tyrefit.conventions import FRAME, GLOSSARY, convention_name
from tyrefit.errors import InputError, OutputError, TyrefitError, did_you_mean
from tyrefit.io.atomic import atomic_open
from tyrefit.io.measurement import (
    Measurement,
    SourceChannel,
    build_measurement,
    declared_frame,
    export_columns,
    extra_name,
)
from tyrefit.io.tabular import (
    check_readable,
    decode,
    fixed_widths,
    head_lines,
    locate_row,
    read_numeric_block,
    write_delimited,
)
from tyrefit.units import get_unit, to_si

#: TYDEX channel → (tyrefit channel, unit tyrefit writes)
CHANNELS: dict[str, tuple[str, str]] = {
    "RUNTIME": ("t", "s"), "LONGVEL": ("vx", "km/h"), "WHROTSPD": ("omega", "rad/s"),
    "SLIPANGL": ("alpha", "deg"), "LONGSLIP": ("kappa", "-"), "INCLANGL": ("gamma", "deg"),
    "INFLPRES": ("p", "kPa"), "FXW": ("fx", "N"), "FYW": ("fy", "N"), "FZW": ("fz", "N"),
    "MXW": ("mx", "Nm"), "MYW": ("my", "Nm"), "MZW": ("mz", "Nm"),
    "LOADRADI": ("rl", "m"), "EFFRADIU": ("re", "m"),
}
_ALIASES = {"FX": "FXW"}
_TO_TYDEX = {name: key for key, (name, _) in CHANNELS.items()}
#: constants that are nominal values of the tyre or test (kept in metadata["nominal"])
NOMINAL = ("FNOMIN", "NOMPRES", "LONGVL", "UNLOADED_RADIUS", "RIM_RADIUS", "RIM_WIDTH")
_DIMENSION = {"FNOMIN": "force", "NOMPRES": "pressure", "LONGVL": "speed",
              "UNLOADED_RADIUS": "length", "RIM_RADIUS": "length", "RIM_WIDTH": "length",
              "OVALLDIA": "length", "RIMDIAME": "length", "RIMWIDTH": "length"}
#: nominal values derived from TYDEX 1.3 tyre constants: nominal → (constant, factor)
#: (overall diameter, nominal rim diameter, rim width)
_DERIVED_NOMINAL = {"UNLOADED_RADIUS": ("OVALLDIA", 0.5), "RIM_RADIUS": ("RIMDIAME", 0.5),
                    "RIM_WIDTH": ("RIMWIDTH", 1.0)}
_NOMINAL_UNITS = {"FNOMIN": "N", "NOMPRES": "kPa", "LONGVL": "km/h",
                  "UNLOADED_RADIUS": "m", "RIM_RADIUS": "m", "RIM_WIDTH": "m"}
_NOMINAL_TEXT = {"FNOMIN": "Nominal load", "NOMPRES": "Nominal inflation pressure",
                 "LONGVL": "Nominal test speed", "UNLOADED_RADIUS": "Unloaded radius",
                 "RIM_RADIUS": "Rim radius", "RIM_WIDTH": "Rim width"}
_KEYWORD = re.compile(r"^\*\*\s*([A-Za-z]+)")


def sniff_tydex(path: Path, head: bytes, suffixes: tuple[str, ...]) -> str | None:
    """Why ``path`` is a TYDEX file (a suffix of ``suffixes``, or ``**HEADER`` /
    ``**MEASURCHANNELS`` in its first lines), None if it is not one."""
    upper = "\n".join(head_lines(head, 8)).upper()
    if path.suffix.lower() in suffixes or "**HEADER" in upper or "**MEASURCHANNELS" in upper:
        return "TYDEX keywords (**HEADER / **MEASURCHANNELS)"
    return None


def read_tydex(path: Path, *, convention: str | None = None,
               side: str | None = None) -> Measurement:
    """Read a TYDEX ``.tdx`` file into the native frame."""
    check_readable(path)
    blocks = _blocks(path)
    for needed in ("MEASURCHANNELS", "MEASURDATA"):
        if needed not in blocks:
            raise InputError(f"no **{needed} block", path=path,
                             hint="a TYDEX measurement file needs **MEASURCHANNELS and "
                             "**MEASURDATA")
    notes: list[str] = []
    header = _header(blocks.get("HEADER", (0, [])))
    comments = "\n".join(text for _, text in blocks.get("COMMENTS", (0, []))[1])
    constants = _constants(blocks.get("CONSTANTS", (0, [])), path)
    specs = _channel_specs(blocks["MEASURCHANNELS"], path)
    first_line = blocks["MEASURDATA"][0] + 1
    widths = fixed_widths(_first_data_lines(path, first_line), len(specs))
    if widths is not None:
        notes.append(f"**MEASURDATA read as fixed-width fields of {widths[0]} characters "
                     "(every row has the same length; numbers may touch)")
    table = read_numeric_block(path, [s["name"] for s in specs], first_line=first_line,
                               delimiter=None, stop_marker="**", widths=widths)
    notes.extend(table.notes)
    channels = []
    extras = []
    for spec in specs:
        raw = table.columns[spec["name"]]
        values = (raw - spec["offset_measured"]) * spec["factor"] + spec["offset_physical"]
        if (spec["factor"], spec["offset_measured"], spec["offset_physical"]) != (1, 0, 0):
            notes.append(f"{spec['name']} scaled: (value − {spec['offset_measured']:g})·"
                         f"{spec['factor']:g} + {spec['offset_physical']:g}")
        key = _ALIASES.get(spec["name"].upper(), spec["name"].upper())
        if key in CHANNELS:
            name = CHANNELS[key][0]
        elif spec["name"].lower() in GLOSSARY:
            name = spec["name"].lower()
        else:
            name = extra_name("tydex_", spec["name"])
            extras.append(f"{spec['name']} → {name}")
        channels.append(SourceChannel(source=spec["name"], name=name, unit=spec["unit"],
                                      values=values, line=spec["line"]))
    if extras:
        notes.append("channels without a glossary entry kept: " + ", ".join(extras))
    other_axes = _other_axis_channels(specs, {c.name for c in channels})
    if other_axes:
        notes.append(other_axes)
    channels.extend(_constant_channels(constants, channels, table.n_rows, notes))
    conv, origin = _convention(convention, comments)
    if side is None:
        side = declared_frame(comments)[1]
    metadata: dict[str, Any] = {"tydex_header": header, "moment_reference": "contact",
                                "slip_definition": "kappa = LONGSLIP (TYDEX W-axis)"}
    nominal = {k: v["si"] for k, v in constants.items() if k in NOMINAL}
    for key, (source, factor) in _DERIVED_NOMINAL.items():
        if key not in nominal and constants.get(source, {}).get("si") is not None:
            nominal[key] = constants[source]["si"] * factor
            half = "/2" if factor == 0.5 else ""
            notes.append(f"{key} = {source}{half} = {nominal[key]:.6g} m (from **CONSTANTS)")
    if nominal:
        metadata["nominal"] = nominal
    if constants:
        metadata["tydex_constants"] = {k: {"value": v["value"], "unit": v["unit"]}
                                       for k, v in constants.items()}
    return build_measurement(
        channels, path=path, fmt="tydex", convention=conv, convention_origin=origin,
        side=side, notes=notes, metadata=metadata,
        line_of=lambda row: locate_row(path, first_line, row))


def write_tydex(
    path: str | Path,
    measurement: Measurement,
    *,
    convention: str = FRAME,
    units: Mapping[str, str] | None = None,
    side: str | None = None,
    precision: int | None = None,
    overwrite: bool = False,
) -> Path:
    """Write ``measurement`` as a TYDEX 1.3 file (W-axis names, tyrefit's default units)."""
    path = Path(path)
    conv = convention_name(convention)
    wanted = {name: unit for name, unit in CHANNELS.values()}
    for key, unit in (units or {}).items():
        name = CHANNELS[key.upper()][0] if key.upper() in CHANNELS else key
        if name not in GLOSSARY and not name.startswith("tydex_"):
            raise OutputError(f"unknown channel '{key}' in the output units",
                              hint=did_you_mean(key, [*GLOSSARY, *CHANNELS]))
        get_unit(unit)
        wanted[name] = unit
    columns = export_columns(measurement, convention=conv, side=side, units=wanted,
                             precision=precision)
    order = sorted(columns, key=lambda n: (n != "t", list(columns).index(n)))
    now = _dt.datetime.now(_dt.UTC)
    source = measurement.source.name if measurement.source else "memory"
    lines = ["**HEADER",
             _row("RELEASE", "Release of TYDEX-Format", "", "1.3"),
             _row("MEASID", "Measurement id", "", source),
             _row("SUPPLIER", "Data supplier", "", f"tyrefit {__version__}"),
             _row("DATE", "Date of measurement", "", now.strftime("%d-%m-%Y")),
             _row("CLCKTIME", "Clock time", "", now.strftime("%H:%M:%S")),
             "**COMMENTS",
             f"written by tyrefit {__version__}; convention: {conv}; side: "
             f"{(side or 'left').lower()}",
             "**CONSTANTS"]
    for key, value in (measurement.metadata.get("nominal") or {}).items():
        if key in _NOMINAL_UNITS and value is not None:
            unit = _NOMINAL_UNITS[key]
            shown = value / get_unit(unit).factor
            lines.append(_row(key, _NOMINAL_TEXT[key], unit, repr(float(shown))))
    lines.append("**MEASURCHANNELS")
    for name in order:
        unit = columns[name][0].replace(" ", "") or "-"
        meaning = GLOSSARY[name].meaning if name in GLOSSARY else name
        lines.append(_row(_tydex_name(name), meaning, unit, "1") + "0         0")
    lines.append("**MEASURDATA")
    block = pd.DataFrame({name: columns[name][1] for name in order}, copy=False)
    with atomic_open(path, "wb", overwrite=overwrite) as fh:
        fh.write(("\n".join(lines) + "\n").encode("utf-8"))
        write_delimited(fh, block, delimiter=" ")
        fh.write(b"**END\n")
    return path


# --- internals ------------------------------------------------------------------------


def _row(name: str, description: str, unit: str, value: str) -> str:
    """One fixed-column line: name (10), description (30), unit (10), value (10)."""
    name = f"{name:<10}" if len(name) < 10 else name + " "
    return f"{name}{description[:29]:<30}{unit:<10}{value:<10}"


def _tydex_name(name: str) -> str:
    if name in _TO_TYDEX:
        return _TO_TYDEX[name]
    if name.startswith("tydex_"):
        return name[6:].upper()
    return name.upper()


def _blocks(path: Path) -> dict[str, tuple[int, list[tuple[int, str]]]]:
    """Keyword → (line of the keyword, [(line, text), ...]) up to the MEASURDATA block."""
    blocks: dict[str, tuple[int, list[tuple[int, str]]]] = {}
    current: str | None = None
    with open(path, "rb") as fh:
        for number, raw in enumerate(fh, start=1):
            text = decode(raw).rstrip("\r\n")
            m = _KEYWORD.match(text.strip())
            if m:
                current = m.group(1).upper()
                blocks[current] = (number, [])
                if current == "MEASURDATA":
                    break
                continue
            if current is not None and text.strip():
                blocks[current][1].append((number, text))
    return blocks


def _header(block: tuple[int, list[tuple[int, str]]]) -> dict[str, str]:
    out = {}
    for _, text in block[1]:
        tokens = text.split()
        if not tokens or text.lstrip().startswith("!"):
            continue
        value = text[40:].strip() if len(text) > 40 else tokens[-1]
        out[tokens[0]] = value
    return out


def _constants(block: tuple[int, list[tuple[int, str]]], path: Path) -> dict[str, dict]:
    out: dict[str, dict] = {}
    for number, text in block[1]:
        if text.lstrip().startswith("!"):
            continue
        tokens = text.split()
        if len(tokens) < 2:
            continue
        name = tokens[0]
        try:
            value = float(tokens[-1])
        except ValueError:
            out[name] = {"value": tokens[-1], "unit": "", "si": None}
            continue
        unit = tokens[-2] if len(tokens) >= 3 and _is_unit(tokens[-2]) else "-"
        try:
            si = float(to_si(value, unit, _DIMENSION.get(name)))
        except TyrefitError as exc:
            raise exc.located(path=path, line=number, column=name) from None
        out[name] = {"value": value, "unit": unit, "si": si}
    return out


def _channel_specs(block: tuple[int, list[tuple[int, str]]], path: Path) -> list[dict]:
    specs = []
    for number, text in block[1]:
        if text.lstrip().startswith("!"):
            continue
        spec = _channel_tokens(text) or _channel_fixed(text)
        if spec is None:
            raise InputError(
                "cannot read this channel line", path=path, line=number,
                hint="expected: name, description, unit, factor[, offset, offset]")
        spec["line"] = number
        specs.append(spec)
    if not specs:
        raise InputError("the **MEASURCHANNELS block is empty", path=path, line=block[0])
    names = [s["name"] for s in specs]
    for spec in specs:
        if names.count(spec["name"]) > 1:
            raise InputError(f"channel '{spec['name']}' is listed twice", path=path,
                             line=spec["line"], column=spec["name"])
    return specs


def _channel_tokens(text: str) -> dict | None:
    """Name first, then the unit and the conversion numbers last: three numbers (factor,
    measurement offset, physical offset) or the factor alone."""
    tokens = text.split()
    for n_numbers in (3, 1):
        if len(tokens) < n_numbers + 2:
            continue
        try:
            numbers = [float(x) for x in tokens[-n_numbers:]]
        except ValueError:
            continue
        unit = tokens[-n_numbers - 1]
        if not _is_unit(unit):
            continue
        factor, off_m, off_p = (*numbers, 0.0, 0.0)[:3]
        return {"name": tokens[0], "unit": unit, "factor": factor,
                "offset_measured": off_m, "offset_physical": off_p}
    return None


def _channel_fixed(text: str) -> dict | None:
    if len(text) < 50:
        return None
    name, unit = text[:10].strip(), text[40:50].strip()
    numbers = text[50:].split()
    try:
        factor, off_m, off_p = (float(x) for x in ([*numbers, "0", "0"] if len(numbers) == 1
                                                   else numbers)[:3])
    except ValueError:
        return None
    if not name:
        return None
    return {"name": name, "unit": unit or "-", "factor": factor, "offset_measured": off_m,
            "offset_physical": off_p}


def _first_data_lines(path: Path, first_line: int, n: int = 200) -> list[str]:
    """Up to ``n`` non-blank lines of the **MEASURDATA block from its start."""
    out: list[str] = []
    with open(path, encoding="latin-1", newline=None) as fh:
        for number, text in enumerate(fh, start=1):
            if number < first_line or not text.strip():
                continue
            if text.lstrip().startswith("**") or len(out) == n:
                break
            out.append(text)
    return out


#: TYDEX axis-system suffixes other than W: C (wheel centre) and H (hub)
_OTHER_AXES = {"C": "C (wheel centre)", "H": "H (hub)"}
_FORCE_MOMENT = re.compile(r"^([FM][XYZ])([CH])$")


def _other_axis_channels(specs: list[dict], present: set[str]) -> str | None:
    """A note for forces and moments given in the C or H axis system but not in W.

    tyrefit reads W-axis (contact point) forces; converting C/H values needs the axis
    definitions and the loaded radius, which tyrefit does not guess.
    """
    found = []
    for spec in specs:
        m = _FORCE_MOMENT.match(spec["name"].upper())
        if m and CHANNELS[f"{m.group(1)}W"][0] not in present:
            found.append(f"{spec['name']} ({_OTHER_AXES[m.group(2)]} axes)")
    if not found:
        return None
    return ("forces/moments outside the W axis system kept as extras, not used as "
            f"fx/fy/fz/mx/my/mz: {', '.join(found)}; export W-axis channels (FXW, FYW, FZW, "
            "MXW, MYW, MZW) from the rig software")


def _is_unit(token: str) -> bool:
    try:
        get_unit(token)
    except TyrefitError:
        return False
    return True


def _constant_channels(constants: dict[str, dict], channels: list[SourceChannel],
                       n: int, notes: list[str]) -> list[SourceChannel]:
    present = {c.name for c in channels}
    out = []
    for key, info in constants.items():
        target = CHANNELS.get(_ALIASES.get(key.upper(), key.upper()))
        if target is None or target[0] in present or info["si"] is None:
            continue
        out.append(SourceChannel(source=key, name=target[0], unit=info["unit"],
                                 values=np.full(n, info["value"], dtype=np.float64)))
        notes.append(f"{target[0]} from the constant {key} = {info['value']:g} {info['unit']}")
    return out


def _convention(given: str | None, comments: str) -> tuple[str, str]:
    if given is not None:
        return convention_name(given), "given"
    declared, _ = declared_frame(comments)
    if declared:
        return convention_name(declared), "declared in **COMMENTS"
    return FRAME, "TYDEX W-axis"

"""Self-describing channel names: CSV/TSV headers that carry their units, and the names
the ``.mat`` reader accepts.

A header cell names a channel and its unit in one of three forms::

    Fy[N]     SA [deg]     FZ (kN)     alpha_deg     t[s]     V[km/h]     SL[-]

``Name_unit`` is read only when the part after the last underscore is a known unit and
the part before it a known name, so ``temp_surface`` stays a name. Units are any spelling
of :mod:`tyrefit.units` (``kN``, ``kph``, ``deg``, ``psi``, ``N-m``, ``deg C``, ...).

Names (:func:`resolve`), matched without regard to case except where noted:

==========  ======================================================  ==============
family      names                                                   convention
==========  ======================================================  ==============
glossary    :data:`tyrefit.conventions.GLOSSARY` (``fy``, ``Fy``,   ISO-W
            ``alpha``, ``temp_surface``; all-capital ``FY`` is
            taken as the alias below)
consortium  ET V N RL RE NFX NFY RST TSTI TSTC TSTO AMBTMP SR        SAE
            (:data:`tyrefit.io.ttc.CHANNELS`)
shared      FX FY FZ MX MY MZ SA SL IA P: consortium and MFeval     (either)
mfeval      PHIT VX                                                 ISO-W
tydex       RUNTIME LONGVEL SLIPANGL ... (:data:`tyrefit.io.tydex.   ISO-W
            CHANNELS`)
==========  ======================================================  ==============

Sign convention of a file (:func:`decide_convention`), unless ``--convention`` says:
SAE when it has consortium names and no ISO-W marker, ISO-W when it has ISO-W markers
(glossary names, not all in capitals, of channels whose sign differs between SAE and
ISO-W — ``fy``, ``Fz``, ``alpha``, ``mz``, ... — or MFeval-only or TYDEX names) and no
consortium name, ISO-W with a note when it has only names that mean the same in both
(``FX``, ``SA``, ``t``); both kinds of marker together are an error. Every assumption
is a note of the :class:`~tyrefit.io.measurement.Measurement` ("header units read:
Fy[N] -> fy N, ...").
Anything in doubt — an unknown name, an unknown unit, a cell without a unit, the same
channel twice — is an :class:`~tyrefit.errors.InputError` naming the column, with the
hint to describe the file in a mapping file instead.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

from tyrefit.conventions import GLOSSARY, convention_name, sign
from tyrefit.errors import InputError, TyrefitError, did_you_mean
from tyrefit.io import ttc, tydex
from tyrefit.io.measurement import Measurement, SourceChannel, build_measurement
from tyrefit.io.tabular import (
    check_readable,
    head_lines,
    locate_row,
    read_numeric_block,
    sniff_delimiter,
    split_cells,
)
from tyrefit.units import get_unit

#: MFeval input and output names (ISO-W, SI) → glossary name
MFEVAL = {"FX": "fx", "FY": "fy", "FZ": "fz", "MX": "mx", "MY": "my", "MZ": "mz",
          "SA": "alpha", "SL": "kappa", "IA": "gamma", "PHIT": "phit", "VX": "vx", "P": "p"}
#: TYDEX channel names → glossary name
TYDEX = {key: name for key, (name, _) in tydex.CHANNELS.items()}
#: consortium names MFeval does not use: they mark a consortium-style (SAE) file
CONSORTIUM_ONLY = frozenset(ttc.CHANNELS) - frozenset(MFEVAL)

MAPPING_HINT = "or describe the file in a mapping file (--format mapped --mapping FILE.toml)"
_BRACKETED = re.compile(r"^\s*(?P<name>[^\[\]()]+?)\s*(?:\[(?P<b>[^\]]*)\]|\((?P<p>[^)]*)\))"
                        r"\s*$")
_WHITESPACE_CELL = re.compile(r"[^\s\[(]+(?:\s*(?:\[[^\]]*\]|\([^)]*\)))?")


@dataclass(frozen=True)
class NamedChannel:
    """A header cell (or ``.mat`` variable) read as a channel name and unit.

    ``cell``: as written; ``written``: its name part; ``unit``: its unit part, None when
    the cell names none; ``name``: the glossary (or ``ttc_`` extra) name; ``family``:
    glossary, consortium, shared, mfeval or tydex (module docstring).
    """

    cell: str
    written: str
    unit: str | None
    name: str
    family: str


def resolve(written: str) -> tuple[str, str] | None:
    """The (glossary name, family) a channel name stands for, or None if unknown."""
    text = written.strip()
    if text in GLOSSARY or (text.lower() in GLOSSARY and not text.isupper()):
        return text.lower(), "glossary"
    key = text.upper()
    if key in MFEVAL:
        return MFEVAL[key], "shared" if key in ttc.CHANNELS else "mfeval"
    if key in ttc.CHANNELS:
        return ttc.CHANNELS[key][0], "consortium"
    if key in TYDEX:
        return TYDEX[key], "tydex"
    if text.lower() in GLOSSARY:
        return text.lower(), "glossary"
    return None


def parse_cell(cell: str) -> NamedChannel | None:
    """Read ``cell`` as ``Name[unit]``, ``Name (unit)``, ``Name_unit`` or a bare name;
    None when its name is not known. An unknown unit in brackets is kept (and refused
    later, naming the column)."""
    m = _BRACKETED.match(cell)
    if m:
        written = m.group("name")
        unit = (m.group("b") if m.group("b") is not None else m.group("p")).strip()
        found = resolve(written)
        return None if found is None else NamedChannel(cell, written, unit, *found)
    found = resolve(cell)
    if found is not None:
        return NamedChannel(cell, cell.strip(), None, *found)
    head, sep, tail = cell.strip().rpartition("_")
    if sep and head and tail and _is_unit(tail):
        found = resolve(head)
        if found is not None:
            return NamedChannel(cell, head, tail, *found)
    return None


def header_cells(line: str) -> list[str]:
    """The cells of a header line (tab, comma or semicolon delimited, or blanks, where
    ``FZ (kN)`` stays one cell)."""
    delimiter = sniff_delimiter(line)
    if delimiter is not None:
        return split_cells(line, delimiter)
    return [c.strip() for c in _WHITESPACE_CELL.findall(line.strip())]


def self_describing(cells: list[str]) -> list[str]:
    """The cells that name a known channel and a unit, when they are at least two and at
    least half of ``cells`` (the test :func:`detect_format` uses); else []. A bracketed
    unit counts even when unknown, so the reader can name it."""
    found = [cell for cell in cells if (parsed := parse_cell(cell)) is not None
             and parsed.unit is not None]
    return found if len(found) >= max(2, (len(cells) + 1) // 2) else []


def sniff_header(path: Path, head: bytes, suffixes: tuple[str, ...]) -> str | None:
    """Why ``path`` is a CSV whose header cells carry their units, None if it is not."""
    lines = head_lines(head, 8)
    described = self_describing(header_cells(lines[0])) if lines else []
    if not described:
        return None
    return (f"header cells name their units ({', '.join(described[:4])}"
            f"{', ...' if len(described) > 4 else ''})")


def decide_convention(channels: list[NamedChannel], *, path: Path | None,
                      notes: list[str]) -> tuple[str, str]:
    """The sign convention the names imply → (convention, origin); see the module
    docstring. Appends a note saying why; raises when the names contradict each other."""
    consortium = [c.written for c in channels if c.family == "consortium"]
    iso = [c.written for c in channels if c.family in ("mfeval", "tydex")
           or (c.family == "glossary" and sign("SAE", c.name) == -1
               and not c.written.isupper())]
    if consortium and iso:
        raise InputError(
            f"the names mix the consortium layout ({', '.join(consortium[:3])}: SAE) and "
            f"glossary, MFeval or TYDEX names ({', '.join(iso[:3])}: ISO-W)",
            path=path, column=iso[0],
            hint="pass --convention SAE or --convention ISO-W to say which signs the file "
            "uses, " + MAPPING_HINT)
    if consortium:
        notes.append(f"sign convention SAE: consortium names ({', '.join(consortium[:4])})"
                     "; pass --convention to override")
        return "SAE", "from the consortium names"
    if iso:
        notes.append(f"sign convention ISO-W: glossary/MFeval/TYDEX names "
                     f"({', '.join(iso[:4])}); pass --convention to override")
        return "ISO-W", "from the channel names"
    notes.append("sign convention ISO-W: no name tells SAE from ISO-W (consortium files "
                 "have ET, V, SR; pass --convention SAE for their signs)")
    return "ISO-W", "default of self-describing names"


def read_header_csv(path: Path, *, convention: str | None = None,
                    side: str | None = None) -> Measurement:
    """Read a CSV/TSV whose first line names every channel with its unit (module
    docstring) into the native frame."""
    head = check_readable(path)
    line = head_lines(head, 1)[0]
    delimiter = sniff_delimiter(line)
    cells = header_cells(line)
    channels = [_channel(cell, path) for cell in cells]
    for i, cell in enumerate(cells):
        if cell in cells[:i]:
            raise InputError(f"column '{cell}' appears twice in the header", path=path,
                             line=1, column=cell, hint=MAPPING_HINT)
    notes = ["header units read: " + ", ".join(
        f"{c.cell} -> {c.name} {c.unit or '-'}" for c in channels)]
    table = read_numeric_block(path, cells, first_line=2, delimiter=delimiter)
    notes.extend(table.notes)
    if convention is not None:
        conv, origin = convention_name(convention), "given"
    else:
        conv, origin = decide_convention(channels, path=path, notes=notes)
    sources = [SourceChannel(source=c.cell, name=c.name, unit=str(c.unit),
                             values=table.columns[c.cell], line=1) for c in channels]
    if not any(s.name == "kappa" for s in sources):
        sources = ttc.slip_channels(sources, notes, path)
    consortium = any(c.family == "consortium" for c in channels)
    return build_measurement(
        sources, path=path, fmt="header", convention=conv, convention_origin=origin,
        side=side, notes=notes, metadata=dict(ttc.LAYOUT_METADATA) if consortium else {},
        line_of=lambda row: locate_row(path, 2, row))


# --- internals ------------------------------------------------------------------------


def _is_unit(text: str) -> bool:
    try:
        get_unit(text)
    except TyrefitError:
        return False
    return True


def _channel(cell: str, path: Path) -> NamedChannel:
    parsed = parse_cell(cell)
    if parsed is None:
        name = _BRACKETED.match(cell)
        written = name.group("name") if name else cell
        suggestion = did_you_mean(written, [*GLOSSARY, *ttc.CHANNELS, *MFEVAL, *TYDEX])
        raise InputError(
            f"'{written}' is not a glossary name or a known consortium, MFeval or TYDEX "
            "name", path=path, line=1, column=cell,
            hint=(suggestion + "; " if suggestion else "") + "rename the column, "
            + MAPPING_HINT)
    if parsed.unit is None:
        raise InputError(
            f"the header cell names no unit for '{parsed.name}'", path=path, line=1,
            column=cell, hint=f"write it as {cell}[{GLOSSARY[parsed.name].unit}] (or the "
            f"unit it is in), {MAPPING_HINT}" if parsed.name in GLOSSARY else MAPPING_HINT)
    try:
        get_unit(parsed.unit)
    except TyrefitError as exc:
        raise InputError(exc.message, path=path, line=1, column=cell,
                         hint=(exc.hint + "; " if exc.hint else "") + MAPPING_HINT) from None
    return parsed

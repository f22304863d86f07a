"""TTC-like flat-track files: the layout of the flat-track consortium test data.

Layout: optional title lines, a line of channel names, a line of units, then one row
per sample (tab-separated in the originals; commas and blanks are read too)::

    Run 12 ... (title)
    ET   V    N    SA   IA   RL   RE   P    FX   FY   FZ   MX   MZ   NFX  NFY  ... SR   SL
    s    kph  rpm  deg  deg  cm   cm   kPa  N    N    N    N-m  N-m  none none ... none none
    ...

Sign convention: SAE (z down, so FZ < 0 for a loaded tyre) unless ``--convention`` says
otherwise or a tyrefit-written title line declares one. Slip: ``kappa`` is taken from SL,
the slip ratio from the effective rolling radius (``rigs.md`` §4, ``mf_fitting.md`` §4);
SR, the practical slip ratio from the loaded radius, is kept as ``sr``. Without SL,
``kappa = (1 + SR)·RE/RL − 1`` when SR, RE and RL are present (rigs.md §4), otherwise
``kappa`` is left out and the notes say why.

Channels and where they go (``CHANNELS``; TTC unit = the layout's unit, used with a note
only when a units cell is empty):

=======  ==============  ========  ===========================================
TTC      tyrefit         TTC unit  meaning
=======  ==============  ========  ===========================================
ET       t               s         elapsed time
V        vx              kph       road (belt) speed
N        omega           rpm       wheel spin
SA       alpha           deg       slip angle
IA       gamma           deg       inclination angle
RL, RE   rl, re          cm        loaded / effective rolling radius
P        p               kPa       inflation pressure
FX..MZ   fx fy fz mx mz  N, N-m    forces and moments (MY → my if present)
NFX/NFY  ttc_nfx/nfy     none      normalised forces (kept)
RST      ttc_rst         deg C     road surface temperature
TSTC     temp_surface    deg C     tread surface temperature, centre
TSTI/O   ttc_tsti/tsto   deg C     tread surface temperature, inboard / outboard
AMBTMP   temp_ambient    deg C     ambient temperature
SR       sr              none      slip ratio from the loaded radius
SL       kappa           none      slip ratio from the effective radius
=======  ==============  ========  ===========================================

Other channels whose lower-case name is a glossary name map to it; any other channel is
kept as ``ttc_<name>`` and listed in the notes. Moments are taken at the contact centre
(SAE tire axis system).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np
import pandas as pd

from tyrefit._version import __version__
from tyrefit.conventions import GLOSSARY, convention_name
from tyrefit.errors import InputError, OutputError, did_you_mean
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
    head_lines,
    locate_row,
    read_numeric_block,
    sniff_delimiter,
    split_cells,
    write_delimited,
)
from tyrefit.units import get_unit, to_si

#: TTC channel → (tyrefit channel, unit of the TTC layout)
CHANNELS: dict[str, tuple[str, str]] = {
    "ET": ("t", "s"), "V": ("vx", "kph"), "N": ("omega", "rpm"), "SA": ("alpha", "deg"),
    "IA": ("gamma", "deg"), "RL": ("rl", "cm"), "RE": ("re", "cm"), "P": ("p", "kPa"),
    "FX": ("fx", "N"), "FY": ("fy", "N"), "FZ": ("fz", "N"), "MX": ("mx", "N-m"),
    "MY": ("my", "N-m"), "MZ": ("mz", "N-m"), "NFX": ("ttc_nfx", "none"),
    "NFY": ("ttc_nfy", "none"), "RST": ("ttc_rst", "deg C"), "TSTI": ("ttc_tsti", "deg C"),
    "TSTC": ("temp_surface", "deg C"), "TSTO": ("ttc_tsto", "deg C"),
    "AMBTMP": ("temp_ambient", "deg C"), "SR": ("sr", "none"), "SL": ("kappa", "none"),
}
_TO_TTC = {name: ttc for ttc, (name, _) in CHANNELS.items()}
#: channel names that mark a TTC channel line (at least three must be present)
MARKERS = frozenset({"ET", "SA", "IA", "FX", "FY", "FZ", "MZ", "SR", "SL", "RL", "RE"})
#: lines searched for the channel line (title lines above it are kept as the title)
SEARCH_LINES = 8
DEFAULT_CONVENTION = "SAE"
#: what the layout says about the run (also used by the .mat and header-CSV readers)
LAYOUT_METADATA = {
    "slip_definition": "kappa = (omega*R_e - V_x)/|V_x| from SL (effective rolling "
                       "radius); sr from the loaded radius",
    "moment_reference": "contact",
}


def find_channel_line(lines: list[str]) -> tuple[int, list[str]] | None:
    """Index and cells of the TTC channel line among the first :data:`SEARCH_LINES` lines.

    The channel line is the line with the most TTC channel names (at least three), so a
    title such as "SA sweep at three FZ and IA" does not pass for it; title lines may be
    missing or several. The channel names are upper case in the layout; lower-case
    glossary headers (native CSV) do not match.
    """
    best: tuple[int, int, list[str]] | None = None
    for index, line in enumerate(lines[:SEARCH_LINES]):
        cells = split_cells(line, sniff_delimiter(line))
        found = len(MARKERS.intersection(cells))
        if found >= 3 and (best is None or found > best[0]):
            best = (found, index, cells)
    return None if best is None else (best[1], best[2])


def sniff_ttc(path: Path, head: bytes, suffixes: tuple[str, ...]) -> str | None:
    """Why ``path`` is a TTC-like file (a line of TTC channel names), None if not."""
    located = find_channel_line(head_lines(head, 8))
    if located is None:
        return None
    index, names = located
    return (f"line {index + 1} holds TTC channel names "
            f"({', '.join(names[:6])}{', ...' if len(names) > 6 else ''})")


def read_ttc(path: Path, *, convention: str | None = None,
             side: str | None = None) -> Measurement:
    """Read a TTC-like file into the native frame (see the module docstring)."""
    head = check_readable(path)
    lines = head_lines(head, SEARCH_LINES + 1)
    located = find_channel_line(lines)
    if located is None:
        raise InputError(
            f"no TTC channel line (ET, SA, FZ, ...) in the first {SEARCH_LINES} lines",
            path=path,
            hint="TTC-like files have a title line, a channel line and a units line")
    index, names = located
    channel_line = index + 1
    if len(set(names)) != len(names):
        dup = next(n for n in names if names.count(n) > 1)
        raise InputError(f"channel '{dup}' appears twice", path=path, line=channel_line,
                         column=dup)
    delimiter = sniff_delimiter(lines[index])
    if len(lines) <= index + 1 or _is_numeric_line(lines[index + 1], delimiter):
        raise InputError(
            "no units line after the channel line", path=path, line=channel_line + 1,
            hint="TTC-like files carry a units line (s, kph, deg, N, ...) under the channel "
            "names; add it, or describe the units in a mapping file (--format mapped)")
    units = _units_cells(lines[index + 1], delimiter, len(names))
    notes: list[str] = []
    title = " ".join(lines[:index]).strip()
    table = read_numeric_block(path, names, first_line=channel_line + 2, delimiter=delimiter)
    notes.extend(table.notes)
    channels = _source_channels(names, units, table.columns, notes, path, channel_line + 1)
    conv, origin = _convention(convention, title)
    side = side if side is not None else declared_frame(title)[1]
    metadata = {"title": title, **LAYOUT_METADATA}
    first = channel_line + 2
    return build_measurement(
        channels, path=path, fmt="ttc", convention=conv, convention_origin=origin,
        side=side, notes=notes, metadata=metadata,
        line_of=lambda row: locate_row(path, first, row))


def write_ttc(
    path: str | Path,
    measurement: Measurement,
    *,
    convention: str = DEFAULT_CONVENTION,
    units: Mapping[str, str] | None = None,
    side: str | None = None,
    precision: int | None = None,
    overwrite: bool = False,
) -> Path:
    """Write ``measurement`` in the TTC-like layout (title, channel and units lines).

    ``units`` maps glossary names (or TTC names) to output units; the default is the TTC
    layout's unit for each channel (SI for channels the layout does not have). The title
    line records the convention and side so tyrefit reads the file back exactly.
    """
    path = Path(path)
    conv = convention_name(convention)
    wanted = output_units(units or {})
    columns = export_columns(measurement, convention=conv, side=side, units=wanted,
                             precision=precision)
    order = sorted(columns, key=ttc_order)
    names = [ttc_name(n) for n in order]
    header = [
        f"tyrefit {__version__} TTC-like layout | convention: {conv} | side: "
        f"{(side or 'left').lower()} | source: "
        f"{measurement.source.name if measurement.source else 'memory'}",
        "\t".join(names),
        "\t".join(unit_cell(columns[n][0]) for n in order),
    ]
    block = pd.DataFrame({name: columns[name][1] for name in order}, copy=False)
    with atomic_open(path, "wb", overwrite=overwrite) as fh:
        fh.write(("\n".join(header) + "\n").encode("utf-8"))
        write_delimited(fh, block, delimiter="\t")
    return path


# --- internals ------------------------------------------------------------------------


def _is_numeric_line(line: str, delimiter: str | None) -> bool:
    cells = [c for c in split_cells(line, delimiter) if c]
    numeric = 0
    for c in cells:
        try:
            float(c)
            numeric += 1
        except ValueError:
            pass
    return bool(cells) and numeric > len(cells) / 2


def _units_cells(line: str, delimiter: str | None, n: int) -> list[str]:
    cells = split_cells(line, delimiter)
    return cells + [""] * (n - len(cells))


def _source_channels(names: list[str], units: list[str], columns: dict[str, np.ndarray],
                     notes: list[str], path: Path, units_line: int) -> list[SourceChannel]:
    out: list[SourceChannel] = []
    kept_extra: list[str] = []
    for source, unit in zip(names, units, strict=False):
        key = source.upper()
        if key in CHANNELS:
            name, layout_unit = CHANNELS[key]
        elif source.lower() in GLOSSARY:
            name, layout_unit = source.lower(), ""
        else:
            name, layout_unit = extra_name("ttc_", source), ""
            kept_extra.append(f"{source} → {name}")
        if not unit:
            if not layout_unit:
                raise InputError(
                    f"the units cell of '{source}' is empty", path=path, line=units_line,
                    column=source, hint="write the unit in the units line (use 'none' for "
                    "ratios), or describe the file in a mapping file")
            unit = layout_unit
            notes.append(f"units cell of {source} is empty: took '{layout_unit}', the TTC "
                         "layout unit of that channel")
        out.append(SourceChannel(source=source, name=name, unit=unit,
                                 values=columns[source], line=units_line))
    if kept_extra:
        notes.append("channels without a glossary entry kept: " + ", ".join(kept_extra))
    return slip_channels(out, notes, path)


def slip_channels(channels: list[SourceChannel], notes: list[str],
                  path: Path) -> list[SourceChannel]:
    """``channels`` with ``kappa`` taken from SL, else derived from SR, RE and RL (see the
    module docstring); the notes say which."""
    by_name = {c.name: c for c in channels}
    if "kappa" in by_name:
        notes.append(f"kappa from {by_name['kappa'].source} (effective-radius slip)"
                     + (f"; {by_name['sr'].source} kept as sr" if "sr" in by_name else ""))
        return channels
    if {"sr", "re", "rl"} <= by_name.keys():
        sr, re_, rl = by_name["sr"], by_name["re"], by_name["rl"]
        try:
            ratio = to_si(re_.values, re_.unit, "length") / to_si(rl.values, rl.unit,
                                                                  "length")
            slip = to_si(sr.values, sr.unit, "dimensionless")
        except InputError as exc:
            raise exc.located(path=path) from None
        with np.errstate(divide="ignore", invalid="ignore"):
            kappa = (1.0 + slip) * ratio - 1.0  # rigs.md §4, NaN where RL = 0
        kappa = np.where(np.isfinite(kappa), kappa, np.nan)
        notes.append(f"no SL channel: kappa = (1 + {sr.source})·{re_.source}/{rl.source} − 1 "
                     "(slip ratio converted from the loaded to the effective radius)")
        return [*channels, SourceChannel(source=f"(1+{sr.source})*{re_.source}/{rl.source}-1",
                                         name="kappa", unit="-", values=kappa)]
    if "sr" in by_name:
        notes.append(f"no SL channel and no RE/RL to convert {by_name['sr'].source}: kappa "
                     "is left out (SR uses the loaded radius and is offset at free rolling)")
    return channels


def _convention(given: str | None, title: str) -> tuple[str, str]:
    if given is not None:
        return convention_name(given), "given"
    declared, _ = declared_frame(title)
    if declared:
        return convention_name(declared), "declared in the title line"
    return DEFAULT_CONVENTION, "TTC layout default"


def output_units(units: Mapping[str, str]) -> dict[str, str]:
    """Glossary name → output unit: the TTC layout units, overridden by ``units`` (keyed
    by glossary or TTC names)."""
    wanted = {name: unit for name, unit in CHANNELS.values()}
    for key, unit in units.items():
        name = CHANNELS[key.upper()][0] if key.upper() in CHANNELS else key
        if name not in GLOSSARY and not name.startswith("ttc_"):
            raise OutputError(f"unknown channel '{key}' in the output units",
                              hint=did_you_mean(key, [*GLOSSARY, *CHANNELS]))
        get_unit(unit)
        wanted[name] = unit
    return wanted


_ORDER = {name: i for i, (name, _) in enumerate(CHANNELS.values())}


def ttc_order(name: str) -> tuple[int, str]:
    """Sort key putting glossary names in the order of the TTC channel table."""
    return (_ORDER.get(name, len(_ORDER)), name)


def ttc_name(name: str) -> str:
    """The TTC channel name written for glossary (or ``ttc_``-prefixed) name ``name``."""
    if name in _TO_TTC:
        return _TO_TTC[name]
    if name.startswith("ttc_"):
        return name[4:].upper()
    return name.upper()


def unit_cell(unit: str) -> str:
    """The unit as the layout writes it (``none`` for ratios)."""
    return "none" if unit in ("", "-") else unit

"""The measurement formats as one table, and the dispatch driven by it.

One :class:`Format` row per layout (``name``, ``aliases``, read function, write function
or None, sniffers, suffixes); :func:`read_measurements`, :func:`write_measurements` and
:func:`detect_format` only walk :data:`TABLE`. A new format is one reader module (which
imports only :mod:`tyrefit.io.measurement` and the other bottom modules) plus one row.

========  ==============================================================================
native    tyrefit's own CSV (+ ``<file>.meta.json`` sidecar) or Parquet (metadata inside)
ttc       flat-track consortium layout: title line, channel line, units line, data (SAE)
tydex     TYDEX 1.3 ``.tdx``: ``**HEADER``, ``**CONSTANTS``, ``**MEASURCHANNELS``, ...
mat       MATLAB ``.mat`` (v5; v7.3 with h5py): one array per channel (:mod:`tyrefit.io.mat`)
header    CSV/TSV whose header cells carry their units, ``Fy[N]``, ``FZ (kN)``,
          ``alpha_deg`` (:mod:`tyrefit.io.headers`)
mapped    any other CSV, described by a TOML mapping file (:mod:`tyrefit.io.mapping`)
========  ==============================================================================

Detection runs the sniffers of every row in the order of their ``rank`` (MATLAB
signature or suffix, Parquet, TYDEX keywords, unit-carrying header cells, glossary
header, TTC channel line); the first that recognises the file decides and gives the
reason shown to the user.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, Protocol

import pandas as pd

from tyrefit.conventions import FRAME, convention_name
from tyrefit.errors import InputError, OutputError, did_you_mean
from tyrefit.io import headers, mat, native, ttc, tydex
from tyrefit.io.mapping import read_mapped
from tyrefit.io.measurement import Measurement, as_measurement
from tyrefit.io.tabular import check_readable

#: a sniffer: (path, first bytes, the format's suffixes) → reason, or None if not this format
SniffTest = Callable[[Path, bytes, tuple[str, ...]], str | None]


class Reader(Protocol):
    """Read ``path`` into the native frame."""

    def __call__(self, path: Path, *, convention: str | None, side: str | None,
                 mapping: Path | None) -> Measurement: ...


class Writer(Protocol):
    """Write ``measurement`` to ``path`` atomically → the path written."""

    def __call__(self, path: str | Path, measurement: Measurement, *, convention: str,
                 units: Mapping[str, str] | None, side: str | None, precision: int | None,
                 overwrite: bool) -> Path: ...


@dataclass(frozen=True)
class Sniffer:
    """One detection test of a format; lower ``rank`` runs first."""

    rank: int
    test: SniffTest


@dataclass(frozen=True)
class Format:
    """One measurement layout.

    ``read``: the reader; ``write``: the writer (None: read only), called with the sign
    convention ``write_convention`` unless the caller gives one; ``sniff``: its detection
    tests; ``aliases``: other names accepted for ``name``; ``suffixes``: file suffixes
    that by themselves name the format (the sniffers test them); ``needs_mapping``: the
    reader needs a mapping file (and a mapping file means this format).
    """

    name: str
    read: Reader
    write: Writer | None = None
    write_convention: str = FRAME
    sniff: tuple[Sniffer, ...] = ()
    aliases: tuple[str, ...] = ()
    suffixes: tuple[str, ...] = ()
    needs_mapping: bool = False


def _reader(read: Callable[..., Measurement]) -> Reader:
    """A reader that takes no mapping file, in the table's call form."""
    def call(path: Path, *, convention: str | None, side: str | None,
             mapping: Path | None) -> Measurement:
        return read(path, convention=convention, side=side)
    return call


def _read_mapped(path: Path, *, convention: str | None, side: str | None,
                 mapping: Path | None) -> Measurement:
    if mapping is None:
        raise InputError("--format mapped needs a mapping file",
                         hint="pass --mapping FILE.toml (see 'tyrefit convert --help')")
    return read_mapped(path, mapping, convention=convention, side=side)


def _write_native(path: str | Path, measurement: Measurement, *, convention: str,
                  units: Mapping[str, str] | None, side: str | None, precision: int | None,
                  overwrite: bool) -> Path:
    """Native files are ISO-W, SI, full precision: anything else is refused."""
    if convention_name(convention) != FRAME:
        raise OutputError(
            f"native files are always {FRAME}; cannot write them in {convention}",
            hint="write --to ttc or --to tydex for another sign convention")
    if units or precision is not None:
        raise OutputError("native files are always SI at full precision",
                          hint="write --to ttc or --to tydex for other units or a "
                          "reduced precision")
    return native.write_native(path, measurement, overwrite=overwrite)


TABLE: tuple[Format, ...] = (
    Format("native", _reader(native.read_native), _write_native, FRAME,
           (Sniffer(20, native.sniff_parquet), Sniffer(50, native.sniff_native_csv)),
           aliases=("csv", "parquet"), suffixes=native.PARQUET_SUFFIXES),
    Format("ttc", _reader(ttc.read_ttc), ttc.write_ttc, ttc.DEFAULT_CONVENTION,
           (Sniffer(60, ttc.sniff_ttc),), aliases=("calspan",)),
    Format("tydex", _reader(tydex.read_tydex), tydex.write_tydex, FRAME,
           (Sniffer(30, tydex.sniff_tydex),), aliases=("tdx",), suffixes=(".tdx",)),
    Format("mat", _reader(mat.read_mat), mat.write_mat, ttc.DEFAULT_CONVENTION,
           (Sniffer(10, mat.sniff_mat),), aliases=("matlab",), suffixes=(".mat",)),
    Format("header", _reader(headers.read_header_csv), None,
           sniff=(Sniffer(40, headers.sniff_header),), aliases=("units",)),
    Format("mapped", _read_mapped, None, aliases=("map",), needs_mapping=True),
)

#: the layouts tyrefit reads, and those it writes
FORMATS = tuple(f.name for f in TABLE)
WRITE_FORMATS = tuple(f.name for f in TABLE if f.write is not None)

_BY_NAME = {key: f for f in TABLE for key in (f.name, *f.aliases)}
_SNIFFERS = sorted(((s.rank, s.test, f) for f in TABLE for s in f.sniff),
                   key=lambda item: item[0])
_MAPPED = next(f for f in TABLE if f.needs_mapping)


def read_measurements(
    path: str | Path,
    *,
    format: str | None = None,
    mapping: str | Path | None = None,
    convention: str | None = None,
    side: str | None = None,
) -> Measurement:
    """Read any supported measurement file into the native frame.

    ``format``: one of :data:`FORMATS`, or None to detect it (the detection and its
    reason are the first note). ``mapping``: a TOML mapping file (implies ``mapped``).
    ``convention``: the sign convention of the file, overriding what the layout or the
    file declares. ``side``: ``"left"`` or ``"right"`` tyre (right tyres are mirrored
    to the left, the frame of ``.tir`` files).
    """
    path = Path(path)
    head = sniff(path)
    if format is not None:
        fmt = _format(format)
        if fmt.needs_mapping and mapping is None:
            raise InputError(f"--format {fmt.name} needs a mapping file",
                             hint="pass --mapping FILE.toml (see 'tyrefit convert --help')")
        if mapping is not None and not fmt.needs_mapping:
            raise InputError(f"a mapping file only goes with --format {_MAPPED.name}, "
                             f"not {fmt.name}")
        first = f"format {fmt.name} (given)"
    elif mapping is not None:
        fmt, first = _MAPPED, f"format {_MAPPED.name} (a mapping file was given)"
    else:
        name, reason = detect_format(path, head)
        fmt, first = _BY_NAME[name], f"format {name} detected: {reason}"
    if convention is not None:
        convention = convention_name(convention)
    measurement = fmt.read(path, convention=convention, side=side,
                           mapping=None if mapping is None else Path(mapping))
    return replace(measurement, notes=[first, *measurement.notes])


def detect_format(path: Path, head: bytes | None = None) -> tuple[str, str]:
    """Guess the layout of ``path`` → (format, reason). Raise if nothing fits."""
    head = sniff(path) if head is None else head
    for _, test, fmt in _SNIFFERS:
        reason = test(path, head, fmt.suffixes)
        if reason is not None:
            return fmt.name, reason
    raise InputError(
        "cannot tell the layout of this file", path=path, line=1,
        hint="tyrefit detects native CSV/Parquet, TTC-like files (title, channel and units "
        "lines), TYDEX .tdx, MATLAB .mat and CSVs whose header cells carry units (Fy[N], "
        "FZ (kN), alpha_deg); for any other CSV write a mapping file and pass "
        "--format mapped --mapping FILE.toml")


def sniff(path: Path) -> bytes:
    """The first bytes of ``path``: MATLAB files as they are, any other file through
    :func:`tyrefit.io.tabular.check_readable` (missing, empty and binary files raise)."""
    head = mat.read_head(path)
    return check_readable(path) if head is None else head


def _format(name: str) -> Format:
    key = name.strip().lower()
    if key not in _BY_NAME:
        raise InputError(f"unknown measurement format '{name}'",
                         hint=did_you_mean(name, FORMATS) or "use " + ", ".join(FORMATS))
    return _BY_NAME[key]


def write_measurements(
    path: str | Path,
    measurement_or_frame: Measurement | pd.DataFrame,
    *,
    to: str = "native",
    convention: str | None = None,
    metadata: Mapping[str, Any] | None = None,
    overwrite: bool = False,
    units: Mapping[str, str] | None = None,
    side: str | None = None,
    precision: int | None = None,
) -> Path:
    """Write a measurement in layout ``to`` (one of :data:`WRITE_FORMATS`), atomically.

    ``convention``: sign convention of the output (default: the layout's own: native and
    TYDEX ISO-W, TTC and mat SAE; native accepts only ISO-W). ``units``: channel → unit
    of the output (TTC, TYDEX and mat; default their lab units; mat takes the TTC ones).
    ``metadata`` is merged over the measurement's own. ``side="right"`` mirrors the data
    to a right-side tyre. ``precision``: significant digits of the numbers in TTC, TYDEX
    and mat files, like a lab logger (default: all, so the file reads back exactly).
    Native CSV gets a ``<file>.meta.json`` sidecar; Parquet keeps the metadata inside.
    """
    measurement = as_measurement(measurement_or_frame)
    if metadata:
        measurement = replace(measurement, metadata={**measurement.metadata, **metadata})
    target = _BY_NAME.get(to.strip().lower())
    if target is None or target.write is None:
        raise OutputError(f"cannot write layout '{to}'",
                          hint=did_you_mean(to, WRITE_FORMATS)
                          or "use " + ", ".join(WRITE_FORMATS))
    return target.write(path, measurement, convention=convention or target.write_convention,
                        units=units, side=side, precision=precision, overwrite=overwrite)

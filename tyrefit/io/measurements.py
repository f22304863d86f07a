"""Measurements: the native frame every importer produces, format detection and dispatch.

A :class:`Measurement` holds a time series (or a table of points) in the internal frame
(ISO-W, SI, radians; column names from :data:`tyrefit.conventions.GLOSSARY`), the
metadata known about it, and the notes of everything the importer did to get there
("FZ negated (SAE → ISO-W)", "V converted kph → m/s", "kappa from SL").

Supported layouts (``format``):

========  ==============================================================================
native    tyrefit's own CSV (+ ``<file>.meta.json`` sidecar) or Parquet (metadata inside)
ttc       flat-track consortium layout: title line, channel line, units line, data (SAE)
tydex     TYDEX 1.3 ``.tdx``: ``**HEADER``, ``**CONSTANTS``, ``**MEASURCHANNELS``, ...
mat       MATLAB ``.mat`` (v5; v7.3 with h5py): one array per channel (:mod:`tyrefit.io.mat`)
header    CSV/TSV whose header cells carry their units, ``Fy[N]``, ``FZ (kN)``,
          ``alpha_deg`` (:mod:`tyrefit.io.headers`)
mapped    any other CSV, described by a TOML mapping file (:mod:`tyrefit.io.mapping`)
========  ==============================================================================

Every reader goes through :func:`build_measurement`, which converts units (from the
file or the mapping, never guessed), runs the plausibility checks of
:func:`check_plausibility` (naming the first implausible line), converts signs with
:func:`tyrefit.conventions.to_internal`, checks that the lateral force opposes the slip
angle (:func:`check_lateral_sign`) and checks the time channel.
"""

from __future__ import annotations

import json
import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from tyrefit import __version__
from tyrefit.conventions import (
    FRAME,
    GLOSSARY,
    convention_name,
    from_internal,
    sign,
    to_internal,
)
from tyrefit.errors import InputError, OutputError, TyrefitError, did_you_mean
from tyrefit.io.tabular import check_readable, head_lines, sniff_delimiter, split_cells
from tyrefit.units import SI_SYMBOL, from_si, get_unit

FORMATS = ("native", "ttc", "tydex", "mat", "header", "mapped")
WRITE_FORMATS = ("native", "ttc", "tydex", "mat")

#: prefixes of channels kept from a source file that have no glossary entry
EXTRA_PREFIXES = ("ttc_", "tydex_", "x_")
#: bookkeeping columns added by :mod:`tyrefit.conditioning`
CONDITIONING_COLUMNS = {"segment": "-", "segment_class": "", "pass": "-", "n_avg": "-"}

_PARQUET_HINT = "pip install tyrefit[parquet]"


@dataclass(frozen=True)
class Measurement:
    """Measured channels in the native frame (ISO-W, SI, radians, glossary names).

    ``data``: one row per sample. ``metadata``: what is known about the run (model, rig,
    programme, tyre file hash, ``source_convention``, ``source_units``, tyrefit version,
    ``nominal`` values such as FNOMIN / UNLOADED_RADIUS / NOMPRES / LONGVL,
    ``moment_reference`` "contact" or "wheel_centre", ``slip_definition``).
    ``source``: the file read (None if built in memory). ``format``: the layout read.
    ``notes``: what the importer did, in order.
    """

    data: pd.DataFrame
    metadata: dict[str, Any] = field(default_factory=dict)
    source: Path | None = None
    format: str = "native"
    notes: list[str] = field(default_factory=list)

    def __len__(self) -> int:
        return int(self.data.shape[0])

    @property
    def channels(self) -> list[str]:
        """Column names of ``data``."""
        return [str(c) for c in self.data.columns]

    def has(self, *names: str) -> bool:
        """True if every channel in ``names`` is present and not all-NaN."""
        for name in names:
            if name not in self.data.columns:
                return False
            column = self.data[name]
            if column.dtype.kind == "f" and not np.isfinite(column.to_numpy()).any():
                return False
        return True

    def unit(self, name: str) -> str:
        """The SI unit of channel ``name`` in ``data``."""
        return channel_unit(name, self.metadata)

    def with_data(self, data: pd.DataFrame, note: str | None = None) -> Measurement:
        """A copy with new ``data`` (and one more note)."""
        notes = [*self.notes, note] if note else list(self.notes)
        return replace(self, data=data, notes=notes)


@dataclass(frozen=True)
class SourceChannel:
    """One column as found in a source file, before conversion.

    ``source``: its name in the file; ``name``: the glossary (or prefixed extra) name it
    maps to; ``unit``: the declared unit; ``invert``: an extra sign flip asked for by a
    mapping file; ``line``: the file line that declares the unit (for error messages).
    """

    source: str
    name: str
    unit: str
    values: np.ndarray
    invert: bool = False
    line: int | None = None


def channel_unit(name: str, metadata: Mapping[str, Any] | None = None) -> str:
    """SI unit of a channel: glossary entry, conditioning column or recorded extra."""
    if name in GLOSSARY:
        return GLOSSARY[name].unit
    if name in CONDITIONING_COLUMNS:
        return CONDITIONING_COLUMNS[name]
    units = (metadata or {}).get("channel_units", {})
    return str(units.get(name, "-"))


def is_known_column(name: str) -> bool:
    """Glossary names, prefixed extras and conditioning bookkeeping columns."""
    return (name in GLOSSARY or name in CONDITIONING_COLUMNS
            or name.startswith(EXTRA_PREFIXES))


# ======================================================================================
# reading
# ======================================================================================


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
        fmt = _format_name(format)
        if fmt == "mapped" and mapping is None:
            raise InputError("--format mapped needs a mapping file",
                             hint="pass --mapping FILE.toml (see 'tyrefit convert --help')")
        if mapping is not None and fmt != "mapped":
            raise InputError(f"a mapping file only goes with --format mapped, not {fmt}")
        first = f"format {fmt} (given)"
    elif mapping is not None:
        fmt, first = "mapped", "format mapped (a mapping file was given)"
    else:
        fmt, reason = detect_format(path, head)
        first = f"format {fmt} detected: {reason}"
    if convention is not None:
        convention = convention_name(convention)
    if fmt == "native":
        from tyrefit.io.native import read_native

        measurement = read_native(path, convention=convention, side=side)
    elif fmt == "ttc":
        from tyrefit.io.ttc import read_ttc

        measurement = read_ttc(path, convention=convention, side=side)
    elif fmt == "tydex":
        from tyrefit.io.tydex import read_tydex

        measurement = read_tydex(path, convention=convention, side=side)
    elif fmt == "mat":
        from tyrefit.io.mat import read_mat

        measurement = read_mat(path, convention=convention, side=side)
    elif fmt == "header":
        from tyrefit.io.headers import read_header_csv

        measurement = read_header_csv(path, convention=convention, side=side)
    else:
        from tyrefit.io.mapping import read_mapped

        measurement = read_mapped(path, Path(mapping), convention=convention, side=side)
    return replace(measurement, notes=[first, *measurement.notes])


def detect_format(path: Path, head: bytes | None = None) -> tuple[str, str]:
    """Guess the layout of ``path`` → (format, reason). Raise if nothing fits."""
    from tyrefit.io.headers import header_cells, self_describing
    from tyrefit.io.mat import mat_version

    head = sniff(path) if head is None else head
    suffix = path.suffix.lower()
    version = mat_version(head)
    if version is not None:
        return "mat", ("HDF5 signature (MATLAB v7.3)" if version == "7.3"
                       else "'MATLAB 5.0 MAT-file' header")
    if suffix == ".mat":
        return "mat", ".mat suffix"
    if head.startswith(b"PAR1") or suffix in (".parquet", ".pq"):
        return "native", "Parquet file"
    lines = head_lines(head, 8)
    upper = "\n".join(lines).upper()
    if suffix == ".tdx" or "**HEADER" in upper or "**MEASURCHANNELS" in upper:
        return "tydex", "TYDEX keywords (**HEADER / **MEASURCHANNELS)"
    described = self_describing(header_cells(lines[0])) if lines else []
    if described:
        return "header", (f"header cells name their units ({', '.join(described[:4])}"
                          f"{', ...' if len(described) > 4 else ''})")
    if lines:
        cells = split_cells(lines[0], sniff_delimiter(lines[0]))
        known = [c for c in cells if c in GLOSSARY]
        if cells and len(known) >= max(2, len(cells) // 2):
            sidecar = " and a .meta.json sidecar" if sidecar_path(path).exists() else ""
            return "native", f"header of glossary names ({', '.join(known[:6])}){sidecar}"
    from tyrefit.io.ttc import find_channel_line

    located = find_channel_line(lines)
    if located is not None:
        index, names = located
        return "ttc", (f"line {index + 1} holds TTC channel names "
                       f"({', '.join(names[:6])}{', ...' if len(names) > 6 else ''})")
    raise InputError(
        "cannot tell the layout of this file", path=path, line=1,
        hint="tyrefit detects native CSV/Parquet, TTC-like files (title, channel and units "
        "lines), TYDEX .tdx, MATLAB .mat and CSVs whose header cells carry units (Fy[N], "
        "FZ (kN), alpha_deg); for any other CSV write a mapping file and pass "
        "--format mapped --mapping FILE.toml")


def sniff(path: Path) -> bytes:
    """The first bytes of ``path``: MATLAB files as they are, any other file through
    :func:`tyrefit.io.tabular.check_readable` (missing, empty and binary files raise)."""
    from tyrefit.io.mat import read_head

    head = read_head(path)
    return check_readable(path) if head is None else head


def _format_name(name: str) -> str:
    key = name.strip().lower()
    aliases = {"csv": "native", "parquet": "native", "tdx": "tydex", "calspan": "ttc",
               "map": "mapped", "matlab": "mat", "units": "header"}
    key = aliases.get(key, key)
    if key not in FORMATS:
        raise InputError(f"unknown measurement format '{name}'",
                         hint=did_you_mean(name, FORMATS) or "use " + ", ".join(FORMATS))
    return key


def sidecar_path(path: Path) -> Path:
    """The metadata sidecar of a native CSV: ``<file>.meta.json``."""
    return path.with_name(path.name + ".meta.json")


# ======================================================================================
# building the native frame
# ======================================================================================


_DECLARED_CONVENTION = re.compile(r"convention:\s*([A-Za-z][A-Za-z-]*)", re.IGNORECASE)
_DECLARED_SIDE = re.compile(r"side:\s*(left|right)", re.IGNORECASE)


def declared_frame(text: str) -> tuple[str | None, str | None]:
    """The sign convention and tyre side a header text declares (``convention: SAE``,
    ``side: right``, as tyrefit's writers put them in a title line or comments), each
    None when the text does not say."""
    convention, side = _DECLARED_CONVENTION.search(text), _DECLARED_SIDE.search(text)
    return (convention.group(1) if convention else None,
            side.group(1).lower() if side else None)


def build_measurement(
    channels: list[SourceChannel],
    *,
    path: Path | None,
    fmt: str,
    convention: str,
    convention_origin: str,
    side: str | None = None,
    notes: list[str] | None = None,
    metadata: Mapping[str, Any] | None = None,
    line_of: Callable[[int], int | None] | None = None,
    text: Mapping[str, np.ndarray] | None = None,
) -> Measurement:
    """Convert source channels to the native frame and check them.

    ``convention``: the sign convention of the source; ``convention_origin`` says where
    it came from (for the note). ``line_of(row)`` gives the file line of a data row, for
    error messages. ``text``: non-numeric bookkeeping columns (``segment_class``) carried
    along unchanged. Raises :class:`InputError` for wrong units, implausible values and
    a time channel that goes backwards.
    """
    notes = list(notes or [])
    convention = convention_name(convention)
    _check_unique(channels, path)
    values: dict[str, np.ndarray] = {}
    declared: dict[str, tuple[str, str]] = {}
    channel_units: dict[str, str] = {}
    for ch in channels:
        si, si_unit = _to_si(ch, path, notes)
        if ch.invert:
            si = -si
            notes.append(f"{ch.source} negated (mapping: invert = true)")
        values[ch.name] = si
        declared[ch.name] = (ch.source, ch.unit)
        if ch.name not in GLOSSARY:
            channel_units[ch.name] = si_unit
    check_plausibility(values, declared, convention=convention, path=path, line_of=line_of)
    flipped = [declared[n][0] for n in values if sign(convention, n) == -1]
    internal = to_internal(values, convention, side or "left")
    check_lateral_sign(internal, declared, convention=convention, path=path)
    if flipped:
        notes.append(f"{', '.join(flipped)} negated ({convention} → {FRAME}; convention "
                     f"{convention_origin})")
    elif convention != FRAME:
        notes.append(f"no sign change needed ({convention} → {FRAME}; convention "
                     f"{convention_origin})")
    side_name = (side or "left").strip().lower()
    if side_name in ("right", "r"):
        mirrored = [declared[n][0] for n in values if n in GLOSSARY
                    and GLOSSARY[n].parity == -1]
        notes.append("right-side tyre mirrored to the left"
                     + (f": {', '.join(mirrored)} negated" if mirrored else ""))
    frame = _ordered_frame({k: np.asarray(v, dtype=np.float64) for k, v in internal.items()})
    for name, column in (text or {}).items():
        frame[name] = column
    frame = _check_time(frame, path=path, notes=notes, line_of=line_of,
                        source=declared.get("t", ("t", "s"))[0])
    _note_missing_values(frame, declared, notes, line_of)
    meta: dict[str, Any] = {
        "frame": FRAME, "units": "SI", "tyrefit_version": __version__,
        "source_convention": convention,
        "source_side": "right" if side_name in ("right", "r") else "left",
        "source_units": {src: unit for src, unit in declared.values()},
        "source_columns": {name: src for name, (src, _) in declared.items()},
    }
    if channel_units:
        meta["channel_units"] = channel_units
    meta.update(metadata or {})
    return Measurement(data=frame, metadata=meta, source=path, format=fmt, notes=notes)


def _check_unique(channels: list[SourceChannel], path: Path | None) -> None:
    seen: dict[str, str] = {}
    for ch in channels:
        if ch.name in seen:
            raise InputError(
                f"columns '{seen[ch.name]}' and '{ch.source}' both map to '{ch.name}'",
                path=path, column=ch.source,
                hint="map one of them to another name (a mapping file can rename columns)")
        seen[ch.name] = ch.source


def _to_si(ch: SourceChannel, path: Path | None, notes: list[str]) -> tuple[np.ndarray, str]:
    try:
        unit = get_unit(ch.unit)
    except TyrefitError as exc:
        raise exc.located(path=path, line=ch.line, column=ch.source) from None
    expected = GLOSSARY[ch.name].dimension if ch.name in GLOSSARY else None
    if expected is not None and unit.dimension != expected:
        raise InputError(
            f"unit '{ch.unit}' is a {unit.dimension.replace('_', ' ')} unit, but "
            f"'{ch.source}' maps to '{ch.name}' ({GLOSSARY[ch.name].meaning}), which needs "
            f"a {expected.replace('_', ' ')} unit",
            path=path, line=ch.line, column=ch.source,
            hint=f"give the column a {expected.replace('_', ' ')} unit such as "
            f"'{SI_SYMBOL[expected]}', or map it to another channel")
    si_unit = SI_SYMBOL[unit.dimension]
    values = np.asarray(ch.values, dtype=np.float64)
    if unit.factor != 1.0 or unit.offset != 0.0:
        values = values * unit.factor + unit.offset
        notes.append(f"{ch.source} converted {ch.unit} → {si_unit}")
    return values, si_unit


def _ordered_frame(columns: Mapping[str, np.ndarray]) -> pd.DataFrame:
    order = [n for n in GLOSSARY if n in columns] + sorted(
        n for n in columns if n not in GLOSSARY)
    return pd.DataFrame({n: columns[n] for n in order}, copy=False)


# --------------------------------------------------------------------------------------
# plausibility checks
# --------------------------------------------------------------------------------------

#: beyond these magnitudes [SI] a value is taken as a unit mistake
ANGLE_LIMIT = 1.0            # rad: |alpha|, |gamma| above 57 deg
KAPPA_LIMIT = 2.0            # -: a slip ratio of 200 %
PRESSURE_RANGE = (2.0e4, 2.5e6)   # Pa: 20 kPa .. 25 bar
SPEED_LIMIT = 120.0          # m/s (432 km/h)
LOADED_FZ = 50.0             # N: samples with |fz| above this count as loaded
RADIUS_RANGE = (0.05, 2.5)   # m: loaded / effective rolling radius of any tyre
KN_AS_N = 20.0               # N: a peak |fz| below this looks like kN declared as N


def check_plausibility(
    values: Mapping[str, np.ndarray],
    declared: Mapping[str, tuple[str, str]],
    *,
    convention: str,
    path: Path | None = None,
    line_of: Callable[[int], int | None] | None = None,
) -> None:
    """Catch the usual unit and sign mistakes; raise :class:`InputError` naming the column.

    ``values``: SI values, still in the source ``convention``; ``declared``: name →
    (source column, declared unit); ``line_of(row)``: the file line of a data row, so the
    error names the first implausible row. Checks: slip/inclination angles beyond ±1 rad
    (degrees declared as rad), |kappa| > 2 (percent declared as ratio), pressure outside
    20 kPa – 25 bar (psi or bar declared as kPa), speed above 120 m/s (km/h declared as
    m/s), a peak load below 20 N (kN declared as N), a peak load above 300 kN with
    horizontal forces under 2 % of it (N declared as kN) and horizontal forces above 50
    times the load, radii outside 5 cm – 2.5 m (mm declared as cm or m), and the sign of
    the load against the convention (SAE: FZ < 0 when loaded).
    """
    for name in ("alpha", "gamma"):
        peak = _peak(values.get(name))
        if peak is not None and peak > ANGLE_LIMIT:
            src, unit = declared[name]
            raise InputError(
                f"'{src}' ({name}) reaches {peak:.4g} rad after converting from '{unit}': "
                "angles beyond ±1 rad (57 deg) are not plausible",
                path=path, line=_first_line(np.abs(values[name]) > ANGLE_LIMIT, line_of),
                column=src, hint="the column is probably in degrees: declare its unit as "
                "'deg'")
    peak = _peak(values.get("kappa"))
    if peak is not None and peak > KAPPA_LIMIT:
        src, unit = declared["kappa"]
        raise InputError(
            f"'{src}' (kappa) reaches {peak:.4g} after converting from '{unit or '-'}': a "
            "slip ratio beyond ±2 is not plausible",
            path=path, line=_first_line(np.abs(values["kappa"]) > KAPPA_LIMIT, line_of),
            column=src, hint="if the column is in percent, declare its unit '%'")
    _check_pressure(values.get("p"), declared, path, line_of)
    peak = _peak(values.get("vx"))
    if peak is not None and peak > SPEED_LIMIT:
        src, unit = declared["vx"]
        raise InputError(
            f"'{src}' (vx) reaches {peak:.4g} m/s after converting from '{unit}': faster "
            "than any tyre rig",
            path=path, line=_first_line(np.abs(values["vx"]) > SPEED_LIMIT, line_of),
            column=src, hint="the column is probably in km/h: declare 'km/h'")
    for name in ("rl", "re"):
        _check_radius(values.get(name), name, declared, path, line_of)
    peak = _peak(values.get("fz"))
    if peak is not None and 0.0 < peak < KN_AS_N:
        src, unit = declared["fz"]
        raise InputError(
            f"'{src}' (fz) never exceeds {peak:.4g} N after converting from '{unit}': no "
            "row carries a tyre load", path=path, column=src,
            hint="the column is probably in kN: declare its unit as 'kN'")
    _check_force_ratio(values, declared, path)
    _check_load_sign(values.get("fz"), declared, convention, path, line_of)


#: peak loads [N] above this are checked against the horizontal forces (a load in N
#: declared as kN reads as meganewtons)
HEAVY_FZ = 3e5
#: a friction-like ratio peak |Fx|, |Fy| / peak Fz outside this range means one of the
#: force columns has the wrong unit (tyres give about 0.3 to 3; a unit slip is 1000x)
FORCE_RATIO = (0.02, 50.0)


def _check_force_ratio(values: Mapping[str, np.ndarray],
                       declared: Mapping[str, tuple[str, str]], path: Path | None) -> None:
    """A load and horizontal forces in units a factor 1000 apart (N declared as kN)."""
    fz = _peak(values.get("fz"))
    horizontal = [(n, _peak(values.get(n))) for n in ("fx", "fy") if n in values]
    horizontal = [(n, p) for n, p in horizontal if p]
    if not fz or not horizontal:
        return
    name, peak = max(horizontal, key=lambda item: item[1])
    ratio = peak / fz
    lo, hi = FORCE_RATIO
    if ratio < lo and fz > HEAVY_FZ:
        src, unit = declared["fz"]
        raise InputError(
            f"'{src}' (fz) reaches {fz:.4g} N after converting from '{unit}', and the "
            f"largest horizontal force is only {ratio:.2g} of it ({name} {peak:.4g} N)",
            path=path, column=src,
            hint="the load column is probably in N: declare its unit as 'N'")
    if ratio > hi:
        src, unit = declared[name]
        raise InputError(
            f"'{src}' ({name}) reaches {peak:.4g} N after converting from '{unit}', "
            f"{ratio:.3g} times the peak load ({fz:.4g} N): no tyre does that",
            path=path, column=src,
            hint=f"check the units of '{src}' and of the load column (N or kN?)")


def _check_radius(r: np.ndarray | None, name: str, declared: Mapping[str, tuple[str, str]],
                  path: Path | None, line_of: Callable[[int], int | None] | None) -> None:
    if r is None:
        return
    r, step = _sample(r)
    with np.errstate(invalid="ignore"):
        usable = np.isfinite(r) & (r > 0)
    if not usable.any():
        return
    typical = float(np.median(r[usable]))
    low, high = RADIUS_RANGE
    if low <= typical <= high:
        return
    src, unit = declared[name]
    outside = usable & ((r < low) if typical < low else (r > high))
    likely = "m or cm" if typical < low else "mm or cm"
    raise InputError(
        f"'{src}' ({name}) is about {typical:.4g} m after converting from '{unit}': no tyre "
        f"has that radius", path=path, line=_first_line(outside, line_of, step), column=src,
        hint=f"the column is probably in {likely}: declare its unit")


def _peak(x: np.ndarray | None) -> float | None:
    if x is None or x.size == 0:
        return None
    with np.errstate(invalid="ignore"):
        high, low = np.nanmax(x), np.nanmin(x)
    return None if np.isnan(high) else float(max(abs(high), abs(low)))


def _first_line(mask: np.ndarray, line_of: Callable[[int], int | None] | None,
                step: int = 1) -> int | None:
    """File line of the first True row of ``mask`` (a mask over every ``step``-th row)."""
    rows = np.flatnonzero(mask)
    return None if rows.size == 0 else _line(line_of, int(rows[0]) * step)


def _sample(x: np.ndarray, size: int = 200_000) -> tuple[np.ndarray, int]:
    """Every k-th value of ``x``, about ``size`` of them, and k (plausibility needs no
    more)."""
    step = max(1, x.size // size)
    return x[::step], step


def _check_pressure(p: np.ndarray | None, declared: Mapping[str, tuple[str, str]],
                    path: Path | None,
                    line_of: Callable[[int], int | None] | None) -> None:
    if p is None:
        return
    p, step = _sample(p)
    with np.errstate(invalid="ignore"):
        usable = np.isfinite(p) & (p > 0)
    if not usable.any():
        return
    typical = float(np.median(p[usable]))
    src, unit = declared["p"]
    low, high = PRESSURE_RANGE
    if typical < low:
        shown = typical / get_unit(unit).factor
        raise InputError(
            f"'{src}' (p) is about {typical / 1e3:.4g} kPa after converting from '{unit}': "
            "too low for an inflated tyre",
            path=path, line=_first_line(usable & (p < low), line_of, step), column=src,
            hint=f"values near {shown:.4g} look like psi ({shown:.4g} psi = "
            f"{shown * 6.894757:.4g} kPa) or bar: declare the unit 'psi' or 'bar'")
    if typical > high:
        raise InputError(
            f"'{src}' (p) is about {typical / 1e3:.4g} kPa after converting from '{unit}': "
            "too high for a tyre",
            path=path, line=_first_line(usable & (p > high), line_of, step), column=src,
            hint="the values are probably in Pa: declare the unit 'Pa'")


def _check_load_sign(fz: np.ndarray | None, declared: Mapping[str, tuple[str, str]],
                     convention: str, path: Path | None,
                     line_of: Callable[[int], int | None] | None) -> None:
    if fz is None:
        return
    fz, step = _sample(fz)
    loaded = np.isfinite(fz) & (np.abs(fz) > LOADED_FZ)
    if not loaded.any():
        return
    wrong = loaded & (fz * sign(convention, "fz") < 0)
    share_negative = float(np.count_nonzero(wrong) / np.count_nonzero(loaded))
    if share_negative < 0.5:
        return
    src = declared["fz"][0]
    raw_sign = "positive" if convention == "SAE" else "negative"
    expected = "FZ < 0" if convention == "SAE" else "FZ > 0"
    other = "ISO-W (or adapted-SAE)" if convention == "SAE" else "SAE"
    raise InputError(
        f"'{src}' is {raw_sign} in {share_negative:.0%} of the loaded rows, but the file is "
        f"read as {convention}, where a loaded tyre has {expected}",
        path=path, line=_first_line(wrong, line_of, step), column=src,
        hint=f"if the file uses another sign convention pass --convention {other.split()[0]}"
        " (the table of conventions is in tyrefit.conventions)")


#: the convention that differs from the key only in the sign of the slip angle
_ALPHA_REVERSED = {"ISO-W": "adapted-ISO", "ISO": "adapted-ISO", "adapted-ISO": "ISO-W"}
#: slip angles [rad] below which Fy is nearly linear in alpha (4 deg)
LINEAR_ALPHA = 0.07
#: correlation of Fy with alpha (ISO-W) above which the slip-angle sign is taken as wrong
SIGN_CORRELATION = 0.5


def check_lateral_sign(
    internal: Mapping[str, np.ndarray],
    declared: Mapping[str, tuple[str, str]],
    *,
    convention: str,
    path: Path | None = None,
) -> None:
    """Check that the lateral force opposes the slip angle after conversion to ISO-W.

    In ISO-W ``Fy ≈ −C_α·α`` for small slip angles (``gim.md`` "Definitions"), so loaded
    rows with |alpha| < 4 deg must show a negative correlation of fy with alpha. A clearly
    positive one means the file defines the slip angle with the other sign (Pacejka's
    "adapted" conventions, or a lab's own). Needs at least 50 such rows spread over more
    than ±0.5 deg; otherwise nothing is checked.
    """
    alpha, fy, fz = (internal.get(n) for n in ("alpha", "fy", "fz"))
    if alpha is None or fy is None or fz is None:
        return
    alpha, step = _sample(np.asarray(alpha, dtype=np.float64))
    fy = np.asarray(fy, dtype=np.float64)[::step]
    fz = np.asarray(fz, dtype=np.float64)[::step]
    with np.errstate(invalid="ignore"):
        use = (np.isfinite(alpha) & np.isfinite(fy) & np.isfinite(fz) & (fz > LOADED_FZ)
               & (np.abs(alpha) < LINEAR_ALPHA))
    if np.count_nonzero(use) < 50:
        return
    a, f = alpha[use] - alpha[use].mean(), fy[use] - fy[use].mean()
    spread_a, spread_f = float(np.sqrt(np.mean(a * a))), float(np.sqrt(np.mean(f * f)))
    if spread_a < np.radians(0.5) or spread_f == 0.0:
        return
    correlation = float(np.mean(a * f)) / (spread_a * spread_f)
    if correlation <= SIGN_CORRELATION:
        return
    src_alpha, src_fy = declared["alpha"][0], declared["fy"][0]
    partner = _ALPHA_REVERSED.get(convention)
    other = f"pass --convention {partner}, or " if partner else ""
    raise InputError(
        f"'{src_fy}' grows with '{src_alpha}' (correlation {correlation:+.2f} at slip angles "
        f"below 4 deg) after reading the file as {convention}; in {FRAME} the lateral force "
        "opposes the slip angle",
        path=path, column=src_alpha,
        hint=f"the file defines the slip angle with the other sign: {other}read it with a "
        "mapping file that sets invert = true on the slip-angle column")


# --------------------------------------------------------------------------------------
# time and missing values
# --------------------------------------------------------------------------------------


def _check_time(frame: pd.DataFrame, *, path: Path | None, notes: list[str],
                line_of: Callable[[int], int | None] | None, source: str) -> pd.DataFrame:
    if "t" not in frame.columns:
        notes.append("no time channel: the rows are taken as independent points")
        return frame
    t = frame["t"].to_numpy()
    finite = np.isfinite(t)
    if not finite.all():
        row = int(np.flatnonzero(~finite)[0])
        raise InputError(
            f"time is missing or not finite in {int(np.count_nonzero(~finite))} rows",
            path=path, line=_line(line_of, row), column=source,
            hint="every row needs a time stamp; remove the rows without one")
    step = np.diff(t)
    backwards = np.flatnonzero(step < 0)
    if backwards.size:
        row = int(backwards[0]) + 1
        raise InputError(
            f"time goes backwards ({t[row]:.6g} s after {t[row - 1]:.6g} s; "
            f"{backwards.size} such places)",
            path=path, line=_line(line_of, row), column=source,
            hint="the file may join several runs: split it, or sort the rows by time")
    repeated = np.flatnonzero(step == 0) + 1
    if repeated.size == 0:
        return frame
    numeric = frame.select_dtypes("number").to_numpy(dtype=np.float64)
    same = np.all((numeric[repeated] == numeric[repeated - 1])
                  | (np.isnan(numeric[repeated]) & np.isnan(numeric[repeated - 1])), axis=1)
    first = _line(line_of, int(repeated[0]))
    where = f" (first at line {first})" if first is not None else ""
    if same.any():
        keep = np.ones(t.size, dtype=bool)
        keep[repeated[same]] = False
        notes.append(f"{int(same.sum())} rows repeat the row before exactly (time stamp "
                     f"and every value){where}: dropped")
        frame = frame.loc[keep].reset_index(drop=True)
        t = frame["t"].to_numpy()
    distinct = int(np.count_nonzero(~same))
    if distinct:
        t, period = spread_repeated_stamps(t)
        notes.append(f"{distinct} rows carry the time stamp of the row before but other "
                     f"values{where}: a clock-resolution artefact; their time is rebuilt "
                     f"from the sample period ({period:.4g} s, {1 / period:.4g} Hz) and the "
                     "rows are kept")
        frame = frame.assign(t=t)
    return frame


def spread_repeated_stamps(t: np.ndarray) -> tuple[np.ndarray, float]:
    """Time [s] rebuilt where rows share a time stamp → (t, sample period [s]).

    The period is the median over stamps of (next stamp − stamp) / rows at the stamp.
    The time is split into runs at gaps (a step over 2.5 stamp steps); in a run with
    shared stamps the rows are taken as evenly sampled, ``t = a + k · period`` with ``a``
    fitted to the stamps (least squares: right for rounded stamps, half a resolution step
    early for truncated ones), unless that moves a row by more than one stamp step from
    its stamp (uneven sampling): then each run of equal stamps is spread evenly up to
    the next stamp instead."""
    t = np.asarray(t, dtype=np.float64)
    starts = np.flatnonzero(np.r_[True, np.diff(t) != 0])
    sizes = np.diff(np.r_[starts, t.size])
    span = np.r_[np.diff(t[starts]), np.nan]
    if starts.size < 2:
        return t + np.arange(t.size), 1.0
    period = float(np.nanmedian(span / sizes))
    resolution = float(np.median(span[:-1]))
    group = np.repeat(np.arange(starts.size), sizes)
    local = np.where(np.isfinite(span) & (span / sizes <= 2.0 * period), span / sizes, period)
    spread = t[starts][group] + (np.arange(t.size) - starts[group]) * local[group]
    gap = np.r_[False, span[:-1] > 2.5 * resolution]
    run = np.cumsum(gap)[group]
    run_start = np.flatnonzero(np.r_[True, np.diff(run) != 0])
    k = np.arange(t.size) - run_start[run]
    offset = np.bincount(run, t - k * period) / np.bincount(run)
    even = offset[run] + k * period
    moved = np.maximum.reduceat(np.abs(even - t), run_start) <= resolution
    return np.where(moved[run], even, spread), period



def _note_missing_values(frame: pd.DataFrame, declared: Mapping[str, tuple[str, str]],
                         notes: list[str], line_of: Callable[[int], int | None] | None
                         ) -> None:
    numeric = [c for c in frame.columns if frame[c].dtype.kind == "f"
               and not np.isfinite(np.sum(frame[c].to_numpy()))]   # fast all-finite test
    rows = np.zeros(frame.shape[0], dtype=bool)
    for c in numeric:
        rows |= ~np.isfinite(frame[c].to_numpy())
    n_bad = int(np.count_nonzero(rows))
    if not n_bad:
        return
    row = int(np.flatnonzero(rows)[0])
    column = next(c for c in numeric if not np.isfinite(frame[c].iat[row]))
    source = declared.get(column, (column, ""))[0]
    line = _line(line_of, row)
    where = f"line {line}" if line is not None else f"row {row}"
    notes.append(f"{n_bad} rows have missing values (first at {where}, column {source}); "
                 "conditioning drops them and counts them per segment")


def _line(line_of: Callable[[int], int | None] | None, row: int) -> int | None:
    return None if line_of is None else line_of(row)


# ======================================================================================
# writing
# ======================================================================================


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
    """Write a measurement in layout ``to`` (``native``, ``ttc``, ``tydex`` or ``mat``),
    atomically.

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
    target = _write_format(to)
    if target == "native":
        if convention is not None and convention_name(convention) != FRAME:
            raise OutputError(
                f"native files are always {FRAME}; cannot write them in {convention}",
                hint="write --to ttc or --to tydex for another sign convention")
        if units or precision is not None:
            raise OutputError("native files are always SI at full precision",
                              hint="write --to ttc or --to tydex for other units or a "
                              "reduced precision")
        from tyrefit.io.native import write_native

        return write_native(path, measurement, overwrite=overwrite)
    if target == "ttc":
        from tyrefit.io.ttc import write_ttc

        return write_ttc(path, measurement, convention=convention or "SAE", units=units,
                         side=side, precision=precision, overwrite=overwrite)
    if target == "mat":
        from tyrefit.io.mat import write_mat

        return write_mat(path, measurement, convention=convention or "SAE", units=units,
                         side=side, precision=precision, overwrite=overwrite)
    from tyrefit.io.tydex import write_tydex

    return write_tydex(path, measurement, convention=convention or FRAME, units=units,
                       side=side, precision=precision, overwrite=overwrite)


def _write_format(name: str) -> str:
    key = name.strip().lower()
    key = {"csv": "native", "parquet": "native", "tdx": "tydex", "matlab": "mat"}.get(key,
                                                                                    key)
    if key not in WRITE_FORMATS:
        raise OutputError(f"cannot write layout '{name}'",
                          hint=did_you_mean(name, WRITE_FORMATS)
                          or "use " + ", ".join(WRITE_FORMATS))
    return key


def as_measurement(obj: Measurement | pd.DataFrame) -> Measurement:
    """Wrap a DataFrame of native channels as a :class:`Measurement` (names checked)."""
    if isinstance(obj, Measurement):
        return obj
    if not isinstance(obj, pd.DataFrame):
        raise InputError(f"expected a Measurement or a pandas DataFrame, got "
                         f"{type(obj).__name__}")
    for name in obj.columns:
        if not is_known_column(str(name)):
            raise InputError(
                f"column '{name}' is not a glossary channel",
                hint=did_you_mean(str(name), GLOSSARY)
                or "use glossary names (tyrefit.conventions.GLOSSARY) or an 'x_' prefix")
    return Measurement(data=obj.reset_index(drop=True), metadata={"frame": FRAME,
                                                                  "units": "SI"})


def export_columns(
    measurement: Measurement,
    *,
    convention: str,
    side: str | None,
    units: Mapping[str, str],
    precision: int | None = None,
) -> dict[str, tuple[str, np.ndarray]]:
    """Channels of ``measurement`` in ``convention`` and ``units`` → name → (unit, values).

    Conditioning bookkeeping columns (``segment_class``) that are not numeric are left
    out. Channels not named in ``units`` stay in SI. ``precision``: round to that many
    significant digits.
    """
    numeric = {str(c): measurement.data[c].to_numpy(dtype=np.float64)
               for c in measurement.data.columns
               if measurement.data[c].dtype.kind in "fiub"}
    converted = from_internal(numeric, convention, side or "left")
    out: dict[str, tuple[str, np.ndarray]] = {}
    for name, values in converted.items():
        unit = units.get(name) or measurement.unit(name)
        dimension = GLOSSARY[name].dimension if name in GLOSSARY else None
        try:
            values = from_si(np.asarray(values, dtype=np.float64), unit, dimension)
        except TyrefitError as exc:
            raise OutputError(f"channel '{name}': {exc.message}", hint=exc.hint) from None
        values = np.asarray(values, dtype=np.float64)
        out[name] = (unit, values if precision is None else round_significant(values,
                                                                              precision))
    return out


def round_significant(x: np.ndarray, digits: int) -> np.ndarray:
    """``x`` rounded to ``digits`` significant decimal digits (NaN and 0 unchanged).

    For magnitudes between 1e-15 and 1e22 the result is the double nearest to the
    rounded decimal, so it prints with at most ``digits`` digits.
    """
    if digits < 1:
        raise OutputError(f"precision must be at least 1 digit, not {digits}")
    x = np.asarray(x, dtype=np.float64)
    finite = np.isfinite(x) & (x != 0)
    exponent = np.zeros(x.shape, dtype=np.int64)
    exponent[finite] = np.floor(np.log10(np.abs(x[finite]))).astype(np.int64)
    shift = np.clip(digits - 1 - exponent, -300, 300)
    out = x.copy()
    up = finite & (shift >= 0)
    down = finite & (shift < 0)
    scale_up = 10.0 ** shift[up]
    out[up] = np.round(x[up] * scale_up) / scale_up
    scale_down = 10.0 ** (-shift[down])
    out[down] = np.round(x[down] / scale_down) * scale_down
    return out


def metadata_json(metadata: Mapping[str, Any]) -> str:
    """Metadata as JSON (numpy scalars and paths made plain)."""
    return json.dumps(_plain(metadata), indent=2, sort_keys=True)


def _plain(obj: Any) -> Any:
    if isinstance(obj, Mapping):
        return {str(k): _plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_plain(v) for v in obj]
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, Path):
        return str(obj)
    if isinstance(obj, float) and not np.isfinite(obj):
        return None
    return obj


_SAFE = re.compile(r"[^a-z0-9]+")


def extra_name(prefix: str, source: str) -> str:
    """The prefixed name kept for a source channel with no glossary entry."""
    return prefix + (_SAFE.sub("_", source.strip().lower()).strip("_") or "unnamed")


def parquet_error(path: Path) -> TyrefitError:
    """The error raised when Parquet is asked for and pyarrow is missing."""
    return TyrefitError("Parquet files need the optional dependency pyarrow", path=path,
                        hint=_PARQUET_HINT)

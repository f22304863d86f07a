"""The measurement type every reader builds: :class:`Measurement` and its builder.

A :class:`Measurement` holds a time series (or a table of points) in the internal frame
(ISO-W, SI, radians; column names from :data:`tyrefit.conventions.GLOSSARY`), the
metadata known about it, and the notes of everything the importer did to get there
("FZ negated (SAE → ISO-W)", "V converted kph → m/s", "kappa from SL").

Every reader goes through :func:`build_measurement`, which converts units (from the
file or the mapping, never guessed), runs the plausibility checks of
:func:`tyrefit.io.plausibility.check_plausibility` (naming the first implausible line),
converts signs with :func:`tyrefit.conventions.to_internal`, checks that the lateral
force opposes the slip angle (:func:`tyrefit.io.plausibility.check_lateral_sign`) and
checks the time channel. The helpers the writers share (:func:`export_columns`,
:func:`round_significant`, :func:`metadata_json`) live here too. This module knows no
format: the table of formats is :mod:`tyrefit.io.formats`.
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

from tyrefit._version import __version__
from tyrefit.conventions import FRAME, GLOSSARY, convention_name, from_internal, sign, to_internal
from tyrefit.errors import InputError, OutputError, TyrefitError, did_you_mean
from tyrefit.io.plausibility import check_lateral_sign, check_plausibility, row_line
from tyrefit.units import SI_SYMBOL, from_si, get_unit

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
            path=path, line=row_line(line_of, row), column=source,
            hint="every row needs a time stamp; remove the rows without one")
    step = np.diff(t)
    backwards = np.flatnonzero(step < 0)
    if backwards.size:
        row = int(backwards[0]) + 1
        raise InputError(
            f"time goes backwards ({t[row]:.6g} s after {t[row - 1]:.6g} s; "
            f"{backwards.size} such places)",
            path=path, line=row_line(line_of, row), column=source,
            hint="the file may join several runs: split it, or sort the rows by time")
    repeated = np.flatnonzero(step == 0) + 1
    if repeated.size == 0:
        return frame
    numeric = frame.select_dtypes("number").to_numpy(dtype=np.float64)
    same = np.all((numeric[repeated] == numeric[repeated - 1])
                  | (np.isnan(numeric[repeated]) & np.isnan(numeric[repeated - 1])), axis=1)
    first = row_line(line_of, int(repeated[0]))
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
    line = row_line(line_of, row)
    where = f"line {line}" if line is not None else f"row {row}"
    notes.append(f"{n_bad} rows have missing values (first at {where}, column {source}); "
                 "conditioning drops them and counts them per segment")



# ======================================================================================
# writing helpers
# ======================================================================================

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

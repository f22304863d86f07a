"""MATLAB ``.mat`` measurement files: read (v5 through scipy, v7.3 through h5py), write.

Layouts read (the channel arrays are looked for at the top level first, then in the
fields of one struct):

(a) **consortium style**: one column array per channel, named as in the TTC layout
    (``ET V N SA IA RL RE P FX FY FZ MX MZ NFX NFY RST TSTI TSTC TSTO AMBTMP SR SL``,
    :data:`tyrefit.io.ttc.CHANNELS`), and the strings ``tireid`` and ``testid``, kept in
    the metadata (and joined as its ``title``, where the fitter looks for the tyre size).
    Earlier rounds store no units: the TTC layout units are taken (s, kph, rpm, deg,
    deg, cm, cm, kPa, N, N, N, N-m, N-m, none, none, deg C, ...), with a note. SAE signs.
(b) the same with a ``channel`` struct array whose ``name`` and ``units`` fields give the
    unit of each channel array (ET in 'sec', ...); a 1×1 struct whose ``name`` and
    ``units`` are cell arrays is read alike. Units go through :mod:`tyrefit.units`.
(c) **any other** set of equal-length 1-D numeric arrays, at the top level or as the
    fields of one struct (``data.fz``, ``run.alpha_deg``), whose names are glossary names
    or the consortium, MFeval or TYDEX aliases of :mod:`tyrefit.io.headers`, optionally
    with a ``_unit`` suffix (``alpha_deg``, ``FZ_kN``). A channel without a unit (suffix
    or ``channel`` struct) is SI when it has a glossary or MFeval-only name, in the TTC
    layout unit when it has a consortium name or shares its name with MFeval in a file
    that has consortium names (ET, V, SR, ...); otherwise (TYDEX names; FY, SA, ... in a
    file without consortium names) its unit is in doubt and it is an error.

Sign convention: ``--convention`` if given, else the one a tyrefit-written file declares
in its ``tyrefit_header`` string, else the names decide as for self-describing CSV
headers (:func:`tyrefit.io.headers.decide_convention`: consortium SAE, glossary, MFeval
and TYDEX ISO-W). Other variables (strings, scalars, arrays with other names) are not
channels and are listed in a note. Errors, each one :class:`InputError` naming the file
and the channel: no channel arrays, channels of unequal length, a 2-D array with a
channel name, a channel without a unit in doubt, an unknown unit, a v7.3 file without
h5py.

Writing (:func:`write_mat`) gives layout (b): n×1 double arrays in TTC names and units
(SAE signs unless asked otherwise), a 1×N ``channel`` struct with their names and units,
``tireid``/``testid`` when the metadata has them, and ``tyrefit_header`` (version,
convention, side), written by :func:`scipy.io.savemat` through the atomic writer.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Mapping
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from tyrefit._version import __version__
from tyrefit.conventions import GLOSSARY, convention_name
from tyrefit.errors import InputError, did_you_mean
from tyrefit.io import ttc
from tyrefit.io.atomic import atomic_open
from tyrefit.io.headers import NamedChannel, decide_convention, parse_cell
from tyrefit.io.measurement import (
    Measurement,
    SourceChannel,
    build_measurement,
    declared_frame,
    export_columns,
)
from tyrefit.io.tabular import SNIFF_BYTES, check_readable
from tyrefit.units import UNITS, get_unit

V5_MAGIC = b"MATLAB 5.0 MAT-file"
V73_MAGIC = b"MATLAB 7.3 MAT-file"
HDF5_MAGIC = b"\x89HDF\r\n\x1a\n"
H5PY_MESSAGE = "MATLAB v7.3 file needs the optional h5py: pip install 'tyrefit[mat73]'"
#: the string variable in which tyrefit records version, convention and side
HEADER_VARIABLE = "tyrefit_header"
#: run identification strings of consortium files, kept in the metadata
ID_VARIABLES = ("tireid", "testid")
_NOT_CHANNELS = frozenset({"channel", HEADER_VARIABLE, *ID_VARIABLES})
_LAYOUT_HINT = ("tyrefit reads one 1-D array per channel, named as in the consortium "
                "layout (ET, SA, FY, FZ, ...) or the glossary (t, alpha, fy, fz, ...), at "
                "the top level or in one struct (see tyrefit.io.mat)")


def mat_version(head: bytes) -> str | None:
    """``"5"`` or ``"7.3"`` from the first bytes of a MATLAB file, None if not one."""
    if head.startswith((V73_MAGIC, HDF5_MAGIC)) or head[512:520] == HDF5_MAGIC:
        return "7.3"
    if head.startswith(V5_MAGIC):
        return "5"
    return None


def sniff_mat(path: Path, head: bytes, suffixes: tuple[str, ...]) -> str | None:
    """Why ``path`` is a MATLAB file (its signature, else a suffix of ``suffixes``), None
    if it is not one."""
    version = mat_version(head)
    if version is not None:
        return ("HDF5 signature (MATLAB v7.3)" if version == "7.3"
                else "'MATLAB 5.0 MAT-file' header")
    suffix = path.suffix.lower()
    return f"{suffix} suffix" if suffix in suffixes else None


def read_head(path: Path) -> bytes | None:
    """The first bytes of ``path`` if it is a MATLAB file (by signature, or by the
    ``.mat`` suffix when not empty), else None."""
    if not path.is_file():
        return None
    with open(path, "rb") as fh:
        head = fh.read(SNIFF_BYTES)
    if mat_version(head) or (path.suffix.lower() == ".mat" and head.strip()):
        return head
    return None


def read_mat(path: Path, *, convention: str | None = None,
             side: str | None = None) -> Measurement:
    """Read a ``.mat`` file into the native frame (see the module docstring)."""
    head = read_head(path)
    if head is None:
        check_readable(path)   # names a missing or empty file
        raise InputError("not a MATLAB file", path=path, hint=_LAYOUT_HINT)
    version = mat_version(head) or "5"
    variables = _load(path, version)
    header_text = _text(variables.get(HEADER_VARIABLE))
    ids = {k: _text(variables[k]) for k in ID_VARIABLES if _text(variables.get(k))}
    struct_units = _struct_units(variables.get("channel"), path)
    where, found, ignored = _channel_arrays(variables, path)
    _check_lengths(found, path)
    notes = [f"MATLAB v{version} file: {len(found)} channel arrays ({where})"]
    if ids:
        notes.append(", ".join(f"{k} '{v}'" for k, v in ids.items()) + " kept in the metadata")
    if ignored:
        notes.append("variables not read as channels: " + ", ".join(ignored))
    consortium = any(c.family == "consortium" for c, _ in found)
    sources = _sources(found, struct_units, consortium, path, notes)
    declared_convention, declared_side = declared_frame(header_text)
    if convention is not None:
        conv, origin = convention_name(convention), "given"
    elif declared_convention:
        conv, origin = convention_name(declared_convention), f"declared in {HEADER_VARIABLE}"
    else:
        conv, origin = decide_convention([c for c, _ in found], path=path, notes=notes)
    if not any(s.name == "kappa" for s in sources):
        sources = ttc.slip_channels(sources, notes, path)
    metadata: dict[str, Any] = {"mat_version": version, **ids}
    if ids:
        metadata["title"] = " | ".join(ids.values())
    if consortium:
        metadata.update(ttc.LAYOUT_METADATA)
    return build_measurement(
        sources, path=path, fmt="mat", convention=conv, convention_origin=origin,
        side=side if side is not None else declared_side, notes=notes, metadata=metadata)


def write_mat(
    path: str | Path,
    measurement: Measurement,
    *,
    convention: str = ttc.DEFAULT_CONVENTION,
    units: Mapping[str, str] | None = None,
    side: str | None = None,
    precision: int | None = None,
    overwrite: bool = False,
) -> Path:
    """Write ``measurement`` as a consortium-style ``.mat`` (v5; module docstring).

    ``units``: glossary or TTC name → output unit (default: the TTC layout units);
    ``precision``: significant digits (default: all, so the file reads back exactly).
    """
    from scipy.io import savemat

    path = Path(path)
    conv = convention_name(convention)
    columns = export_columns(measurement, convention=conv, side=side,
                             units=ttc.output_units(units or {}), precision=precision)
    order = sorted(columns, key=ttc.ttc_order)
    names = [ttc.ttc_name(n) for n in order]
    variables: dict[str, Any] = {name: columns[n][1].reshape(-1, 1)
                                 for name, n in zip(names, order, strict=True)}
    channel = np.zeros((1, len(names)), dtype=[("name", object), ("units", object)])
    channel["name"][0] = names
    channel["units"][0] = [ttc.unit_cell(columns[n][0]) for n in order]
    variables["channel"] = channel
    for key in ID_VARIABLES:
        if measurement.metadata.get(key):
            variables[key] = str(measurement.metadata[key])
    variables[HEADER_VARIABLE] = (
        f"tyrefit {__version__} consortium layout | convention: {conv} | side: "
        f"{(side or 'left').lower()} | source: "
        f"{measurement.source.name if measurement.source else 'memory'}")
    with atomic_open(path, "wb", overwrite=overwrite) as fh:
        savemat(fh, variables, oned_as="column")
    return path


# --- loading --------------------------------------------------------------------------


def _load(path: Path, version: str) -> dict[str, Any]:
    """The variables of the file as plain Python: arrays, str, dicts (structs), lists
    (cell and struct arrays)."""
    if version == "7.3":
        return _load_hdf5(path)
    from scipy.io import loadmat

    try:
        raw = loadmat(path, simplify_cells=True)
    except Exception as exc:  # scipy raises ValueError, TypeError, OSError, ... for bad files
        raise InputError(f"cannot read the MATLAB file: {exc}", path=path,
                         hint="the file may be truncated or not a MATLAB .mat file") from None
    return {k: v for k, v in raw.items() if not k.startswith("__")}


def _load_hdf5(path: Path) -> dict[str, Any]:
    try:
        import h5py
    except ImportError:
        raise InputError(H5PY_MESSAGE, path=path,
                         hint="or save the file from MATLAB with save(..., '-v7')") from None
    try:
        with h5py.File(path, "r") as f:
            return {k: _h5_value(f[k], f, h5py) for k in f if not k.startswith("#")}
    except OSError as exc:
        raise InputError(f"cannot read the MATLAB v7.3 (HDF5) file: {exc}", path=path,
                         hint="the file may be truncated") from None


def _h5_value(obj, f, h5py) -> Any:
    """One HDF5 object of a MATLAB v7.3 file in the shapes scipy gives for v5."""
    if isinstance(obj, h5py.Group):
        return {k: _h5_value(obj[k], f, h5py) for k in obj if not k.startswith("#")}
    cls = obj.attrs.get("MATLAB_class", b"")
    cls = cls.decode() if isinstance(cls, bytes) else str(cls)
    if obj.attrs.get("MATLAB_empty", 0):
        return "" if cls == "char" else np.empty(0)
    data = np.asarray(obj[()])
    if h5py.check_ref_dtype(obj.dtype) is not None:   # cell array or struct-array field
        return [_h5_value(f[ref], f, h5py) for ref in data.T.ravel()]
    if cls == "char":
        return "".join(map(chr, data.T.ravel()))
    return (data.T if cls else data).squeeze()   # MATLAB stores column-major


def _text(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, str):
        return value.strip()
    if isinstance(value, (list, tuple, np.ndarray)):
        return " ".join(t for t in (_text(v) for v in np.asarray(value, dtype=object).ravel())
                        if t)
    return str(value).strip()


# --- channels -------------------------------------------------------------------------


def _struct_units(value: Any, path: Path) -> dict[str, str]:
    """Channel name → unit from the ``channel`` struct (blank units left out)."""
    if value is None:
        return {}
    if isinstance(value, dict):
        names, units = value.get("name"), value.get("units", value.get("unit"))
        pairs = (list(zip(_as_list(names), _as_list(units), strict=False))
                 if names is not None and units is not None else None)
    elif isinstance(value, (list, np.ndarray)) and all(isinstance(v, dict) for v in value):
        pairs = [(v.get("name"), v.get("units", v.get("unit"))) for v in value]
    else:
        pairs = None
    if pairs is None:
        raise InputError("the 'channel' variable is not a struct with 'name' and 'units' "
                         "fields", path=path, column="channel",
                         hint="consortium files carry channel(i).name and channel(i).units")
    out: dict[str, str] = {}
    for name, unit in pairs:
        name, unit = _text(name), _text(unit)
        if not name or not unit:
            continue
        try:
            get_unit(unit)
        except InputError:
            raise InputError(
                f"unknown unit '{unit}' of channel '{name}' in the channel struct",
                path=path, column=name,
                hint=did_you_mean(unit, UNITS) or "use a unit of tyrefit.units") from None
        out[name] = unit
    return out


def _as_list(value: Any) -> list[Any]:
    if isinstance(value, (list, tuple)):
        return list(value)
    if isinstance(value, np.ndarray):
        return list(value.ravel())
    return [value]


def _channel_arrays(variables: Mapping[str, Any], path: Path
                    ) -> tuple[str, list[tuple[NamedChannel, np.ndarray]], list[str]]:
    """(where, channels with their arrays, ignored variable names)."""
    top = {k: v for k, v in variables.items() if k not in _NOT_CHANNELS}
    found, ignored = _named_arrays(top, path, "")
    if found:
        return "top level", found, ignored
    hits = {}
    for key, value in top.items():
        if isinstance(value, dict):
            in_struct, skipped = _named_arrays(value, path, f"{key}.")
            if in_struct:
                hits[key] = (in_struct, skipped)
    if len(hits) > 1:
        raise InputError(f"several structs hold channel arrays ({', '.join(hits)})",
                         path=path, column=next(iter(hits)),
                         hint="save one run per file, in one struct or at the top level")
    if hits:
        key, (in_struct, skipped) = hits.popitem()
        return f"fields of struct '{key}'", in_struct, [k for k in ignored if k != key] + [
            *skipped]
    raise InputError(
        f"no channel arrays (variables: {', '.join(variables) or 'none'})", path=path,
        hint=_LAYOUT_HINT)


def _named_arrays(mapping: Mapping[str, Any], path: Path, prefix: str
                  ) -> tuple[list[tuple[NamedChannel, np.ndarray]], list[str]]:
    found, ignored = [], []
    for key, value in mapping.items():
        parsed = parse_cell(key)
        numeric = isinstance(value, np.ndarray) and value.dtype.kind in "fiub"
        if parsed is None or not numeric or value.size < 2:
            ignored.append(prefix + key)
            continue
        array = value.squeeze()
        if array.ndim != 1:
            raise InputError(
                f"'{prefix}{key}' is a {'×'.join(map(str, value.shape))} array, not one "
                "column per channel", path=path, column=prefix + key,
                hint="store each channel as its own n×1 array")
        found.append((replace(parsed, cell=prefix + key), array.astype(np.float64)))
    return found, ignored


def _check_lengths(found: list[tuple[NamedChannel, np.ndarray]], path: Path) -> None:
    sizes = Counter(a.size for _, a in found)
    if len(sizes) == 1:
        return
    common = sizes.most_common(1)[0][0]   # ties go to the first channel's length
    good = next(c.cell for c, a in found if a.size == common)
    bad, array = next((c.cell, a) for c, a in found if a.size != common)
    raise InputError(
        f"channels of unequal length: '{bad}' has {array.size} samples, '{good}' has "
        f"{common}", path=path, column=bad,
        hint="every channel array must hold one value per sample: re-export the run")


def _sources(found: list[tuple[NamedChannel, np.ndarray]], struct_units: Mapping[str, str],
             consortium: bool, path: Path, notes: list[str]) -> list[SourceChannel]:
    """Source channels with their units: suffix, channel struct, or the layout default."""
    lower_units = {k.lower(): u for k, u in struct_units.items()}
    by_origin: dict[str, list[str]] = {}
    out = []
    for c, values in found:
        key = c.cell.rpartition(".")[2]
        if c.unit is not None:
            unit, origin = c.unit, "from the names"
        elif key in struct_units or key.lower() in lower_units:
            unit = struct_units.get(key) or lower_units[key.lower()]
            origin = "from the channel struct"
        elif c.family == "consortium" or (c.family == "shared" and consortium):
            unit, origin = ttc.CHANNELS[c.written.upper()][1], "not stored: TTC layout units"
        elif c.family in ("glossary", "mfeval"):
            unit, origin = GLOSSARY[c.name].unit, "not stored: SI for glossary/MFeval names"
        else:
            raise InputError(
                f"no unit for '{c.cell}': the name does not fix one (consortium files say "
                "deg and kph, MFeval files rad and m/s)", path=path, column=c.cell,
                hint=f"give the units in a 'channel' struct, or a unit suffix "
                f"({key}_deg, {key}_N)")
        by_origin.setdefault(origin, []).append(f"{c.cell} {unit}")
        out.append(SourceChannel(source=c.cell, name=c.name, unit=unit, values=values))
    for origin, entries in by_origin.items():
        notes.append(f"units {origin}: " + ", ".join(entries))
    return out

"""tyrefit's own measurement files: CSV (+ JSON sidecar) and Parquet, ISO-W and SI.

Columns carry glossary names (:data:`tyrefit.conventions.GLOSSARY`), channels without a
glossary entry keep a prefix (``ttc_``, ``tydex_``, ``x_``). Every file says what it is:

* CSV ``run.csv`` → sidecar ``run.csv.meta.json`` with ``"frame": "ISO-W"``,
  ``"units": "SI"``, the unit of every column, the tyrefit version, and whatever is known
  about the run (model, rig, programme, nominal values, importer notes).
* Parquet → the same JSON under the key ``tyrefit`` of the Parquet key-value metadata.
  Parquet is read column-wise with pyarrow (an optional dependency, ``pip install
  tyrefit[parquet]``), which keeps 10^7-row files fast and light.

A CSV without its sidecar is still read as native (ISO-W, SI), with a note saying so.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from tyrefit.conventions import FRAME, GLOSSARY
from tyrefit.errors import InputError, OutputError
from tyrefit.io.atomic import atomic_path, check_output
from tyrefit.io.input_files import require_file
from tyrefit.io.measurement import (
    CONDITIONING_COLUMNS,
    Measurement,
    SourceChannel,
    build_measurement,
    channel_unit,
    extra_name,
    is_known_column,
    metadata_json,
    parquet_error,
    sidecar_path,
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

PARQUET_KEY = b"tyrefit"
TEXT_COLUMNS = frozenset({"segment_class"})
#: suffixes that make a file Parquet
PARQUET_SUFFIXES = (".parquet", ".pq")


def sniff_parquet(path: Path, head: bytes, suffixes: tuple[str, ...]) -> str | None:
    """"Parquet file" when ``head`` has the Parquet signature or the suffix is one of
    ``suffixes``, else None."""
    if head.startswith(b"PAR1") or path.suffix.lower() in suffixes:
        return "Parquet file"
    return None


def sniff_native_csv(path: Path, head: bytes, suffixes: tuple[str, ...]) -> str | None:
    """Why ``path`` is a native CSV (at least two, and half, of its header cells are
    glossary names), None if it is not one."""
    lines = head_lines(head, 8)
    if not lines:
        return None
    cells = split_cells(lines[0], sniff_delimiter(lines[0]))
    known = [c for c in cells if c in GLOSSARY]
    if not cells or len(known) < max(2, len(cells) // 2):
        return None
    sidecar = " and a .meta.json sidecar" if sidecar_path(path).exists() else ""
    return f"header of glossary names ({', '.join(known[:6])}){sidecar}"


def read_native(path: Path, *, convention: str | None = None,
                side: str | None = None) -> Measurement:
    """Read a native CSV or Parquet file (``convention`` overrides ISO-W if given)."""
    head = check_readable(path)
    if head.startswith(b"PAR1") or path.suffix.lower() in PARQUET_SUFFIXES:
        return _read_parquet(path, convention=convention, side=side)
    return _read_csv(path, head, convention=convention, side=side)


def write_native(path: str | Path, measurement: Measurement, *,
                 overwrite: bool = False) -> Path:
    """Write ``measurement`` as native CSV (+ sidecar) or Parquet, chosen by extension."""
    path = Path(path)
    metadata = _file_metadata(measurement)
    if path.suffix.lower() in PARQUET_SUFFIXES:
        return _write_parquet(path, measurement, metadata, overwrite=overwrite)
    if path.suffix.lower() != ".csv":
        raise OutputError(f"native files end in .csv or .parquet, not '{path.suffix}'",
                          path=path, hint="rename the output, or pass --to ttc / tydex")
    sidecar = sidecar_path(path)
    check_output(path, overwrite=overwrite)
    # the CSV decides: a sidecar without its CSV (left by a deleted file) is replaced, and
    # the sidecar moves into place only after the CSV did (the inner block ends first),
    # so a CSV another writer placed meanwhile keeps its own sidecar
    with atomic_path(sidecar, overwrite=True) as tmp_meta:
        tmp_meta.write_text(metadata_json(metadata) + "\n", encoding="utf-8")
        with atomic_path(path, overwrite=overwrite) as tmp, open(tmp, "wb") as fh:
            write_delimited(fh, measurement.data, delimiter=",", header=True)
    return path


# --- CSV ------------------------------------------------------------------------------


def _read_csv(path: Path, head: bytes, *, convention: str | None,
              side: str | None) -> Measurement:
    lines = head_lines(head, 2)
    delimiter = sniff_delimiter(lines[0])
    names = split_cells(lines[0], delimiter)
    if len(set(names)) != len(names):
        dup = next(n for n in names if names.count(n) > 1)
        raise InputError(f"column '{dup}' appears twice in the header", path=path, line=1,
                         column=dup)
    notes: list[str] = []
    sidecar = sidecar_path(path)
    metadata: dict[str, Any] = {}
    if sidecar.exists():
        metadata = _read_sidecar(sidecar)
        notes.append(f"metadata from {sidecar.name}")
    else:
        notes.append(f"no {sidecar.name} beside the file: read as native ({FRAME}, SI)")
    table = read_numeric_block(path, names, first_line=2, delimiter=delimiter,
                               text_columns=TEXT_COLUMNS & set(names))
    notes.extend(table.notes)
    return _build(path, table.columns, metadata, notes, convention=convention, side=side,
                  line_of=lambda row: locate_row(path, 2, row), text=table.text,
                  fmt="native")


def _read_sidecar(path: Path) -> dict[str, Any]:
    require_file(path, "a metadata sidecar (JSON)")
    return _metadata(path.read_bytes(), path, "the metadata sidecar")


#: metadata items with a fixed type: key → (type, what it must be)
_METADATA_TYPES = {"frame": (str, "text (a sign convention such as 'ISO-W')"),
                   "units": (str, "text ('SI')"),
                   "channel_units": (dict, "an object of channel → unit text"),
                   "source_units": (dict, "an object of channel → unit text"),
                   "source_columns": (dict, "an object")}


def _metadata(raw: bytes, path: Path, where: str) -> dict[str, Any]:
    """The tyrefit metadata JSON of a native file (sidecar or Parquet key), checked."""
    try:
        meta = json.loads(raw.decode("utf-8"))
    except UnicodeDecodeError:
        raise InputError(f"{where} is not UTF-8 text", path=path,
                         hint="the metadata must be UTF-8 JSON written by tyrefit") from None
    except json.JSONDecodeError as exc:
        raise InputError(f"invalid JSON in {where}: {exc.msg}", path=path,
                         line=exc.lineno, column=exc.colno) from None
    if not isinstance(meta, dict):
        raise InputError(f"{where} must hold a JSON object", path=path)
    for key, (kind, what) in _METADATA_TYPES.items():
        if key in meta and not isinstance(meta[key], kind):
            raise InputError(f"{where}: '{key}' must be {what}, not {meta[key]!r:.40}",
                             path=path)
    for key in ("channel_units", "source_units"):
        bad = [k for k, v in meta.get(key, {}).items() if not isinstance(v, str)]
        if bad:
            raise InputError(f"{where}: the unit of '{bad[0]}' in '{key}' must be text",
                             path=path)
    units = meta.get("units", "SI")
    if units != "SI":
        raise InputError(f"native files are in SI units, {where} says '{units}'",
                         path=path, hint="read the file with --format mapped and a mapping")
    return meta


def _build(path: Path, columns: dict[str, np.ndarray], metadata: dict[str, Any],
           notes: list[str], *, convention: str | None, side: str | None, line_of,
           text: dict[str, np.ndarray], fmt: str) -> Measurement:
    file_frame = str(metadata.get("frame", FRAME))
    if convention is None:
        source_convention, origin = file_frame, (
            "from the file metadata" if "frame" in metadata else "native layout")
    else:
        source_convention, origin = convention, "given"
    recorded = metadata.get("channel_units", {})
    channels: list[SourceChannel] = []
    for source, values in columns.items():
        name = source if is_known_column(source) else extra_name("x_", source)
        if name != source:
            notes.append(f"column {source} has no glossary entry: kept as {name}")
        unit = GLOSSARY[name].unit if name in GLOSSARY else str(
            recorded.get(source, CONDITIONING_COLUMNS.get(name, "-")))
        channels.append(SourceChannel(source=source, name=name, unit=unit, values=values))
    kept = {k: v for k, v in metadata.items()
            if k not in ("frame", "units", "channel_units", "source_units",
                         "source_columns")}
    measurement = build_measurement(
        channels, path=path, fmt=fmt, convention=source_convention,
        convention_origin=origin, side=side, notes=notes, metadata=kept, line_of=line_of,
        text=text)
    if "source_units" in metadata:
        measurement.metadata["file_source_units"] = metadata["source_units"]
    return measurement


def _file_metadata(measurement: Measurement) -> dict[str, Any]:
    meta = dict(measurement.metadata)
    meta.pop("file_source_units", None)
    meta.update({
        "frame": FRAME,
        "units": "SI",
        "channel_units": {c: channel_unit(c, measurement.metadata)
                          for c in measurement.channels},
    })
    meta.setdefault("import_notes", list(measurement.notes))
    if measurement.source is not None:
        meta.setdefault("source_file", str(measurement.source.name))
    return meta


# --- Parquet --------------------------------------------------------------------------


def _read_parquet(path: Path, *, convention: str | None, side: str | None) -> Measurement:
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        raise parquet_error(path) from None
    try:
        table = pq.ParquetFile(path, memory_map=True).read()
    except Exception as exc:  # pyarrow raises ArrowInvalid / OSError subclasses
        raise InputError(f"cannot read the Parquet file: {exc}", path=path,
                         hint="the file may be truncated or not Parquet") from None
    raw = (table.schema.metadata or {}).get(PARQUET_KEY)
    notes: list[str] = []
    metadata: dict[str, Any] = {}
    if raw is not None:
        metadata = _metadata(raw, path, "the Parquet file's tyrefit metadata")
        notes.append("metadata from the Parquet key-value metadata")
    else:
        notes.append(f"no tyrefit metadata in the Parquet file: read as native ({FRAME}, SI)")
    names = list(table.column_names)
    if len(set(names)) != len(names):
        dup = next(n for n in names if names.count(n) > 1)
        raise InputError(f"column '{dup}' appears twice", path=path, column=dup)
    if table.num_rows == 0:
        raise InputError("the Parquet file has no rows", path=path,
                         hint="check that the export finished writing")
    columns: dict[str, np.ndarray] = {}
    text: dict[str, np.ndarray] = {}
    for name in names:
        column = table.column(name)
        if name in TEXT_COLUMNS:
            text[name] = column.to_pandas().astype(str).to_numpy()
        elif pa.types.is_floating(column.type) or pa.types.is_integer(column.type) or (
                pa.types.is_boolean(column.type)):
            # zero-copy for one chunk without nulls; the table drops the column right
            # away, so at most one column is held twice
            values = column.to_numpy()
            columns[name] = values if values.dtype == np.float64 else values.astype(
                np.float64)
        else:
            raise InputError(f"column '{name}' is not numeric ({column.type})", path=path,
                             column=name)
        table = table.drop_columns([name])
    return _build(path, columns, metadata, notes, convention=convention, side=side,
                  line_of=None, text=text, fmt="native")


def _write_parquet(path: Path, measurement: Measurement, metadata: dict[str, Any], *,
                   overwrite: bool) -> Path:
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        raise parquet_error(path) from None
    table = pa.Table.from_pandas(measurement.data, preserve_index=False)
    schema_meta = dict(table.schema.metadata or {})
    schema_meta.pop(b"pandas", None)
    schema_meta[PARQUET_KEY] = metadata_json(metadata).encode("utf-8")
    table = table.replace_schema_metadata(schema_meta)
    with atomic_path(path, overwrite=overwrite) as tmp:
        # measured float channels hardly compress; plain, uncompressed pages in one row
        # group read fastest and back into numpy without copies
        pq.write_table(table, tmp, compression="none", use_dictionary=False,
                       row_group_size=max(1, measurement.data.shape[0]))
    return path

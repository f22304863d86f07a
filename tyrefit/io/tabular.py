"""Shared text-table reading for the measurement readers (TTC-like, mapped CSV, native CSV).

One job: turn the numeric block of a delimited text file into float columns, and say
exactly where a bad cell is (file, line, column). The readers decide what the columns
mean; this module only knows about text.

Defects handled here, each with a note or a located error:

* CRLF line ends, a UTF-8 byte-order mark, Latin-1 text: read transparently.
* trailing separators (an empty last header cell and an all-empty last column): dropped.
* a last line without its newline (a file cut while being written): dropped, with a note.
* a non-numeric cell ("4.2 kN", "n/a"): error naming the line and the column.
* a line with more fields than the header: error naming the line.
* a blank-separated line with fewer fields (the values after the gap would shift): error
  naming the line; with a real delimiter the missing cells are read as NaN.
* fixed-width fields whose numbers touch: read by :func:`fixed_widths` widths.
* an empty file, a binary file: error.
"""

from __future__ import annotations

import os
import re
from collections import deque
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from tyrefit.errors import InputError
from tyrefit.io.input_files import require_file

#: bytes read to sniff a file (format detection, binary check, header lines)
SNIFF_BYTES = 65536


@dataclass
class TextTable:
    """Float columns read from a text file, with the file lines they came from.

    ``columns`` keeps the file's column order; ``first_line`` is the 1-based file line
    of the first data row; ``notes`` says what was dropped or repaired.
    """

    columns: dict[str, np.ndarray]
    first_line: int
    notes: list[str] = field(default_factory=list)
    text: dict[str, np.ndarray] = field(default_factory=dict)

    @property
    def n_rows(self) -> int:
        """Number of data rows."""
        return len(next(iter(self.columns.values()))) if self.columns else 0


def check_readable(path: Path) -> bytes:
    """Return the first bytes of ``path``; raise for a missing, empty or binary file."""
    require_file(path, "a measurement file")
    with open(path, "rb") as fh:
        head = fh.read(SNIFF_BYTES)
    if not head.strip():
        raise InputError("the file is empty", path=path,
                         hint="check that the export finished writing")
    if head.startswith(b"PAR1"):
        return head
    if b"\x00" in head:
        raise InputError(
            "the file is binary, not a text measurement file", path=path,
            hint="tyrefit reads text (CSV, TTC-like .dat, TYDEX .tdx) and Parquet; "
            "export MATLAB .mat or other binary data to text first")
    return head


def decode(raw: bytes) -> str:
    """Decode file bytes as UTF-8 (BOM removed), falling back to Latin-1."""
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        return raw.decode("latin-1")


def head_lines(head: bytes, n: int = 8) -> list[str]:
    """The first ``n`` lines of the sniffed bytes, without line ends."""
    text = decode(head)
    lines = text.splitlines()
    if not text.endswith(("\n", "\r")) and len(head) >= SNIFF_BYTES and lines:
        lines = lines[:-1]  # the sniff cut the last line
    return lines[:n]


def sniff_delimiter(line: str) -> str | None:
    """The delimiter of a header line: tab, comma, semicolon, or None for whitespace."""
    for sep in ("\t", ",", ";"):
        if sep in line:
            return sep
    return None


_WORD_UNITS = re.compile(r"\bdeg\s+([CF])\b")


def split_cells(line: str, delimiter: str | None) -> list[str]:
    """Split one header or units line into stripped cells.

    With whitespace delimiting, the two-word unit ``deg C`` stays one cell. Trailing
    empty cells (trailing separators) are removed.
    """
    line = line.rstrip("\r\n")
    if delimiter is None:
        cells = _WORD_UNITS.sub(r"deg_\1", line).split()
        cells = [c.replace("deg_", "deg ") for c in cells]
    else:
        cells = [c.strip().strip('"').strip() for c in line.split(delimiter)]
    while cells and cells[-1] == "":
        cells.pop()
    return cells


def read_numeric_block(
    path: Path,
    names: list[str],
    *,
    first_line: int,
    delimiter: str | None,
    decimal: str = ".",
    comment: str | None = None,
    stop_marker: str | None = None,
    text_columns: frozenset[str] = frozenset(),
    only: frozenset[str] | None = None,
    widths: list[int] | None = None,
) -> TextTable:
    """Read the numeric rows of ``path`` from file line ``first_line`` (1-based) on.

    ``names`` are the column names in file order. Rows are parsed by pandas' C engine;
    every cell must be a number or empty/NaN. ``stop_marker``: a line starting with it
    ends the block (TYDEX ``**``). ``text_columns`` are kept as strings. ``only``: the
    columns to convert (the others are skipped unread). ``widths``: read fixed-width
    fields of these widths instead of delimited ones (numbers may touch).
    """
    notes: list[str] = []
    sep = r"\s+" if delimiter is None else delimiter
    n_lines_to_read = None
    if stop_marker is not None:
        n_lines_to_read = _lines_until(path, first_line, stop_marker)
    options = dict(header=None, skiprows=first_line - 1, nrows=n_lines_to_read,
                   skip_blank_lines=True, encoding="latin-1", keep_default_na=True,
                   na_values=["NaN", "nan", "NA", "N/A", "n/a", "NOTAVAIL"])
    try:
        if widths is not None:
            frame = pd.read_fwf(path, widths=widths, **options)
        else:
            frame = pd.read_csv(path, sep=sep, engine="c", decimal=decimal,
                                comment=comment, **options)
    except pd.errors.EmptyDataError:
        raise InputError("the file has no data rows", path=path, line=first_line,
                         hint="the header was found but no numbers follow it") from None
    except pd.errors.ParserError as exc:
        line = _line_from_parser_error(str(exc))
        raise InputError(
            f"a data line has more fields than the {len(names)} columns of the header",
            path=path, line=line,
            hint="check the delimiter and that every line has one value per column",
        ) from None
    if frame.shape[0] == 0:
        raise InputError("the file has no data rows", path=path, line=first_line)
    frame = _drop_trailing_empty(frame, names, path, first_line)
    if stop_marker is None and not _ends_with_newline(path):
        last = _last_line_number(path)
        n_fields = len(split_cells(_last_line(path), delimiter))
        if n_fields < len(names):
            frame = frame.iloc[:-1]
            notes.append(f"last line {last} has {n_fields} of {len(names)} fields and no "
                         "line end (file cut while writing?): dropped")
            if frame.shape[0] == 0:
                raise InputError("the file has no complete data rows", path=path,
                                 line=last)
        else:
            notes.append(f"the file does not end with a line end; last line {last} kept "
                         f"(all {len(names)} fields present)")
    if delimiter is None and widths is None:
        _check_short_rows(frame, path, first_line, len(names), comment)
    columns: dict[str, np.ndarray] = {}
    text: dict[str, np.ndarray] = {}
    for i, name in enumerate(names):
        if only is not None and name not in only:
            continue
        if name in text_columns:
            text[name] = frame.iloc[:, i].astype(str).to_numpy()
            continue
        columns[name] = _as_float(frame.iloc[:, i], path=path, column=name,
                                  first_line=first_line, comment=comment)
    return TextTable(columns=columns, first_line=first_line, notes=notes, text=text)


def fixed_widths(lines: list[str], n_fields: int) -> list[int] | None:
    """Equal field widths of fixed-width data ``lines`` of ``n_fields`` numbers each.

    Fixed-width writers (FORTRAN ``8F10.4``, MATLAB ``%10f``) let wide numbers touch
    ("-9.2043-1001.1155"). The lines (a sample from the start of the block) are taken as
    fixed-width when they all have the same length, a multiple of ``n_fields``, and every
    slice of that width is a number; None otherwise (blank-separated reading then).
    """
    texts = [line.rstrip() for line in lines if line.strip()]
    if n_fields < 2 or not texts or len({len(t) for t in texts}) != 1:
        return None
    if len(texts[0]) % n_fields:
        return None
    width = len(texts[0]) // n_fields
    try:
        for text in texts:
            for start in range(0, len(text), width):
                float(text[start:start + width])
    except ValueError:
        return None
    return [width] * n_fields


def locate_row(path: Path, first_line: int, row: int, comment: str | None = None) -> int:
    """The 1-based file line of data row ``row`` (blank and comment lines skipped)."""
    seen = -1
    with open(path, encoding="latin-1", newline=None) as fh:
        for number, text in enumerate(fh, start=1):
            if number < first_line:
                continue
            stripped = text.strip()
            if not stripped or (comment and stripped.startswith(comment)):
                continue
            seen += 1
            if seen == row:
                return number
    return first_line + row


# --- internals ------------------------------------------------------------------------


def _as_float(series: pd.Series, *, path: Path, column: str, first_line: int,
              comment: str | None) -> np.ndarray:
    if pd.api.types.is_float_dtype(series.dtype) or pd.api.types.is_integer_dtype(
            series.dtype):
        return series.to_numpy(dtype=np.float64)
    numeric = pd.to_numeric(series, errors="coerce")
    bad = numeric.isna().to_numpy() & series.notna().to_numpy()
    if bad.any():
        row = int(np.flatnonzero(bad)[0])
        line = locate_row(path, first_line, row, comment)
        raise InputError(
            f"cell '{series.iloc[row]}' is not a number", path=path, line=line,
            column=column,
            hint="units belong in the units line or the mapping file, not in the cells; "
            "missing values may be empty or NaN")
    return numeric.to_numpy(dtype=np.float64)


def _check_short_rows(frame: pd.DataFrame, path: Path, first_line: int, n: int,
                      comment: str | None) -> None:
    """Blank-separated rows with fewer than ``n`` fields are corrupt: every value after
    the gap moves one column left, so they cannot be read as missing values."""
    suspects = np.flatnonzero(frame.iloc[:, n - 1].isna().to_numpy())
    if suspects.size == 0:
        return
    wanted = set(suspects.tolist())
    seen = -1
    with open(path, encoding="latin-1", newline=None) as fh:
        for number, line in enumerate(fh, start=1):
            stripped = line.strip()
            if number < first_line or not stripped or (comment and stripped.startswith(
                    comment)):
                continue
            seen += 1
            if seen in wanted and len(stripped.split()) < n:
                raise InputError(
                    f"a data line has {len(stripped.split())} of the {n} fields",
                    path=path, line=number,
                    hint="in blank-separated data a missing value shifts the ones after it; "
                    "write NaN for a missing value")
            if seen >= suspects[-1]:
                return


def _drop_trailing_empty(frame: pd.DataFrame, names: list[str], path: Path,
                         first_line: int) -> pd.DataFrame:
    n = len(names)
    if frame.shape[1] == n:
        return frame
    if frame.shape[1] < n:
        raise InputError(
            f"the data rows have {frame.shape[1]} fields but the header names {n} columns",
            path=path, line=first_line,
            hint="check the delimiter, or whether a header cell is duplicated")
    extra = frame.iloc[:, n:]
    if extra.isna().all().all():
        return frame.iloc[:, :n]
    row = int(np.flatnonzero(extra.notna().any(axis=1).to_numpy())[0])
    raise InputError(
        f"a data line has more fields than the {n} columns of the header",
        path=path, line=locate_row(path, first_line, row),
        hint="check the delimiter and that every line has one value per column")


def _ends_with_newline(path: Path) -> bool:
    with open(path, "rb") as fh:
        fh.seek(0, 2)
        size = fh.tell()
        if size == 0:
            return True
        fh.seek(size - 1)
        return fh.read(1) in (b"\n", b"\r")


def _last_line(path: Path) -> str:
    with open(path, "rb") as fh:
        fh.seek(0, 2)
        size = fh.tell()
        fh.seek(max(0, size - 65536))
        tail = fh.read()
    return decode(tail).splitlines()[-1] if tail.strip() else ""


def _last_line_number(path: Path) -> int:
    count = 0
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            count += block.count(b"\n")
    return count + 1


def _lines_until(path: Path, first_line: int, marker: str) -> int | None:
    """Number of non-blank lines from ``first_line`` up to the first ``marker`` line."""
    count = 0
    with open(path, encoding="latin-1", newline=None) as fh:
        for number, text in enumerate(fh, start=1):
            if number < first_line:
                continue
            stripped = text.strip()
            if stripped.startswith(marker):
                return count
            if stripped:
                count += 1
    return None


_PARSER_LINE = re.compile(r"line (\d+)")


def _line_from_parser_error(message: str) -> int | None:
    m = _PARSER_LINE.search(message)
    return int(m.group(1)) if m else None


#: rows formatted per block when writing with pyarrow (blocks are formatted in threads)
WRITE_CHUNK_ROWS = 200_000


def write_delimited(fh, frame: pd.DataFrame, *, delimiter: str = "\t",
                    header: bool = False) -> None:
    """Write ``frame`` as delimited text to the binary file ``fh``.

    Floats are written in their shortest round-trip form, so reading back gives the same
    numbers. Missing values become ``NaN``. pyarrow's CSV writer is used when it is
    installed (about ten times faster), pandas otherwise.
    """
    has_missing = bool(frame.isna().to_numpy().any()) if frame.size else False
    try:
        import pyarrow as pa
        import pyarrow.csv as pa_csv
    except ImportError:
        pa = None
    if pa is not None and not has_missing:
        def encode(start: int):
            block = frame.iloc[start:start + WRITE_CHUNK_ROWS]
            sink = pa.BufferOutputStream()
            options = pa_csv.WriteOptions(include_header=header and start == 0,
                                          delimiter=delimiter, quoting_style="none")
            pa_csv.write_csv(pa.Table.from_pandas(block, preserve_index=False), sink,
                             write_options=options)
            return sink.getvalue()

        # blocks formatted in parallel, written in order, at most 2 per thread in memory
        workers = max(1, min(4, os.cpu_count() or 1))
        with ThreadPoolExecutor(max_workers=workers) as pool:
            pending: deque = deque()
            for start in range(0, max(len(frame), 1), WRITE_CHUNK_ROWS):
                pending.append(pool.submit(encode, start))
                if len(pending) > 2 * workers:
                    fh.write(pending.popleft().result())
            while pending:
                fh.write(pending.popleft().result())
        return
    text = frame.to_csv(sep=delimiter, header=header, index=False, na_rep="NaN",
                        lineterminator="\n")
    fh.write(text.encode("utf-8"))


"""Lossless model of a TeimOrbit (``.tir``) property file: parse, inspect, edit, render.

This layer knows the *syntax* of the format and nothing about tyre models:

* ``[SECTION]`` headers, in any order, repeated sections allowed;
* ``KEY = value`` entries, the value a number (``1.2345e+001``, ``-.5``, Fortran
  ``1.0D+00``), a quoted string (``'MF_05'``, ``''``) or a bare word;
* comments: full lines starting with ``$`` or ``!``, and trailing ``$ ...`` / ``! ...``
  after a value (outside quotes);
* table sections (``[SHAPE]``, ``[BOTTOMING_CURVE]``, ``[DEFLECTION_LOAD_CURVE]``, any
  ``*_CURVE`` / ``*_TABLE`` / ``*_MAP`` section, or any section after a ``{col col}`` header
  or a ``(BLOCK)`` line): rows of numbers or quoted strings separated by spaces or tabs;
* vendor sections (``[GOODYEAR]``, anything but the standard TeimOrbit / Magic Formula
  sections, see :data:`ENTRY_SECTIONS`): rows of numbers or strings become a table, other
  lines without ``=`` are kept as ``text`` lines (not an error; ``tyrefit check`` warns);
* CRLF, LF or CR line endings (kept per line), tabs, trailing whitespace, a UTF-8 BOM.

Text that is plainly another format (an HTML page saved instead of the raw file, JSON)
gives a single error at line 1 instead of one per line.

``render(parse(text)) == text`` for every file: each :class:`TirLine` keeps its exact text
and line ending, so a document written back unchanged is byte-identical. Edits go through
:class:`TirEditor`, which changes only the value (or key) characters of a line and keeps
its alignment and trailing comment.

Parsing collects every problem as a :class:`~tyrefit.errors.PropertyFileError` naming
the file, line and key; :func:`parse_tir` raises the first one, :func:`parse_tir_text`
returns them all (``tyrefit check`` lists them).
"""

from __future__ import annotations

import re
from collections.abc import Iterator
from dataclasses import dataclass, field, replace
from pathlib import Path

from tyrefit.errors import PropertyFileError
from tyrefit.io.input_files import require_file

#: table sections known without a ``{...}`` header (rows without ``=``)
TABLE_SECTIONS = frozenset({"SHAPE", "BOTTOMING_CURVE", "DEFLECTION_LOAD_CURVE"})
_TABLE_SUFFIXES = ("_CURVE", "_TABLE", "_MAP")
#: TeimOrbit / Magic Formula sections made of ``KEY = value`` lines only: a line without
#: ``=`` there is an error. In any other (vendor) section, such as ``[GOODYEAR]``, it is
#: kept as a ``text`` line.
ENTRY_SECTIONS = frozenset({"", "MDI_HEADER", "UNITS", "MODEL", "DIMENSION",
                            "OPERATING_CONDITIONS", "TIRE_CONDITIONS", "INERTIA", "VERTICAL",
                            "STRUCTURAL", "CONTACT_PATCH"})
_ENTRY_SUFFIXES = ("_COEFFICIENTS", "_RANGE")

NUMBER = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eEdD][+-]?\d+)?")
_KEY = re.compile(r"[A-Za-z_][A-Za-z0-9_.\-]*")
_TOKEN = re.compile(r"'[^']*'|\"[^\"]*\"|\S+")
_EOL = re.compile(r"\r\n|\n|\r")

Value = float | str


def parse_number(text: str) -> float | None:
    """The float written as ``text`` (Fortran ``D`` exponents accepted), or None."""
    text = text.strip()
    if not NUMBER.fullmatch(text):
        return None
    return float(text.replace("D", "e").replace("d", "e"))


@dataclass(frozen=True)
class TirLine:
    """One physical line of a ``.tir`` file.

    ``kind`` is ``blank``, ``comment``, ``section``, ``entry``, ``table_header``,
    ``table_block``, ``row``, ``text`` (a line without ``=`` in a vendor section, kept
    as written) or ``invalid`` (a line that did not parse; only in tolerant parses).
    ``section`` is the upper-case name of the enclosing section (``""`` before the first
    one). For entries, ``key`` is the key as written, ``value`` the parsed value (float or
    str), ``quoted`` whether the string was quoted and ``span`` the character range of
    the value text in ``text``. For rows, ``cells`` holds the values.
    """

    number: int
    text: str
    eol: str
    kind: str
    section: str = ""
    key: str = ""
    value: Value | None = None
    quoted: bool = False
    span: tuple[int, int] = (0, 0)
    cells: tuple[Value, ...] = ()

    @property
    def value_text(self) -> str:
        """The value exactly as written (quotes included)."""
        return self.text[self.span[0]:self.span[1]]

    @property
    def is_number(self) -> bool:
        return self.kind == "entry" and isinstance(self.value, float)

    @property
    def number_value(self) -> float | None:
        """The number an entry gives: its value, or a number written in quotes
        (``'4850'``, as some exporters write them); None when it is not a number."""
        if isinstance(self.value, float):
            return self.value
        if self.quoted and isinstance(self.value, str):
            return parse_number(self.value)
        return None


@dataclass(frozen=True)
class TirTable:
    """A table section (or one table inside a section): header names and rows.

    Values are as written in the file (no unit conversion); ``line`` is where the table
    starts (not compared).
    """

    section: str
    header: tuple[str, ...]
    rows: tuple[tuple[Value, ...], ...]
    block: str = ""
    line: int = field(default=0, compare=False)


@dataclass(frozen=True)
class TirDocument:
    """A parsed ``.tir`` file: its lines, in order, with their exact text."""

    lines: tuple[TirLine, ...]
    encoding: str = "utf-8"
    bom: bool = False
    source: str | None = field(default=None, compare=False)

    def render(self) -> str:
        """The file text (identical to the parsed text if nothing was edited)."""
        return "".join(line.text + line.eol for line in self.lines)

    def to_bytes(self) -> bytes:
        """The file bytes, in the original encoding (BOM kept)."""
        data = self.render().encode(self.encoding)
        return (b"\xef\xbb\xbf" + data) if self.bom else data

    @property
    def newline(self) -> str:
        """The dominant line ending (``\\r\\n`` for new files and ties)."""
        counts: dict[str, int] = {}
        for line in self.lines:
            if line.eol:
                counts[line.eol] = counts.get(line.eol, 0) + 1
        if not counts:
            return "\r\n"
        return max(counts, key=lambda e: (counts[e], e == "\r\n"))

    def with_line_endings(self, eol: str) -> TirDocument:
        """The same document with every line ending ``eol`` (the last one included)."""
        lines = tuple(replace(line, eol=eol) for line in self.lines)
        return TirDocument(lines, self.encoding, self.bom, self.source)

    def entries(self) -> Iterator[TirLine]:
        """All ``KEY = value`` lines, in file order."""
        return (line for line in self.lines if line.kind == "entry")

    def sections(self) -> list[str]:
        """Section names in file order (repeated sections appear repeatedly)."""
        return [line.section for line in self.lines if line.kind == "section"]

    def find(self, key: str, section: str | None = None) -> TirLine | None:
        """The entry called ``key`` (case-insensitive), optionally in ``section``; of a
        key given more than once, the last (the rule of the reader, checker and writer)."""
        key = key.upper()
        found = None
        for line in self.entries():
            if line.key.upper() == key and (section is None or line.section == section.upper()):
                found = line
        return found

    def section_entries(self, section: str) -> dict[str, TirLine]:
        """The entries of ``section`` by upper-case key (later duplicates win)."""
        section = section.upper()
        return {line.key.upper(): line for line in self.entries() if line.section == section}

    def tables(self) -> list[TirTable]:
        """Every table in file order (a repeated table section gives several tables)."""
        tables: list[TirTable] = []
        current: dict | None = None

        def close() -> None:
            if current is not None and (current["rows"] or current["header"]):
                tables.append(TirTable(current["section"], current["header"],
                                       tuple(current["rows"]), current["block"],
                                       current["line"]))

        def start(line: TirLine, header: tuple[str, ...] = (), block: str = "") -> dict:
            return {"section": line.section, "header": header, "rows": [], "block": block,
                    "line": line.number}

        for line in self.lines:
            if line.kind == "section" or (line.kind == "entry" and current
                                          and current["rows"]):
                close()
                current = None
            elif line.kind == "table_block":
                close()
                current = start(line, block=line.text.strip()[1:-1].strip())
            elif line.kind == "table_header":
                if current is not None and current["block"] and not current["rows"] \
                        and not current["header"]:
                    current["header"] = _header_names(line.text)
                else:
                    close()
                    current = start(line, header=_header_names(line.text))
            elif line.kind == "row":
                if current is None:
                    current = start(line)
                current["rows"].append(line.cells)
        close()
        return tables


def is_table_section(name: str) -> bool:
    """True for sections whose body is a table even without a ``{...}`` header."""
    name = name.upper()
    return name in TABLE_SECTIONS or name.endswith(_TABLE_SUFFIXES)


def is_entry_section(name: str) -> bool:
    """True for the standard sections whose every line must be ``KEY = value``."""
    name = name.upper()
    return name in ENTRY_SECTIONS or name.endswith(_ENTRY_SUFFIXES)


def _header_names(text: str) -> tuple[str, ...]:
    inner = text.strip()
    inner = inner[1:inner.index("}")] if "}" in inner else inner[1:]
    return tuple(inner.split())


# ------------------------------------------------------------------ parsing


def read_tir_text(path: str | Path) -> tuple[str, str, bool]:
    """Read ``path`` → (text, encoding, had BOM); reject missing, empty and binary files."""
    path = Path(path)
    require_file(path, "a .tir property file", PropertyFileError)
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise PropertyFileError(f"cannot read the file: {exc.strerror}", path=path) from None
    if b"\x00" in raw:
        raise PropertyFileError(
            "binary file, not a .tir property file", path=path,
            hint="a .tir file is plain text with [SECTION] headers and KEY = value lines",
        )
    bom = raw.startswith(b"\xef\xbb\xbf")
    if bom:
        raw = raw[3:]
    try:
        text, encoding = raw.decode("utf-8"), "utf-8"
    except UnicodeDecodeError:
        text, encoding = raw.decode("latin-1"), "latin-1"
    if not text.strip():
        raise PropertyFileError(
            "empty file", path=path,
            hint="a .tir file needs at least [MODEL] and the tyre's parameters",
        )
    return text, encoding, bom


def parse_tir(path: str | Path) -> TirDocument:
    """Parse a ``.tir`` file; raise the first problem as :class:`PropertyFileError`."""
    text, encoding, bom = read_tir_text(path)
    doc, problems = parse_tir_text(text, source=str(path), encoding=encoding, bom=bom)
    if problems:
        raise problems[0]
    return doc


#: this many lines that do not parse, before any section or entry, end the reading
JUNK_LINES = 50


def parse_tir_text(
    text: str, *, source: str | None = None, encoding: str = "utf-8", bom: bool = False
) -> tuple[TirDocument, list[PropertyFileError]]:
    """Parse ``.tir`` text tolerantly → (document, problems).

    Lines that do not parse become ``invalid`` lines (their text is kept) and produce one
    :class:`PropertyFileError` each, naming ``source``, the line and the key.
    """
    lines: list[TirLine] = []
    problems: list[PropertyFileError] = []
    foreign = foreign_format(text)
    if foreign is not None:
        what, hint = foreign
        doc = TirDocument(tuple(TirLine(i + 1, body, "\n", "invalid")
                                for i, body in enumerate(text.splitlines())),
                          encoding=encoding, bom=bom, source=source)
        return doc, [PropertyFileError(f"{what}, not a .tir property file", path=source,
                                       line=1, hint=hint)]
    section = ""
    table_mode = False
    pieces = _EOL.split(text)
    endings = _EOL.findall(text)
    for index, body in enumerate(pieces):
        eol = endings[index] if index < len(endings) else ""
        if index == len(pieces) - 1 and body == "" and eol == "":
            break
        number = index + 1
        try:
            line = _parse_line(body, eol, number, section, table_mode)
        except PropertyFileError as exc:
            if index == len(pieces) - 1 and eol == "" and len(pieces) > 1:
                exc.hint = "the last line has no line ending and does not parse: is the " \
                    "file truncated (an interrupted download or copy)?"
            problems.append(exc.located(path=source, line=number))
            lines.append(TirLine(number, body, eol, "invalid", section))
            if len(problems) >= JUNK_LINES and not any(
                    line.kind in ("section", "entry") for line in lines):
                problems.insert(0, PropertyFileError(
                    f"not a .tir property file: none of its first {number} lines is a "
                    "[SECTION] header or a KEY = value line (reading stopped here)",
                    path=source, line=number,
                    hint="a .tir file has [SECTION] headers followed by KEY = value lines"))
                break
            continue
        if line.kind == "section":
            section = line.section
            table_mode = is_table_section(section)
        elif line.kind in ("table_header", "table_block"):
            table_mode = True
        lines.append(line)
    doc = TirDocument(tuple(lines), encoding=encoding, bom=bom, source=source)
    if not problems and not any(line.kind in ("entry", "row") for line in lines):
        problems.append(PropertyFileError(
            "no KEY = value lines: not a .tir property file", path=source,
            hint="a .tir file has [SECTION] headers followed by KEY = value lines",
        ))
    return doc, problems


#: (pattern on the first non-blank line, what the file is, hint)
_FOREIGN = (
    (re.compile(r"<(!doctype|html|\?xml|head|body)\b", re.I), "an HTML or XML page",
     "this is a web page (e.g. a repository's page for the file): download the raw file"),
    (re.compile(r"[{\[]\s*(\"|\{|$)"), "a JSON document",
     "tyrefit reads JSON tyre data with other commands; a .tir file is plain text with "
     "[SECTION] headers and KEY = value lines"),
)


def foreign_format(text: str) -> tuple[str, str] | None:
    """(what the text is, hint) when it is plainly another format (HTML, XML, JSON),
    else None. A ``.tir`` file starts with a comment, a blank line or a ``[SECTION]``."""
    first = next((line.strip() for line in text.splitlines() if line.strip()), "")
    if first.startswith("[") and _KEY.fullmatch(first[1:first.find("]")].strip() or "-"):
        return None
    for pattern, what, hint in _FOREIGN:
        if pattern.match(first):
            return what, hint
    return None


def _parse_line(body: str, eol: str, number: int, section: str, table_mode: bool) -> TirLine:
    stripped = body.strip()
    if not stripped:
        return TirLine(number, body, eol, "blank", section)
    if stripped[0] in "$!":
        return TirLine(number, body, eol, "comment", section)
    if stripped[0] == "[":
        return _parse_section(body, eol, number)
    if table_mode and stripped[0] in "'\"":
        return TirLine(number, body, eol, "row", section, cells=_parse_row(_code_part(body)))
    if "=" in _code_part(body):
        return _parse_entry(body, eol, number, section)
    if stripped[0] == "{":
        if "}" not in stripped:
            raise PropertyFileError("table header without closing '}'",
                                    hint="write a header like {pen fz}")
        return TirLine(number, body, eol, "table_header", section)
    if stripped[0] == "(" and stripped.endswith(")"):
        return TirLine(number, body, eol, "table_block", section)
    if not table_mode and not is_entry_section(section):
        try:
            return TirLine(number, body, eol, "row", section,
                           cells=_parse_row(_code_part(body)))
        except PropertyFileError:
            return TirLine(number, body, eol, "text", section)
    if not table_mode:
        where = f"in [{section}]" if section else "before the first [SECTION]"
        raise PropertyFileError(
            f"line without '=' {where}: {_show(stripped)}",
            hint="parameters are written KEY = value; rows without '=' belong only in "
            "table sections such as [SHAPE] or after a {col col} header",
        )
    return TirLine(number, body, eol, "row", section, cells=_parse_row(_code_part(body)))


def _parse_section(body: str, eol: str, number: int) -> TirLine:
    stripped = body.strip()
    if "]" not in stripped:
        raise PropertyFileError(
            f"section header without closing ']': {_show(stripped)}",
            hint="write section headers like [VERTICAL]",
        )
    name = stripped[1:stripped.index("]")].strip()
    rest = stripped[stripped.index("]") + 1:].strip()
    if not name or not _KEY.fullmatch(name) or (rest and rest[0] not in "$!"):
        raise PropertyFileError(f"malformed section header: {_show(stripped)}",
                                hint="write section headers like [VERTICAL]")
    return TirLine(number, body, eol, "section", name.upper())


def _parse_entry(body: str, eol: str, number: int, section: str) -> TirLine:
    eq = body.index("=")
    key = body[:eq].strip()
    if not _KEY.fullmatch(key):
        raise PropertyFileError(
            f"malformed key {key!r}" if key else "line starts with '=' (no key)",
            column=key or None,
            hint="keys are names like FNOMIN or UNLOADED_RADIUS",
        )
    start = eq + 1
    while start < len(body) and body[start] in " \t":
        start += 1
    end = _comment_start(body, start)
    while end > start and body[end - 1] in " \t":
        end -= 1
    text = body[start:end]
    value: Value
    quoted = False
    if text[:1] in ("'", '"'):
        quote = text[0]
        if len(text) < 2 or not text.endswith(quote):
            raise PropertyFileError(
                f"unterminated quoted string in {key} = {_show(text)}", column=key,
                hint=f"close the string with {quote} (is the file truncated?)",
            )
        value, quoted = text[1:-1], True
    else:
        number_value = parse_number(text)
        value = number_value if number_value is not None else text
    return TirLine(number, body, eol, "entry", section, key=key, value=value,
                   quoted=quoted, span=(start, end))


def _parse_row(code: str) -> tuple[Value, ...]:
    cells: list[Value] = []
    for token in _TOKEN.findall(code):
        if token[0] in "'\"":
            cells.append(token[1:-1])
            continue
        number = parse_number(token)
        if number is None:
            raise PropertyFileError(
                f"table row has a non-number {_show(token)}",
                hint="table rows are numbers separated by spaces or tabs",
            )
        cells.append(number)
    return tuple(cells)


def _comment_start(body: str, start: int = 0) -> int:
    """Index where a trailing ``$``/``!`` comment starts (outside quotes), else len."""
    quote = ""
    for i in range(start, len(body)):
        ch = body[i]
        if quote:
            if ch == quote:
                quote = ""
        elif ch in "'\"":
            quote = ch
        elif ch in "$!":
            return i
    return len(body)


def _code_part(body: str) -> str:
    return body[:_comment_start(body)]


def _show(text: str, limit: int = 40) -> str:
    return repr(text if len(text) <= limit else text[:limit] + "...")


# ------------------------------------------------------------------ editing


class TirEditor:
    """Edit a :class:`TirDocument` while keeping everything not edited byte-identical.

    Values are replaced in place (padding after the value absorbs length changes, so
    trailing comments keep their column); new entries are inserted at the end of their
    section (created at the end of the file if absent) in the document's own alignment.
    """

    def __init__(self, doc: TirDocument) -> None:
        self._lines: list[TirLine | None] = list(doc.lines)
        self._added: dict[int, list[str]] = {}
        self._new_sections: dict[str, list[str]] = {}
        self._doc = doc
        self._eq_column = _typical_eq_column(doc)

    def set_value(self, line: TirLine, text: str) -> None:
        """Replace the value text of entry ``line`` (``text`` as it should appear)."""
        current = self._current(line)
        start, end = current.span
        rest = current.text[end:]
        pad = len(rest) - len(rest.lstrip(" "))
        if rest.strip() and pad:
            rest = " " * max(1, pad - (len(text) - (end - start))) + rest[pad:]
        body = current.text[:start] + text + rest
        self._store(line, replace(current, text=body, span=(start, start + len(text))))

    def rename(self, line: TirLine, key: str) -> None:
        """Change the key of entry ``line`` (the ``=`` column kept where possible)."""
        current = self._current(line)
        eq = current.text.index("=")
        head = current.text[:eq]
        indent = head[: len(head) - len(head.lstrip())]
        tail = head[len(indent) + len(current.key):]
        if "\t" in tail or not tail:
            new_head = indent + key + tail
        else:
            width = len(current.key) + len(tail)
            new_head = indent + (key.ljust(width) if len(key) < width else key + " ")
        shift = len(new_head) - eq
        span = (current.span[0] + shift, current.span[1] + shift)
        self._store(line, replace(current, text=new_head + current.text[eq:], key=key,
                                  span=span))

    def delete(self, line: TirLine) -> None:
        """Remove entry ``line``."""
        self._lines[line.number - 1] = None

    def add_entry(self, section: str, key: str, value_text: str, comment: str = "") -> None:
        """Add ``key = value`` at the end of ``section`` (creating the section if needed)."""
        text = self.format_entry(key, value_text, comment)
        section = section.upper()
        anchor = self._section_end(section)
        if anchor is not None:
            self._added.setdefault(anchor, []).append(text)
            return
        if section not in self._new_sections:
            self._new_sections[section] = [rule(section.lower()), f"[{section}]"]
        self._new_sections[section].append(text)

    def add_table(self, table: TirTable) -> None:
        """Append ``table`` as a new table section at the end of the file."""
        lines = [rule(table.section.lower()), f"[{table.section}]"]
        if table.block:
            lines.append(f"({table.block})")
        if table.header:
            lines.append("{" + " ".join(table.header) + "}")
        lines += [" " + "  ".join(_cell_text(c) for c in row) for row in table.rows]
        self._new_sections[f"table {len(self._new_sections)}"] = lines

    def format_entry(self, key: str, value_text: str, comment: str = "") -> str:
        """An entry line in this document's alignment."""
        head = f"{key:<{max(self._eq_column, len(key) + 1)}}= {value_text}"
        if comment:
            head = f"{head:<{self._eq_column + 20}} ${comment}"
        return head

    def document(self) -> TirDocument:
        """The edited document (re-parsed, so line numbers and kinds are consistent)."""
        eol = self._doc.newline
        texts: list[str] = []
        endings: list[str] = []
        for index, line in enumerate(self._lines):
            if line is not None:
                texts.append(line.text)
                endings.append(line.eol)
            for text in self._added.get(index, []):
                texts.append(text)
                endings.append(eol)
        for lines in self._new_sections.values():
            texts += lines
            endings += [eol] * len(lines)
        # a line that had no line ending (the old last line) needs one if text follows
        out = "".join(text + (ending or (eol if i < len(texts) - 1 else ""))
                      for i, (text, ending) in enumerate(zip(texts, endings, strict=True)))
        doc, problems = parse_tir_text(out, source=self._doc.source,
                                       encoding=self._doc.encoding, bom=self._doc.bom)
        if problems:
            raise problems[0]
        return doc

    def _current(self, line: TirLine) -> TirLine:
        current = self._lines[line.number - 1]
        if current is None:
            raise ValueError(f"line {line.number} was deleted")
        return current

    def _store(self, line: TirLine, new: TirLine) -> None:
        self._lines[line.number - 1] = new

    def _section_end(self, section: str) -> int | None:
        """Index of the last entry/row of the last occurrence of ``section``."""
        last = None
        in_section = False
        for index, line in enumerate(self._doc.lines):
            if line.kind == "section":
                in_section = line.section == section
                if in_section:
                    last = index
            elif in_section and line.kind in ("entry", "row", "table_header", "table_block"):
                last = index
        return last


def rule(title: str) -> str:
    """A ``$-----title`` separator comment."""
    return "$" + "-" * max(4, 70 - len(title)) + title


def _typical_eq_column(doc: TirDocument) -> int:
    counts: dict[int, int] = {}
    for line in doc.entries():
        head = line.text[: line.text.index("=")]
        if "\t" not in head and not head.startswith(" "):
            counts[len(head)] = counts.get(len(head), 0) + 1
    return max(counts, key=counts.__getitem__) if counts else 25


def _cell_text(cell: Value) -> str:
    return f"'{cell}'" if isinstance(cell, str) else format_number(cell)


def format_number(value: float) -> str:
    """Shortest exact text of ``value`` (``repr`` precision; integers without ``.0``)."""
    value = float(value)
    if value == 0.0:
        return "-0.0" if str(value).startswith("-") else "0"
    if value.is_integer() and abs(value) < 1e15:
        return str(int(value))
    return repr(value)


def format_string(value: str) -> str:
    """A quoted ``.tir`` string."""
    return f"'{value}'"

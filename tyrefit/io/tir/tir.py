"""``.tir`` tyre property files: read into a :class:`~tyrefit.params.ParameterSet`, write back.

Reading (:func:`load_tir`) runs four steps, each in its own module:

1. :mod:`tyrefit.io.tir.document` parses the TeimOrbit syntax losslessly (comments,
   section order, tables, unknown keys, line endings);
2. :func:`select_dialect` chooses the model (Magic Formula by FITTYP /
   PROPERTY_FILE_FORMAT through :mod:`tyrefit.io.tir.mf`; any other registered ``.tir``
   model by its ``tir_format``, :mod:`tyrefit.io.tir.dialects`) and says why:

   a. the Magic Formula table decides from ``FITTYP`` and ``PROPERTY_FILE_FORMAT``;
   b. otherwise any registered model with ``file_format == "tir"`` whose ``tir_format``
      (or one of its ``tir_formats``) equals the file's ``PROPERTY_FILE_FORMAT``
      (case-insensitive) is chosen, with its spec names as the ``.tir`` keys;
   c. otherwise the file is refused with the list of known formats;
3. :mod:`tyrefit.io.tir.units` converts the file's ``[UNITS]`` to SI, using each
   parameter's unit from the model's spec;
4. this module maps keys to spec names (aliases resolved, original spelling kept), fills
   defaults from the spec and builds the set with ``spec.make``.

The set's ``meta`` holds ``source``, ``format="tir"``, ``dialect``, ``equation_set`` (the
reason for the model choice), ``document`` (the parsed file), ``units`` (the declared
``[UNITS]``), ``lines`` (name → line), ``spellings`` (name → key as written, where it
differs) and ``notes``. ``extras`` holds every key the model does not know, string
settings included (``TYRESIDE``, ``PROPERTY_FILE_FORMAT``, ``FILE_TYPE``, ...), as written
(no unit conversion), and each table section as ``extras["[SHAPE]"]``: a tuple of
:class:`~tyrefit.io.tir.document.TirTable` (a repeated section gives several).

Writing (:func:`write_tir`) edits the source document when there is one (so comments,
order, alignment and unknown keys survive, and unchanged values keep their original
text), or builds a clean, complete file from the spec sections. ``dialect=`` retargets a
file (``"MF_05"``, ``"PAC2002"``, ``"MF_61"``, ``"MF_62"``, or a model's ``tir_format``).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from tyrefit import models
from tyrefit._version import __version__
from tyrefit.core import TyreModel
from tyrefit.errors import OutputError, ParameterError, PropertyFileError, did_you_mean
from tyrefit.io.atomic import atomic_path
from tyrefit.io.tir import mf as tir_mf
from tyrefit.io.tir.dialects import (
    OTHER_FORMATS,
    Selection,
    TirDialect,
    generic_dialect,
    model_formats,
    setting,
    tir_models,
)
from tyrefit.io.tir.document import (
    TirDocument,
    TirEditor,
    TirLine,
    format_number,
    format_string,
    parse_tir_text,
    read_tir_text,
    rule,
)
from tyrefit.io.tir.units import SI, SI_SPELLING, UnitSystem, document_units
from tyrefit.params import ParameterSet, ParameterSpec

#: keys that belong in [MDI_HEADER] when tyrefit adds them
MDI_KEYS = ("FILE_TYPE", "FILE_VERSION", "FILE_FORMAT")


@dataclass
class TirReading:
    """What the reader learnt from one file (``load_tir`` and ``tyrefit check`` use it).

    ``values`` are the SI values the file gives (spec names); ``linked`` the names that
    took another item's value (see :class:`~tyrefit.io.tir.dialects.TirDialect`);
    ``problems`` every error found (a strict read raises the first).
    """

    document: TirDocument
    selection: Selection | None = None
    model: TyreModel | None = None
    units: UnitSystem = SI
    values: dict[str, float] = field(default_factory=dict)
    linked: dict[str, str] = field(default_factory=dict)
    lines: dict[str, int] = field(default_factory=dict)
    spellings: dict[str, str] = field(default_factory=dict)
    extras: dict[str, Any] = field(default_factory=dict)
    duplicates: dict[str, list[int]] = field(default_factory=dict)
    quoted_numbers: dict[str, int] = field(default_factory=dict)
    problems: list[PropertyFileError] = field(default_factory=list)
    params: ParameterSet | None = None

    @property
    def notes(self) -> list[str]:
        """Reader notes: dialect remarks and duplicated keys."""
        out = list(self.selection.notes) if self.selection else []
        for name, numbers in self.duplicates.items():
            out.append(f"{name} is given {len(numbers)} times (lines "
                       + ", ".join(map(str, numbers)) + "); the last value is used")
        for name, number in self.quoted_numbers.items():
            out.append(f"{name} (line {number}) is a number written in quotes; read as "
                       "the number")
        return out


def load_tir(path: str | Path) -> tuple[str, ParameterSet]:
    """Read a ``.tir`` file → (model name, parameters in SI, ISO-W).

    Raises :class:`PropertyFileError` (naming the file, line and key, with a hint) for
    a file that cannot be read, does not parse, names no known model, lacks a required
    value (``FNOMIN``, ``UNLOADED_RADIUS`` for the Magic Formula) or has a value out of
    its bounds.
    """
    reading = read_tir(path, strict=True)
    assert reading.model is not None and reading.params is not None
    return reading.model.name, reading.params


def read_tir(path: str | Path, *, strict: bool = False) -> TirReading:
    """Read a ``.tir`` file into a :class:`TirReading`.

    ``strict`` raises the first problem; otherwise problems are collected and as much as
    possible is read (``tyrefit check``). A missing, empty or binary file always raises.
    """
    text, encoding, bom = read_tir_text(path)
    doc, problems = parse_tir_text(text, source=str(path), encoding=encoding, bom=bom)
    if strict and problems:
        raise problems[0]
    reading = TirReading(doc, problems=problems)
    if problems and not any(doc.entries()):  # not a .tir file at all: one error is enough
        return reading
    _read_units(reading)
    try:
        reading.selection = select_dialect(doc)
    except PropertyFileError as exc:
        reading.problems.append(exc)
    if strict and reading.problems:
        raise reading.problems[0]
    if reading.selection is None:
        return reading
    reading.model = models.get(reading.selection.dialect.model)
    _read_values(reading)
    _build(reading, strict=strict)
    return reading


def _read_units(reading: TirReading) -> None:
    try:
        reading.units = document_units(reading.document)
    except PropertyFileError as exc:
        reading.problems.append(exc)


def name_resolver(spec: ParameterSpec, dialect: TirDialect) -> Callable[[str], str | None]:
    """A function file key → spec name (case-insensitive, dialect aliases), or None."""
    names = {name.upper(): name for name in spec}
    names.update({alias.upper(): spec.canonical(alias) for alias in spec.aliases})
    for alias, name in dialect.read_aliases.items():
        if name in spec:
            names.setdefault(alias.upper(), spec[name].name)
    return lambda key: names.get(key.upper())


def _read_values(reading: TirReading) -> None:
    doc = reading.document
    spec = reading.model.spec
    dialect = reading.selection.dialect
    resolve = name_resolver(spec, dialect)
    seen: dict[str, list[int]] = {}
    for line in doc.entries():
        if line.section == "UNITS":
            continue
        name = resolve(line.key)
        seen.setdefault(name or line.key, []).append(line.number)
        if name is None:
            reading.extras[line.key] = line.value
            continue
        value = line.number_value
        if value is None:
            reading.problems.append(_not_a_number(doc, line, spec, name))
            continue
        if not isinstance(line.value, float):
            reading.quoted_numbers[name] = line.number
        try:
            factor = reading.units.factor(spec[name].unit)
        except ValueError as exc:  # a spec unit the converter does not know: a bug
            raise ValueError(f"{name}: {exc}") from None
        reading.values[name] = value * factor
        reading.lines[name] = line.number
        if line.key != name:
            reading.spellings[name] = line.key
    reading.duplicates = {k: v for k, v in seen.items() if len(v) > 1}
    for table in doc.tables():
        key = f"[{table.section}]"
        reading.extras[key] = (*reading.extras.get(key, ()), table)
    for name, other in dialect.linked_defaults.items():
        if name in spec and name not in reading.values and other in reading.values:
            reading.values[name] = reading.values[other]
            reading.linked[name] = other


def _not_a_number(doc: TirDocument, line: TirLine, spec: ParameterSpec,
                  name: str) -> PropertyFileError:
    unit = spec[name].unit
    what = "has no value" if line.value_text == "" else \
        f"= {line.value_text} is not a number"
    return PropertyFileError(
        f"{line.key} {what}", path=doc.source, line=line.number, column=line.key,
        hint=f"{name} is a numeric parameter" + (f" [{unit}]" if unit != "-" else "")
        + ": write a number such as 1.25 or -3.5e-2",
    )


def _build(reading: TirReading, *, strict: bool) -> None:
    doc = reading.document
    spec = reading.model.spec
    dialect = reading.selection.dialect
    required = [n for n in dialect.required if n in spec] + \
        [n for n, p in spec.items() if p.required and n not in dialect.required]
    unreadable = {str(p.column).upper() for p in reading.problems if p.column}
    for name in required:  # a value that is there but unreadable was reported already
        if name not in reading.values and name.upper() not in unreadable:
            unit = spec[name].unit
            reading.problems.append(PropertyFileError(
                f"required parameter {name} is missing", path=doc.source, column=name,
                hint=f"{name} ({spec[name].doc} [{unit}]) has no default: add "
                f"'{name} = ...' to [{spec[name].section or 'MODEL'}]",
            ))
    for name, value in reading.values.items():
        try:
            spec[name].check(value)
        except ParameterError as exc:
            reading.problems.append(PropertyFileError(
                exc.message, path=doc.source, line=reading.lines.get(name), column=name,
                hint=exc.hint))
    if strict and reading.problems:
        raise reading.problems[0]
    if any(n not in reading.values for n in required):
        return
    meta = {
        "source": doc.source, "format": "tir", "dialect": dialect.name,
        "equation_set": reading.selection.reason, "document": doc,
        "units": dict(reading.units.declared), "lines": dict(reading.lines),
        "spellings": dict(reading.spellings), "notes": reading.notes,
    }
    if reading.problems:  # tolerant read: keep the values as they are for the lint
        complete = {n: reading.values.get(n, p.default) for n, p in spec.items()}
        defaulted = frozenset(n for n in spec if n not in reading.values)
        reading.params = ParameterSet(spec, complete, extras=reading.extras, meta=meta,
                                      defaulted=defaulted | frozenset(reading.linked))
        return
    made = spec.make(reading.values, extras=reading.extras, meta=meta)
    reading.params = ParameterSet(spec, made.to_dict(), extras=made.extras, meta=made.meta,
                                  defaulted=made.defaulted | frozenset(reading.linked))


# ------------------------------------------------------------------ writing


def write_tir(
    path: str | Path,
    model_name: str,
    params: ParameterSet,
    *,
    overwrite: bool = False,
    dialect: str | None = None,
    drop_unsupported: bool = False,
) -> Path:
    """Write ``params`` of model ``model_name`` as a ``.tir`` file (atomic).

    With a source document (``params.meta["document"]``, set by :func:`load_tir`) the
    file is that document with changed values rewritten (``repr`` precision; unchanged
    values keep their text), removed extras dropped and added values inserted in their
    sections, so ``load_tir(write_tir(...))`` gives identical parameters. Without one,
    a clean complete file is written: ``[MDI_HEADER]``, a header comment (ISO-W, SI,
    tyrefit version), SI ``[UNITS]`` and every parameter in its spec section, CRLF line
    endings (MFeval's reader expects them).

    ``dialect`` retargets the file: its settings (``PROPERTY_FILE_FORMAT``, ``FITTYP``)
    replace the file's, keys are written in the dialect's spelling (PAC2002 names for
    ``"PAC2002"``), every parameter of the target model is written, defaults included,
    and every line ends with CRLF. Parameters the target model does not have are kept unless
    ``drop_unsupported``.
    """
    model = models.get(model_name)
    source = params.meta.get("document")
    if not isinstance(source, TirDocument):
        source = None
    export = dialect is not None
    target = target_dialect(model, dialect if export else _own_dialect(model, params))
    target_model = models.get(target.model)
    _check_writable(target, params)
    doc = source if source is not None else _skeleton(target, target_model)
    plan = _WritePlan(target, target_model.spec, params, complete=export or source is None,
                      export=export, drop=drop_unsupported, clean=source is None)
    out = plan.compose(doc)
    if export:
        out = out.with_line_endings("\r\n")
    with atomic_path(path, overwrite=overwrite) as tmp:
        tmp.write_bytes(out.to_bytes())
    return Path(path)


def _own_dialect(model: TyreModel, params: ParameterSet) -> str | None:
    """The dialect the set was read in, if it is one of this model's."""
    name = params.meta.get("dialect")
    if not name or params.meta.get("format") != "tir":
        return None
    try:
        dialect = target_dialect(model, name)
    except PropertyFileError:
        return None
    return name if dialect.model == model.name else None


def _check_writable(target: TirDialect, params: ParameterSet) -> None:
    for name in target.positive:
        value = params.get(name)
        if value is not None and not value > 0:
            raise OutputError(
                f"{name} = {value:g} cannot be written: ADAMS, CarMaker, MFeval and "
                f"Chrono need a positive {name}",
                hint="tyrefit works in ISO-W (loads positive in compression); convert "
                "the parameters before writing",
            )


def _skeleton(target: TirDialect, model: TyreModel) -> TirDocument:
    eol = "\r\n"
    sections = ["MODEL"]
    for name, p in model.spec.items():
        section = (target.write_sections.get(name) or p.section or "MODEL").strip("[]").upper()
        if section not in sections:
            sections.append(section)
    title = model.traits.title or model.name
    lines = [
        "[MDI_HEADER]",
        "FILE_TYPE                = 'tir'",
        "FILE_VERSION             = 3.0",
        "FILE_FORMAT              = 'ASCII'",
        f"! : TIRE_VERSION :      {target.title} (model {model.name}, dialect {target.name})",
        f"! : COMMENT :           {title}",
        f"! : COMMENT :           written by tyrefit {__version__}",
        "! : COMMENT :           axis system ISO-W (TYDEX W-axis): x forward, y left, "
        "z up, Fz > 0 when loaded",
        "! : COMMENT :           SI units (see [UNITS]), angles in radians",
        rule("units"),
        "[UNITS]",
    ]
    lines += [f"{dim.upper():<25}= '{spelling}'" for dim, spelling in SI_SPELLING.items()]
    for section in sections:
        lines += [rule(section.lower()), f"[{section}]"]
    doc, problems = parse_tir_text(eol.join(lines) + eol)
    assert not problems, problems
    return doc


@dataclass
class _WritePlan:
    """Bring a document in line with a parameter set for one target dialect.

    ``complete``: write every parameter (defaults included) and every parameter of the
    target model; ``export``: an explicit dialect (its settings, key spellings and
    sections win); ``clean``: the document is a new skeleton.
    """

    target: TirDialect
    target_spec: ParameterSpec
    params: ParameterSet
    complete: bool
    export: bool
    drop: bool
    clean: bool

    def compose(self, doc: TirDocument) -> TirDocument:
        """The document for the set (re-read, it gives the set's values)."""
        override = self.export
        out = self._edit(doc, override)
        if not override and _selected_model(out) != self.target.model:
            override = True
            out = self._edit(doc, override)
        values = self._values(override)
        for _ in range(4):  # make explicit what a linked default would change on re-read
            missing = self._reread_differences(out, values)
            if not missing:
                break
            editor = TirEditor(out)
            units = document_units(out)
            for name in missing:
                self._add(editor, name, values[name], self.params.spec, units)
            out = editor.document()
        return out

    def _values(self, override: bool) -> dict[str, float]:
        """Values to write; ``override``: the dialect's numeric settings replace them."""
        values = self.params.to_dict()
        if override:
            for key, value in self.target.settings.items():
                if isinstance(value, float) and key in self.params.spec:
                    values[key] = value
        return values

    def _extras(self, override: bool) -> dict[str, Any]:
        """Extras to write; a clean file gets the dialect's settings it lacks."""
        extras = {k: v for k, v in self.params.extras.items() if not k.startswith("[")}
        if self.clean:
            extras = {"FILE_TYPE": "tir", "FILE_VERSION": 3.0, "FILE_FORMAT": "ASCII",
                      **extras}
        if override or self.clean:
            upper = {k.upper(): k for k in extras}
            for key, value in self.target.settings.items():
                if key in self.params.spec:
                    continue
                if override or key.upper() not in upper:
                    extras[upper.get(key.upper(), key)] = value
        return extras

    def _edit(self, doc: TirDocument, override: bool) -> TirDocument:
        units = document_units(doc)
        editor = TirEditor(doc)
        values = self._values(override)
        extras = self._extras(override)
        extras_upper = {k.upper(): k for k in extras}
        resolve = name_resolver(self.params.spec, self.target)
        resolve_target = name_resolver(self.target_spec, self.target)
        written: set[str] = set()
        present: set[str] = set()
        written_extras: set[str] = set()
        last = {resolve(line.key) or line.key.upper(): line.number for line in doc.entries()
                if line.section != "UNITS"}
        for line in doc.entries():
            if line.section == "UNITS":
                continue
            name = resolve(line.key)
            if last[name or line.key.upper()] != line.number:
                editor.delete(line)  # a key given twice: only the last (the value read) stays
                continue
            if resolve_target(line.key) is not None:
                present.add(resolve_target(line.key))
            if name is None:
                key = extras_upper.get(line.key.upper())
                if key is None:
                    editor.delete(line)
                    continue
                written_extras.add(key)
                if not _same(line.value, extras[key]):
                    editor.set_value(line, _extra_text(line, extras[key]))
                continue
            moved = self.export and self.target.write_sections.get(name, line.section) \
                != line.section
            if (self.drop and name not in self.target_spec) or moved:
                editor.delete(line)
                continue
            written.add(name)
            text = _number_text(line, values[name], units.factor(self.params.spec[name].unit))
            if text != line.value_text:
                editor.set_value(line, text)
            if self.export and self.target.key_for(name) != line.key:
                editor.rename(line, self.target.key_for(name))
        for name, value in values.items():
            if name in written or (self.drop and name not in self.target_spec):
                continue
            if self.complete or name not in self.params.defaulted:
                self._add(editor, name, value, self.params.spec, units)
                present.add(name)
        if self.complete:
            for name, p in self.target_spec.items():
                if name not in values and name not in present and p.default is not None:
                    self._add(editor, name, p.default, self.target_spec, units)
        for key, value in extras.items():
            if key not in written_extras:
                section = "MDI_HEADER" if key.upper() in MDI_KEYS else "MODEL"
                text = format_string(value) if isinstance(value, str) else format_number(value)
                editor.add_entry(section, key, text)
        doc_tables = {f"[{t.section}]" for t in doc.tables()}
        for key, tables in self.params.extras.items():
            if key.startswith("[") and key not in doc_tables:
                for table in tables:
                    editor.add_table(table)
        return editor.document()

    def _add(self, editor: TirEditor, name: str, value: float, spec: ParameterSpec,
             units: UnitSystem) -> None:
        p = spec[name]
        section = self.target.write_sections.get(name) or p.section or "MODEL"
        comment = p.doc if p.unit in ("-", "") or "[" in p.doc else f"{p.doc} [{p.unit}]"
        text = _scaled_text(value, units.factor(p.unit))
        editor.add_entry(section.strip("[]"), self.target.key_for(name), text, comment)

    def _reread_differences(self, doc: TirDocument, values: Mapping[str, float]) -> list[str]:
        """Names absent from ``doc`` whose re-read value would differ from ``values``."""
        model = models.get(self.target.model)
        if model.spec is not self.params.spec:
            return []
        reading = TirReading(doc, units=document_units(doc), model=model,
                             selection=Selection(self.target, ""))
        _read_values(reading)
        out = []
        for name, p in self.params.spec.items():
            if name in reading.lines:
                continue
            reread = reading.values.get(name, p.default)
            if reread is not None and not _same(reread, values[name]):
                out.append(name)
        return out


def _selected_model(doc: TirDocument) -> str | None:
    try:
        return select_dialect(doc).dialect.model
    except PropertyFileError:
        return None


def _same(a: Any, b: Any) -> bool:
    """Equal values (floats: the sign of zero counts, NaN equals NaN)."""
    if isinstance(a, float) and isinstance(b, float):
        if math.isnan(a) or math.isnan(b):
            return math.isnan(a) and math.isnan(b)
        return a == b and math.copysign(1.0, a) == math.copysign(1.0, b)
    return type(a) is type(b) and a == b


def _number_text(line: TirLine, value: float, factor: float) -> str:
    """The value text for ``line``: its own text if it still reads as ``value``."""
    if isinstance(line.value, float) and _same(line.value * factor, value):
        return line.value_text
    return _scaled_text(value, factor)


def _scaled_text(value: float, factor: float) -> str:
    """Text of the file value for SI ``value`` (the float that converts back exactly,
    when there is one)."""
    if factor == 1.0:
        return format_number(value)
    raw = value / factor
    for candidate in (raw, math.nextafter(raw, math.inf), math.nextafter(raw, -math.inf)):
        if candidate * factor == value:
            return format_number(candidate)
    return format_number(raw)


def _extra_text(line: TirLine, value: Any) -> str:
    if isinstance(value, str):
        return format_string(value) if line.quoted or not value.strip() else value
    return format_number(float(value))


# --------------------------------------------------------------------------------------
# dialect selection
# --------------------------------------------------------------------------------------


def select_dialect(doc: TirDocument) -> Selection:
    """Choose the dialect (and so the model) of a parsed ``.tir`` document."""
    chosen = tir_mf.select(doc)
    if chosen is not None:
        return chosen
    fmt_line = setting(doc, "PROPERTY_FILE_FORMAT")
    fmt = str(fmt_line.value).strip() if fmt_line is not None else None
    known: dict[str, TyreModel] = {}
    loaded, broken = tir_models()
    for model in loaded.values():
        if model.traits.family == "mf":
            continue  # the Magic Formula table above decided already
        for spelling in model_formats(model):
            known.setdefault(spelling.upper(), model)
    if fmt is not None and fmt.upper() in known:
        model = known[fmt.upper()]
        dialect = generic_dialect(model, fmt)
        return Selection(dialect, f"PROPERTY_FILE_FORMAT '{fmt}' → {dialect.title} "
                                  f"(model {model.name})")
    names = sorted(set(tir_mf.FORMAT_NAMES) | set(known))
    unloadable = f" (models that failed to load: {', '.join(broken)})" if broken else ""
    other = OTHER_FORMATS.get(tir_mf.format_key(fmt)) if fmt is not None else None
    if other is not None:
        raise PropertyFileError(
            f"PROPERTY_FILE_FORMAT '{fmt}': a {other} property file; tyrefit has no model "
            "for it", path=doc.source, line=fmt_line.number, column="PROPERTY_FILE_FORMAT",
            hint="tyrefit's .tir formats: " + ", ".join(names)
            + "; a Magic Formula file gives FITTYP" + unloadable,
        )
    if fmt is None:
        raise PropertyFileError(
            "no FITTYP and no PROPERTY_FILE_FORMAT: cannot tell which tyre model the file "
            "is for", path=doc.source,
            hint="add FITTYP (5, 6, 21, 52: MF 5.2; 61: MF 6.1; 62: MF 6.2) or "
            "PROPERTY_FILE_FORMAT (" + ", ".join(f"'{n}'" for n in names) + ") to [MODEL]"
            + unloadable,
        )
    raise PropertyFileError(
        f"unknown PROPERTY_FILE_FORMAT '{fmt}'", path=doc.source, line=fmt_line.number,
        column="PROPERTY_FILE_FORMAT",
        hint=(did_you_mean(fmt, names) or "known formats: " + ", ".join(names)
              + "; a Magic Formula file can instead give FITTYP") + unloadable,
    )


def target_dialect(model: TyreModel, name: str | None) -> TirDialect:
    """The dialect called ``name`` for writing ``model`` (None: the model's default)."""
    if tir_mf.is_mf_model(model.name):
        return tir_mf.write_dialect(model.name, name)
    formats = model_formats(model)
    if not formats:
        raise PropertyFileError(
            f"model {model.name} has no .tir format",
            hint="models without a tir_format are written as TOML property files",
        )
    if name is not None and name.upper() not in {f.upper() for f in formats}:
        raise PropertyFileError(
            f"model {model.name} cannot be written as dialect '{name}'",
            hint="its .tir formats: " + ", ".join(formats),
        )
    return generic_dialect(model, name)

"""Lint a ``.tir`` property file: the library side of ``tyrefit check``.

:func:`lint_tir` reads a file tolerantly (every parse error, non-numeric value, missing
required value and out-of-bounds value is reported, not just the first), then adds:
the model choice and its reason, the parameters that took defaults, duplicated keys,
numbers written in quotes, vendor-section lines kept as text, a missing ``[UNITS]``,
keys kept as extras, tool-compatibility notes (line endings, FITTYP), and the model's own
checks (Magic Formula: :mod:`tyrefit.io.tir.mf_lint`; other models: their ``check``
method, if they have one).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from tyrefit import models
from tyrefit.core import Finding
from tyrefit.io.tir.tir import MDI_KEYS, TirReading, read_tir

SEVERITIES = ("error", "warning", "info")
#: parse problems listed one by one; the rest are counted in one finding
MAX_PROBLEMS = 20


@dataclass
class LintReport:
    """The findings for one file, with what the reader chose."""

    source: str
    model: str | None
    dialect: str | None
    equation_set: str | None
    defaulted: list[str] = field(default_factory=list)
    findings: list[Finding] = field(default_factory=list)

    def count(self, severity: str) -> int:
        """Number of findings of ``severity``."""
        return sum(f.severity == severity for f in self.findings)

    @property
    def sound(self) -> bool:
        """True when there is no error (warnings allowed)."""
        return self.count("error") == 0

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready dict (schema of ``tyrefit check --json``)."""
        return {
            "file": self.source,
            "model": self.model,
            "dialect": self.dialect,
            "equation_set": self.equation_set,
            "defaulted": list(self.defaulted),
            "findings": [{"severity": f.severity, "parameter": f.parameter,
                          "message": f.message, "line": f.line, "details": f.details}
                         for f in self.findings],
            "summary": {"errors": self.count("error"), "warnings": self.count("warning"),
                        "infos": self.count("info")},
            "status": "ok" if self.sound else "errors",
        }


def lint_property_file(path: str | Path) -> LintReport:
    """Check any tyre property file: ``.tir`` (:func:`lint_tir`) or tyrefit's TOML
    (read strictly, then the model's own checks). Raises
    :class:`~tyrefit.errors.PropertyFileError` for a file that is not a property file."""
    from tyrefit.io.property_files import property_kind

    path = Path(path)
    if property_kind(path) == "tir":
        return lint_tir(path)
    from tyrefit.io.tir.toml_props import load_toml

    name, params = load_toml(path)
    model = models.get(name)
    report = LintReport(source=str(path), model=name, dialect="tyrefit TOML",
                        equation_set=f"[model] name = '{name}'")
    report.defaulted = [n for n in params.spec if n in params.defaulted]
    findings = [Finding("info", f"{len(report.defaulted)} parameters not in the file take "
                        "the model's defaults")] if report.defaulted else []
    if model.traits.checks is not None:
        findings += list(model.traits.checks(params))
    order = {s: i for i, s in enumerate(SEVERITIES)}
    report.findings = sorted(findings, key=lambda f: order[f.severity])
    return report


def lint_tir(path: str | Path) -> LintReport:
    """Check a ``.tir`` file; raises :class:`~tyrefit.errors.PropertyFileError` only for a
    file that cannot be read at all (missing, empty, binary)."""
    reading = read_tir(path, strict=False)
    selection = reading.selection
    report = LintReport(
        source=str(path), model=reading.model.name if reading.model else None,
        dialect=selection.dialect.name if selection else None,
        equation_set=selection.reason if selection else None,
    )
    shown = reading.problems[:MAX_PROBLEMS]
    findings = [Finding("error", p.message, _parameter(p.column), p.line,
                        {"hint": p.hint} if p.hint else {}) for p in shown]
    if len(reading.problems) > MAX_PROBLEMS:
        rest = reading.problems[MAX_PROBLEMS:]
        findings.append(Finding("error", f"... and {len(rest)} more lines that do not "
                                f"parse (lines {rest[0].line}-{rest[-1].line}; the first "
                                f"{MAX_PROBLEMS} are shown)", None, rest[0].line))
    if selection is not None:
        findings.append(Finding("info", f"equation set: {selection.reason}"))
        findings += [Finding("info", note) for note in selection.notes]
    findings += _duplicates(reading)
    findings += _quoted_numbers(reading)
    findings += _text_lines(reading)
    findings += _line_endings(reading)
    params = reading.params
    if params is not None:
        report.defaulted = [n for n in params.spec if n in params.defaulted]
        findings += _units(reading)
        findings += _defaults(reading)
        findings += _extras(reading)
        findings += _model_checks(reading, already={f.parameter for f in findings
                                                    if f.severity == "error"})
    order = {s: i for i, s in enumerate(SEVERITIES)}
    report.findings = sorted(findings, key=lambda f: order[f.severity])
    return report


def _parameter(column: Any) -> str | None:
    return None if column is None else str(column)


def _duplicates(reading: TirReading) -> list[Finding]:
    return [Finding("warning", f"given {len(lines)} times (lines "
                    + ", ".join(map(str, lines)) + "); the last value is used", name,
                    lines[-1]) for name, lines in reading.duplicates.items()]


def _quoted_numbers(reading: TirReading) -> list[Finding]:
    return [Finding("warning", "a number written in quotes: read as the number (ADAMS "
                    "and MFeval expect it unquoted)", name, number)
            for name, number in reading.quoted_numbers.items()]


def _text_lines(reading: TirReading) -> list[Finding]:
    by_section: dict[str, list[int]] = {}
    for line in reading.document.lines:
        if line.kind == "text":
            by_section.setdefault(line.section, []).append(line.number)
    return [Finding("warning", f"[{section}]: " + (
        "a line without '=' is kept as text, not read" if len(numbers) == 1 else
        f"{len(numbers)} lines without '=' are kept as text, not read (lines "
        + ", ".join(map(str, numbers)) + ")"), None, numbers[0])
        for section, numbers in by_section.items()]


def _units(reading: TirReading) -> list[Finding]:
    if reading.document.find("LENGTH", "UNITS") or reading.units.declared:
        return []
    return [Finding("info", "no [UNITS] section: SI units assumed (meter, newton, radians, "
                    "kg, second; pressures in pascal)")]


def _line_endings(reading: TirReading) -> list[Finding]:
    from tyrefit.io.tir import mf as tir_mf

    if reading.model is None or not tir_mf.is_mf_model(reading.model.name):
        return []
    lines = reading.document.lines
    if any(line.eol == "\n" for line in lines) or (lines and lines[-1].eol == ""):
        return [Finding("warning", "not every line ends with CRLF: MFeval 4.0's readTIR "
                        "drops the last character of such lines (write the file with "
                        "tyrefit and a dialect to get CRLF)")]
    return []


def _defaults(reading: TirReading) -> list[Finding]:
    params = reading.params
    out = []
    for name, p in params.spec.items():
        if name not in params.defaulted:
            continue
        unit = "" if p.unit in ("-", "") else f" {p.unit}"
        if name in reading.linked:
            other = reading.linked[name]
            text = f"not in the file: takes {other} = {params[name]:g}{unit}"
        else:
            text = f"not in the file: default {params[name]:g}{unit}"
        out.append(Finding("info", text, name, details={"check": "default"}))
    return out


def _extras(reading: TirReading) -> list[Finding]:
    model = reading.model.name
    standard = {*MDI_KEYS, "PROPERTY_FILE_FORMAT"}
    keys = [k for k in reading.extras if not k.startswith("[") and k.upper() not in standard]
    tables = [k for k in reading.extras if k.startswith("[")]
    out = []
    if keys:
        out.append(Finding("info", f"{len(keys)} keys the {model} model does not use are "
                           "kept: " + ", ".join(keys)))
    if tables:
        out.append(Finding("info", "table sections kept: " + ", ".join(tables)))
    return out


def _model_checks(reading: TirReading, already: set[str | None]) -> list[Finding]:
    from tyrefit.io.tir import mf as tir_mf
    from tyrefit.io.tir import mf_lint as tir_mf_lint

    model = reading.model
    if tir_mf.is_mf_model(model.name):
        found = tir_mf_lint.lint(reading.params, model.name)
    elif model.traits.checks is not None:
        found = list(model.traits.checks(reading.params))
    else:
        found = []
    return [f for f in found if not (f.severity == "error" and f.parameter in already)]

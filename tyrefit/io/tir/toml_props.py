"""TOML tyre property files (models without a ``.tir`` dialect: Guo–Xu, brush, Sakai).

Layout::

    # comment lines
    [model]
    name = "guo_xu"

    [<section>]          # sections come from the model's ParameterSpec
    NAME = value

Parameter names are strict (a typo is an error naming the line, with a suggestion);
missing parameters take the spec defaults and are reported in ``params.defaulted``.
"""

from __future__ import annotations

import math
import re
import tomllib
from pathlib import Path

from tyrefit import models
from tyrefit.errors import ParameterError, PropertyFileError, did_you_mean
from tyrefit.io.atomic import atomic_open
from tyrefit.params import ParameterSet


def load_toml(path: str | Path) -> tuple[str, ParameterSet]:
    """Read a TOML property file → (model name, parameters)."""
    path = Path(path)
    raw = path.read_bytes()
    if b"\x00" in raw:
        raise PropertyFileError("binary file, not a TOML property file", path=path)
    text = raw.decode("utf-8", errors="replace")
    if not text.strip():
        raise PropertyFileError("empty file", path=path)
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        line = _line_of_error(str(exc))
        raise PropertyFileError(f"not valid TOML: {exc}", path=path, line=line) from None
    model_table = doc.get("model")
    if not isinstance(model_table, dict) or "name" not in model_table:
        raise PropertyFileError(
            "no [model] name", path=path, hint='start the file with [model] name = "guo_xu"'
        )
    name = str(model_table["name"])
    model = models.get(name)
    values: dict[str, float] = {}
    for section, table in doc.items():
        if section == "model":
            continue
        if not isinstance(table, dict):
            raise PropertyFileError(
                f"'{section}' is not a section", path=path, line=_line_of(text, section)
            )
        for key, value in table.items():
            if key not in model.spec:
                raise PropertyFileError(
                    f"unknown parameter '{key}' for model {name}",
                    path=path, line=_line_of(text, key),
                    hint=did_you_mean(key, model.spec),
                )
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise PropertyFileError(
                    f"parameter '{key}' must be a number, not {value!r}",
                    path=path, line=_line_of(text, key),
                )
            values[model.spec.canonical(key)] = float(value)
    try:
        params = model.spec.make(values, meta={"source": str(path), "format": "toml",
                                               "model_meta": dict(model_table)})
    except ParameterError as exc:
        line = _line_of(text, exc.message.split()[1]) if exc.message.startswith("parameter") \
            else None
        raise exc.located(path=path, line=line) from None
    return model.name, params


def write_toml(
    path: str | Path, model_name: str, params: ParameterSet, *, overwrite: bool = False
) -> Path:
    """Write ``params`` as a TOML property file (atomic; lossless for float values)."""
    model = models.get(model_name)
    lines = [
        f"# tyrefit property file for model {model.name}: {model.traits.title}",
        "# ISO-W axes, SI units, angles in radians",
        "",
        "[model]",
        f'name = "{model.name}"',
    ]
    variant = model.traits.variant
    if variant:
        lines.append(f'variant = "{variant}"')
    by_section: dict[str, list[str]] = {}
    for name in params:
        p = model.spec[name]
        by_section.setdefault(p.section or "parameters", []).append(name)
    for section, names in by_section.items():
        lines += ["", f"[{section}]"]
        width = max(len(n) for n in names)
        for name in names:
            p = model.spec[name]
            note = f"  # [{p.unit}] {p.doc}".rstrip() if (p.unit or p.doc) else ""
            lines.append(f"{name:<{width}} = {_number(params[name])}{note}")
    with atomic_open(path, "w", overwrite=overwrite, encoding="utf-8", newline="\n") as fh:
        fh.write("\n".join(lines) + "\n")
    return Path(path)


def _number(value: float) -> str:
    if math.isinf(value):
        return "inf" if value > 0 else "-inf"
    return repr(float(value))


def _line_of(text: str, key: str) -> int | None:
    pattern = re.compile(rf"^\s*\[?{re.escape(key)}\]?\s*(=|$)", re.MULTILINE)
    m = pattern.search(text)
    return text.count("\n", 0, m.start()) + 1 if m else None


def _line_of_error(message: str) -> int | None:
    m = re.search(r"line (\d+)", message)
    return int(m.group(1)) if m else None

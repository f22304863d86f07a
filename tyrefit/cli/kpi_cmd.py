"""``tyrefit kpi``: tyre characteristics of one or more tyres side by side."""

from __future__ import annotations

import csv
import html
import io
import json
import textwrap
from pathlib import Path

import click

from tyrefit._version import __version__
from tyrefit.cli.common import note, overwrite_option, quiet_option, resolve_tyre
from tyrefit.errors import InputError
from tyrefit.kpi import FIGURE_KEYS, FIGURES, characteristics, load_warnings, resolve_loads, shown

_FORMATS = {".csv": "csv", ".html": "html", ".htm": "html"}


def _help() -> str:
    figures = "\n".join(
        textwrap.fill(f"{f.key} (shown in {f.unit}): {f.definition}", width=88,
                      initial_indent="  ", subsequent_indent="      ")
        for f in FIGURES)
    return (
        "Characteristics of each TYRE (a property file or a model name; default: the "
        "bundled default tyre) at its nominal load FNOMIN and at the loads of --fz, "
        "computed from the model's steady-state forces and moments (ISO-W, SI inside). "
        "Tyres are the columns of the table, one block per load; a figure the model "
        "cannot give is 'n/a' with the reason.\n\n"
        "\b\nExamples:\n"
        "  tyrefit kpi\n"
        "  tyrefit kpi mf61 brush --fz \"0.5,1.5 Fz0\"\n"
        "  tyrefit kpi a.tir b.tir --fz \"2,4,6 kN\" -o kpi.html\n\n"
        "\b\nFigures: key in JSON and CSV (SI), the unit of the table, definition. Each "
        "row also has\ntyre, model, load (as asked), fz_n, missing (key: reason), notes.\n"
        + figures)


@click.command("kpi", help=_help())
@click.argument("tyres", nargs=-1, metavar="[TYRE]...")
@click.option("--fz", "loads", metavar="LOADS",
              help="Loads besides FNOMIN: '2,4,6 kN', '4000' (newtons) or relative to "
              "each tyre's nominal load, '0.5,1,1.5 Fz0'. A load outside the tyre's "
              "FZMIN..FZMAX is computed with a warning.")
@click.option("--json", "as_json", is_flag=True,
              help="Print a JSON list on stdout instead of the table: one object per tyre "
              "and load, keys as listed below (null where absent, with the reason in "
              "'missing').")
@click.option("-o", "--output", type=click.Path(dir_okay=False),
              help="Also write FILE.csv (one row per tyre and load) or FILE.html (a "
              "self-contained page with the table and the definitions).")
@overwrite_option
@quiet_option
def kpi(tyres, loads, as_json, output, overwrite, quiet) -> None:
    """The command (help text: :func:`_help`)."""
    kind = _format(output) if output else None
    rows: list[dict] = []
    seen: dict[str, int] = {}
    for spec in tyres or (None,):
        tyre = resolve_tyre(spec)
        points = resolve_loads(tyre, loads)
        for warning in load_warnings(tyre, points):
            note("warning: " + warning, quiet)
        found = characteristics(tyre, points)
        name = found[0]["tyre"]
        seen[name] = seen.get(name, 0) + 1  # a repeated tyre: "a.tir #2"
        column = name + (f" #{seen[name]}" if seen[name] > 1 else "")
        rows.extend({**row, "column": column} for row in found)
    if output:
        from tyrefit.io.atomic import atomic_open

        text = _csv(rows) if kind == "csv" else _html(rows)
        with atomic_open(output, "w", overwrite=overwrite, encoding="utf-8",
                         newline="") as fh:
            fh.write(text)
        note(f"wrote {len(rows)} tyre-load rows to {output}", quiet)
    click.echo(json.dumps([_public(r) for r in rows], indent=2) if as_json
               else _table(rows))


def _format(output: str) -> str:
    kind = _FORMATS.get(Path(output).suffix.lower())
    if kind is None:
        raise InputError(f"-o {output}: cannot tell the format from the file name",
                         hint="end the name in .csv or .html")
    return kind


def _public(row: dict) -> dict:
    return {k: v for k, v in row.items() if k != "column"}


def _blocks(rows: list[dict]) -> list[tuple[str, list[dict]]]:
    """Rows grouped by load label, in the order asked."""
    order: dict[str, list[dict]] = {}
    for row in rows:
        order.setdefault(row["load"], []).append(row)
    return list(order.items())


def _lines(block: list[dict]) -> list[tuple[str, list[str]]]:
    """``(row label, one cell per tyre)`` of one load block."""
    lines = [("load fz [N]", [f"{r['fz_n']:.6g}" for r in block])]
    lines += [(f"{f.label} [{f.unit}]", [shown(r, f) for r in block]) for f in FIGURES]
    return lines


def _notes(block: list[dict]) -> list[str]:
    return [f"{r['column']}: {n}" for r in block for n in r["notes"]]


def _table(rows: list[dict]) -> str:
    out = []
    for load, block in _blocks(rows):
        lines = _lines(block)
        heads = [r["column"] for r in block]
        width0 = max(len(label) for label, _ in lines)
        widths = [max(len(h), *(len(cells[j]) for _, cells in lines))
                  for j, h in enumerate(heads)]
        out.append(f"load {load}")
        out.append("  ".join([" " * width0, *(h.rjust(w) for h, w in zip(heads, widths,
                                                                          strict=True))]))
        for label, cells in lines:
            out.append("  ".join([label.ljust(width0),
                                  *(c.rjust(w) for c, w in zip(cells, widths, strict=True))]))
        out.extend("note: " + n for n in _notes(block))
        out.append("")
    return "\n".join(out).rstrip()


def _csv(rows: list[dict]) -> str:
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(["tyre", "model", "load", "fz_n", *FIGURE_KEYS, "notes"])
    for r in rows:
        remarks = [f"{k}: {why}" for k, why in r["missing"].items()] + r["notes"]
        writer.writerow([r["column"], r["model"], r["load"], repr(r["fz_n"]),
                         *("" if r[k] is None else repr(r[k]) for k in FIGURE_KEYS),
                         "; ".join(remarks)])
    return buffer.getvalue()


_STYLE = ("body{font-family:sans-serif;margin:2em;max-width:70em}"
          "table{border-collapse:collapse;margin-bottom:.5em}"
          "td,th{border:1px solid #bbb;padding:.2em .6em;text-align:right}"
          "td:first-child,th:first-child{text-align:left}"
          "td.na{color:#888;font-style:italic}dt{font-weight:bold;margin-top:.4em}")


def _html(rows: list[dict]) -> str:
    esc = html.escape
    parts = ["<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">',
             "<title>tyrefit kpi: tyre characteristics</title>",
             f"<style>{_STYLE}</style></head><body>",
             "<h1>Tyre characteristics</h1>",
             f"<p>tyrefit {esc(__version__)} &mdash; computed from each model's "
             "steady-state forces and moments; ISO-W, SI (units as shown).</p>"]
    for load, block in _blocks(rows):
        parts.append(f"<h2>load {esc(load)}</h2><table><tr><th></th>"
                     + "".join(f"<th>{esc(r['column'])}</th>" for r in block) + "</tr>")
        for label, cells in _lines(block):
            parts.append(f"<tr><td>{esc(label)}</td>" + "".join(
                f'<td class="na">{esc(c)}</td>' if c.startswith("n/a") else f"<td>{esc(c)}</td>"
                for c in cells) + "</tr>")
        parts.append("</table>")
        notes = _notes(block)
        if notes:
            parts.append("<ul>" + "".join(f"<li>{esc(n)}</li>" for n in notes) + "</ul>")
    parts.append("<h2>Definitions</h2><dl>")
    parts += [f"<dt>{esc(f.label)} [{esc(f.unit)}] <code>{esc(f.key)}</code></dt>"
              f"<dd>{esc(f.definition)}</dd>" for f in FIGURES]
    parts.append("</dl></body></html>\n")
    return "\n".join(parts)

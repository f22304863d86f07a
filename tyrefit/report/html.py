"""Self-contained HTML pages: plain HTML, inline CSS, images as base64 PNG, no script.

A page opens from disk with no network: nothing is referenced outside the file. The
builders return strings; :func:`write_page` writes atomically.

>>> section("Metrics", table(["channel", "RMSE"], [["fy", "12.3"]]))  # doctest: +SKIP
"""

from __future__ import annotations

import base64
import html
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from tyrefit.io.atomic import atomic_open

CSS = """
body { font-family: system-ui, -apple-system, "Segoe UI", sans-serif; margin: 1.5em auto;
       max-width: 1280px; padding: 0 1em; color: #222; line-height: 1.4; }
h1 { font-size: 1.5em; margin-bottom: 0.2em; }
h2 { font-size: 1.2em; border-bottom: 1px solid #ccc; margin-top: 1.8em; }
h3 { font-size: 1.05em; margin-top: 1.2em; }
table { border-collapse: collapse; margin: 0.5em 0; font-size: 0.9em; }
th, td { border: 1px solid #ddd; padding: 0.2em 0.5em; text-align: left;
         vertical-align: top; }
th { background: #f3f3f3; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
.pass { color: #1a7f37; font-weight: 600; }
.fail { color: #c62828; font-weight: 600; }
.warn { color: #b26a00; font-weight: 600; }
.skipped { color: #666; font-style: italic; }
.note { background: #f6f8fa; border-left: 4px solid #8aa; padding: 0.4em 0.8em; }
.warning { background: #fff8e1; border-left: 4px solid #e0a800; padding: 0.4em 0.8em; }
.error { background: #fdecea; border-left: 4px solid #c62828; padding: 0.4em 0.8em; }
.figures { display: flex; flex-wrap: wrap; gap: 0.6em; }
figure { margin: 0; border: 1px solid #eee; padding: 0.3em; }
figure img { display: block; max-width: 100%; }
figcaption { font-size: 0.8em; color: #444; max-width: 30em; }
code, pre { font-family: ui-monospace, "SFMono-Regular", Menlo, monospace; font-size: 0.85em; }
pre { background: #f6f8fa; padding: 0.5em; overflow-x: auto; white-space: pre-wrap; }
details { margin: 0.3em 0; }
summary { cursor: pointer; }
mark.diff { background: #ffe08a; padding: 0 0.2em; }
section.summary { background: #fafbfc; border: 1px solid #ddd; padding: 0.2em 1em 0.6em; }
"""


def escape(value: Any) -> str:
    """``value`` as HTML text."""
    return html.escape(str(value), quote=True)


def attributes(attrs: Mapping[str, Any] | None) -> str:
    """`` key="value"`` pairs (escaped), for an element's opening tag."""
    return "".join(f' {k}="{escape(v)}"' for k, v in (attrs or {}).items())


def png_data_uri(png: bytes) -> str:
    """A PNG as a ``data:`` URI (base64)."""
    return "data:image/png;base64," + base64.b64encode(png).decode("ascii")


def figure(png: bytes, caption: str, *, alt: str | None = None,
           attrs: Mapping[str, Any] | None = None) -> str:
    """One ``<figure>``: the image inline, a caption below it."""
    return (f"<figure{attributes(attrs)}><img src=\"{png_data_uri(png)}\" "
            f"alt=\"{escape(alt or caption)}\"><figcaption>{escape(caption)}</figcaption>"
            "</figure>")


def table(headers: Sequence[str], rows: Iterable[Sequence[Any]], *,
          numeric: Sequence[int] = (), attrs: Mapping[str, Any] | None = None,
          raw: Sequence[int] = ()) -> str:
    """A table; cells are escaped text except the column indices in ``raw`` (already
    HTML); columns in ``numeric`` are right-aligned."""
    head = "".join(f"<th>{escape(h)}</th>" for h in headers)
    body = []
    for row in rows:
        cells = []
        for i, cell in enumerate(row):
            cls = ' class="num"' if i in numeric else ""
            text = str(cell) if i in raw else escape(cell)
            cells.append(f"<td{cls}>{text}</td>")
        body.append("<tr>" + "".join(cells) + "</tr>")
    return (f"<table{attributes(attrs)}><thead><tr>{head}</tr></thead><tbody>"
            + "".join(body) + "</tbody></table>")


def paragraph(text: str, cls: str | None = None) -> str:
    """A paragraph of escaped text (``cls``: note, warning, error)."""
    return f"<p{attributes({'class': cls} if cls else None)}>{escape(text)}</p>"


def bullet_list(items: Iterable[str], cls: str | None = None) -> str:
    """An unordered list of escaped items (empty string for no items)."""
    items = list(items)
    if not items:
        return ""
    return (f"<ul{attributes({'class': cls} if cls else None)}>"
            + "".join(f"<li>{escape(i)}</li>" for i in items) + "</ul>")


def section(title: str, *parts: str, level: int = 2, ident: str | None = None,
            cls: str | None = None) -> str:
    """A heading followed by HTML ``parts`` (``cls``: the section's CSS class)."""
    anchor = attributes({k: v for k, v in (("id", ident), ("class", cls)) if v})
    return f"<section{anchor}><h{level}>{escape(title)}</h{level}>" + "".join(parts) + \
        "</section>"


def details(title: str, *parts: str) -> str:
    """A collapsible block (closed): ``title`` always shown, HTML ``parts`` on opening."""
    return f"<details><summary>{escape(title)}</summary>" + "".join(parts) + "</details>"


def highlight(text: Any) -> str:
    """Escaped ``text`` marked as a difference (``<mark class="diff">``)."""
    return f'<mark class="diff">{escape(text)}</mark>'


def status(text: str) -> str:
    """A status word styled by its value (pass, fail, warn, skipped)."""
    return f'<span class="{escape(text)}">{escape(text)}</span>'


def number(x: float | None, digits: int = 4) -> str:
    """A number for a table cell (``—`` when missing)."""
    if x is None:
        return "—"
    return f"{x:.{digits}g}"


def page(title: str, body: Sequence[str], *, subtitle: str = "") -> str:
    """A complete HTML document."""
    sub = f"<p>{escape(subtitle)}</p>" if subtitle else ""
    return ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            f"<title>{escape(title)}</title><style>{CSS}</style></head><body>"
            f"<h1>{escape(title)}</h1>{sub}" + "\n".join(body) + "</body></html>\n")


def write_page(path: str | Path, text: str, *, overwrite: bool = False) -> Path:
    """Write ``text`` to ``path`` atomically (refusing an existing file without
    ``overwrite``)."""
    with atomic_open(path, "w", overwrite=overwrite, encoding="utf-8") as fh:
        fh.write(text)
    return Path(path)

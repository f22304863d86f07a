"""Page building blocks: escaping, tables, inline images, atomic writing."""

from __future__ import annotations

import base64

import pytest

from tyrefit.errors import OutputError
from tyrefit.report import html


def test_text_is_escaped_and_raw_cells_are_not():
    out = html.table(["a<b", "n"], [["<script>", "1.5"], [html.status("pass"), "2"]],
                     numeric=(1,), raw=())
    assert "<script>" not in out and "&lt;script&gt;" in out and "a&lt;b" in out
    assert '<td class="num">1.5</td>' in out
    raw = html.table(["s"], [[html.status("fail")]], raw=(0,))
    assert '<span class="fail">fail</span>' in raw


def test_figures_are_inline_png():
    png = b"\x89PNG\r\n\x1a\nrest"
    out = html.figure(png, 'Fz = 4 kN "quoted"', attrs={"data-panel": "a&b"})
    src = out.split('src="', 1)[1].split('"', 1)[0]
    assert base64.b64decode(src.removeprefix("data:image/png;base64,")) == png
    assert 'data-panel="a&amp;b"' in out and "&quot;quoted&quot;" in out


def test_page_is_one_document_with_inline_css_and_no_script():
    text = html.page("T & co", [html.section("S", html.paragraph("p", "note"))])
    assert text.startswith("<!DOCTYPE html>") and "<style>" in text
    assert "<script" not in text and "http" not in text.split("<body>")[1]
    assert "<title>T &amp; co</title>" in text


def test_number_and_list_helpers():
    assert html.number(None) == "—" and html.number(1234.5678, 3) == "1.23e+03"
    assert html.bullet_list([]) == "" and html.bullet_list(["a"], "warning").count("<li>") == 1


def test_write_page_refuses_an_existing_file(tmp_path):
    path = html.write_page(tmp_path / "p.html", "<p>x</p>")
    assert path.read_text(encoding="utf-8") == "<p>x</p>"
    with pytest.raises(OutputError, match="exists"):
        html.write_page(path, "<p>y</p>")
    html.write_page(path, "<p>y</p>", overwrite=True)
    assert path.read_text(encoding="utf-8") == "<p>y</p>"


def test_details_highlight_and_section_class():
    block = html.details("Definitions <all>", html.paragraph("x"))
    assert block.startswith("<details><summary>Definitions &lt;all&gt;</summary><p>")
    assert block.endswith("</details>")
    assert html.highlight("1<2") == '<mark class="diff">1&lt;2</mark>'
    assert html.section("S", ident="s", cls="summary").startswith(
        '<section id="s" class="summary"><h2>S</h2>')
    assert html.section("S").startswith("<section><h2>")

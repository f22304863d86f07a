"""``tyrefit kpi``: tyres side by side, JSON keys, CSV/HTML files, bad input."""

from __future__ import annotations

import csv
import json
from html.parser import HTMLParser

import pytest
from click.testing import CliRunner

from tyrefit.cli.main import cli
from tyrefit.kpi import FIGURE_KEYS


def _run(*args):
    return CliRunner().invoke(cli, ["kpi", *map(str, args)], catch_exceptions=False)


def _block(text: str, load: str) -> list[str]:
    lines = text.split("\n")
    start = lines.index(f"load {load}")
    end = lines.index("", start) if "" in lines[start:] else len(lines)
    return lines[start + 1:end]


def test_two_tyres_side_by_side_one_block_per_load():
    result = _run("mf61", "brush", "--fz", "0.5 Fz0")
    assert result.exit_code == 0, result.output
    for load in ("FNOMIN", "0.5 Fz0"):
        block = _block(result.stdout, load)
        assert block[0].split() == ["mf61", "brush"]
        row = next(line for line in block if line.startswith("load fz [N]"))
        assert row.split()[-2:] == (["6752", "4000"] if load == "FNOMIN" else ["3376", "2000"])
        assert any(line.startswith("cornering stiffness C_alpha [N/rad]") for line in block)
    assert "8.5 /rad" in result.stdout  # the plausibility note


def test_the_same_tyre_twice_gives_identical_columns():
    result = _run("brush", "brush")
    assert result.exit_code == 0, result.output
    block = _block(result.stdout, "FNOMIN")
    assert block[0].split() == ["brush", "brush", "#2"]
    for line in block[1:]:
        if line.startswith("note:"):
            continue
        cells = line.rsplit(None, 2)
        assert cells[1] == cells[2], line


def test_json_has_one_object_per_tyre_and_load_with_unit_keys():
    result = _run("mf61", "gim", "--fz", "2,4 kN", "--json")
    assert result.exit_code == 0, result.output
    rows = json.loads(result.stdout)
    assert [(r["tyre"], r["fz_n"]) for r in rows] == [
        ("mf61", 6752.0), ("mf61", 2000.0), ("mf61", 4000.0),
        ("gim", 4000.0), ("gim", 2000.0), ("gim", 4000.0)]
    for key in ("model", "load", "cornering_stiffness_n_per_rad",
                "cornering_stiffness_per_load_per_deg", "peak_mu_y", "missing", "notes",
                *FIGURE_KEYS):
        assert key in rows[0], key
    assert rows[3]["cornering_stiffness_n_per_rad"] == rows[5]["cornering_stiffness_n_per_rad"]


class _Tags(HTMLParser):
    def __init__(self):
        super().__init__()
        self.tags: list[tuple[str, dict]] = []

    def handle_starttag(self, tag, attrs):
        self.tags.append((tag, dict(attrs)))


def test_csv_and_html_written(tmp_path):
    out = tmp_path / "kpi.csv"
    result = _run("mf61", "brush", "--fz", "1.5 Fz0", "-o", out)
    assert result.exit_code == 0, result.output
    with out.open(newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert [r["tyre"] for r in rows] == ["mf61", "mf61", "brush", "brush"]
    assert float(rows[2]["vertical_stiffness_n_per_m"]) == pytest.approx(2.2e5)
    assert list(rows[0])[:4] == ["tyre", "model", "load", "fz_n"]
    again = _run("brush", "-o", out)
    assert again.exit_code == 1 and "exists" in again.output

    page = tmp_path / "kpi.html"
    result = _run("mf61", "fiala", "-o", page)
    assert result.exit_code == 0, result.output
    text = page.read_text(encoding="utf-8")
    parser = _Tags()
    parser.feed(text)
    tags = [t for t, _ in parser.tags]
    assert tags.count("table") == 1 and "dl" in tags
    assert "http" not in text and "<script" not in text and "<link" not in text
    assert not any("src" in attrs or "href" in attrs for _, attrs in parser.tags)
    assert "the largest -dFy/dalpha" in text and "fiala" in text


def test_bad_input_one_line_exit_1(tmp_path):
    broken = tmp_path / "broken.tir"
    broken.write_text("[MODEL]\nFITTYP = 61\nthis is not a property file\n")
    for args in ([broken], [tmp_path / "absent.tir"], ["brush", "--fz", "4 deg"],
                 ["brush", "--fz", "-2 kN"], ["brush", "-o", tmp_path / "kpi.txt"]):
        result = _run(*args)
        assert result.exit_code == 1, (args, result.output)
        assert result.output.count("\n") == 1 and result.output.startswith("tyrefit: error:")
        assert "Traceback" not in result.output
    warned = _run("mf61", "--fz", "20,4 kN")
    assert warned.exit_code == 0
    assert warned.stderr.count("warning:") == 1 and "20000 N" in warned.stderr
    assert "load 20 kN" in warned.stdout  # still computed


def test_help_defines_every_figure():
    result = CliRunner().invoke(cli, ["kpi", "--help"])
    assert result.exit_code == 0
    flat = " ".join(result.output.split())
    for key in FIGURE_KEYS:
        assert key in flat, key

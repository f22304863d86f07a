"""The shared conditioning options on inspect, fit, report and convert."""

from __future__ import annotations

import json

import pandas as pd
import pytest
from click.testing import CliRunner
from helpers.raw_run import raw_run

from tyrefit.cli.main import cli
from tyrefit.io.measurements import write_measurements


@pytest.fixture(scope="module")
def raw_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("raw") / "raw.csv"
    run = raw_run(rate=50.0)
    write_measurements(path, run.measurement, to="native")
    return path


def _run(*args):
    return CliRunner().invoke(cli, [str(a) for a in args])


def test_inspect_json_reports_the_rules(raw_file):
    result = _run("inspect", raw_file, "--json", "--keep", "20:", "--drop", "5",
                  "--where", "temp_surface=30:95", "--outliers", "6", "--remove-offsets")
    assert result.exit_code == 0, result.output
    report = json.loads(result.output)
    rules = report["conditioning"]["rules"]
    assert rules["outliers"]["sigma"] == 6.0
    assert rules["selection"]["drop"] == [5] and rules["selection"]["rows_left_out"]["keep"]
    assert report["conditioning"]["detected_offsets"]["fx"]["removed"] is True
    assert any(n.startswith("selection:") for n in report["notes"])


def test_inspect_text_prints_stiffness_and_outliers_off(raw_file):
    result = _run("inspect", raw_file, "--outliers", "off")
    assert result.exit_code == 0, result.output
    assert "vertical stiffness 200" in result.output
    assert "outliers: not judged (outliers off)" in result.output


@pytest.mark.parametrize("args, match", [
    (["--outliers", "lots"], "cannot read --outliers"),
    (["--keep", "9:1"], "empty"),
    (["--drop", "999"], "segments 0.."),
    (["--where", "nosuch=1:2"], "does not have"),
])
def test_bad_options_exit_1_with_one_line(raw_file, args, match):
    result = _run("inspect", raw_file, *args)
    assert result.exit_code == 1
    assert match in result.output and "Traceback" not in result.output


def test_fit_takes_the_options(raw_file, tmp_path):
    out = tmp_path / "fitted.tir"
    result = _run("fit", raw_file, "--model", "mf61", "--stages", "vertical_core",
                  "--outliers", "off", "--keep", "0:120", "-o", out)
    assert result.exit_code == 0, result.output
    assert out.is_file()
    assert "selection: " in result.output and "outside --keep 0:120 s" in result.output


def test_convert_writes_the_selected_rows(raw_file, tmp_path):
    out = tmp_path / "kept.csv"
    result = _run("convert", raw_file, "-o", out, "--keep", "60:100")
    assert result.exit_code == 0, result.output
    t = pd.read_csv(out)["t"]
    assert t.min() >= 60.0 and t.max() <= 100.0
    assert "segment" not in pd.read_csv(out, nrows=1).columns


def test_help_shows_the_options():
    for command in ("inspect", "fit", "report", "convert"):
        text = _run(command, "--help").output
        for option in ("--outliers", "--keep", "--drop", "--where", "--remove-offsets"):
            assert option in text, (command, option)

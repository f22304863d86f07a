"""``tyrefit report`` (in-process CliRunner, files under tmp_path)."""

from __future__ import annotations

import json
import os

import pytest
from click.testing import CliRunner

from tests.helpers.fitted_run import fitted_gim
from tyrefit.cli.main import cli
from tyrefit.io.property_files import write_property_file


@pytest.fixture(scope="module")
def fitted(tmp_path_factory):
    folder = tmp_path_factory.mktemp("report_cmd")
    run = fitted_gim(folder)
    tir = write_property_file(folder / "fitted.tir", run.model, run.result.params)
    result = folder / "result.json"
    result.write_text(run.result.to_json(), encoding="utf-8")
    return run, tir, result


def _invoke(*args):
    return CliRunner().invoke(cli, ["report", *map(str, args)])


def test_report_with_result_compare_and_pdf(fitted, tmp_path):
    run, tir, result = fitted
    out = tmp_path / "reports" / "fit.html"
    done = _invoke(run.path, "--model", tir, "--result", result, "--compare", "gim",
                   "--channels", "fy,fx", "-o", out, "--pdf", tmp_path / "reports" / "fit.pdf",
                   "-q")
    assert done.exit_code == 0, done.output
    text = out.read_text(encoding="utf-8")
    assert text.count('data-figure="fy_alpha"') == 4 and "compare: gim" in text
    assert "fitted (pure_slip)" in text  # the parameter table from the result JSON
    assert f"sha256 {json.loads(result.read_text())['provenance']['inputs'][0]['sha256']}" in text
    assert (tmp_path / "reports" / "fit.pdf").read_bytes()[:4] == b"%PDF"


def test_data_given_with_the_data_option_and_missing_channels_noted(fitted, tmp_path):
    run, tir, _ = fitted
    out = tmp_path / "r.html"
    done = _invoke("--data", run.path, "--model", tir, "--channels", "fy,phit", "-o", out,
                   "-q")
    assert done.exit_code == 0, done.output
    assert "no fit result given" in out.read_text(encoding="utf-8")
    assert "has no report view" in out.read_text(encoding="utf-8")


def test_existing_output_and_unwritable_folder_exit_1_writing_nothing(fitted, tmp_path,
                                                                      monkeypatch):
    run, tir, _ = fitted
    out = tmp_path / "r.html"
    out.write_text("mine", encoding="utf-8")
    done = _invoke(run.path, "--model", tir, "-o", out, "-q")
    assert done.exit_code == 1 and "exists" in done.output
    assert out.read_text(encoding="utf-8") == "mine"
    locked = tmp_path / "locked"
    locked.mkdir()
    real_access = os.access
    # a folder this user may not write (chmod does not stop root, so access() says so)
    monkeypatch.setattr("tyrefit.io.atomic.os.access",
                        lambda path, mode: False if str(path) == str(locked)
                        else real_access(path, mode))
    done = _invoke(run.path, "--model", tir, "-o", locked / "r.html", "-q")
    assert done.exit_code == 1 and "not writable" in done.output
    assert list(locked.iterdir()) == []


def test_output_under_a_file_exits_1(fitted, tmp_path):
    run, tir, _ = fitted
    blocker = tmp_path / "file"
    blocker.write_text("x", encoding="utf-8")
    done = _invoke(run.path, "--model", tir, "-o", blocker / "r.html", "-q")
    assert done.exit_code == 1 and "is a file, not a folder" in done.output


@pytest.mark.parametrize("content, message", [
    ("{not json", "not valid JSON"),
    ('{"schema": "something/1"}', "not a tyrefit fit result"),
])
def test_bad_result_files_exit_1(fitted, tmp_path, content, message):
    run, tir, _ = fitted
    bad = tmp_path / "bad.json"
    bad.write_text(content, encoding="utf-8")
    done = _invoke(run.path, "--model", tir, "--result", bad, "-o", tmp_path / "r.html")
    assert done.exit_code == 1 and message in done.output
    assert not (tmp_path / "r.html").exists()


def test_result_of_another_model_exits_1(fitted, tmp_path):
    run, _, result = fitted
    done = _invoke(run.path, "--model", "fiala", "--result", result, "-o", tmp_path / "r.html")
    assert done.exit_code == 1 and "for model gim" in done.output
    assert not (tmp_path / "r.html").exists()


def test_no_data_exits_1_and_no_model_is_a_usage_error(tmp_path):
    done = _invoke("--model", "gim", "-o", tmp_path / "r.html")
    assert done.exit_code == 1 and "no measurement files" in done.output
    assert _invoke("data.csv", "-o", tmp_path / "r.html").exit_code == 2


def test_a_model_name_with_a_result_shows_the_fitted_parameters(fitted, tmp_path):
    run, _, result = fitted
    out = tmp_path / "r.html"
    done = _invoke(run.path, "--model", "gim", "--result", result, "--channels", "fy", "-o",
                   out, "-q")
    assert done.exit_code == 0, done.output
    text = out.read_text(encoding="utf-8")
    assert "differ from the fit result" not in text
    assert f"{run.result.params['CALPHA']:.8g}" in text


def test_a_misspelt_channel_is_an_error_with_a_suggestion(fitted, tmp_path):
    run, tir, _ = fitted
    out = tmp_path / "r.html"
    done = _invoke("--data", run.path, "--model", tir, "--channels", "fyy", "-o", out)
    assert done.exit_code == 1
    assert "no channel 'fyy'" in done.output and "did you mean 'fy'" in done.output
    assert not out.exists()


def test_compare_with_itself_summary_first_and_characteristics(fitted, tmp_path):
    run, tir, result = fitted
    out = tmp_path / "self.html"
    done = _invoke(run.path, "--model", tir, "--result", result, "--compare", tir,
                   "--channels", "fy", "-o", out, "-q")
    assert done.exit_code == 0, done.output
    text = out.read_text(encoding="utf-8")
    assert text.index('id="summary"') < text.index("<figure") < text.index('id="kpi"')
    assert 'id="compare-parameters"' in text and 'class="diff"' not in text
    assert "highlighted (0)" in text
    assert "<th>fit · FNOMIN" in text and "<th>fitted.tir · 5 kN</th>" in text
    assert "<td>tyre</td><td>fitted.tir</td>" in text.split("<figure", 1)[0]

"""``tyrefit fit`` on the command line: files written, exit codes, bad input."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
from click.testing import CliRunner

import tyrefit
from tyrefit.cli.main import cli
from tyrefit.io.measurements import read_measurements, write_measurements
from tyrefit.rig import find_rig, parse_programme, simulate

PROGRAMME = """
[programme]
name = "gim_small"
rig = "flat_track"
mode = "steady"
[conditions]
vs = "40 km/h"
p = "1.0 p0"
gamma = "0 deg"
fz = "0.5, 1.0, 1.5 Fz0"
[[runs]]
name = "fx0"
steps = ["Free roll for 2 s", "Sweep kappa from -0.2 to 0.2 at 0.1 /s",
         "Sweep kappa from 0.2 to -0.2 at 0.1 /s"]
[[runs]]
name = "fy0"
steps = ["Free roll for 2 s", "Sweep alpha from -10 deg to 10 deg at 4 deg/s",
         "Sweep alpha from 10 deg to -10 deg at 4 deg/s"]
"""


@pytest.fixture(scope="module")
def rig_file(tmp_path_factory):
    truth = tyrefit.load("gim").with_params(CALPHA=52000.0, UMAX=1.1)
    run = simulate(truth, find_rig("flat_track"), parse_programme(PROGRAMME), seed=2)
    path = tmp_path_factory.mktemp("data") / "gim_small.csv"
    write_measurements(path, run.data, to="native", metadata=run.metadata)
    return path


def _run(*args, cwd=None):
    return CliRunner().invoke(cli, list(map(str, args)), catch_exceptions=False)


def test_fit_writes_property_file_and_json(rig_file, tmp_path):
    out, js = tmp_path / "fitted.tir", tmp_path / "result.json"
    result = _run("fit", rig_file, "--model", "gim", "-o", out, "--json", js, "-q", "-v")
    assert result.exit_code == 0, result.output
    assert "[[Stage pure_slip" in result.output
    fitted = tyrefit.load(out)
    assert fitted.name == "gim"
    assert fitted.params["CALPHA"] == pytest.approx(52000.0, rel=0.01)
    doc = json.loads(js.read_text())
    assert doc["schema"] == "tyrefit.fit-result/2" and doc["success"] is True
    assert doc["provenance"]["inputs"][0]["sha256"]
    again = _run("fit", rig_file, "--model", "gim", "-o", out, "-q")
    assert again.exit_code == 1 and "exists" in again.output


def test_summary_on_stderr_full_report_with_verbose(rig_file, tmp_path):
    """Without -v stdout stays empty and stderr ends with the summary: the error on all
    kept rows and the verdicts; -q leaves both empty."""
    result = _run("fit", rig_file, "--model", "gim", "-o", tmp_path / "a.tir")
    assert result.exit_code == 0, result.stderr
    assert result.stdout == ""
    assert "fit gim: success" in result.stderr and "error on all kept rows:" in result.stderr
    assert "[pass" in result.stderr or "[stage 1/" in result.stderr
    quiet = _run("fit", rig_file, "--model", "gim", "-o", tmp_path / "b.tir", "-q")
    assert quiet.exit_code == 0 and quiet.stdout == "" and quiet.stderr == ""


def test_stage_without_data_names_the_stage(rig_file, tmp_path):
    plan = tmp_path / "plan.toml"
    plan.write_text('[plan]\nmodel = "gim"\n[[stage]]\nname = "combined_only"\n'
                    'channels = ["fy"]\nvary = ["CALPHA"]\n'
                    'select = { classes = ["combined"] }\n')
    result = _run("fit", rig_file, "--model", "gim", "--plan", plan, "-o",
                  tmp_path / "x.tir", "-q")
    assert result.exit_code == 1
    assert "combined_only" in result.output and "no segment of class combined" in \
        result.output
    assert not (tmp_path / "x.tir").exists()


def test_bounds_that_exclude_the_start_value(rig_file, tmp_path):
    plan = tmp_path / "plan.toml"
    plan.write_text('[plan]\nmodel = "gim"\n[[stage]]\nname = "s"\nchannels = ["fy"]\n'
                    'vary = ["CALPHA"]\nbounds = { CALPHA = [1.0, 2.0] }\n')
    result = _run("fit", rig_file, "--model", "gim", "--plan", plan, "-o",
                  tmp_path / "x.tir", "-q")
    assert result.exit_code == 1 and "outside its bounds" in result.output


def test_start_file_of_another_model(rig_file, tmp_path):
    result = _run("fit", rig_file, "--model", "gim", "--start",
                  tyrefit.resources.default_tyre_path(), "-o", tmp_path / "x.tir", "-q")
    assert result.exit_code == 1 and "mf61 file" in result.output


def test_non_convergence_exits_3_and_writes_no_fitted_file(rig_file, tmp_path):
    plan = tmp_path / "plan.toml"
    plan.write_text('[plan]\nmodel = "gim"\n[[stage]]\nname = "s"\nchannels = ["fy"]\n'
                    'vary = ["CALPHA", "UMAX", "UMIN"]\nmax_nfev = 2\nprimary = true\n'
                    'select = { classes = ["alpha_sweep"] }\n')
    out, js = tmp_path / "x.tir", tmp_path / "r.json"
    result = _run("fit", rig_file, "--model", "gim", "--plan", plan, "-o", out,
                  "--json", js, "-q")
    assert result.exit_code == 3
    assert "did not converge" in result.output
    assert not out.exists() and json.loads(js.read_text())["success"] is False


def test_nan_rows_are_dropped_and_counted(rig_file, tmp_path):
    data = read_measurements(rig_file).data.copy()
    data.loc[data.index[100:150], "fy"] = np.nan
    path = tmp_path / "holes.csv"
    write_measurements(path, data, to="native")
    result = _run("fit", path, "--model", "gim", "-o", tmp_path / "x.tir", "--stages",
                  "pure_slip")
    assert result.exit_code == 0, result.output
    assert "50 rows with missing values dropped" in result.output


def test_unknown_stage_and_model(rig_file, tmp_path):
    result = _run("fit", rig_file, "--model", "gim", "--stages", "fy0", "-q")
    assert result.exit_code == 1 and "no stage 'fy0'" in result.output
    result = _run("fit", rig_file, "--model", "brush", "-q")
    assert result.exit_code == 1 and "no built-in fit plan" in result.output


def test_help_teaches():
    result = _run("fit", "--help")
    assert result.exit_code == 0 and "Examples" in result.output and "--dynamics" in \
        result.output


def test_missing_channel_is_reported(tmp_path):
    frame = pd.DataFrame({"t": np.arange(0, 10, 0.01), "fz": 4000.0, "alpha": 0.0})
    path = tmp_path / "nofy.csv"
    write_measurements(path, frame, to="native")
    result = _run("fit", path, "--model", "gim", "-o", tmp_path / "x.tir", "-q")
    assert result.exit_code == 1


def test_a_cornering_run_alone_fits_the_lateral_stages(tmp_path):
    """A cornering round (no slip-ratio sweeps), as labs deliver it apart from the
    drive/brake round: the Magic Formula fits Fy0, Mz0 and My, skips the longitudinal
    and combined stages with their reasons, and keeps their start values."""
    data = tmp_path / "cornering.csv"
    made = _run("sweep", tyrefit.resources.tyres_dir() / "mf61_fsae_defaults.tir",
                "--programme", "cornering", "--steady", "-o", data, "-q")
    assert made.exit_code == 0, made.output
    out, doc = tmp_path / "fit.tir", tmp_path / "fit.json"
    result = _run("fit", data, "--model", "mf61", "-o", out, "--json", doc, "-q")
    assert result.exit_code == 0, result.output
    stages = {s["name"]: s for s in json.loads(doc.read_text())["stages"]}
    for name in ("fy0", "mz0", "my"):
        assert stages[name]["status"] == "fitted", name
    # this tyre's Mx (about 1 N m) is at the rig's sensor noise: not identified, and said
    assert stages["mx"]["status"] in ("fitted", "not identified")
    assert "no segment of class kappa_sweep" in stages["fx0"]["reason"]
    for name in ("fx_combined", "fy_combined"):
        assert stages[name]["reason"] == "builds on stage fx0, which was skipped"
    assert stages["fy0"]["metrics"]["fy"]["nrmse_pct"] < 1.0
    fitted_names = {n for s in stages.values() for n in s.get("parameters", {})}
    assert "PDY1" in fitted_names and not fitted_names & {"PKX1", "PDX1", "RBX1", "RBY1"}
    asked = _run("fit", data, "--model", "mf61", "--stages", "fx0,fy0", "-o",
                 tmp_path / "x.tir", "-q")
    assert asked.exit_code == 1 and "fx0" in asked.output


def test_json_dash_goes_to_stdout_and_one_file_cannot_be_two_outputs(rig_file, tmp_path,
                                                                     monkeypatch):
    out = tmp_path / "fitted.tir"
    monkeypatch.chdir(tmp_path)
    result = CliRunner().invoke(cli, ["fit", str(rig_file), "--model", "gim", "-o",
                                      str(out), "--json", "-", "-q"])
    assert result.exit_code == 0, result.stderr
    assert json.loads(result.stdout)["schema"] == "tyrefit.fit-result/2"
    assert not (tmp_path / "-").exists()
    same = tmp_path / "same.tir"
    clash = _run("fit", rig_file, "--model", "gim", "-o", same, "--json", same)
    assert clash.exit_code == 1 and "name the same file" in clash.output
    assert not same.exists()

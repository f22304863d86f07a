"""``tyrefit eval`` and ``tyrefit models``: grids, inputs files, outputs, bad input."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
from click.testing import CliRunner

import tyrefit
from tyrefit.cli.main import cli


def _run(*args):
    return CliRunner().invoke(cli, list(map(str, args)), catch_exceptions=False)


def test_grid_prints_a_table_with_iso_w_signs():
    result = _run("eval", "--grid", "alpha=-4:4:4 deg", "--fz", "4 kN")
    assert result.exit_code == 0, result.output
    lines = result.output.strip().splitlines()
    assert lines[0].split()[0] == "alpha" and "fy" in lines[0]
    fy = [float(line.split()[2]) for line in lines[1:]]
    assert fy[0] > 0 > fy[-1]  # ISO-W: positive slip angle, negative Fy


def test_grid_values_match_the_library(tmp_path):
    out = tmp_path / "out.csv"
    result = _run("eval", "mf61", "--grid", "kappa=-0.1,0,0.1", "--grid", "fz=2,6 kN",
                  "-o", out)
    assert result.exit_code == 0, result.output
    frame = pd.read_csv(out)
    assert len(frame) == 6 and {"fx", "fy", "mz", "re", "kya", "omega"} <= set(frame)
    tyre = tyrefit.load("mf61")
    ref = tyre.evaluate(fz=frame["fz"].to_numpy(), kappa=frame["kappa"].to_numpy())
    np.testing.assert_allclose(frame["fx"], ref.fx, rtol=1e-12)
    meta = json.loads(out.with_name("out.csv.meta.json").read_text())
    assert meta["model"] == "mf61"
    again = _run("eval", "mf61", "--fz", "4000", "-o", out)
    assert again.exit_code == 1 and "exists" in again.output


def test_inputs_file_with_neutral_columns_and_options(tmp_path):
    points = tmp_path / "points.csv"
    pd.DataFrame({"fz": [3000.0, 5000.0], "alpha": [2.0, -2.0]}).to_csv(points, index=False)
    result = _run("eval", "--inputs", points, "--angle-unit", "deg", "--no-limits",
                  "--columns", "fy,mz")
    assert result.exit_code == 0, result.output
    tyre = tyrefit.load("mf61")
    fy = tyre.evaluate(fz=[3000.0, 5000.0], alpha=np.radians([2.0, -2.0]), limits=False).fy
    printed = [float(line.split()[-2]) for line in result.output.strip().splitlines()[1:]]
    np.testing.assert_allclose(printed, fy, rtol=1e-5)


def test_physical_model_by_name_and_option():
    assert _run("eval", "gim", "--grid", "alpha=0:6:3 deg", "--fz", "4000").exit_code == 0
    result = _run("eval", "fiala", "--alpha", "2 deg", "--option", "mz_length=width")
    assert result.exit_code == 0, result.output
    result = _run("eval", "gim", "--alpha", "2 deg", "--no-limits")
    assert result.exit_code == 1 and "no option 'limits'" in result.output


@pytest.mark.parametrize(("content", "message"), [
    ("alpha,kappa\n0.1,0\n", "missing column 'fz'"),
    ("fz,alpha\n4000,0.1\n4000,\n", "points.csv:3: column 'alpha': empty cell"),
    ("fz,alpha\n4000,0.1\n4000,abc\n", "'abc' is not a number"),
    ("fz,alpha\n4000,5\n", "look like degrees"),
    ("fz,alhpa\n4000,0.1\n", "did you mean 'alpha'"),
    ("", "empty file"),
])
def test_bad_inputs_file(tmp_path, content, message):
    points = tmp_path / "points.csv"
    points.write_text(content)
    out = tmp_path / "out.csv"
    result = _run("eval", "--inputs", points, "-o", out)
    assert result.exit_code == 1
    assert message in result.output and "Traceback" not in result.output
    assert not out.exists()


def test_bad_grid_and_tyre():
    assert "never reaches" in _run("eval", "--grid", "alpha=0:5:-1 deg").output
    assert "no such tyre file or model" in _run("eval", "nonexistent.tir", "--fz",
                                                "1").output
    assert "no operating points" in _run("eval").output


def test_models_list_and_show():
    result = _run("models")
    assert result.exit_code == 0
    for name in ("mf52", "mf61", "mf62", "gim", "guo_xu", "brush", "fiala", "sakai"):
        assert name in result.output
    shown = _run("models", "show", "gim")
    assert shown.exit_code == 0 and "CALPHA" in shown.output and "N/rad" in shown.output
    doc = json.loads(_run("models", "show", "mf61", "--json").output)
    assert doc["options"]["limits"]["default"] is True
    assert any(p["name"] == "FNOMIN" and p["default"] is None for p in doc["parameters"])
    assert _run("models", "show", "mf16").exit_code == 1


@pytest.mark.parametrize("args", [["--alpha", "12"], ["--grid", "alpha=-12:12:6"],
                                  ["--gamma", "4"]])
def test_bare_angles_too_large_for_radians_are_refused_like_inputs_files(args):
    result = CliRunner().invoke(cli, ["eval", *args, "--fz", "4000"])
    assert result.exit_code == 1
    assert "look like degrees" in result.output and "deg" in result.output


def test_slip_angles_just_beyond_90_degrees_evaluate():
    result = _run("eval", "--alpha", "1.575", "--fz", "4000", "--no-limits")
    assert result.exit_code == 0, result.output
    assert "look like degrees" not in result.output


def test_an_unloaded_tyre_is_said_to_be_off_the_ground():
    result = CliRunner().invoke(cli, ["eval", "--fz", "-4000", "--alpha", "0.1"])
    assert result.exit_code == 0
    assert "off the ground" in result.output


def test_models_show_names_a_wrong_group_with_a_suggestion():
    result = CliRunner().invoke(cli, ["models", "show", "mf61", "--group", "fy00"])
    assert result.exit_code == 1
    assert "no parameter group 'fy00'" in result.output and "fy0" in result.output
    assert _run("models", "show", "mf61", "--group", "fy0").exit_code == 0


def test_global_quiet_silences_every_command_s_notes(tmp_path):
    loud = CliRunner().invoke(cli, ["eval", "--fz", "-4000"])
    quiet = CliRunner().invoke(cli, ["-q", "eval", "--fz", "-4000"])
    assert "off the ground" in loud.stderr
    assert quiet.exit_code == 0 and quiet.stderr == "" and "fz [N]" in quiet.stdout
    out = tmp_path / "map.csv"
    sweep = CliRunner().invoke(cli, ["-q", "sweep", "-o", str(out)])
    assert sweep.exit_code == 0 and sweep.stderr == "" and out.exists()

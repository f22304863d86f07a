"""The bundled sample measurement: still what its recorded command makes, and usable."""

from __future__ import annotations

import json

import numpy as np
import pytest
from click.testing import CliRunner

from tyrefit.cli.main import cli
from tyrefit.io.measurements import read_measurements
from tyrefit.resources import data_dir, tyres_dir

SAMPLE = data_dir() / "measurements" / "sample_round_fsae.dat"


def test_sample_is_what_its_recorded_command_makes(tmp_path):
    remade = tmp_path / "remade.dat"
    result = CliRunner().invoke(cli, [
        "sweep", str(tyres_dir() / "mf61_fsae_defaults.tir"), "--programme", "sample_round",
        "--format", "ttc", "--set", "measurement.sample_rate=25", "--seed", "7",
        "-o", str(remade), "-q"])
    assert result.exit_code == 0, result.output
    bundled, fresh = read_measurements(SAMPLE).data, read_measurements(remade).data
    assert list(bundled.columns) == list(fresh.columns)
    assert len(bundled) == len(fresh) == 4658
    for name in ("fx", "fy", "fz", "mx", "my", "mz", "alpha", "kappa", "gamma"):
        scale = max(float(np.abs(fresh[name]).max()), 1e-9)
        assert np.max(np.abs(bundled[name] - fresh[name])) <= 1e-6 * scale, name


def test_sample_feeds_the_magic_formula_stages():
    result = CliRunner().invoke(cli, ["inspect", str(SAMPLE), "--json"])
    assert result.exit_code == 0, result.output
    report = json.loads(result.stdout)
    stages = report["stages"]
    for name in ("fx0", "fy0", "mz0", "fx_combined", "fy_combined", "mx", "my"):
        assert stages[name]["status"] == "fits", (name, stages[name]["reason"])
    # one pressure and one speed: their terms are listed as kept at their start values
    assert "PPY1" in stages["fy0"]["frozen"] and "QSY3" in stages["my"]["frozen"]
    # the sample was run at finite sweep rates, but 25 Hz cannot resolve relaxation at
    # 40 km/h (conditioning/dynamics.py): it is fitted steady, without a relaxation stage
    assert "relaxation" not in stages
    assert "25 Hz cannot resolve relaxation" in report["dynamics"]["reason"]
    assert sorted(round(v) for v in report["levels"]["fz"]) == [500, 1000, 1500]


def test_gim_fits_the_sample(tmp_path):
    """A model other than the one that made the data fits it without breaking its own
    rules (UMIN <= UMAX) and reports its error honestly."""
    out, doc = tmp_path / "gim.tir", tmp_path / "gim.json"
    result = CliRunner().invoke(cli, ["fit", str(SAMPLE), "--model", "gim", "-o", str(out),
                                      "--json", str(doc), "-q"])
    assert result.exit_code == 0, result.output
    fitted = json.loads(doc.read_text())
    pure = next(s for s in fitted["stages"] if s["name"] == "pure_slip")
    values = {n: p["value"] for n, p in pure["parameters"].items()}
    assert values["UMIN"] <= values["UMAX"]
    assert pure["metrics"]["fy"]["nrmse_pct"] < 5.0


def test_fit_files_from_python(tmp_path):
    """``tyrefit.fit.fit_files``: the same fit as the command line, and a fitted tyre to
    evaluate and save."""
    from tyrefit import load
    from tyrefit.fit import fit_files

    result = fit_files(SAMPLE, "gim")
    assert result.success and result.model == "gim"
    tyre = result.tyre()
    fy = tyre.evaluate(fz=1000.0, alpha=np.radians(4.0)).fy[0]
    assert -3000.0 < fy < -1000.0  # ISO-W: positive slip angle, negative side force
    saved = tyre.save(tmp_path / "gim.tir")
    back = load(saved).params
    assert all(back[name] == tyre.params[name] for name in tyre.params)
    cli_doc = tmp_path / "cli.json"
    CliRunner().invoke(cli, ["fit", str(SAMPLE), "--model", "gim", "-o",
                             str(tmp_path / "cli.tir"), "--json", str(cli_doc), "-q"])
    cli_values = {n: p["value"] for s in json.loads(cli_doc.read_text())["stages"]
                  for n, p in s.get("parameters", {}).items()}
    assert cli_values["CALPHA"] == result.params["CALPHA"]


@pytest.mark.parametrize(("programme", "mode", "expected"), [
    ("sample_round", "steady", "steady"), ("sample_round", "transient", "transient"),
    ("cornering", "steady", "steady")])  # cornering: a fast ramp from 0 to -12 deg first
def test_dynamics_detected_from_hysteresis_without_a_recorded_mode(tmp_path, programme,
                                                                   mode, expected):
    """A file that does not say whether it is steady: finite-rate up/down sweeps are
    told from steady ones by their hysteresis; the fast ramp to a sweep's start (which
    lags only through the lab's filter) does not count."""
    from tyrefit.conditioning import condition
    from tyrefit.conditioning.dynamics import HYSTERESIS_THRESHOLD, sweep_hysteresis
    from tyrefit.fit.session import load_fit_data

    path = tmp_path / "run.dat"
    made = CliRunner().invoke(cli, ["sweep", str(tyres_dir() / "mf61_fsae_defaults.tir"),
                                    "--programme", programme, f"--{mode}",
                                    "--format", "ttc", "-o", str(path), "-q"])
    assert made.exit_code == 0, made.output
    measurement = read_measurements(path)
    assert "mode" not in measurement.metadata  # the TTC-like layout does not record it
    level = sweep_hysteresis(condition(measurement), 40)
    assert (level > HYSTERESIS_THRESHOLD) == (expected == "transient"), level
    assert load_fit_data([measurement]).data.metadata["mode"] == expected

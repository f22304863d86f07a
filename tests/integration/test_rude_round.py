"""A transient two-file round with the drift of a real rig (issue 10): the fitter joins
the files without joining their time series, keeps the terms the data hold at one level
at their start values, writes a file its own check passes, and recovers the tyre on
held-out conditions."""

from __future__ import annotations

import json

import pytest
from click.testing import CliRunner

import tyrefit
from tests.helpers.rude_round import rude_round
from tyrefit.cli.main import cli
from tyrefit.validation.closed_loop import held_out_errors

PRESSURE_TERMS = ("PPX", "PPY", "PPZ", "PPMX", "PFZ1", "QSY8", "PCFX3", "PCFY3")
LOAD_TERMS = ("PDX2", "PEX2", "PEX3", "PKX2", "PKX3", "PDY2", "PEY2", "PKY2", "PKY4",
              "QBZ2", "QBZ3", "QDZ2", "QDZ7", "QEZ2", "QEZ3", "QHZ2", "REX2", "REY2",
              "RHY2", "RVY2", "SSZ4")


def _fit(folder, round_, *options):
    out, doc = folder / "round.tir", folder / "round.json"
    result = CliRunner().invoke(cli, ["fit", str(round_.cornering), str(round_.drive_brake),
                                      "--model", "mf61", "-o", str(out), "--json", str(doc),
                                      "-q", *options])
    return result, out, json.loads(doc.read_text()) if doc.exists() else None


@pytest.fixture(scope="module")
def fitted_round(tmp_path_factory):
    folder = tmp_path_factory.mktemp("round")
    round_ = rude_round(folder)
    return (round_, *_fit(folder, round_))


def test_two_transient_files_fit_together(fitted_round):
    _, result, out, doc = fitted_round
    assert result.exit_code == 0, result.output
    assert doc["provenance"]["dynamics"].startswith("transient")
    assert [s["status"] for s in doc["stages"] if s["name"] == "relaxation"] == ["fitted"]
    assert len(doc["provenance"]["inputs"]) == 2
    checked = CliRunner().invoke(cli, ["check", str(out)])
    assert checked.exit_code == 0, checked.output


def test_one_held_pressure_leaves_every_pressure_term_at_its_start(fitted_round):
    """The pressure drifts by about 8 kPa within the run: that is not a second level."""
    _, _, _, doc = fitted_round
    start, fitted = doc["start"], doc["parameters"]
    pressure = [n for n in fitted if n.startswith(PRESSURE_TERMS)]
    assert pressure
    assert {n: fitted[n] for n in pressure} == {n: start[n] for n in pressure}
    fy0 = next(s for s in doc["stages"] if s["name"] == "fy0")
    assert fy0["frozen"]["PPY1"] == "the data hold 1 level of p; its term needs 2"


def test_held_out_curves_recovered(fitted_round):
    round_, _, out, _ = fitted_round
    fitted = tyrefit.Tyre(round_.truth.model, tyrefit.load(out).params)
    # at the pressure the data were measured at (the fit's NOMPRES, the held level): the
    # pressure terms were not identified, so the fit answers for that pressure only
    errors = held_out_errors(round_.truth, fitted, pressure=fitted.params["NOMPRES"])
    assert errors["fy@0deg"] < 1.0 and errors["fy@3deg"] < 1.0, errors
    # Mz at 3 deg is an extrapolation (the data hold 0 and 2 deg): 1.3 % of peak since the
    # outlier filter stopped dropping clean rows (it removed 7 % of them, mostly for Mx
    # noise, and Mz at 3 deg came out at 0.7 %); with 0 and 4 deg held it is 1.0 %
    assert max(errors.values()) < 1.5, errors


def test_one_held_load_leaves_the_load_terms_at_their_start(tmp_path):
    """One load level: the load terms keep their start values; the free radius cannot
    be extrapolated from one load, so it is asked for."""
    round_ = rude_round(tmp_path, one_load=True)
    result, out, _ = _fit(tmp_path, round_)
    assert result.exit_code == 1 and "--r0" in result.output and not out.exists()
    r0 = round_.truth.params["UNLOADED_RADIUS"]
    result, _, doc = _fit(tmp_path, round_, "--r0", f"{r0} m")
    assert result.exit_code == 0, result.output
    start, fitted = doc["start"], doc["parameters"]
    load = [n for n in LOAD_TERMS if n in fitted]
    assert {n: fitted[n] for n in load} == {n: start[n] for n in load}


def test_files_of_two_tyres_are_refused(tmp_path):
    """A cornering file of one tyre and a drive/brake file of another: one message
    naming both files, exit 1, nothing written."""
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    first = rude_round(tmp_path / "a")
    second = rude_round(tmp_path / "b", tyre="mf61_255_55R20.tir")
    out = tmp_path / "mixed.tir"
    result = CliRunner().invoke(cli, ["fit", str(first.cornering), str(second.drive_brake),
                                      "--model", "mf61", "-o", str(out), "-q"])
    assert result.exit_code == 1
    assert "different tyres" in result.output and "rude_cornering.csv" in result.output
    assert "--allow-mixed" in result.output
    assert not out.exists()

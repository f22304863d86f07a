"""Fit properties (issue 6): cross-model identification, lossless fitted files,
reproducibility."""

from __future__ import annotations

import numpy as np
import pytest

import tyrefit
from tyrefit.fit import default_plan
from tyrefit.fit.session import load_fit_data, run_fit
from tyrefit.io.measurements import read_measurements, write_measurements
from tyrefit.io.property_files import read_property_file, write_property_file
from tyrefit.rig import find_rig, parse_programme, simulate

PROGRAMME = """
[programme]
name = "small"
rig = "flat_track"
mode = "steady"
[conditions]
vs = "40 km/h"
p = "1.0 p0"
gamma = "0, 3 deg"
fz = "0.5, 1.0, 1.5 Fz0"
[[runs]]
name = "free_rolling"
conditions = { gamma = "0 deg", vs = "20, 60 km/h" }
steps = ["Free roll for 2 s"]
[[runs]]
name = "fx0"
steps = ["Free roll for 2 s", "Sweep kappa from -0.25 to 0.25 at 0.1 /s",
         "Sweep kappa from 0.25 to -0.25 at 0.1 /s"]
[[runs]]
name = "fy0"
steps = ["Free roll for 2 s", "Sweep alpha from -12 deg to 12 deg at 4 deg/s",
         "Sweep alpha from 12 deg to -12 deg at 4 deg/s"]
[[runs]]
name = "combined"
conditions = { gamma = "0 deg", alpha = "4 deg" }
steps = ["Free roll for 2 s", "Hold for 1 s", "Sweep kappa from -0.25 to 0.25 at 0.1 /s"]
"""


def _data(tyre: tyrefit.Tyre, folder, name: str):
    run = simulate(tyre, find_rig("flat_track"), parse_programme(PROGRAMME), seed=3)
    path = folder / f"{name}.csv"
    write_measurements(path, run.data, to="native", metadata=run.metadata)
    return load_fit_data([read_measurements(path)])


@pytest.fixture(scope="module")
def gim_data(tmp_path_factory):
    return _data(tyrefit.load("gim"), tmp_path_factory.mktemp("gim"), "gim")


@pytest.fixture(scope="module")
def mf_data(tmp_path_factory):
    return _data(tyrefit.load("mf61"), tmp_path_factory.mktemp("mf"), "mf")


def _honest(result, data) -> None:
    """The last stage's reported metrics (computed with the final parameters) recomputed
    independently."""
    model = tyrefit.models.get(result.model)
    tyre = tyrefit.Tyre(model, result.params)
    for stage in result.stages[-1:]:
        plan_stage = default_plan(model.name).stage(stage.name)
        rows, _ = data.select(plan_stage.select, plan_stage.channels)
        inputs = {c: rows[c].to_numpy() for c in ("fz", "kappa", "alpha", "gamma", "vx", "p",
                                                  "omega") if c in rows}
        if model.traits.free_rolling_reference:
            continue  # evaluated at the model's own free-rolling slip: see the fitter
        out = tyre.evaluate(**inputs)
        for m in stage.metrics:
            y = rows[m.channel].to_numpy()
            rmse = float(np.sqrt(np.mean((out[m.channel] - y) ** 2)))
            assert m.rmse == pytest.approx(rmse, rel=1e-6)
            assert m.nrmse_pct == pytest.approx(100 * rmse / np.max(np.abs(y)), rel=1e-6)


@pytest.mark.parametrize(("model_name", "source"), [("mf61", "gim_data"),
                                                    ("mf61", "guo_xu"),
                                                    ("gim", "mf_data")])
def test_cross_model_identification_converges_and_reports_honestly(
        model_name, source, request, tmp_path):
    data = (_data(tyrefit.load("guo_xu"), tmp_path, "gx") if source == "guo_xu"
            else request.getfixturevalue(source))
    model = tyrefit.models.get(model_name)
    result, _ = run_fit(model, data, default_plan(model.name), None)
    assert result.success, result.report()
    _honest(result, data.data)
    worst = max(m.nrmse_pct for s in result.stages for m in s.metrics)
    assert np.isfinite(worst)


def test_fitted_file_round_trips_and_evaluates_identically(gim_data, tmp_path):
    model = tyrefit.models.get("gim")
    result, _ = run_fit(model, gim_data, default_plan("gim"), None)
    path = write_property_file(tmp_path / "fitted.tir", model, result.params)
    back_model, back = read_property_file(path)
    assert back_model is model
    assert back.to_dict() == result.params.to_dict()
    grid = dict(fz=np.array([2000.0, 4000.0, 6000.0])[:, None],
                alpha=np.radians(np.linspace(-10, 10, 7)), kappa=0.03)
    a = tyrefit.Tyre(model, result.params).evaluate(**grid)
    b = tyrefit.Tyre(back_model, back).evaluate(**grid)
    for name in a:
        np.testing.assert_array_equal(a[name], b[name])


def test_mf_fitted_tir_round_trips(mf_data, tmp_path):
    model = tyrefit.models.get("mf61")
    plan = default_plan("mf61").only(["vertical_core", "vertical", "fx0", "fy0"])
    result, _ = run_fit(model, mf_data, plan, None)
    path = write_property_file(tmp_path / "fitted.tir", model, result.params)
    back_model, back = read_property_file(path)
    assert back_model.name == "mf61"
    for name, value in result.params.items():
        assert back[name] == value, name
    grid = dict(fz=4000.0, alpha=np.radians(np.linspace(-10, 10, 9)), kappa=-0.02)
    np.testing.assert_array_equal(tyrefit.Tyre(model, result.params).evaluate(**grid).fy,
                                  tyrefit.Tyre(back_model, back).evaluate(**grid).fy)


def test_fits_are_reproducible(gim_data):
    model = tyrefit.models.get("gim")
    a, _ = run_fit(model, gim_data, default_plan("gim"), None, seed=5)
    b, _ = run_fit(model, gim_data, default_plan("gim"), None, seed=5)
    assert a.params.to_dict() == b.params.to_dict()
    assert [s.to_dict()["metrics"] for s in a.stages] == [s.to_dict()["metrics"]
                                                         for s in b.stages]

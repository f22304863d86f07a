"""Spring-rate ramps: classed, kept, and fitted for vertical stiffness and free radius."""

from __future__ import annotations

import numpy as np
import pytest
from helpers.raw_run import FREE_RADIUS, STIFFNESS, raw_run

from tyrefit.conditioning import condition, spring_rate
from tyrefit.conditioning.ramps import fit_spring_rate
from tyrefit.io.measurements import Measurement


@pytest.fixture(scope="module")
def run():
    return raw_run(rate=50.0)


@pytest.fixture(scope="module")
def conditioned(run):
    return condition(run.measurement)


def test_ramps_are_a_kept_class_of_their_own(run, conditioned):
    ramps = conditioned.segments.loc[conditioned.segments["class"] == "spring_rate"]
    assert len(ramps) == 1 and ramps["kept"].all()
    assert ramps["reason"].iloc[0].startswith("kept: spring-rate ramps: fz")
    rows = conditioned.data.loc[conditioned.data["segment_class"] == "spring_rate"]
    assert len(rows) >= 0.9 * np.count_nonzero(run.truth == "spring_rate")


def test_vertical_stiffness_and_free_radius(conditioned):
    vertical = conditioned.vertical
    assert vertical is not None and vertical == spring_rate(conditioned)
    assert vertical.stiffness == pytest.approx(STIFFNESS, rel=0.03)
    assert abs(vertical.free_radius - FREE_RADIUS) < 1e-3
    assert vertical.stiffness_se < 0.01 * vertical.stiffness
    assert vertical.fz_range[0] < 200 and vertical.fz_range[1] > 1600
    assert vertical.model == "linear" and vertical.residual < 1e-4
    assert "vertical stiffness 200" in vertical.describe()
    assert conditioned.summary()["vertical"]["n"] == vertical.n
    assert any(n.startswith("vertical stiffness") for n in conditioned.notes)


def test_quadratic_load_deflection_is_fitted_as_such():
    rng = np.random.default_rng(0)
    fz = np.tile(np.linspace(100, 4000, 200), 3)
    rho = fz / 2.0e5
    rho = rho - 40.0 * rho ** 2                     # stiffening: rl falls ever slower
    rl = 0.3 - rho + rng.normal(0, 2e-6, fz.size)
    fit = fit_spring_rate(fz, rl)
    assert fit is not None and fit.model == "quadratic"
    assert fit.stiffness == pytest.approx(2.0e5, rel=0.03)
    assert fit.free_radius == pytest.approx(0.3, abs=1e-4)


def test_no_fit_without_rl_or_with_too_few_rows(run):
    c = condition(Measurement(data=run.measurement.data.drop(columns=["rl"])))
    assert c.vertical is None
    assert fit_spring_rate(np.arange(5.0), np.arange(5.0)) is None

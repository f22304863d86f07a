"""The one-call Jacobian identifiability judges a stage with (fitter._data_jacobian) is
the column-by-column differences of the residual without its penalties
(statistics._differences): at bounds, for an ordered pair's members, with a penalty
active, and the verdicts are the same."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

import tyrefit
from tyrefit.fit.fitter import _bounds, _data_jacobian, _data_residual, _lm_parameters
from tyrefit.fit.plan import Stage, default_plan
from tyrefit.fit.problem import StageProblem
from tyrefit.fit.statistics import _differences, identifiability

VARY = ("PCY1", "PDY1", "PDY2", "PEY1", "PKY1", "PKY2", "PHY1", "PVY1")


def _rows(tyre, n=150, seed=7) -> pd.DataFrame:
    rng = np.random.default_rng(seed)
    rows = pd.DataFrame({"fz": rng.choice([0.6, 1.0, 1.4], n) * tyre.params["FNOMIN"],
                         "alpha": rng.uniform(-0.2, 0.2, n), "kappa": 0.0, "gamma": 0.0,
                         "segment": 0})
    fy = tyre.evaluate(**{c: rows[c].to_numpy() for c in ("fz", "alpha", "kappa",
                                                          "gamma")})["fy"]
    rows["fy"] = fy * (1.0 + 0.01 * np.random.default_rng(seed + 1).standard_normal(n))
    return rows


def _setup(ordered: bool = False) -> tuple[StageProblem, Stage, object]:
    """An fy0 problem whose result sits at bounds: PDY2 at its lower bound (negative),
    PKY2 at its upper bound; with ``ordered``, PEY1 <= PDY1 an ordered pair (PEY1 an
    expression of a fraction and PDY1)."""
    tyre = tyrefit.load("mf61")
    stage = default_plan("mf61").stage("fy0").with_changes(
        vary=VARY, scale={"fy": 1000.0},
        bounds={"PDY2": (tyre.params["PDY2"], 0.0), "PKY2": (0.0, tyre.params["PKY2"])},
        ordered=(("PEY1", "PDY1"),) if ordered else ())
    problem = StageProblem(tyre.model, tyre.params, _rows(tyre), stage)
    lm = _lm_parameters(tyre.model, stage, tyre.params, list(VARY))
    return problem, stage, lm


@pytest.mark.parametrize("ordered", [False, True])
def test_the_one_call_jacobian_equals_the_column_by_column_differences(ordered):
    problem, _, lm = _setup(ordered)
    assert problem.has_jacobian
    # a penalty that is active here: identifiability judges the data without it
    problem.penalty = lambda params: np.array([1e3 * (params["PKY1"] + 100.0), 5.0])
    values = {n: float(lm[n].value) for n in VARY}
    assert lm["PDY2"].value == lm["PDY2"].min < 0 and lm["PKY2"].value == lm["PKY2"].max
    assert bool(lm["PEY1"].expr) is ordered
    base, jac = _data_jacobian(problem, lm)(values)
    ref_base, reference = _differences(_data_residual(problem), values, _bounds(lm, VARY))
    assert base.size == ref_base.size == len(problem.targets["fy"])  # no penalty rows
    np.testing.assert_array_equal(base, ref_base)
    scale = np.abs(reference).max(axis=0)
    assert np.all(scale > 0.0)
    np.testing.assert_allclose(jac / scale, reference / scale, rtol=0, atol=1e-5)
    assert problem.penalty is not None  # put back


@pytest.mark.parametrize("ordered", [False, True])
def test_identifiability_judges_alike_with_either_jacobian(ordered):
    problem, _, lm = _setup(ordered)
    values = {n: float(lm[n].value) for n in VARY}
    starts = {n: 1.05 * v for n, v in values.items()}
    bounds = _bounds(lm, VARY)
    one_call = identifiability(_data_residual(problem), values, starts, bounds,
                               jacobian=_data_jacobian(problem, lm))
    columns = identifiability(_data_residual(problem), values, starts, bounds)
    assert ([(h.name, h.detail["test"]) for h in one_call.not_identified]
            == [(h.name, h.detail["test"]) for h in columns.not_identified])
    assert (one_call.covariance is None) is (columns.covariance is None)
    if columns.covariance is not None:
        np.testing.assert_allclose(one_call.covariance.stderr(),
                                   columns.covariance.stderr(), rtol=1e-4)


def test_a_problem_without_a_one_call_jacobian_uses_the_differences():
    problem, _, lm = _setup()
    problem.has_jacobian = False
    assert _data_jacobian(problem, lm) is None

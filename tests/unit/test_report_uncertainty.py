"""Uncertainty bands: covariance blocks from lmfit or from a result JSON, and the
linearised propagation through a model."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tyrefit.params import Param, ParameterSpec
from tyrefit.report.uncertainty import (
    Z95,
    Covariance,
    curve_sigma,
    fit_covariances,
    from_stage_dict,
)

SPEC = ParameterSpec([Param("A", 1.0, bounds=(-10.0, 10.0)), Param("B", 2.0, bounds=(0.0, 5.0)),
                      Param("C", 0.5)])
X = np.linspace(-2.0, 3.0, 11)


def _line(params):
    return {"y": params["A"] + params["B"] * X, "z": params["C"] * X ** 2}


def test_a_straight_line_has_the_textbook_variance():
    cov = Covariance("s", ("A", "B"), np.array([[0.04, -0.01], [-0.01, 0.09]]))
    sigma = curve_sigma(_line, SPEC.make(), [cov], ("y", "z"))
    expected = np.sqrt(0.04 + 2 * X * -0.01 + X ** 2 * 0.09)
    assert np.allclose(sigma["y"], expected, rtol=1e-9)
    assert np.all(sigma["z"] == 0.0)  # C is not in any block


def test_blocks_add_and_a_bound_gives_a_one_sided_difference():
    params = SPEC.make({"B": 5.0})  # at its upper bound
    blocks = [Covariance("s1", ("B",), np.array([[0.25]])),
              Covariance("s2", ("C",), np.array([[0.01]]))]
    sigma = curve_sigma(_line, params, blocks, ("y", "z"))
    assert np.allclose(sigma["y"], 0.5 * np.abs(X))
    assert np.allclose(sigma["z"], 0.1 * X ** 2)


def test_json_stage_rebuilds_the_covariance_from_stderr_and_correlations():
    stage = {"name": "fy0", "status": "fitted",
             "parameters": {"A": {"stderr": 0.2}, "B": {"stderr": 0.3}, "C": {"stderr": None}},
             "correlations": [["A", "B", -0.5], ["A", "C", 0.9]]}
    cov = from_stage_dict(stage)
    assert cov.names == ("A", "B")
    assert np.allclose(cov.matrix, [[0.04, -0.03], [-0.03, 0.09]])
    assert from_stage_dict({"name": "x", "parameters": {"A": {"stderr": None}}}) is None


def test_kept_covariance_and_later_stages_supersede_earlier_ones():
    """A stage's kept covariance is used as it is (before its stderr table), and a later
    stage's block replaces an earlier one for the parameters it fits again."""
    kept = {"names": ["A", "B"], "matrix": [[1.0, 0.1], [0.1, 4.0]]}
    stages = [{"name": "first", "status": "fitted", "covariance": kept,
               "parameters": {"A": {"stderr": 9.0}, "B": {"stderr": 9.0}}, "correlations": []},
              {"name": "skipped", "status": "skipped"},
              {"name": "second", "status": "fitted", "parameters": {"B": {"stderr": 0.5}},
               "correlations": []}]
    assert from_stage_dict(stages[0]).names == ("A", "B")
    blocks = fit_covariances(stages)
    assert [(b.stage, b.names) for b in blocks] == [("first", ("A",)), ("second", ("B",))]
    assert blocks[0].matrix[0, 0] == 1.0 and blocks[1].matrix[0, 0] == 0.25


def test_z95_is_the_two_sided_95_percent_quantile():
    assert math.erf(Z95 / math.sqrt(2)) == pytest.approx(0.95, abs=1e-12)


def test_a_step_across_an_ordered_pair_falls_back_to_a_one_sided_difference():
    """UMIN = UMAX − 1e-5 (a Gim fit's result): the model refuses UMIN + h > UMAX; the
    band is still drawn, from the step the model accepts."""
    from tyrefit.errors import ParameterError

    def ordered(params):
        if params["A"] > params["C"]:
            raise ParameterError(f"A = {params['A']:g} is larger than C = {params['C']:g}")
        return _line(params)

    params = SPEC.make({"A": 0.49999, "C": 0.5})
    cov = Covariance("s", ("A",), np.array([[0.01]]))
    sigma = curve_sigma(ordered, params, [cov], ("y",))
    assert np.allclose(sigma["y"], 0.1)

"""One-call Jacobians of a stage's residuals (StageProblem.jacobian) and their use by
the least-squares runs (solve.polish)."""

from __future__ import annotations

import lmfit
import numpy as np
import pandas as pd
import pytest

import tyrefit
from tyrefit.fit.plan import Stage, default_plan
from tyrefit.fit.problem import StageProblem, forward_steps
from tyrefit.fit.solve import polish


def _rows(tyre, n=120, seed=5) -> pd.DataFrame:
    rng = np.random.default_rng(seed)
    fz = rng.choice([0.5, 1.0, 1.4], n) * tyre.params["FNOMIN"]
    rows = pd.DataFrame({"fz": fz, "alpha": rng.uniform(-0.2, 0.2, n),
                         "kappa": rng.uniform(-0.1, 0.1, n),
                         "gamma": rng.choice([0.0, 0.03], n), "segment": 0})
    out = tyre.evaluate(**{c: rows[c].to_numpy() for c in ("fz", "alpha", "kappa", "gamma")})
    noise = np.random.default_rng(seed + 1).standard_normal((3, n))
    for i, channel in enumerate(("fx", "fy", "mz")):
        rows[channel] = out[channel] * (1.0 + 0.01 * noise[i])
    return rows


def _stage(name: str) -> Stage:
    stage = default_plan("mf61").stage(name)  # (the family plan: keep the MF 6.1 names)
    spec = tyrefit.models.get("mf61").spec
    return stage.with_changes(scale={c: 1000.0 for c in stage.channels},
                              vary=tuple(n for n in stage.vary if n in spec))


def _lm_params(problem: StageProblem, stage: Stage, bound_at: str | None = None
               ) -> lmfit.Parameters:
    lm = lmfit.Parameters()
    for name in stage.vary:
        value = problem.params[name]
        lm.add(name, value=value, min=value if name == bound_at else -np.inf,
               max=value + 1.0 if name == bound_at else np.inf)
    return lm


def _differences(problem: StageProblem, lm: lmfit.Parameters) -> np.ndarray:
    names = list(lm)
    x = np.array([lm[n].value for n in names])
    steps = forward_steps(x, np.array([lm[n].min for n in names]),
                          np.array([lm[n].max for n in names]))
    base = problem.residual(lm)
    columns = []
    for name, step in zip(names, steps, strict=True):
        moved = lm.copy()
        moved[name].set(value=lm[name].value + step)
        columns.append((problem.residual(moved) - base) / step)
    return np.array(columns).T


@pytest.mark.parametrize("name", ["fy0", "mz_combined", "fx_combined"])
def test_one_call_jacobian_equals_column_by_column_differences(name):
    tyre = tyrefit.load("mf61")
    stage = _stage(name)
    problem = StageProblem(tyre.model, tyre.params, _rows(tyre), stage)
    assert problem.has_jacobian
    lm = _lm_params(problem, stage, bound_at=stage.vary[0])
    jac = problem.jacobian(lm)
    assert jac.shape == (len(problem.residual(lm)), len(stage.vary))
    reference = _differences(problem, lm)
    scale = np.abs(reference).max(axis=0) + 1e-300
    assert np.abs(reference).max() > 0.0
    np.testing.assert_allclose(jac / scale, reference / scale, rtol=0, atol=1e-6)


def test_forward_steps_stay_within_the_bounds():
    x = np.array([0.0, -3.0, 2.0, 1.0])
    lower = np.array([-1.0, -np.inf, -np.inf, 1.0 - 1e-12])
    upper = np.array([0.0, np.inf, 2.0, 1.0 + 1e-12])
    h = forward_steps(x, lower, upper)
    assert h[0] < 0 and h[1] < 0 and h[2] < 0  # reversed at an upper bound
    assert np.all(x + h >= lower) and np.all(x + h <= upper)
    assert h[1] == pytest.approx(-3.0 * np.finfo(float).eps ** 0.5)


def test_polish_with_the_one_call_jacobian_recovers_the_tyre():
    tyre = tyrefit.load("mf61")
    stage = _stage("fy0").with_changes(vary=("PCY1", "PDY1", "PKY1", "PEY1"))
    rows = _rows(tyre)
    rows["fy"] = tyre.evaluate(**{c: rows[c].to_numpy()
                                  for c in ("fz", "alpha", "kappa", "gamma")})["fy"]
    start = tyre.params.with_values(PCY1=1.1 * tyre.params["PCY1"],
                                    PKY1=0.9 * tyre.params["PKY1"])
    problem = StageProblem(tyre.model, start, rows, stage)
    lm = lmfit.Parameters()
    for name in stage.vary:
        lm.add(name, value=start[name])
    outcome = polish(problem, lm, stage)
    assert outcome.success
    for name in ("PCY1", "PKY1"):
        assert outcome.params[name].value == pytest.approx(tyre.params[name], rel=1e-5)
    assert outcome.nfev > len(stage.vary)  # Jacobians count as one evaluation per column


def test_penalty_columns():
    tyre = tyrefit.load("mf61")
    stage = _stage("fy0")
    rows = _rows(tyre)

    def active(params):  # a violated condition on PKY1 (its slope is 2)
        return np.array([2.0 * (params["PKY1"] + 100.0), 0.0])

    for penalty, slope in ((active, 2.0), (lambda params: np.zeros(3), 0.0)):
        problem = StageProblem(tyre.model, tyre.params, rows, stage, penalty=penalty)
        lm = _lm_params(problem, stage)
        jac = problem.jacobian(lm)
        column = list(lm).index("PKY1")
        assert jac[-2, column] == pytest.approx(slope, rel=1e-6)
        np.testing.assert_allclose(np.delete(jac[-2:], column, axis=1), 0.0)
        reference = _differences(problem, lm)
        np.testing.assert_allclose(jac[-2:], reference[-2:], atol=1e-6)


def test_ordered_pair_columns_move_the_partner():
    """A fraction variable (an ordered pair, ``low = lo + f (high - lo)``) moves its
    expression parameter; the partner's column moves it too."""
    tyre = tyrefit.load("mf61")
    stage = _stage("fy0").with_changes(vary=("PDY1", "PEY1", "PKY1"))
    problem = StageProblem(tyre.model, tyre.params, _rows(tyre), stage)
    lm = lmfit.Parameters()
    lm.add("PDY1", value=tyre.params["PDY1"])
    lm.add("PKY1", value=tyre.params["PKY1"])
    lo = -2.0
    fraction = (tyre.params["PEY1"] - lo) / (tyre.params["PDY1"] - lo)
    lm.add("order__PEY1", value=fraction, min=0.0, max=1.0)
    lm.add("PEY1", expr=f"{lo!r} + order__PEY1 * (PDY1 - {lo!r})")
    lm.update_constraints()
    jac = problem.jacobian(lm)
    names = [n for n, p in lm.items() if not p.expr]
    assert jac.shape[1] == len(names) == 3
    x = np.array([lm[n].value for n in names])
    steps = forward_steps(x, np.array([lm[n].min for n in names]),
                          np.array([lm[n].max for n in names]))
    base = problem.residual(lm)
    for j, name in enumerate(names):
        moved = lm.copy()
        moved[name].set(value=lm[name].value + steps[j])
        moved.update_constraints()
        reference = (problem.residual(moved) - base) / steps[j]
        scale = np.abs(reference).max()
        assert scale > 0.0
        np.testing.assert_allclose(jac[:, j] / scale, reference / scale, atol=1e-6,
                                   err_msg=name)


def test_a_restart_reuses_the_last_jacobian():
    tyre = tyrefit.load("mf61")
    stage = _stage("fy0").with_changes(vary=("PCY1", "PDY1", "PKY1"))
    start = tyre.params.with_values(PKY1=0.8 * tyre.params["PKY1"])
    problem = StageProblem(tyre.model, start, _rows(tyre), stage)
    computed = []
    original = problem.jacobian

    def counted(lm_params):
        computed.append(tuple(p.value for p in lm_params.values()))
        return original(lm_params)

    problem.jacobian = counted
    lm = lmfit.Parameters()
    for name in stage.vary:
        lm.add(name, value=start[name])
    outcome = polish(problem, lm, stage)
    assert outcome.success and len(computed) > 2
    assert len(set(computed)) == len(computed)  # none computed twice at one point

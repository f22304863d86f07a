"""Shape-factor penalties of the fit stages, the checks of fitted parameters, and plans
that keep the optimiser out of parameter regions a model refuses."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

import tyrefit
from tyrefit.fit import default_plan
from tyrefit.fit.session import load_fit_data, run_fit
from tyrefit.fit.validity import (
    CONDITIONS,
    MIN_DATA_SLIP,
    STAGE_FACTORS,
    check_fitted,
    stage_penalty,
)
from tyrefit.io.measurements import read_measurements, write_measurements
from tyrefit.io.tir.lint import lint_tir
from tyrefit.rig import find_rig, parse_programme, simulate

MF = tyrefit.load("mf61")


def _rows(tyre=MF, loads=(3000.0, 5000.0, 7000.0), gammas=(0.0,), kappa_max=0.0,
          alpha_max=10.0) -> pd.DataFrame:
    """Pure or combined sweeps of ``tyre`` (the stage rows a penalty is built on)."""
    fz, gamma, alpha, kappa = np.meshgrid(
        loads, gammas, np.radians(np.linspace(-alpha_max, alpha_max, 21)),
        np.linspace(-kappa_max, kappa_max, 5 if kappa_max else 1), indexing="ij")
    rows = pd.DataFrame({"fz": fz.ravel(), "gamma": gamma.ravel(), "alpha": alpha.ravel(),
                         "kappa": kappa.ravel(), "p": MF.params["NOMPRES"]})
    out = tyre.evaluate(**{c: rows[c].to_numpy() for c in ("fz", "gamma", "alpha", "kappa")})
    for channel in ("fx", "fy", "mz"):
        rows[channel] = out[channel]
    return rows


ROWS = _rows()
COMBINED = _rows(kappa_max=0.15)


def _penalty(stage, params, rows=ROWS):
    channels = {CONDITIONS[f].channel for f in STAGE_FACTORS[stage][0]}
    return stage_penalty(MF.model, stage, tuple(channels), rows)(params)


@pytest.mark.parametrize("stage", sorted(STAGE_FACTORS))
def test_a_valid_tyre_has_zero_penalty_of_fixed_finite_length(stage):
    rows = COMBINED if "combined" in stage else ROWS
    r = _penalty(stage, MF.params, rows)
    assert r.ndim == 1 and 0 < r.size <= 600
    assert np.all(r == 0.0)
    bad = MF.params.with_values(PEX1=5.0, PEY1=5.0, QEZ1=5.0, REX1=5.0, REY1=5.0,
                                PCX1=-1.0, PCY1=-1.0, QCZ1=-1.0)
    r_bad = _penalty(stage, bad, rows)
    assert r_bad.shape == r.shape
    assert np.all(np.isfinite(r_bad)) and np.any(r_bad > 0.0)


@pytest.mark.parametrize(("stage", "change", "factor"), [
    ("fx0", {"PEX1": 1.5, "PEX2": 0.0, "PEX3": 0.0, "PEX4": 0.0}, "Ex"),
    ("fx0", {"PKX1": -20.0}, "Kxk"),
    ("fx0", {"PDX1": -0.5, "PDX2": 0.0, "PDX3": 0.0}, "Dx"),
    ("fy0", {"PCY1": -0.2}, "Cy"),
    ("fy0", {"PKY1": -27.0}, "Kya"),
    ("fx_combined", {"RCX1": 1.6}, "Gxa"),
    # Bxa largest at zero slip ratio: Gxa fails only there (a fitted FSAE file)
    ("fx_combined", {"RCX1": 1.46, "RBX1": 8.3, "RBX2": 36.5, "RBX3": 0.0}, "Gxa"),
    ("fy_combined", {"RBY1": -5.0, "RBY2": 0.0, "RBY3": 0.0, "RBY4": 0.0}, "Byk"),
    ("mz0", {"QEZ1": 2.0, "QEZ2": 0.0, "QEZ3": 0.0, "QEZ4": 0.0, "QEZ5": 0.0}, "Et"),
])
def test_each_violated_condition_is_penalised(stage, change, factor):
    rows = COMBINED if "combined" in stage else ROWS
    r = _penalty(stage, MF.params.with_values(**change), rows)
    factors = list(STAGE_FACTORS[stage][0])
    blocks = np.split(r, len(factors))
    i = factors.index(factor)
    assert blocks[i].max() > 0.0
    assert all(np.all(b == 0.0) for j, b in enumerate(blocks) if j != i)


def test_penalty_grows_with_the_violation_and_is_scaled_to_the_fit_error():
    """E = 1.1 at every grid point is 0.11 past the condition with its margin (E <= 0.99)
    and costs what a fit error of 11 % of peak at every row costs: n_rows * 0.11^2."""
    flat = {"PEX2": 0.0, "PEX3": 0.0, "PEX4": 0.0}
    costs = []
    for pex1 in (0.98, 1.1, 1.3):
        r = _penalty("fx0", MF.params.with_values(PEX1=pex1, **flat))
        costs.append(float(r @ r))
    assert costs[0] == 0.0
    excess = 1.1 - (1.0 - CONDITIONS["Ex"].margin)
    assert costs[1] == pytest.approx(len(ROWS) * excess**2, rel=1e-9)
    assert costs[2] > costs[1]
    half = stage_penalty(MF.model, "fx0", ("fx",), ROWS, weight=0.5)
    r = half(MF.params.with_values(PEX1=1.1, **flat))
    assert float(r @ r) == pytest.approx(0.25 * costs[1], rel=1e-9)


def test_the_grid_spans_the_data_and_the_nominal_condition():
    """A factor that fails at a load, camber or slip of the data, or at the nominal
    condition within the checks' nominal slips (0.35 rad), is caught; one that fails
    only beyond the data's largest load (where ``tyrefit check`` only warns) is left to
    the data."""
    def ey_fails_above(load: float):
        dfz = (load - MF.params["FNOMIN"]) / MF.params["FNOMIN"]
        return MF.params.with_values(PEY2=(1.0 - MF.params["PEY1"]) / dfz, PEY3=0.0,
                                     PEY4=0.0, PEY5=0.0)

    # Ey rises with load: failing within the data's loads is caught, beyond them it is not
    assert _penalty("fy0", ey_fails_above(0.95 * 7000.0)).max() > 0.0
    assert _penalty("fy0", ey_fails_above(1.25 * 7000.0)).max() == 0.0
    # Bt negative only at the data's camber
    cambered = _rows(gammas=(0.0, math.radians(4.0)))
    lean = MF.params.with_values(QBZ4=-200.0, QBZ5=0.0)
    assert _penalty("mz0", lean, ROWS).max() == 0.0
    assert _penalty("mz0", lean, cambered).max() > 0.0
    # Gxa < 0 only at large slip angles (C > 1): data to 3 deg, checks to 0.35 rad
    small = _rows(kappa_max=0.15, alpha_max=3.0)
    assert _penalty("fx_combined", MF.params.with_values(RCX1=1.15, RBX1=30.0), small
                    ).max() > 0.0


def test_no_penalty_for_other_stages_channels_or_models():
    assert stage_penalty(MF.model, "vertical", ("rl",), ROWS) is None
    assert stage_penalty(MF.model, "fx0", ("fy",), ROWS) is None
    assert stage_penalty(MF.model, "fy0", ("fy",), ROWS.iloc[:0]) is None
    gim = tyrefit.load("gim")
    assert stage_penalty(gim.model, "pure_slip", ("fx", "fy"), ROWS) is None
    assert stage_penalty(gim.model, "fx0", ("fx",), ROWS) is None


def test_cornering_sign_follows_the_data():
    """Kya keeps the sign the data show: data of a mirrored tyre flip the condition."""
    mirrored = ROWS.assign(fy=-ROWS["fy"])
    flipped = MF.params.with_values(PKY1=-MF.params["PKY1"])
    assert _penalty("fy0", MF.params, mirrored).max() > 0.0
    assert _penalty("fy0", flipped, mirrored).max() == 0.0
    assert MIN_DATA_SLIP["alpha"] < np.abs(ROWS["alpha"]).max()


def test_check_fitted_reports_what_tyrefit_check_reports(tmp_path):
    bad = MF.params.with_values(PEY1=3.0, PEY2=0.0, PEY3=0.0, PEY4=0.0, PEY5=0.0,
                                KPUMIN=0.05)
    path = MF.with_params(**bad.to_dict()).save(tmp_path / "bad.tir")
    written = {(f.severity, f.parameter) for f in lint_tir(path).findings
               if f.severity != "info"}
    found = check_fitted(MF.model, bad)
    assert {(f.severity, f.parameter) for f in found if f.severity != "info"} == written
    assert ("error", "PEY1") in written and ("warning", "KPUMIN") in written
    assert [f.severity for f in found] == sorted((f.severity for f in found),
                                                 key=["error", "warning", "info"].index)
    assert not [f for f in check_fitted(MF.model, MF.params) if f.severity == "error"]


def test_check_fitted_of_a_model_that_refuses_the_parameters():
    gim = tyrefit.load("gim")
    assert not check_fitted(gim.model, gim.params)
    wrong = gim.params.with_values(CARCASS_RADIUS=gim.params["UNLOADED_RADIUS"])
    (finding,) = check_fitted(gim.model, wrong)
    assert finding.severity == "error" and "CARCASS_RADIUS" in finding.message


PROGRAMME = """
[programme]
name = "gim_carcass"
[conditions]
vs = "40 km/h"
gamma = "0, 4 deg"
fz = "2500, 5000 N"

[[runs]]
name = "fy0"
steps = ["Free roll for 1 s", "Sweep alpha from -8 deg to 8 deg at 8 deg/s"]

[[runs]]
name = "fx0"
conditions = { gamma = "0 deg" }
steps = ["Free roll for 1 s", "Sweep kappa from -0.2 to 0.2 at 0.2 /s"]
"""


def test_a_gim_fit_from_a_carcass_radius_near_the_free_radius_finishes(tmp_path):
    """The overturning moment of the data wants a carcass radius above the start's free
    radius: the plan keeps CARCASS_RADIUS below UNLOADED_RADIUS, so the fit finishes
    with a model the Gim equations accept (it used to stop with a ParameterError)."""
    truth = tyrefit.load("gim").with_params(CARCASS_RADIUS=0.30)
    run = simulate(truth, find_rig("flat_track"), parse_programme(PROGRAMME), seed=2)
    path = tmp_path / "gim.csv"
    write_measurements(path, run.data, to="native", metadata=run.metadata)
    prepared = load_fit_data([read_measurements(path)])
    start = truth.params.with_values(UNLOADED_RADIUS=0.29, CARCASS_RADIUS=0.285)
    result, _ = run_fit(truth.model, prepared, default_plan("gim"), start,
                        dynamics="steady")
    fitted = result.tyre().params
    mx = next(s for s in result.stages if s.name == "mx")
    assert mx.status != "skipped"
    assert fitted["UNLOADED_RADIUS"] == 0.29
    assert 0.285 < fitted["CARCASS_RADIUS"] < 0.29
    assert not [f for f in check_fitted(truth.model, fitted) if f.severity == "error"]


def test_guo_xu_plan_bounds_keep_the_pressure_centre_offset_valid():
    """Every corner of the plan's X_E and A0 bounds gives a pressure law the model accepts
    (default shape); the spec's own bounds do not."""
    guo_xu = tyrefit.load("guo_xu")
    plan = default_plan("guo_xu")
    x_e = plan.stage("my").bounds["X_E"]
    a0 = plan.stage("fy0_mz0").bounds["A0"]
    for x in x_e:
        for a in a0:
            assert not check_fitted(guo_xu.model, guo_xu.params.with_values(X_E=x, A0=a))
    corner = guo_xu.params.with_values(X_E=guo_xu.model.spec["X_E"].bounds[1],
                                       A0=guo_xu.model.spec["A0"].bounds[0])
    assert check_fitted(guo_xu.model, corner)[0].severity == "error"


BAD = MF.params.with_values(PEX1=5.0, PEY1=5.0, QEZ1=5.0, REX1=5.0, REY1=5.0, PCX1=-1.0,
                            PCY1=-1.0, QCZ1=-1.0)


@pytest.mark.parametrize("stage", sorted(STAGE_FACTORS))
def test_batched_penalties_equal_one_call_per_parameter_set(stage):
    """``StagePenalty.sets`` (a one-call Jacobian's penalty rows) gives each set what a
    call with that set gives: the stage's parameters varied, one at a time and several
    at once, valid and violating values, and one far beyond any tyre (1e6)."""
    rows = COMBINED if "combined" in stage else ROWS
    channels = {CONDITIONS[f].channel for f in STAGE_FACTORS[stage][0]}
    penalty = stage_penalty(MF.model, stage, tuple(channels), rows)
    vary = [n for n in default_plan("mf61").stage(stage).vary if n in MF.params]
    vary = vary[::max(len(vary) // 6, 1)][:6]  # (spread over the stage's terms)
    rng = np.random.default_rng(4)
    count = 2 * len(vary) + 2
    varied = {n: BAD[n] + rng.normal(0.0, 0.5 * max(abs(BAD[n]), 0.1), count)
              for n in vary}
    for i, name in enumerate(vary):  # the base set, then one column per parameter
        for other in vary:
            varied[other][i + 1] = BAD[other] if other != name else varied[other][i + 1]
        varied[name][0] = BAD[name]
    varied[vary[-1]][-1] = 1e6
    rows_of_sets = penalty.sets(BAD, varied)
    assert rows_of_sets.shape == (count, penalty(BAD).size)
    one_by_one = np.array([penalty(BAD.with_values(**{n: float(v[k])
                                                      for n, v in varied.items()}))
                           for k in range(count)])
    assert np.any(one_by_one > 0.0) and np.all(np.isfinite(one_by_one))
    np.testing.assert_allclose(rows_of_sets, one_by_one, rtol=1e-12, atol=1e-12)
    np.testing.assert_array_equal(penalty.sets(BAD, {})[0], penalty(BAD))


def test_a_rise_trapped_far_from_the_data_is_redone_from_the_start_values():
    """An aligning-moment fit that violates the conditions (Et far above 1, a huge Br)
    from which the rising penalties lead far from the data (the cost 880 times the
    tyre's): the rise from the stage's start values (the tyre) is run as well and wins,
    with a valid result at the tyre's cost."""
    from tyrefit.fit.fitter import _cost, _invalid, _keep_valid, _lm_parameters, _rise
    from tyrefit.fit.problem import StageProblem
    from tyrefit.fit.solve import minimise

    rng = np.random.default_rng(5)
    n = 240
    rows = pd.DataFrame({"fz": rng.choice([0.6, 1.0, 1.4], n) * MF.params["FNOMIN"],
                         "alpha": rng.uniform(-0.25, 0.25, n), "kappa": 0.0,
                         "gamma": 0.0, "segment": 0})
    mz = MF.evaluate(**{c: rows[c].to_numpy() for c in ("fz", "alpha", "kappa",
                                                        "gamma")})["mz"]
    rows["mz"] = mz + 0.005 * np.abs(mz).max() * np.random.default_rng(6).standard_normal(n)
    stage = default_plan("mf61").stage("mz0_core").with_changes(method="least_squares")
    free = list(stage.vary)
    problem = StageProblem(MF.model, MF.params, rows, stage)
    tyre_cost = float(np.sum(problem.residual(
        _lm_parameters(MF.model, stage, MF.params, free)) ** 2))
    violating = minimise(problem, _lm_parameters(
        MF.model, stage, MF.params.with_values(QEZ1=30.0, QBZ9=600.0), free), stage, rng)
    assert _invalid(MF.model, problem.values(violating.params), stage.vary)
    full = stage_penalty(MF.model, stage.name, stage.channels, rows)
    trapped = _rise(MF.model, stage, rows, problem, violating.params,
                    np.random.default_rng(0))
    problem.penalty = full
    assert _cost(problem, trapped) > 100.0 * tyre_cost  # (what the rise alone gives)
    problem.penalty = None
    kept = _keep_valid(MF.model, stage, rows, problem, violating, np.random.default_rng(0))
    assert problem.penalty is not None  # the full-weight penalty, for later refits
    assert _cost(problem, kept) < 1.05 * tyre_cost
    assert not _invalid(MF.model, problem.values(kept.params), stage.vary)

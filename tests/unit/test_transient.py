"""Relaxation dynamics (tyrefit.models.transient) with any model."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pytest

from tyrefit import models
from tyrefit.core import ModelOption, TyreInputs, TyreOutputs, as_inputs
from tyrefit.errors import InputError
from tyrefit.models.brush import BRUSH, FIALA, SAKAI
from tyrefit.models.gim import GIM
from tyrefit.models.transient import (
    evaluate_transient,
    lag_in_distance,
    linear_recurrence,
    relax_slips,
)
from tyrefit.params import Param, ParameterSpec


def test_linear_recurrence_matches_a_loop():
    rng = np.random.default_rng(1)
    for n in (1, 2, 3, 17, 1000):
        a, c = rng.uniform(0.0, 1.0, n), rng.normal(size=n)
        y = np.empty(n + 1)
        y[0] = 0.7
        for k in range(n):
            y[k + 1] = a[k] * y[k] + c[k]
        np.testing.assert_allclose(linear_recurrence(a, c, 0.7), y, rtol=1e-12, atol=1e-12)
    assert linear_recurrence(np.array([]), np.array([]), 2.0).tolist() == [2.0]


def test_step_reaches_63_percent_after_sigma_rolled_distance():
    v, sigma_x, sigma_y, rate = 10.0, 0.15, 0.4, 20000.0
    t = np.arange(0.0, 0.5, 1.0 / rate)
    step = np.where(t >= 0.1, 1.0, 0.0)
    kappa_lag, alpha_lag = relax_slips(t, v, 0.02 * step, 0.03 * step, sigma_x, sigma_y)
    start = 0.1 - 0.5 / rate  # the sampled step is a ramp over one interval
    for lagged, final, sigma in ((kappa_lag, 0.02, sigma_x), (np.tan(alpha_lag),
                                                               np.tan(0.03), sigma_y)):
        i = round((start + sigma / v) * rate + 0.5)
        s = v * (t[i] - start)
        assert lagged[i] / final == pytest.approx(1.0 - np.exp(-s / sigma), abs=1e-5)
        assert lagged[i] / final == pytest.approx(1.0 - np.exp(-1.0), abs=2e-3)
    assert kappa_lag[-1] == pytest.approx(0.02, rel=1e-6)


def _zoh_speed(t):
    return np.select([t < 1.0, t < 2.0, t < 2.5], [5.0, 20.0, 0.0], 12.0)


def _reference(t, vx, x, sigma, v_low, substeps=100):
    """RK4 of σ dy/dt = max(|v|, v_low)(x(t) - y): speed held, x linear in each interval."""
    y = np.empty_like(x)
    y[0] = x[0]
    for k in range(len(t) - 1):
        h = (t[k + 1] - t[k]) / substeps
        rate = max(abs(vx[k]), v_low) / sigma
        yk = y[k]
        for j in range(substeps):
            def f(tau, yy, k=k, rate=rate):
                xx = x[k] + (x[k + 1] - x[k]) * tau / (t[k + 1] - t[k])
                return rate * (xx - yy)

            tau = j * h
            k1 = f(tau, yk)
            k2 = f(tau + h / 2, yk + h / 2 * k1)
            k3 = f(tau + h / 2, yk + h / 2 * k2)
            k4 = f(tau + h, yk + h * k3)
            yk = yk + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        y[k + 1] = yk
    return y


def test_exact_for_piecewise_constant_speed():
    t = np.arange(0.0, 3.0, 0.02)
    vx = _zoh_speed(t)
    x = np.sin(2.0 * np.pi * 0.8 * t) + 0.3 * (t > 1.3)
    for v_low in (0.0, 0.5):
        y = lag_in_distance(t, vx, x, 0.4, v_low=v_low)
        np.testing.assert_allclose(y, _reference(t, vx, x, 0.4, v_low), atol=1e-9)
    # non-uniform sampling too
    tu = np.unique(np.concatenate([t, [0.333, 1.7771, 2.901]]))
    xu = np.cos(3.0 * tu)
    vu = _zoh_speed(tu)
    np.testing.assert_allclose(lag_in_distance(tu, vu, xu, 0.25, v_low=0.0),
                               _reference(tu, vu, xu, 0.25, 0.0), atol=1e-9)


def test_steady_state_is_the_limit_for_slow_inputs():
    p = GIM.default_params()
    errors = []
    for freq in (0.02, 0.01):
        t = np.arange(0.0, 1.0 / freq, 0.01)
        alpha = np.radians(8.0) * np.sin(2 * np.pi * freq * t)
        kappa = 0.1 * np.sin(2 * np.pi * freq * t + 1.0)
        tr = evaluate_transient(GIM, p, t, fz=4000.0, vx=20.0, kappa=kappa, alpha=alpha)
        ss = GIM.evaluate(as_inputs(fz=4000.0, vx=20.0, kappa=kappa, alpha=alpha), p)
        err = max(np.max(np.abs(tr.fy - ss.fy)), np.max(np.abs(tr.fx - ss.fx)))
        errors.append(err / 4000.0)
    assert errors[0] < 5e-3 and errors[1] < 2.5e-3
    assert errors[1] == pytest.approx(errors[0] / 2.0, rel=0.1)  # first order in rate


def test_deflection_form_with_changing_relaxation_length():
    """The deflection u = σ κ' is continuous: doubling σ at constant slip halves κ'."""
    t = np.arange(0.0, 1.0, 0.001)
    sigma = np.where(t < 0.5, 0.2, 0.4)
    k_lag, _ = relax_slips(t, 10.0, 0.05, 0.0, sigma, 0.4)
    i = int(np.searchsorted(t, 0.5))
    assert k_lag[i - 1] == pytest.approx(0.05)
    assert k_lag[i] == pytest.approx(0.025, rel=1e-9)
    assert k_lag[-1] == pytest.approx(0.05, rel=1e-4)


def test_finite_at_low_speed_and_standstill():
    t = np.arange(0.0, 20.0, 0.005)
    p = GIM.default_params()
    vx = np.maximum(0.0, 2.0 - 0.2 * t)  # coasts to standstill at t = 10 s
    out = evaluate_transient(GIM, p, t, fz=4000.0, vx=vx, kappa=-0.05, alpha=0.05,
                             kappa0=0.0, alpha0=0.0)
    assert all(np.all(np.isfinite(v)) for v in out.values())
    assert out.kappa_lag[-1] == pytest.approx(-0.05, rel=1e-6)
    stand = evaluate_transient(GIM, p, t, fz=4000.0, vx=0.0, kappa=-0.05, alpha=0.05,
                               kappa0=0.0, alpha0=0.0)
    assert np.all(np.isfinite(stand.fx))
    # the guard relaxes with time constant sigma/v_low at standstill
    i = round(0.15 / 0.1 / 0.005)
    assert stand.kappa_lag[i] == pytest.approx(-0.05 * (1 - np.exp(-1.0)), rel=1e-3)
    frozen = evaluate_transient(GIM, p, t, fz=4000.0, vx=0.0, kappa=-0.05, alpha=0.05,
                                kappa0=0.0, alpha0=0.0, v_low=0.0)
    np.testing.assert_array_equal(frozen.kappa_lag, 0.0)
    np.testing.assert_array_equal(frozen.fx, 0.0)


def test_long_programme_and_zero_relaxation_length():
    t = np.arange(120_000) / 200.0
    alpha = 0.05 * np.sin(t)
    k_lag, a_lag = relax_slips(t, 40.0, 0.01 * np.cos(t), alpha, 1e-3, 0.0)
    assert np.all(np.isfinite(k_lag)) and np.all(np.isfinite(a_lag))
    np.testing.assert_allclose(a_lag, alpha, rtol=1e-12, atol=1e-15)  # no lag at all
    np.testing.assert_allclose(k_lag[1:], 0.01 * np.cos(t[1:]), atol=1e-6)


@dataclass(frozen=True, eq=False)
class LinearTyre:
    """A minimal third-party model: linear forces, constant relaxation lengths."""

    name: str = "linear_test"
    title: str = "linear test tyre"
    spec: ParameterSpec = field(default_factory=lambda: ParameterSpec(
        [Param("C", 5.0e4, "N"), Param("SX", 0.2, "m"), Param("SY", 0.5, "m")]))
    references: tuple[str, ...] = ()
    options: dict[str, ModelOption] = field(default_factory=dict)

    def evaluate(self, inputs: TyreInputs, params, **options) -> TyreOutputs:
        n = len(inputs)
        return TyreOutputs({"fx": params["C"] * inputs.kappa, "fy": -params["C"] * inputs.alpha,
                            "mz": 0.01 * params["C"] * inputs.alpha,
                            "sigma_x": np.full(n, params["SX"]),
                            "sigma_y": np.full(n, params["SY"])})

    def neutral_inputs(self, params):
        return {"fz": 3000.0, "vx": 10.0}


def _model_cases():
    cases = [GIM, BRUSH, FIALA, SAKAI, LinearTyre()]
    return [pytest.param(m, id=m.name) for m in cases]


def _check_any_model(model, params):
    t = np.arange(0.0, 2.0, 0.005)
    alpha = np.radians(4.0) * (t > 0.5)
    kappa = 0.04 * (t > 1.0)
    out = evaluate_transient(model, params, t, vx=15.0, kappa=kappa, alpha=alpha)
    steady = model.evaluate(as_inputs(model.neutral_inputs(params), vx=15.0, kappa=kappa,
                                      alpha=alpha), params)
    s_y = steady["sigma_y"][0]
    i = int(np.searchsorted(t, 0.5 + s_y / 15.0))
    assert 0.55 < np.tan(out.alpha_lag[i]) / np.tan(np.radians(4.0)) < 0.72
    assert abs(out.fy[i]) < abs(steady.fy[i])
    lagged = model.evaluate(as_inputs(model.neutral_inputs(params), vx=15.0,
                                      kappa=out.kappa_lag, alpha=out.alpha_lag), params)
    np.testing.assert_allclose(out.fy, lagged.fy, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(out.fy[-1], steady.fy[-1], rtol=1e-3)
    np.testing.assert_allclose(out.fx[-1], steady.fx[-1], rtol=1e-3)


@pytest.mark.parametrize("model", _model_cases())
def test_works_with_any_model(model):
    params = model.spec.make()
    _check_any_model(model, params)


def test_works_with_mf61():
    from tyrefit.tyre import default_params

    try:
        model = models.get("mf61")
        params = default_params(model)
    except Exception as exc:  # the MF model is written by another part of the project
        pytest.skip(f"mf61 is not importable yet: {exc}")
    _check_any_model(model, params)


def test_force_lag_option():
    t = np.arange(0.0, 1.0, 0.002)
    p = GIM.default_params()
    alpha = np.radians(3.0) * (t > 0.2)
    out = evaluate_transient(GIM, p, t, fz=4000.0, vx=20.0, alpha=alpha, lag="force")
    steady = GIM.evaluate(as_inputs(fz=4000.0, vx=20.0, alpha=alpha), p)
    np.testing.assert_allclose(out.fy, lag_in_distance(t, 20.0, steady.fy, 0.40))
    np.testing.assert_allclose(out.mz, lag_in_distance(t, 20.0, steady.mz, 0.40))
    np.testing.assert_allclose(out.fx, lag_in_distance(t, 20.0, steady.fx, 0.15))
    assert "kappa_lag" not in out
    assert out.diagnostics["lag"] == "force"


def test_model_options_and_overrides_pass_through():
    t = np.arange(0.0, 0.5, 0.01)
    out = evaluate_transient(FIALA, FIALA.default_params(), t, alpha=0.05, vx=10.0,
                             mz_length="width", sigma_y=0.0)
    ref = FIALA.evaluate(as_inputs(fz=4000.0, alpha=0.05, vx=10.0), FIALA.default_params(),
                         mz_length="width")
    np.testing.assert_allclose(out.mz, ref.mz[0], rtol=1e-12)
    assert out.diagnostics["sigma_at"] == "kinematic slips"


def test_errors():
    p = GIM.default_params()
    with pytest.raises(InputError, match="decreases"):
        evaluate_transient(GIM, p, [0.0, 0.2, 0.1], alpha=0.01)
    with pytest.raises(InputError, match="3 values for 2"):
        evaluate_transient(GIM, p, [0.0, 0.1], alpha=[0.0, 0.1, 0.2])
    with pytest.raises(InputError, match="lag"):
        evaluate_transient(GIM, p, [0.0, 0.1], lag="deflection")
    with pytest.raises(InputError, match="no option"):
        evaluate_transient(GIM, p, [0.0, 0.1], camber="x")

    @dataclass(frozen=True, eq=False)
    class NoSigma(LinearTyre):
        def evaluate(self, inputs, params, **options):
            return TyreOutputs({"fy": -params["C"] * inputs.alpha})

    with pytest.raises(InputError, match="sigma_x"):
        evaluate_transient(NoSigma(), NoSigma().spec.make(), [0.0, 0.1], alpha=0.01)
    ok = evaluate_transient(NoSigma(), NoSigma().spec.make(), [0.0, 0.1], alpha=0.01,
                            sigma_x=0.1, sigma_y=0.3)
    assert ok.fy.shape == (2,)


@pytest.mark.parametrize("lag", ["slip", "force"])
def test_selected_outputs_equal_the_full_series(lag):
    from tyrefit.tyre import default_params

    model = models.get("mf61")
    params = default_params(model)
    t = np.arange(0.0, 2.0, 0.01)
    alpha = np.radians(4.0) * np.sin(3.0 * t)
    kappa = 0.05 * (t > 1.0)
    full = evaluate_transient(model, params, t, fz=4000.0, vx=15.0, alpha=alpha,
                              kappa=kappa, lag=lag)
    part = evaluate_transient(model, params, t, fz=4000.0, vx=15.0, alpha=alpha,
                              kappa=kappa, lag=lag, outputs=("fy", "mz"))
    assert {"fy", "mz"} <= set(part) and "rl" not in part
    for name in ("fy", "mz", *(("kappa_lag", "alpha_lag") if lag == "slip" else ())):
        np.testing.assert_array_equal(part[name], full[name], err_msg=name)


@pytest.mark.parametrize("lag", ["slip", "force"])
def test_restarts_equal_separate_runs(lag):
    """Independent runs in one call (one scan) equal each run evaluated on its own."""
    p = GIM.default_params()
    t = np.arange(0.0, 3.0, 0.01)
    alpha = np.radians(5.0) * np.sin(2.0 * t) + np.radians(2.0) * (t >= 2.0)
    kappa = 0.03 * np.cos(3.0 * t)
    vx = np.where(t < 1.0, 20.0, 8.0)
    restarts = [100, 200]
    whole = evaluate_transient(GIM, p, t, fz=4000.0, vx=vx, alpha=alpha, kappa=kappa,
                               lag=lag, restarts=restarts, kappa0=0.01)
    for a, b in ((0, 100), (100, 200), (200, 300)):
        part = evaluate_transient(GIM, p, t[a:b], fz=4000.0, vx=vx[a:b], alpha=alpha[a:b],
                                  kappa=kappa[a:b], lag=lag, kappa0=0.01 if a == 0 else None)
        for name in ("fx", "fy", "mz", *(("kappa_lag", "alpha_lag") if lag == "slip"
                                          else ())):
            np.testing.assert_allclose(whole[name][a:b], part[name], rtol=1e-12,
                                       atol=1e-9, err_msg=f"{name} run {a}")
    assert whole["fy"][100] == pytest.approx(
        GIM.evaluate(as_inputs(fz=4000.0, vx=8.0, alpha=alpha[100], kappa=kappa[100]),
                     p).fy[0], rel=1e-12)

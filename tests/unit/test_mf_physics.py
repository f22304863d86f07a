"""Magic Formula behaviour: signs, stiffnesses, symmetry, low speed, limits, omega,
instantaneous cornering stiffness, turn slip, alpha-star and other dialects."""

from __future__ import annotations

import numpy as np
import pytest

import tyrefit
from tyrefit.io.tir.tir import load_tir
from tyrefit.models.mf.model import coefficients
from tyrefit.models.mf.radii import vertical_force_62


@pytest.fixture(scope="module", params=["mf61", "mf62", "mf52"])
def tyre(request):
    return tyrefit.load(request.param)


@pytest.fixture(scope="module")
def mf61():
    return tyrefit.load("mf61")


def test_iso_w_signs_of_the_bundled_tyres(tyre):
    out = tyre.evaluate(alpha=[0.05, -0.05, 0.02, 0.0, 0.0], kappa=[0, 0, 0, 0.05, -0.05])
    assert out.fy[0] < 0 < out.fy[1]
    assert out.mz[2] > 0
    assert out.fx[3] > 0 > out.fx[4]
    assert np.all(out.my < 0)  # rolling resistance, forward rolling
    assert np.all(out.kya < 0) and np.all(out.kxk > 0)


def test_small_slip_stiffness_equals_kya_and_kxk(tyre):
    params, h = tyre.params, 1e-6
    fz = np.array([0.5, 1.0, 1.5]) * params["FNOMIN"]
    coeffs = tyre.model.pure_slip_coefficients(params, fz)
    a0 = -coeffs["SHy"]  # alpha_y = 0
    fy = tyre.evaluate(fz=np.concatenate([fz, fz]), alpha=np.concatenate([a0 - h, a0 + h]),
                       limits=False).fy
    np.testing.assert_allclose((fy[3:] - fy[:3]) / (2 * h), coeffs["Kya"], rtol=1e-6)
    k0 = -coeffs["SHx"]  # kappa_x = 0
    fx = tyre.evaluate(fz=np.concatenate([fz, fz]), kappa=np.concatenate([k0 - h, k0 + h]),
                       limits=False).fx
    np.testing.assert_allclose((fx[3:] - fx[:3]) / (2 * h), coeffs["Kxk"], rtol=1e-6)


def test_odd_symmetry_without_asymmetry_terms(tyre):
    sym = tyre.with_params(**{name: 0.0 for name in tyre.model.traits.asymmetry})
    alpha = np.linspace(0.01, 0.3, 12)
    for kappa in (0.0, 0.1, -0.2):
        pos = sym.evaluate(alpha=alpha, kappa=kappa)
        neg = sym.evaluate(alpha=-alpha, kappa=kappa)
        np.testing.assert_allclose(neg.fy, -pos.fy, rtol=1e-12, atol=1e-9)
    kappa = np.linspace(0.01, 0.5, 12)
    for alpha_value in (0.0, 0.1):
        pos = sym.evaluate(kappa=kappa, alpha=alpha_value)
        neg = sym.evaluate(kappa=-kappa, alpha=alpha_value)
        np.testing.assert_allclose(neg.fx, -pos.fx, rtol=1e-12, atol=1e-9)


def test_low_speed_fade(mf61):
    vxlow = mf61.params["VXLOW"]
    vx = np.array([0.0, 0.25, 0.5, 0.75, 1.0 - 1e-9, 1.0 + 1e-9, 2.0]) * vxlow
    out = mf61.evaluate(vx=vx, kappa=0.1, alpha=0.1)
    assert out.fx[0] == 0.0 and out.fy[0] == 0.0 and out.my[0] == 0.0
    assert abs(out.fx[1]) < abs(out.fx[4]) and abs(out.fy[1]) < abs(out.fy[4])
    assert abs(out.mzr[1]) < abs(out.mzr[4]) and abs(out.trail[1]) < abs(out.trail[4])
    np.testing.assert_allclose(out.fx[4], out.fx[5], rtol=1e-6)
    np.testing.assert_allclose(out.fy[4], out.fy[5], rtol=1e-6)
    np.testing.assert_array_equal(out.diagnostics["low_speed"], [1, 1, 1, 1, 1, 0, 0])
    np.testing.assert_allclose(out.kappa, 0.1 * np.minimum(vx / vxlow, 1.0))
    unlimited = mf61.evaluate(vx=0.0, kappa=0.1, alpha=0.1, limits=False)
    assert abs(unlimited.fx[0]) > 1000.0 and abs(unlimited.fy[0]) > 1000.0


def test_limit_checks_clip_and_report(mf61):
    P = mf61.params
    fz = [P["FZMAX"] * 1.2, P["FNOMIN"], P["FNOMIN"], P["FNOMIN"], P["FNOMIN"], P["FNOMIN"]]
    kappa = [0.0, P["KPUMAX"] + 0.5, 0.0, 0.0, 0.0, 0.0]
    alpha = [0.0, 0.0, P["ALPMIN"] - 0.3, 0.0, 0.0, 0.0]
    gamma = [0.0, 0.0, 0.0, P["CAMMAX"] + 0.1, 0.0, 0.0]
    p = [P["INFLPRES"]] * 4 + [P["PRESMAX"] * 1.5, P["INFLPRES"]]
    out = mf61.evaluate(fz=fz, kappa=kappa, alpha=alpha, gamma=gamma, p=p)
    clipped = out.diagnostics["clipped"]
    expected = {"fz": [1, 0, 0, 0, 0, 0], "kappa": [0, 1, 0, 0, 0, 0],
                "alpha": [0, 0, 1, 0, 0, 0], "gamma": [0, 0, 0, 1, 0, 0],
                "p": [0, 0, 0, 0, 1, 0]}
    assert set(clipped) == set(expected)
    for name, mask in expected.items():
        np.testing.assert_array_equal(clipped[name], np.array(mask, dtype=bool), err_msg=name)
    at_limit = mf61.evaluate(fz=P["FZMAX"], alpha=P["ALPMIN"], p=P["PRESMAX"])
    assert mf61.evaluate(alpha=alpha[2]).fy[0] == at_limit_fy(mf61, alpha=P["ALPMIN"])
    assert out.p[4] == P["PRESMAX"] and out.fz[0] == fz[0]
    assert at_limit.kya_inst[0] != 0.0 and out.kya_inst[2] == 0.0
    free = mf61.evaluate(fz=fz, kappa=kappa, alpha=alpha, gamma=gamma, p=p, limits=False)
    assert not any(mask.any() for mask in free.diagnostics["clipped"].values())
    assert free.fy[2] != out.fy[2] and free.p[4] == p[4]


def at_limit_fy(tyre, **inputs):
    return tyre.evaluate(**inputs).fy[0]


def test_omega_estimate_converges_every_point(mf61):
    rng = np.random.default_rng(7)
    n = 5000
    vx = rng.uniform(0.5, 60.0, n)
    kappa = rng.uniform(-0.9, 1.5, n)
    fz = rng.uniform(0.0, 2.5, n) * mf61.params["FNOMIN"]
    out = mf61.evaluate(vx=vx, kappa=kappa, fz=fz)
    assert out.diagnostics["omega_converged"].all()
    np.testing.assert_allclose(out.omega * out.re, vx * (1.0 + kappa), rtol=1e-13)
    # an independent fixed-point solution of R_e(omega) = R_omega(omega) - offset
    P = coefficients(mf61.params, mf61.model.spec)
    offset = (P.FNOMIN / P.VERTICAL_STIFFNESS) * (
        P.DREFF * np.arctan(P.BREFF * fz / P.FNOMIN) + P.FREFF * fz / P.FNOMIN)
    re = np.full(n, P.UNLOADED_RADIUS)
    for _ in range(200):
        omega = vx * (1.0 + kappa) / re
        re = P.UNLOADED_RADIUS * (P.Q_RE0 + P.Q_V1 * (omega * P.UNLOADED_RADIUS / P.LONGVL)
                                  ** 2) - offset
    np.testing.assert_allclose(out.re, re, rtol=1e-13)
    given = mf61.evaluate(vx=vx[:10], kappa=kappa[:10], omega=np.full(10, 40.0))
    np.testing.assert_array_equal(given.omega, 40.0)
    assert given.diagnostics["omega_converged"].all()


@pytest.mark.parametrize("name, options", [
    ("mf61", {}), ("mf61", {"alpha_star": True}), ("mf61", {"limits": False}),
    ("mf61", {"turn_slip": True, "limits": False}), ("mf52", {}), ("mf62", {})])
def test_instantaneous_cornering_stiffness_is_dfy_dalpha(name, options):
    model_tyre = tyrefit.load(name)
    rng = np.random.default_rng(11)
    n, h = 300, 1e-6
    inputs = {"alpha": rng.uniform(-0.25, 0.25, n), "kappa": rng.uniform(-0.2, 0.2, n),
              "gamma": rng.uniform(-0.05, 0.05, n),
              "fz": rng.uniform(0.5, 1.5, n) * model_tyre.params["FNOMIN"]}
    if options.get("turn_slip"):
        # the turn-slip factors are held fixed: give a spin that does not depend on alpha
        # (no camber spin, and without limit checks phit is not scaled by cos(alpha))
        inputs.update(gamma=np.zeros(n), phit=rng.uniform(-0.3, 0.3, n))
    out = model_tyre.evaluate(**inputs, **options)
    plus = model_tyre.evaluate(**{**inputs, "alpha": inputs["alpha"] + h}, **options)
    minus = model_tyre.evaluate(**{**inputs, "alpha": inputs["alpha"] - h}, **options)
    numeric = (plus.fy - minus.fy) / (2 * h)
    np.testing.assert_allclose(out.kya_inst, numeric, rtol=1e-5,
                               atol=1e-6 * np.abs(numeric).max())


def test_turn_slip_at_zero_spin(mf61):
    off = mf61.evaluate(alpha=[0.05, -0.1], kappa=[0.05, 0.1])
    on = mf61.evaluate(alpha=[0.05, -0.1], kappa=[0.05, 0.1], turn_slip=True)
    np.testing.assert_allclose(on.fx, off.fx, rtol=1e-12)
    np.testing.assert_allclose(on.fy, off.fy, rtol=1e-12)
    spin = mf61.evaluate(alpha=0.05, gamma=0.02, phit=[0.0, 1e-9, -1e-9], turn_slip=True)
    assert np.isfinite(spin.mz).all() and np.isfinite(spin.mzr).all()
    np.testing.assert_allclose(spin.mz[1:], spin.mz[0], rtol=1e-6)
    standstill = mf61.evaluate(vx=0.0, alpha=0.05, gamma=0.02, turn_slip=True)
    assert all(np.isfinite(v).all() for v in standstill.values())
    turning = mf61.evaluate(alpha=0.0, phit=[0.1, 0.0, -0.1], turn_slip=True).fy
    assert abs(turning[0] - turning[1]) > 100.0
    assert turning[0] - turning[1] == pytest.approx(turning[1] - turning[2], rel=0.2)


def test_alpha_star_option(mf61):
    small = {"alpha": [0.002, -0.003], "gamma": [0.001, -0.002]}
    np.testing.assert_allclose(mf61.evaluate(**small, alpha_star=True).fy,
                               mf61.evaluate(**small).fy, rtol=1e-4)
    large_star = mf61.evaluate(alpha=0.4, alpha_star=True).fy[0]
    assert large_star == pytest.approx(mf61.evaluate(alpha=np.tan(0.4)).fy[0], rel=1e-12)
    # backwards: alpha* = tan(alpha) sign(Vx) and Fy0 changes sign
    back = mf61.evaluate(alpha=0.1, vx=-10.0, alpha_star=True).fy[0]
    assert back < 0 and mf61.evaluate(alpha=0.1, vx=-10.0).fy[0] < 0


def test_rolling_resistance_signs(mf61):
    kappa = np.array([0.0, -0.5, -1.0, -1.02, -1.2])
    my = mf61.evaluate(kappa=kappa).my
    assert my[0] < 0 and my[1] < 0 and abs(my[2]) < 1e-9 * abs(my[0]) and my[3] > 0
    assert my[4] > 0
    assert mf61.evaluate(vx=-10.0).my[0] > 0
    assert mf61.evaluate(vx=0.0).my[0] == 0.0


def test_mf62_loaded_radius_solves_the_vertical_force():
    tyre = tyrefit.load("mf62")
    fz = np.array([0.3, 1.0, 2.0]) * tyre.params["FNOMIN"]
    out = tyre.evaluate(fz=fz, gamma=0.03, alpha=0.05, kappa=0.02)
    assert out.diagnostics["rl_converged"].all()
    P = coefficients(tyre.params, tyre.model.spec)
    romega = P.UNLOADED_RADIUS * (P.Q_RE0 + P.Q_V1 * (out.omega * P.UNLOADED_RADIUS
                                                       / P.LONGVL) ** 2)
    force, rho = vertical_force_62(out.rl, np.full(3, 0.03), out.omega, romega,
                                   np.zeros(3), out.fx, out.fy, P)
    np.testing.assert_allclose(force, fz, atol=1e-6 * P.FNOMIN)
    np.testing.assert_allclose(rho, out.rho)
    np.testing.assert_allclose(out.cz, fz / rho)


def test_mf52_file_takes_readtir_defaults(shared_tir_dir):
    name, params = load_tir(shared_tir_dir / "MagicFormula52_Paramerters.tir")
    assert name == "mf52"
    for item, value in {"NOMPRES": 220000.0, "INFLPRES": 220000.0, "QSX4": 5.0,
                        "Q_FZ2": 1e-4, "LONGITUDINAL_STIFFNESS": 300000.0,
                        "Q_RA1": 0.5}.items():
        assert params[item] == value and item in params.defaulted


@pytest.mark.parametrize("file_name", [
    "chrono_335_65R22_5_G275MSA_40psi.tir", "chrono_335_65R22_5_G275MSA_60psi.tir",
    "chrono_335_65R22_5_G275MSA_70psi.tir", "chrono_335_65R22_5_G275MSA_95psi.tir",
    "chrono_CityBus_Pac02Tire.tir", "chrono_mf_185_80R14.tir"])
def test_pac2002_and_chrono_files_evaluate_finite(shared_tir_dir, file_name):
    tyre = tyrefit.load(shared_tir_dir / file_name)
    assert tyre.model.name == "mf52"
    rng = np.random.default_rng(5)
    n = 400
    inputs = {"fz": rng.uniform(0.0, 2.0, n) * tyre.params["FNOMIN"],
              "kappa": rng.uniform(-1.2, 1.2, n), "alpha": rng.uniform(-0.6, 0.6, n),
              "gamma": rng.uniform(-0.1, 0.1, n), "vx": rng.uniform(-5.0, 40.0, n),
              "phit": rng.uniform(-0.2, 0.2, n)}
    for options in ({}, {"limits": False}, {"turn_slip": True, "alpha_star": True}):
        out = tyre.evaluate(**inputs, **options)
        bad = [name for name, value in out.items() if not np.isfinite(value).all()]
        assert not bad, f"{file_name} {options}: non-finite {bad}"
    nominal = tyre.evaluate(alpha=[0.05, 0.0], kappa=[0.0, -0.05])
    assert nominal.fy[0] < 0 < nominal.mz[0] and nominal.fx[1] < 0

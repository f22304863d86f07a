"""Guo–Xu model (``docs/models/guo_xu.md``): check values, findings, solver, inputs, files."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from scipy import integrate, optimize

import tyrefit
from tyrefit.core import TyreInputs, as_inputs
from tyrefit.errors import InputError, ParameterError
from tyrefit.io.property_files import read_property_file, write_property_file
from tyrefit.models import guo_xu as gx
from tyrefit.models.guo_xu_carcass import adhesion_solution, small_slip_stiffness
from tyrefit.models.guo_xu_friction import FrictionLaw, savkoor_n
from tyrefit.models.guo_xu_patch import PatchPoints
from tyrefit.models.guo_xu_pressure import PressureLaw, check_pressure_shape
from tyrefit.models.guo_xu_reference import reference_forces

MODEL = gx.GUO_XU
INF = math.inf
FZ = 4000.0
A = 0.075

# §11 common values; Sets A–C: constant mu = 1, stress-direction sliding
SET_A = MODEL.spec.make({"KCX": INF, "MU_M": 1.0, "X_E": 0.0, "N_P": 1.0})
SET_B = SET_A.with_values(KCB=3e6, KCGAMMA=3e4)
SET_C = SET_A.with_values(KCX=4e5)
SET_D = SET_C.with_values(MU_M=1.1)      # default friction law (0.8, 1.1, 3, 1.5, 0.8)
MECHANICS = {"sliding_direction": "stress", "friction_law": "constant"}
SETS = {"A": (SET_A, MECHANICS), "B": (SET_B, MECHANICS), "C": (SET_C, MECHANICS),
        "D": (SET_D, {})}
RIGID = {"KCY": INF, "KCTHETA": INF, "KCX": INF}


def slips_to_inputs(sx, sy, gamma_deg=0.0, fz=FZ, vr=20.0) -> TyreInputs:
    """ISO-W inputs for theoretical slips (guo_xu.md §2) at rolling speed ``vr``."""
    sx, sy = np.asarray(sx, float), np.asarray(sy, float)
    kappa = sx / (1.0 - sx)
    return as_inputs(fz=fz, kappa=kappa, alpha=np.arctan(-sy * (1.0 + kappa)),
                     gamma=np.radians(gamma_deg), vx=vr * (1.0 - sx))


def run(params, sx, sy, gamma_deg=0.0, **options):
    return MODEL.evaluate(slips_to_inputs(sx, sy, gamma_deg), params, **options)


def close(value, ref, rel=3e-3, abs_mz=None):
    """The tolerance of guo_xu.md §11: 0.3 % (0.01 N·m absolute where |Mz| < 3 N·m)."""
    if abs_mz is not None and abs(ref) < 3.0:
        return abs(value - ref) <= abs_mz
    return abs(value - ref) <= rel * max(abs(ref), 1e-9)


# --------------------------------------------------------------------------- §3 pressure
@pytest.mark.parametrize(("n", "lam", "xe", "eta0"), [
    (1.5, 0.3, 0.02, 1.278539), (2.3, -0.4, 0.05, 1.267081), (3.0, 1.0, 0.0, 1.083333)])
def test_pressure_law_check_values(n, lam, xe, eta0):
    b = check_pressure_shape(n, lam, xe)
    law = PressureLaw(n, lam, b)
    assert law.eta(np.array([0.0]))[0] == pytest.approx(eta0, abs=5e-7)
    opts = {"epsabs": 1e-13, "epsrel": 1e-13, "points": [0.0]}
    total = integrate.quad(lambda u: law.eta(np.array([u]))[0], -1, 1, **opts)[0]
    moment = integrate.quad(lambda u: u * law.eta(np.array([u]))[0], -1, 1, **opts)[0]
    assert total == pytest.approx(2.0, abs=1e-10)
    assert moment / total == pytest.approx(xe, abs=1e-10)


@pytest.mark.parametrize(("n", "lam", "b"), [(1.0, 0.0, 0.0), (2.0, 0.3, 0.12),
                                             (1.37, -0.6, -0.2), (3.6, 4.0, 0.05)])
def test_closed_form_moments_match_quadrature(n, lam, b):
    law = PressureLaw(n, lam, b)
    uc = np.array([-0.93, -0.4, 0.0, 0.25, 0.8, 1.0])
    m0, m1, m2, e = law.moments(uc, second=True, square=True)
    eta = lambda u: law.eta(np.array([u]))[0]  # noqa: E731
    for i, c in enumerate(uc):
        pts = [0.0] if c > 0 else None
        for got, f in ((m0, eta), (m1, lambda u: u * eta(u)), (m2, lambda u: u * u * eta(u)),
                       (e, lambda u: eta(u) ** 2)):
            ref = integrate.quad(f, -1.0, c, points=pts, epsabs=1e-13, epsrel=1e-12)[0]
            assert got[i] == pytest.approx(ref, abs=1e-11)


def test_gap_ratio_slope_and_leading_limit():
    law = PressureLaw(1.7, 0.4, 0.1)
    u = np.array([-0.9, -0.3, 0.2, 0.7, 0.999])
    g, dg = law.gap_ratio(u)
    np.testing.assert_allclose(g, law.eta(u) / (1 - u), rtol=1e-12)
    h = 1e-6
    num = (law.gap_ratio(u + h)[0] - law.gap_ratio(u - h)[0]) / (2 * h)
    np.testing.assert_allclose(dg, num, rtol=1e-6)
    g1, _ = law.gap_ratio(np.array([1.0]))
    assert g1[0] == pytest.approx(law.gap_ratio(np.array([1 - 1e-9]))[0][0], rel=1e-7)


# --------------------------------------------------------------------------- §4 friction
VS = np.array([0.0, 0.5, 1.58498, 3.0, 10.0, 30.0])


@pytest.mark.parametrize(("log", "expected"), [
    ("log10", [1.093727, 1.096353, 1.100000, 1.091646, 0.960756, 0.831620]),
    ("ln", [1.068204, 1.081161, 1.100000, 1.058280, 0.810979, 0.800002])])
def test_friction_law_check_values(log, expected):
    np.testing.assert_allclose(savkoor_n(VS, 0.8, 1.1, 3.0, 1.5, 0.8, log), expected, atol=5e-7)


def test_friction_peak_lies_at_x_star():
    for n_sav, x_star in ((0.8, 0.52833), (0.5, 0.76804), (0.0, 1.0)):
        mu = savkoor_n(np.array([x_star * 3.0]), 0.8, 1.1, 3.0, 1.5, n_sav)
        assert mu[0] == pytest.approx(1.1, abs=1e-9)
    assert savkoor_n(np.array([0.0]), 0.8, 1.1, 3.0, 1.5, 0.0)[0] == pytest.approx(0.8)


def test_other_friction_laws():
    law = dict(mu_m=1.1, mu_s=0.8, v_sm=3.0, h=1.5, n=0.8, v_c=5.0, a_mu=0.05)
    vs = np.array([0.0, 5.0])
    np.testing.assert_allclose(FrictionLaw("constant", **law)(vs), [1.1, 1.1])
    np.testing.assert_allclose(FrictionLaw("exponential", **law)(vs),
                               [1.1, 0.8 + 0.3 * math.exp(-1.0)])
    np.testing.assert_allclose(FrictionLaw("treadsim", **law)(vs), [1.1, 1.1 / 1.25])


# --------------------------------------------------------------------------- §11 rows
def _closed_form(params, sx, sy, gamma_deg):
    opts = {name: o.default for name, o in gx.OPTIONS.items()}
    st, cc = gx.settings_from(params, opts, 4), gx.carcass_from(params, opts)
    one = np.ones(1)
    k = 1.0 / (4 * A * A * 0.08)
    pts = PatchPoints.build(FZ * one, A * one, 0.08 * one, 8e4 * k, 6e4 * k, sx / (1 - sx) * one,
                            -sy / (1 - sx) * one, 20.0 * one, math.radians(gamma_deg) * one)
    return [float(v[0]) for v in adhesion_solution(pts, st, cc)]


@pytest.mark.parametrize(("set_name", "sx", "sy", "gamma", "fx", "fy", "mz"), [
    ("A", 0, -0.01, 0, 0, -505.263, 12.6316), ("A", 0.01, -0.01, 0, 800.0, -484.615, 15.3846),
    ("A", -0.01, -0.01, 0, -800.0, -527.632, 9.6491), ("A", 0, 0, 2, 0, -233.306, -8.2225),
    ("B", 0, -0.01, 0, 0, -360.744, 15.4647), ("C", 0.01, -0.01, 0, 800.0, -490.574, 14.5902),
    ("C", -0.01, -0.01, 0, -800.0, -520.779, 10.5628)])
def test_adhesion_rows_closed_form(set_name, sx, sy, gamma, fx, fy, mz):
    got = _closed_form(SETS[set_name][0], sx, sy, gamma)
    for value, ref in zip(got, (fx, fy, mz), strict=True):
        assert abs(value - ref) <= 3e-3 * abs(ref) + 1e-9


SLIDING_ROWS = [
    ("A", 0, -0.03, 0, (1, 0, 0), 0, -1399.47, 26.077),
    ("A", 0, -0.08, 0, (1, 0, 0), 0, -3061.09, 26.980),
    ("A", 0.03, -0.05, 0, (1, 0, 0), 1759.84, -1919.17, 51.027),
    ("A", -0.03, -0.05, 0, (1, 0, 0), -1707.03, -2171.89, -7.1428),
    ("A", 0, -0.03, 3, (1, 0, 0), 0, -1709.61, 13.273),
    ("A", 0, -0.03, 0, (2, 0.3, 0.03), 0, -1442.26, 30.028),
    ("A", 0.03, -0.05, 0, (2, 0.3, 0.03), 1821.75, -1955.51, 56.505),
    ("B", 0, -0.03, 0, (1, 0, 0), 0, -1016.29, 34.691),
    ("B", 0.03, -0.05, 0, (1, 0, 0), 1805.54, -1448.00, 56.432),
    ("C", 0.03, -0.05, 0, (1, 0, 0), 1752.69, -1955.33, 43.004),
    ("C", -0.03, -0.05, 0, (1, 0, 0), -1715.75, -2132.29, 2.3128),
    ("C", 0.03, -0.05, 0, (2, 0.3, 0.03), 1811.25, -1992.44, 47.989),
    ("D", 0, -0.03, 0, (1, 0, 0), 0, -1410.94, 27.080),
    ("D", 0, -0.08, 0, (1, 0, 0), 0, -3166.21, 31.967),
    ("D", 0.03, -0.05, 0, (1, 0, 0), 1724.47, -2051.08, 49.546),
    ("D", -0.03, -0.05, 0, (1, 0, 0), -1678.41, -2244.52, 7.947),
]


@pytest.mark.parametrize(("set_name", "sx", "sy", "gamma", "pressure", "fx", "fy", "mz"),
                         SLIDING_ROWS)
def test_sliding_rows(set_name, sx, sy, gamma, pressure, fx, fy, mz):
    params, options = SETS[set_name]
    n, lam, xe = pressure
    out = run(params.with_values(N_P=n, LAMBDA_P=lam, X_E=xe * A), sx, sy, gamma, **options)
    assert out.diagnostics["converged"].all()
    assert abs(out.fx[0] - fx) <= 3e-3 * abs(fx) + 1e-6
    assert close(out.fy[0], fy)
    assert close(out.mz[0], mz, abs_mz=0.01)


def test_small_slip_figures():
    opts = {name: o.default for name, o in gx.OPTIONS.items()}
    for params, cy_eff, cmz, trail in ((SET_A, 50526.3, 1263.16, 0.02500),
                                       (SET_B, 36074.4, 1546.47, 0.04287)):
        st, cc = gx.settings_from(params, opts, 4), gx.carcass_from(params, opts)
        c, t = small_slip_stiffness(np.array([A]), np.array([0.08]), np.array([8e4]),
                                    np.array([6e4]), st, cc)
        assert c[0] == pytest.approx(cy_eff, rel=1e-5)
        assert (c * t)[0] == pytest.approx(cmz, rel=1e-5)
        assert t[0] == pytest.approx(trail, abs=5e-6)
        # the full model at a tiny slip angle, and its kya / trail outputs
        alpha = 1e-7
        out = MODEL.evaluate(as_inputs(fz=FZ, alpha=[alpha, 0.0], vx=20.0), params)
        assert -out.fy[0] / alpha == pytest.approx(cy_eff, rel=1e-4)
        assert out.mz[0] / alpha == pytest.approx(cmz, rel=1e-4)
        assert out.kya[0] == pytest.approx(-cy_eff, rel=1e-5)
        assert out.trail[1] == pytest.approx(trail, abs=5e-6)


def _cornering(params, kappa, alpha, fz=FZ, vx=20.0, **options):
    out = MODEL.evaluate(as_inputs(fz=fz, kappa=kappa, alpha=[alpha, -alpha], vx=vx),
                         params, **options)
    return -(out.fy[0] - out.fy[1]) / (2 * alpha)


def test_finding2_cornering_stiffness_figures():
    # finding 2: cornering stiffness rises under slight braking, then falls (§11 figures)
    alpha = math.radians(0.1)
    for params, expected in ((SET_A, (50329, 51087, 49210, 25044)),
                             (SET_C, (50329, 50492, 47516, 24380))):
        got = [_cornering(params, sx / (1 - sx), alpha, **MECHANICS)
               for sx in (0.0, -0.01, -0.04, -0.15)]
        np.testing.assert_allclose(got, expected, rtol=3e-3)
        assert got[1] > got[0] > got[2] > got[3]
    # the rise is parameter dependent (Fz = 3 kN, alpha = ±0.002 rad, V_x = 16 m/s)
    a3, c3 = SET_A.with_values(FNOMIN=3000.0), SET_C.with_values(FNOMIN=3000.0)
    pairs = (((a3, MECHANICS), (49166, 50224)),
             ((a3.with_values(MU_M=1.1), {}), (51843, 50250)),
             ((c3.with_values(MU_M=1.1), {}), (50738, 50250)))
    for (params, options), expected in pairs:
        got = [_cornering(params, k, 0.002, fz=3000.0, vx=16.0, **options) for k in (-0.02, 0.0)]
        np.testing.assert_allclose(got, expected, rtol=3e-3)


def test_gim_equivalence_rigid_parabolic():
    # guo_xu.md §8: rigid, parabolic, isotropic, gamma = 0 equals Gim §8 with l = 2a
    params = SET_A.with_values(**RIGID)
    out = run(params, 0.0, -0.03, **MECHANICS)
    assert out.fy[0] == pytest.approx(-1543.50, abs=0.005)
    assert out.mz[0] == pytest.approx(27.636, abs=0.0005)
    ln = 1.0 - 6e4 * 0.03 / (3 * FZ)          # Gim l_n, mu = 1
    assert -out.fy[0] == pytest.approx(FZ * (1 - ln**3), rel=1e-10)
    assert out.mz[0] == pytest.approx(FZ * A * ln**3 * (1 - ln), rel=1e-10)


# --------------------------------------------------------------------------- findings §0a
def test_finding1_stiffness_falls_with_bending_and_twist_ratios():
    # finding 1: cornering stiffness falls as the bending or twisting ratio grows
    alpha = 1e-4
    for name, values in (("KCB", (INF, 1e7, 3e6, 1e6)), ("KCTHETA", (INF, 3e4, 8e3, 2e3))):
        got = [_cornering(gx.SPEC.make({name: v}), 0.0, alpha) for v in values]
        assert all(x > y for x, y in itertools.pairwise(got)), (name, got)


def test_finding3_mz_vs_fx_depends_on_translating_compliance():
    # finding 3: Mz vs Fx at fixed alpha depends strongly on 1/K_cx - 1/K_cy
    inputs = as_inputs(fz=3000.0, kappa=np.linspace(-0.15, 0.15, 13), alpha=math.radians(3.0),
                       vx=20.0)
    params = gx.SPEC.make({"FNOMIN": 3000.0})
    with_xc = MODEL.evaluate(inputs, params)
    without = MODEL.evaluate(inputs, params, xc_moment=False)
    delta = with_xc.mz - without.mz
    np.testing.assert_allclose(delta, with_xc.fx * with_xc.fy / 4e5, rtol=0.05, atol=0.05)
    assert delta[6] == pytest.approx(0.0, abs=1e-9)          # no Fx, no x_c term
    assert delta[0] > 5.0 and delta[-1] < -5.0               # braking +, driving -
    # the §11 (±0.03, −0.05) rows of Sets A and C differ by 8.0 and 9.5 N·m
    rows_a = run(SET_A, [0.03, -0.03], [-0.05, -0.05], **MECHANICS)
    rows_c = run(SET_C, [0.03, -0.03], [-0.05, -0.05], **MECHANICS)
    np.testing.assert_allclose(rows_a.mz - rows_c.mz, [8.0, -9.5], atol=0.05)


def test_finding4_force_direction_moves_from_adhesion_to_slip_direction():
    # finding 4: anisotropy — resultant between adhesion and slip direction, moving to the latter
    params = gx.SPEC.make({**RIGID, "CX": 1.2e5, "X_E": 0.0})
    s = np.geomspace(1e-4, 0.3, 12)
    out = run(params, s * math.sqrt(0.5), s * math.sqrt(0.5))
    angle = np.degrees(np.arctan2(out.fy, out.fx))
    adhesion = math.degrees(math.atan(6e4 / 1.2e5))
    assert angle[0] == pytest.approx(adhesion, abs=0.02)
    assert angle[-1] == pytest.approx(45.0, abs=1e-6)
    assert np.all(np.diff(angle) > 0) and np.all((angle >= adhesion - 1e-9) & (angle <= 45 + 1e-9))
    stress = run(params, s * math.sqrt(0.5), s * math.sqrt(0.5), sliding_direction="stress")
    np.testing.assert_allclose(np.degrees(np.arctan2(stress.fy, stress.fx)), adhesion, atol=1e-6)


def test_finding5_side_slip_with_camber():
    # finding 5: camber shifts Fy(alpha), changes it near the peak, makes Mz(alpha) asymmetric
    alpha = np.radians(np.linspace(-12, 12, 25))
    curves = {g: MODEL.evaluate(as_inputs(fz=3000.0, alpha=alpha, gamma=math.radians(g),
                                          vx=20.0), gx.SPEC.make({"FNOMIN": 3000.0}))
              for g in (-10, 0, 10)}
    assert curves[10].fy[12] < -300.0 < 300.0 < curves[-10].fy[12]
    assert curves[0].fy[12] == pytest.approx(0.0, abs=1e-9)
    peak = {g: np.max(np.abs(c.fy[13:])) for g, c in curves.items()}
    assert abs(peak[10] - peak[-10]) > 0.02 * peak[0]
    mz = curves[10].mz
    assert np.max(np.abs(mz + mz[::-1])) > 0.3 * np.max(np.abs(mz))
    np.testing.assert_allclose(curves[0].mz + curves[0].mz[::-1], 0.0, atol=1e-9)


def test_finding6_longitudinal_slip_with_camber():
    # finding 6: with camber Fy varies strongly with kappa and can change sign when driving
    out = MODEL.evaluate(as_inputs(fz=3000.0, kappa=[-0.1, 0.0, 0.1, 0.3], alpha=math.radians(1),
                                   gamma=math.radians(-10), vx=20.0),
                         gx.SPEC.make({"FNOMIN": 3000.0}))
    assert out.fy[1] > 0 > out.fy[2]
    assert np.ptp(out.fy) > 200.0


def test_finding7_combined_slip_with_camber():
    # finding 7: Fx falls as alpha grows; the speed-dependent friction shows; Fy, Mz asymmetric
    params = gx.SPEC.make({"FNOMIN": 3000.0})
    alpha = np.radians([0.0, 2.0, 4.0, 8.0, 12.0])
    out = MODEL.evaluate(as_inputs(fz=3000.0, kappa=0.1, alpha=alpha, gamma=math.radians(5),
                                   vx=20.0), params)
    assert np.all(np.diff(out.fx) < 0)
    speeds = MODEL.evaluate(as_inputs(fz=3000.0, kappa=0.3, alpha=math.radians(4),
                                      vx=[3.0, 30.0]), params)
    assert abs(speeds.fx[0] - speeds.fx[1]) > 0.05 * abs(speeds.fx[0])
    mirror = MODEL.evaluate(as_inputs(fz=3000.0, kappa=0.1, alpha=-alpha, gamma=math.radians(5),
                                      vx=20.0), params)
    assert np.max(np.abs(out.fy + mirror.fy)) > 100.0
    assert np.max(np.abs(out.mz + mirror.mz)) > 5.0


def test_finding8_parameters_identifiable_from_force_and_moment_data():
    # finding 8: CY, MU_M and A0 are recovered from noisy Fy, Mz sweeps at 4000 and 7000 N
    rng = np.random.default_rng(8)
    truth = MODEL.default_params()
    fz, alpha = np.meshgrid([4000.0, 7000.0], np.radians(np.linspace(-12, 12, 25)))
    inputs = as_inputs(fz=fz.ravel(), alpha=alpha.ravel(), kappa=0.0, vx=20.0)
    ref = MODEL.evaluate(inputs, truth)
    fy_data = ref.fy + rng.normal(0, 20.0, ref.fy.size)
    mz_data = ref.mz + rng.normal(0, 1.0, ref.mz.size)
    names = ("CY", "MU_M", "A0")

    def residual(x):
        out = MODEL.evaluate(inputs, truth.with_values(**dict(zip(names, x, strict=True))))
        return np.concatenate([(out.fy - fy_data) / 20.0, (out.mz - mz_data) / 1.0])

    start = np.array([4.5e4, 0.95, 0.065])
    fit = optimize.least_squares(residual, start, x_scale=start, diff_step=1e-4)
    np.testing.assert_allclose(fit.x, [truth[n] for n in names], rtol=0.02)


# --------------------------------------------------------------------------- solver
def test_carcass_converges_over_default_operating_range():
    fz, kappa, alpha, gamma = np.meshgrid(np.linspace(500, 8000, 5), np.linspace(-1, 1, 17),
                                          np.radians(np.linspace(-20, 20, 17)),
                                          np.radians([-10.0, -4.0, 0.0, 6.0, 10.0]),
                                          indexing="ij")
    inputs = as_inputs(fz=fz.ravel(), kappa=kappa.ravel(), alpha=alpha.ravel(),
                       gamma=gamma.ravel(), vx=20.0)
    for params in (MODEL.default_params(), SET_B.with_values(MU_M=1.1)):
        out = MODEL.evaluate(inputs, params)
        assert out.diagnostics["converged"].all()
        assert out.diagnostics["iterations"].max() <= 20
        assert np.all(out.diagnostics["residual"] < 1e-9)
        assert all(np.isfinite(v).all() for v in out.values())


def test_non_convergence_is_reported_per_point():
    # shoulder-heavy pressure: the first crossing jumps, so G(theta) has no fixed point there
    params = MODEL.default_params().with_values(LAMBDA_P=5.0, N_P=2.5, X_E=0.0)
    out = MODEL.evaluate(as_inputs(fz=8000.0, alpha=np.radians([1.0, 4.0]), vx=20.0), params)
    assert list(out.diagnostics["converged"]) == [True, False]
    assert out.diagnostics["residual"][1] > 1e-3
    assert np.isfinite(out.fy).all()
    capped = MODEL.evaluate(as_inputs(fz=4000.0, alpha=math.radians(5.0), vx=20.0),
                            MODEL.default_params(), max_iter=1)
    assert not capped.diagnostics["converged"][0]
    assert capped.diagnostics["iterations"][0] == 1


def test_rigid_carcass_needs_one_evaluation():
    out = MODEL.evaluate(as_inputs(fz=4000.0, alpha=np.radians([2.0, 9.0]), vx=20.0),
                         MODEL.default_params().with_values(**RIGID))
    assert list(out.diagnostics["iterations"]) == [1, 1]


def test_agrees_with_brute_force_reference():
    inputs = as_inputs(fz=[2500.0, 6000.0], kappa=[0.08, -0.15], alpha=np.radians([5.0, -3.0]),
                       gamma=np.radians([6.0, -4.0]), vx=20.0)
    params = MODEL.default_params()
    out = MODEL.evaluate(inputs, params, width_rows=8)
    ref = reference_forces(inputs, params, nu=2000, nw=12)
    a = gx.contact_size(inputs.fz, inputs.curvature, params)[0]
    np.testing.assert_allclose(out.fx, ref["fx"], atol=2e-5 * inputs.fz.max())
    np.testing.assert_allclose(out.fy, ref["fy"], atol=2e-5 * inputs.fz.max())
    np.testing.assert_allclose(out.mz, ref["mz"], atol=2e-5 * (inputs.fz * a).max())


def test_width_rows_converge_and_one_row_is_exact_without_camber():
    inputs = as_inputs(fz=5000.0, kappa=0.05, alpha=math.radians(4), gamma=math.radians(8),
                       vx=20.0)
    params = MODEL.default_params()
    fine = MODEL.evaluate(inputs, params, width_rows=32)
    coarse = MODEL.evaluate(inputs, params)
    assert coarse.diagnostics["width_rows"] == 4
    for name in ("fx", "fy", "mz"):
        assert coarse[name][0] == pytest.approx(fine[name][0], rel=1e-4, abs=1e-3)
    flat = inputs.replace(gamma=0.0)
    one = MODEL.evaluate(flat, params)
    many = MODEL.evaluate(flat, params, width_rows=7)
    assert one.diagnostics["width_rows"] == 1
    for name in ("fx", "fy", "mz"):
        assert one[name][0] == pytest.approx(many[name][0], rel=1e-12, abs=1e-9)


def test_width_pressure_and_width_effect_hook_keep_the_load():
    # the hook of §6 (row load and length ~ 1 + c w sin gamma_c) and a shaped width pressure
    # redistribute the load across the width but keep its total: full sliding gives mu Fz
    params = MODEL.default_params().with_values(CQ_W=-0.5, CA_W=-0.4, **RIGID)
    inputs = as_inputs(fz=4000.0, kappa=-1.0, alpha=math.radians(5), gamma=math.radians(8),
                       vx=10.0)
    for options in ({}, {"width_pressure": "shaped"}):
        out = MODEL.evaluate(inputs, params, friction_law="constant", **options)
        assert math.hypot(out.fx[0], out.fy[0]) == pytest.approx(1.1 * 4000.0, rel=1e-12)
    rolling = inputs.replace(kappa=0.05)
    hooked = MODEL.evaluate(rolling, params)
    plain = MODEL.evaluate(rolling, params.with_values(CQ_W=0.0, CA_W=0.0))
    assert abs(hooked.mz[0] - plain.mz[0]) > 0.5          # the hook acts under camber ...
    flat = rolling.replace(gamma=0.0)
    np.testing.assert_allclose(MODEL.evaluate(flat, params, width_rows=6).fy,
                               MODEL.evaluate(flat, params.with_values(CQ_W=0.0, CA_W=0.0)).fy,
                               rtol=1e-12)                # ... and not without it


# --------------------------------------------------------------------------- outputs
def test_locked_wheel_slides_along_the_sliding_velocity():
    params = MODEL.default_params()
    out = MODEL.evaluate(as_inputs(fz=4000.0, kappa=-1.0, alpha=[0.0, math.radians(10)],
                                   vx=15.0), params)
    vs = 15.0 * np.hypot(1.0, [0.0, math.tan(math.radians(10))])
    mu = savkoor_n(vs, 0.8, 1.1, 3.0, 1.5, 0.8)
    np.testing.assert_allclose(np.hypot(out.fx, out.fy), mu * 4000.0, rtol=1e-12)
    assert out.fy[1] / out.fx[1] == pytest.approx(math.tan(math.radians(10)), rel=1e-12)
    assert out.fy[0] == 0.0 and out.mz[0] == pytest.approx(0.0, abs=1e-9)
    assert out.omega[0] == 0.0
    np.testing.assert_array_equal(out.diagnostics["adhesion_fraction"], 0.0)
    small = MODEL.evaluate(as_inputs(fz=4000.0, alpha=1e-6, vx=15.0), params)
    assert small.diagnostics["adhesion_fraction"][0] == pytest.approx(1.0, abs=1e-3)


def test_zero_and_negative_load_give_no_force():
    out = MODEL.evaluate(as_inputs(fz=[0.0, -50.0], kappa=0.1, alpha=0.1, gamma=0.05, vx=20.0),
                         MODEL.default_params())
    for name in ("fx", "fy", "fz", "mx", "my", "mz", "contact_length", "kya", "sigma_y"):
        np.testing.assert_array_equal(out[name], 0.0)
    np.testing.assert_allclose(out.rl, 0.316)
    assert out.diagnostics["converged"].all()


def test_other_outputs():
    params = MODEL.default_params()
    out = MODEL.evaluate(as_inputs(fz=[4000.0, 8000.0], alpha=0.0, vx=20.0), params)
    assert out.kxk[0] == pytest.approx(8e4) and out.contact_length[0] == pytest.approx(0.15)
    assert out.kxk[1] == pytest.approx(8e4 * 2.0 ** (2 * 0.468))
    cy_eff = 6e4 / (1 + 6e4 * A / (3 * 8e3))
    assert out.kya[0] == pytest.approx(-cy_eff)
    assert out.sigma_x[0] == pytest.approx(8e4 / 4e5)
    assert out.sigma_y[0] == pytest.approx(cy_eff / 1.5e5)
    assert out.my[0] == pytest.approx(-4000.0 * 0.003)
    assert out.my[1] == pytest.approx(-8000.0 * 0.003 * 2.0**0.468)
    assert out.re[0] == 0.305 and out.rl[0] == pytest.approx(0.316 - 4000 / 2.2e5)
    assert out.omega[0] == pytest.approx(20.0 / 0.305)
    assert out.mux[0] == pytest.approx(savkoor_n(np.zeros(1), 0.8, 1.1, 3.0, 1.5, 0.8)[0])
    side = MODEL.evaluate(as_inputs(fz=4000.0, alpha=math.radians(3), vx=20.0), params)
    assert side.mx[0] == pytest.approx(4000.0 * side.fy[0] / 1.5e5)
    assert side.trail[0] == pytest.approx(-side.mz[0] / side.fy[0])
    backwards = MODEL.evaluate(as_inputs(fz=4000.0, vx=-5.0), params)
    assert backwards.my[0] == pytest.approx(4000.0 * 0.003)


def test_drum_curvature_changes_the_contact_length():
    params = MODEL.default_params().with_values(**RIGID)
    rd = 0.8534
    out = MODEL.evaluate(as_inputs(fz=4000.0, alpha=1e-8, vx=20.0,
                                   curvature=[0.0, 1 / rd, -1 / 1.9]), params)
    ratio = out.contact_length / out.contact_length[0]
    assert ratio[1] == pytest.approx(math.sqrt(rd / (rd + 0.316)), rel=1e-12)
    assert ratio[2] == pytest.approx(math.sqrt(1.9 / (1.9 - 0.316)), rel=1e-12)
    np.testing.assert_allclose(out.fy / out.fy[0], ratio**2, rtol=1e-6)


# --------------------------------------------------------------------------- bad input
def test_out_of_bounds_parameters():
    with pytest.raises(ParameterError, match="LAMBDA_P"):
        gx.SPEC.make({"LAMBDA_P": -1.0})
    with pytest.raises(ParameterError, match="LAMBDA_P"):
        gx.SPEC.make({"LAMBDA_P": -1.5})
    with pytest.raises(ParameterError, match=r"\|B\|"):
        gx.SPEC.make({"X_E": 0.02})             # B = 4.2 * 0.02/0.075 > 1 for n = 2
    with pytest.raises(ParameterError, match="KCY"):
        gx.SPEC.make({"KCY": -1.0})
    with pytest.raises(ParameterError, match="MU_M"):
        gx.SPEC.make({"MU_M": math.nan})
    bad = MODEL.default_params().with_values(N_P=1.0, X_E=0.016)   # B = 5 x_e/a > 1
    with pytest.raises(ParameterError, match="X_E"):
        MODEL.evaluate(as_inputs(fz=4000.0, vx=20.0), bad)
    assert gx.SPEC.make({"KCY": INF})["KCY"] == INF


def test_bad_inputs_and_options():
    params = MODEL.default_params()
    good = as_inputs(fz=[4000.0, 4000.0], vx=20.0)
    with pytest.raises(InputError, match="non-finite"):
        as_inputs(fz=[4000.0, math.nan], vx=20.0)
    with pytest.raises(InputError, match="alpha"):
        MODEL.evaluate(good.replace(alpha=[0.0, math.nan]), params)
    with pytest.raises(InputError, match="slip angle"):
        MODEL.evaluate(good.replace(alpha=math.pi / 2), params)
    with pytest.raises(InputError, match="drum"):
        MODEL.evaluate(good.replace(curvature=-1 / 0.3), params)
    with pytest.raises(InputError, match="tol"):
        MODEL.evaluate(good, params, tol=-1.0)
    with pytest.raises(InputError, match="max_iter"):
        MODEL.evaluate(good, params, max_iter=0)
    with pytest.raises(InputError, match="width_rows"):
        MODEL.evaluate(good, params, width_rows=0)
    with pytest.raises(InputError, match="sliding_direction"):
        MODEL.evaluate(good, params, sliding_direction="sideways")
    with pytest.raises(InputError, match="no option"):
        MODEL.evaluate(good, params, frictionlaw="constant")


# --------------------------------------------------------------------------- files, registry
def test_registry_protocol_and_bundled_defaults(bundled_tyres):
    assert tyrefit.models.get("guo_xu") is MODEL
    assert isinstance(MODEL, tyrefit.core.TyreModel)
    assert MODEL.variant == "tyrefit-gx-v2" and MODEL.traits.file_format == "toml"
    assert set(MODEL.spec.groups) >= {"geometry", "pressure", "tread", "carcass", "friction",
                                      "camber", "rolling"}
    model, params = read_property_file(bundled_tyres / "guo_xu_passenger.toml")
    assert model is MODEL and params == MODEL.default_params()
    assert tyrefit.load("guo_xu").params == params


def test_toml_joint_limit_names_the_line(tmp_path):
    bad = tmp_path / "bad.toml"
    good = read_property_file(write_property_file(tmp_path / "ok.toml", MODEL,
                                                  MODEL.default_params()))[1]
    assert good == MODEL.default_params()
    lines = (tmp_path / "ok.toml").read_text().splitlines()
    lines = [("X_E = 0.02" if line.startswith("X_E ") else line) for line in lines]
    bad.write_text("\n".join(lines) + "\n")
    with pytest.raises(ParameterError) as err:
        read_property_file(bad)
    assert err.value.line == next(i for i, x in enumerate(lines, 1) if x.startswith("X_E"))
    assert "X_E" in str(err.value) and "|B|" in str(err.value)


def test_toml_round_trip(tmp_path):
    params = MODEL.default_params().with_values(N_P=1.37, KCB=2.5e6, MU_M=1.234567890123,
                                                KCX=INF)
    path = write_property_file(tmp_path / "gx.toml", MODEL, params)
    model, back = read_property_file(path)
    assert model is MODEL and back == params and back["KCX"] == INF
    assert 'variant = "tyrefit-gx-v2"' in path.read_text()

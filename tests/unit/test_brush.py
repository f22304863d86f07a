"""Brush, Fiala and Sakai: the check tables of brush_fiala.md §4, laws, options, files."""

from __future__ import annotations

import numpy as np
import pytest

from tyrefit import models
from tyrefit.core import as_inputs
from tyrefit.errors import ParameterError
from tyrefit.models.brush import BRUSH, FIALA, SAKAI, uniform_brush

FZ, R0, A = 4000.0, 0.316, 0.075
#: vertical stiffness that gives the check-table half-length a = sqrt(2 R0 Fz/k_z) = 0.075 m
KZ_A = 2.0 * R0 * FZ / A**2


def run(model, params, **inputs):
    inputs.setdefault("fz", FZ)
    inputs.setdefault("vx", 20.0)
    options = {k: inputs.pop(k) for k in list(inputs) if k in model.options}
    return model.evaluate(as_inputs(**inputs), params, **options)


@pytest.fixture(scope="module")
def fiala_p():
    return FIALA.spec.make({"UMAX": 0.9, "UMIN": 0.9, "VERTICAL_STIFFNESS": KZ_A})


@pytest.fixture(scope="module")
def brush_p():
    return BRUSH.spec.make({"MU": 0.9, "VERTICAL_STIFFNESS": KZ_A})


@pytest.fixture(scope="module")
def sakai_p():
    return SAKAI.spec.make({"MU_STATIC": 1.0, "MU_DYNAMIC": 0.8, "VERTICAL_STIFFNESS": KZ_A})


def slip_for_sigma(sigma):
    """κ whose theoretical slip κ/(1+κ) equals ``sigma`` (the table uses σ = κ)."""
    sigma = np.asarray(sigma, dtype=float)
    return sigma / (1.0 - sigma)


KAPPA = np.array([0.01, 0.02, 0.05, 0.10, 0.20])


def test_fx_check_table(fiala_p, brush_p, sakai_p):
    """brush_fiala.md §4 first table (0.1 % or 0.05 N, one printed decimal)."""
    fiala = run(FIALA, fiala_p, kappa=KAPPA).fx
    brush = run(BRUSH, brush_p, kappa=slip_for_sigma(KAPPA)).fx
    sakai = run(SAKAI, sakai_p, kappa=slip_for_sigma(KAPPA)).fx
    np.testing.assert_allclose(fiala, [800.0, 1600.0, 2790.0, 3195.0, 3397.5], atol=0.05)
    np.testing.assert_allclose(brush, [742.2, 1374.7, 2701.4, 3537.3, 3600.0], atol=0.05)
    np.testing.assert_allclose(sakai, [737.7, 1357.3, 2607.4, 3259.3, 3200.0], atol=0.05)


def test_fx_check_table_derived_values(fiala_p, brush_p, sakai_p):
    # Adams S* = U Fz/(2 C_s): linear up to it, not beyond
    s_star = 0.9 * FZ / (2 * 8.0e4)
    assert s_star == pytest.approx(0.02250)
    lin = run(FIALA, fiala_p, kappa=np.array([s_star * 0.999, s_star * 1.01])).fx
    assert lin[0] == pytest.approx(8.0e4 * s_star * 0.999)
    assert lin[1] < 8.0e4 * s_star * 1.01
    # parabolic brush: full sliding at σ* = 3 μ Fz/C = 0.1350
    ad = run(BRUSH, brush_p, kappa=slip_for_sigma([0.1349, 0.1351])).diagnostics
    assert ad["adhesion_fraction"][0] > 0.0 and ad["adhesion_fraction"][1] == 0.0
    # Sakai: peak 3265.3 N at σ = 0.1071, full sliding at 0.1500
    sigma = np.linspace(0.09, 0.13, 40001)
    fx = run(SAKAI, sakai_p, kappa=slip_for_sigma(sigma)).fx
    i = int(np.argmax(fx))
    assert fx[i] == pytest.approx(3265.3, abs=0.05)
    assert sigma[i] == pytest.approx(0.1071, abs=5e-5)
    ad = run(SAKAI, sakai_p, kappa=slip_for_sigma([0.1499, 0.1501])).diagnostics
    assert ad["adhesion_fraction"][0] > 0.0 and ad["adhesion_fraction"][1] == 0.0


ALPHA_DEG = np.array([1.0, 2.0, 4.0, 8.0, 12.0])


def test_fiala_lateral_check_table(fiala_p):
    """brush_fiala.md §4 second table; α* = atan(3 U Fz/C_α) = 10.204°."""
    out = run(FIALA, fiala_p, alpha=np.radians(ALPHA_DEG))
    np.testing.assert_allclose(out.fy, [-949.0, -1715.0, -2776.8, -3562.1, -3600.0], atol=0.05)
    np.testing.assert_allclose(out.mz, [19.28, 27.43, 23.99, 2.22, 0.0], atol=0.005)
    np.testing.assert_allclose(out.contact_length, 2 * A)
    wide = run(FIALA, fiala_p.with_values(WIDTH=0.205), alpha=np.radians(ALPHA_DEG),
               mz_length="width")
    np.testing.assert_allclose(wide.mz, [52.70, 74.97, 65.56, 6.07, 0.0], atol=0.005)
    np.testing.assert_allclose(wide.mz[:4] / out.mz[:4], 0.205 / A, rtol=1e-12)
    alpha_star = np.degrees(np.arctan(3 * 0.9 * FZ / 6.0e4))
    assert alpha_star == pytest.approx(10.204, abs=5e-4)
    edge = run(FIALA, fiala_p, alpha=np.radians([alpha_star - 1e-4, alpha_star + 1e-4]))
    assert edge.fy[1] == pytest.approx(-0.9 * FZ)
    assert edge.fy[0] == pytest.approx(-0.9 * FZ, rel=1e-8)


def test_fiala_friction_law_and_no_coupling():
    p = FIALA.spec.make({"UMAX": 1.0, "UMIN": 0.6})
    out = run(FIALA, p, kappa=0.3, alpha=np.radians(10.0))
    u = 1.0 - 0.4 * np.hypot(0.3, np.tan(np.radians(10.0)))
    assert out.mux[0] == pytest.approx(u)
    fx_alone = run(FIALA, p.with_values(UMIN=1.0, UMAX=1.0), kappa=0.3).fx
    # Fx is the uniform law with the reduced U only: no Fx-Fy coupling otherwise
    assert out.fx[0] == pytest.approx(u * FZ - (u * FZ) ** 2 / (4 * 0.3 * 8.0e4))
    assert fx_alone[0] != out.fx[0]
    assert out.mx[0] == 0.0


def test_uniform_pressure_pure_law_equals_adams_law():
    c, mu = 8.0e4, 0.9
    sigma = np.array([0.005, 0.0225, 0.05, 0.3])
    res = uniform_brush(c * sigma, 0 * sigma, FZ + 0 * sigma, 0.15 + 0 * sigma, 6.0e4, mu, mu)
    expected = np.where(sigma <= mu * FZ / (2 * c), c * sigma,
                        mu * FZ - (mu * FZ) ** 2 / (4 * c * sigma))
    np.testing.assert_allclose(res.f_xi, expected, rtol=1e-12)


def test_brush_uniform_pressure_option(brush_p):
    out = run(BRUSH, brush_p, kappa=slip_for_sigma(KAPPA), pressure="uniform")
    np.testing.assert_allclose(out.fx, [800.0, 1600.0, 2790.0, 3195.0, 3397.5], atol=1e-9)
    # uniform: l_n = μFz/(2 C tan α) never reaches 0; Mz (derived form) decays slowly
    alpha = np.array([0.01, 0.5, 1.4])
    lat = run(BRUSH, brush_p, alpha=alpha, pressure="uniform")
    ky = 6.0e4 * np.tan(alpha)
    ln = np.minimum(1.0, 0.9 * FZ / (2 * ky))
    tz = 2 * A * (ky * ln**2 * (2 * ln / 3 - 0.5) + 0.5 * 0.9 * FZ * ln * (1 - ln))
    np.testing.assert_allclose(lat.mz, tz, rtol=1e-12)
    assert lat.mz[0] > lat.mz[1] > lat.mz[2] > 0.0


def test_isotropic_combined_closed_form():
    """brush_fiala.md §1: F = μFz(1 - (1 - λ)³) along σ, Mz = -(σ_y/σ) μ Fz a λ(1 - λ)³."""
    c = 6.0e4
    p = BRUSH.spec.make({"CSLIP": c, "CALPHA": c, "MU": 0.9, "VERTICAL_STIFFNESS": KZ_A})
    kappa, alpha = np.array([0.02, -0.03]), np.radians(np.array([2.0, -1.5]))
    out = run(BRUSH, p, kappa=kappa, alpha=alpha, mz_fx_term=False)
    sx, sy = kappa / (1 + kappa), -np.tan(alpha) / (1 + kappa)
    s = np.hypot(sx, sy)
    lam = c * s / (3 * 0.9 * FZ)
    f = 0.9 * FZ * (1 - (1 - lam) ** 3)
    np.testing.assert_allclose(out.fx, f * sx / s, rtol=1e-12)
    np.testing.assert_allclose(out.fy, f * sy / s, rtol=1e-12)
    np.testing.assert_allclose(out.mz, -(sy / s) * 0.9 * FZ * A * lam * (1 - lam) ** 3,
                               rtol=1e-12)
    stress = run(BRUSH, p, kappa=kappa, alpha=alpha, mz_fx_term=False,
                 sliding_direction="stress")
    np.testing.assert_allclose(stress.fy, out.fy, rtol=1e-12)  # isotropic: identical


def test_anisotropic_sliding_direction_options_differ(brush_p):
    slip = run(BRUSH, brush_p, kappa=0.05, alpha=0.05)
    stress = run(BRUSH, brush_p, kappa=0.05, alpha=0.05, sliding_direction="stress")
    assert abs(slip.fx[0] - stress.fx[0]) > 1.0
    with_fx = run(BRUSH, brush_p, kappa=0.05, alpha=0.05)
    without = run(BRUSH, brush_p, kappa=0.05, alpha=0.05, mz_fx_term=False)
    assert with_fx.mz[0] > without.mz[0]  # driving adds to the aligning moment


def test_brush_small_slip_trail_and_stiffness(brush_p):
    out = run(BRUSH, brush_p, alpha=1e-6)
    assert out.trail[0] == pytest.approx(A / 3.0, rel=1e-4)
    assert out.fy[0] / 1e-6 == pytest.approx(-6.0e4, rel=1e-5)
    scaled = run(BRUSH, brush_p.with_values(CONTACT_LENGTH_SCALE=0.7), alpha=1e-6)
    assert scaled.contact_length[0] == pytest.approx(0.7 * 2 * A)


def test_sakai_equals_brush_for_equal_friction(brush_p):
    p = SAKAI.spec.make({"MU_STATIC": 0.9, "MU_DYNAMIC": 0.9, "VERTICAL_STIFFNESS": KZ_A})
    kw = {"kappa": np.array([0.03, -0.2, 0.0]), "alpha": np.array([0.02, 0.1, -0.05])}
    a, b = run(SAKAI, p, **kw), run(BRUSH, brush_p, **kw)
    for name in ("fx", "fy", "mz", "trail"):
        np.testing.assert_allclose(a[name], b[name], rtol=1e-14, atol=1e-12)


def test_sakai_aligning_moment_formula(sakai_p):
    """brush_fiala.md §3: T_z = Cσ l l_n²(2l_n/3 - 1/2) + (3/2) μ_d Fz l l_n²(1 - l_n)²."""
    alpha = np.radians(3.0)
    out = run(SAKAI, sakai_p, alpha=alpha)
    cs = 6.0e4 * np.tan(alpha)
    ln = 1 - cs / (3 * 1.0 * FZ)
    l = 2 * A
    tz = cs * l * ln**2 * (2 * ln / 3 - 0.5) + 1.5 * 0.8 * FZ * l * ln**2 * (1 - ln) ** 2
    assert out.mz[0] == pytest.approx(tz, rel=1e-12)
    assert out.mux[0] == 1.0


def test_locked_and_reversed_wheel_are_full_sliding(brush_p):
    out = run(BRUSH, brush_p, kappa=np.array([-1.0, -1.5]), alpha=np.array([0.1, 0.0]))
    assert np.all(np.isfinite(out.fx))
    np.testing.assert_allclose(np.hypot(out.fx, out.fy), 0.9 * FZ, rtol=1e-9)
    assert out.fx[0] < 0 and out.fy[0] < 0
    assert out.fx[0] / out.fy[0] == pytest.approx(-1.0 / -np.tan(0.1), rel=1e-6)


def test_zero_load_and_bad_parameters(brush_p):
    for model, p in ((BRUSH, brush_p), (FIALA, FIALA.spec.make()), (SAKAI, SAKAI.spec.make())):
        out = run(model, p, fz=np.array([0.0, -1.0]), kappa=0.1, alpha=0.1)
        for name in ("fx", "fy", "fz", "mz", "my", "mx"):
            np.testing.assert_array_equal(out[name], 0.0)
        assert all(np.all(np.isfinite(v)) for v in out.values())
    with pytest.raises(ParameterError, match="MU_DYNAMIC"):
        run(SAKAI, SAKAI.spec.make({"MU_STATIC": 0.8, "MU_DYNAMIC": 1.0}))
    with pytest.raises(ParameterError, match="UMIN"):
        run(FIALA, FIALA.spec.make({"UMIN": 1.1}))
    with pytest.raises(ParameterError, match="outside its bounds"):
        BRUSH.spec.make({"MU": -0.5})


def test_registry_and_attributes():
    assert models.get("brush") is BRUSH and models.get("sakai") is SAKAI
    assert models.get("fiala") is FIALA
    assert FIALA.traits.tir_format == "FIALA" and FIALA.traits.file_format == "tir"
    assert BRUSH.traits.file_format == "toml" and SAKAI.traits.file_format == "toml"
    assert FIALA.spec["REL_LEN_LAT"].name == "RELAX_LENGTH_Y"
    assert {m.variant for m in (BRUSH, FIALA, SAKAI)} == {
        "tyrefit-brush-v1", "tyrefit-fiala-v1", "tyrefit-sakai-v1"}
    out = run(BRUSH, BRUSH.default_params(), kappa=0.0)
    assert out.sigma_x[0] == 0.15 and out.sigma_y[0] == 0.40


@pytest.mark.parametrize("model", [BRUSH, SAKAI], ids=lambda m: m.name)
def test_toml_round_trip_lossless(tmp_path, model):
    from tyrefit.io.property_files import read_property_file, write_property_file

    values = {name: p.default * 1.0123456789 for name, p in model.spec.items()}
    if model is SAKAI:
        values["MU_DYNAMIC"] = 0.7123456789
    params = model.spec.make(values)
    path = write_property_file(tmp_path / f"{model.name}.toml", model, params)
    back_model, back = read_property_file(path)
    assert back_model is model
    assert back.to_dict() == params.to_dict()
    assert not back.defaulted


def test_fiala_tir_round_trip_lossless(tmp_path):
    from tyrefit.io.property_files import read_property_file, write_property_file

    params = FIALA.spec.make({"CALPHA": 51234.56789012, "WIDTH": 0.2251, "UMIN": 0.7})
    path = write_property_file(tmp_path / "fiala.tir", FIALA, params)
    model, back = read_property_file(path)
    assert model is FIALA
    assert back.to_dict() == params.to_dict()


def test_bundled_fiala_truck_file(bundled_tyres):
    import tyrefit

    tyre = tyrefit.load(bundled_tyres / "fiala_truck_315_80R22_5.tir")
    assert tyre.model is FIALA
    out = tyre.evaluate(kappa=1e-5)
    assert out.fx[0] / 1e-5 == pytest.approx(519680.0, rel=1e-9)

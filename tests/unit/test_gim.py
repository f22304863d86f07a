"""Gim / UA model: the check table of gim.md §13, reductions, options, errors, files."""

from __future__ import annotations

import numpy as np
import pytest

from tyrefit import models
from tyrefit.core import TyreModel, as_inputs
from tyrefit.errors import InputError, ParameterError
from tyrefit.models.brush import parabolic_brush
from tyrefit.models.contact import deflection_from_height, normal_force
from tyrefit.models.gim import GIM, gim_slips

FZ = 4000.0
R1, R2, KZ = 0.316, 0.10, 2.2e5
DELTA = FZ / KZ


@pytest.fixture(scope="module")
def params():
    """§3 parameters; the rolling-resistance lever e = f_r R_l with f_r = 0.010."""
    return GIM.spec.make({"ROLLING_RESISTANCE": 0.010 * (R1 - DELTA)})


def run(params, **inputs):
    inputs.setdefault("fz", FZ)
    inputs.setdefault("vx", 20.0)
    options = {k: inputs.pop(k) for k in list(inputs) if k in GIM.options}
    return GIM.evaluate(as_inputs(**inputs), params, **options)


# gim.md §13: κ, α [deg], γ [deg], μ, l_n, Fx, Fy, Mz, Mx
CHECK_TABLE = [
    (0, 1, 0, 0.99564, 0.9123, 0.00, -958.18, 28.419, 0),
    (0, 3, 0, 0.98690, 0.7345, 0.00, -2383.45, 44.519, 0),
    (0, 6, 0, 0.97372, 0.4603, 0.00, -3515.05, 21.976, 0),
    (0, 10, 0, 0.95592, 0.0777, 0.00, -3821.88, 0.177, 0),
    (0, -3, 0, 0.98690, 0.7345, 0.00, 2383.45, -44.519, 0),
    (-0.02, 0, 0, 0.99500, 0.8660, -1395.17, 0, 0, 0),
    (-0.05, 0, 0, 0.98750, 0.6624, -2801.71, 0, 0, 0),
    (-0.10, 0, 0, 0.97500, 0.3162, -3776.66, 0, 0, 0),
    (-0.30, 0, 0, 0.92500, 0.0, -3700.00, 0, 0, 0),
    (0.05, 0, 0, 0.98810, 0.6787, 2716.66, 0, 0, 0),
    (0.10, 0, 0, 0.97727, 0.3798, 3694.85, 0, 0, 0),
    (-0.05, 4, 0, 0.97851, 0.5063, -2350.25, -2465.18, 6.263, 0),
    (0.05, 4, 0, 0.97953, 0.5303, 2300.40, -2412.89, 33.990, 0),
    (0, 0, 3, 0.99804, 1.0000, 0.00, -157.01, 0.000, -17.152),
    (0, 2, 3, 0.98931, 0.8162, 0.00, -1890.77, 40.711, -17.152),
    (0, -2, 3, 0.99323, 0.8309, 0.00, 1603.88, -42.946, -17.152),
]


def close(value: float, ref: float, digits: int) -> bool:
    """Within 0.1 % of the reference or half a unit of its last printed digit."""
    return abs(value - ref) <= max(1.0e-3 * abs(ref), 0.5 * 10.0**-digits + 1e-12)


@pytest.mark.parametrize("row", CHECK_TABLE, ids=lambda r: f"k{r[0]}_a{r[1]}_g{r[2]}")
def test_check_table(params, row):
    kappa, a_deg, g_deg, mu, ln, fx, fy, mz, mx = row
    out = run(params, kappa=kappa, alpha=np.radians(a_deg), gamma=np.radians(g_deg))
    assert close(out.mux[0], mu, 5)
    assert close(out.diagnostics["adhesion_fraction"][0], ln, 4)
    assert close(out.fx[0], fx, 2)
    assert close(out.fy[0], fy, 2)
    assert close(out.mz[0], mz, 3)
    assert close(out.mx[0], mx, 3)
    assert close(out.my[0], -11.913, 3)


def test_check_table_derived_geometry(params):
    out = run(params, alpha=0.01)
    assert out.rho[0] == pytest.approx(0.018182, abs=5e-7)
    assert out.contact_length[0] == pytest.approx(0.21439, abs=5e-6)
    assert out.rl[0] == pytest.approx(R1 - DELTA)
    assert out.re[0] == pytest.approx(R1 - DELTA / 3.0)


def test_hand_check_row_two(params):
    """gim.md §13 hand check: l_n = 1 - C_α tan 3°/(3 μ Fz)."""
    out = run(params, alpha=np.radians(3.0))
    mu = 1.0 - 0.25 * np.tan(np.radians(3.0))
    ln = 1.0 - 6.0e4 * np.tan(np.radians(3.0)) / (3.0 * mu * FZ)
    l = np.sqrt(8.0 * R1 * DELTA)
    assert out.fy[0] == pytest.approx(-mu * FZ * (1.0 - ln**3), rel=1e-12)
    assert out.mz[0] == pytest.approx(mu * FZ * l / 2.0 * ln**3 * (1.0 - ln), rel=1e-12)


def test_slip_definitions():
    s_s, s_a = gim_slips(np.array([-0.2, 0.25]), np.array([0.1, 0.1]))
    np.testing.assert_allclose(s_s, [0.2, 0.2])
    np.testing.assert_allclose(s_a, [np.tan(0.1), np.tan(0.1) / 1.25])


def test_pure_longitudinal_parabolic_law(params):
    """Fx = sign(κ) μ Fz (1 - l_n³), l_n = 1 - C_s S_s/(3 μ Fz) (not the Adams law)."""
    kappa = np.array([-0.04, 0.04])
    out = run(params, kappa=kappa)
    s_s = np.abs(kappa) / (1.0 + np.maximum(kappa, 0.0))
    mu = 1.0 - 0.25 * s_s
    ln = 1.0 - 8.0e4 * s_s / (3.0 * mu * FZ)
    np.testing.assert_allclose(out.fx, np.sign(kappa) * mu * FZ * (1.0 - ln**3), rtol=1e-12)


def test_small_slip_limits(params):
    eps = 1e-6
    out = run(params, kappa=np.array([eps, 0.0]), alpha=np.array([0.0, eps]))
    l = np.sqrt(8.0 * R1 * DELTA)
    assert out.fx[0] / eps == pytest.approx(8.0e4, rel=1e-4)
    assert out.fy[1] / eps == pytest.approx(-6.0e4, rel=1e-4)
    assert out.mz[1] / eps == pytest.approx(l / 6.0 * 6.0e4, rel=1e-4)
    assert out.trail[1] == pytest.approx(l / 6.0, rel=1e-4)
    assert out.kxk[0] == 8.0e4
    assert out.kya[0] == -6.0e4


def test_full_adhesion_combined_torque():
    """gim.md §8: at full adhesion T_z2 = (2 l/3) |Fx| |Fy| / C_α."""
    kx, ky, l, c_a = np.array([300.0]), np.array([200.0]), np.array([0.2]), 6.0e4
    res = parabolic_brush(kx, ky, np.array([4000.0]), l, c_a, 1.0e7, 1.0e7)
    assert res.tz2[0] == pytest.approx(2.0 * 0.2 / 3.0 * res.f_xi[0] * res.f_eta[0] / c_a,
                                       rel=1e-6)


def test_critical_slip_closed_form(params):
    """S_s* = 3 μ0 Fz/(C_s + 3(μ0 - μ1) Fz): l_n reaches 0 exactly there."""
    s_crit = 3.0 * FZ / (8.0e4 + 3.0 * 0.25 * FZ)
    out = run(params, kappa=-s_crit * np.array([1.0 - 1e-6, 1.0 + 1e-6]))
    ln = out.diagnostics["adhesion_fraction"]
    assert 0.0 < ln[0] < 1e-5
    assert ln[1] == 0.0
    t_crit = 3.0 * FZ / (6.0e4 + 3.0 * 0.25 * FZ)
    out = run(params, alpha=np.arctan(t_crit * np.array([1.0 - 1e-6, 1.0 + 1e-6])))
    ln = out.diagnostics["adhesion_fraction"]
    assert 0.0 < ln[0] < 1e-5
    assert ln[1] == 0.0
    assert out.mz[1] == pytest.approx(0.0, abs=1e-12)


def test_camber_thrust_full_adhesion(params):
    """Stiffness mode: C_γ sin γ toward the lean side; geometric: C_α l sin γ/(6 R1)."""
    gamma = np.radians(np.array([0.5, -0.5]))
    out = run(params, gamma=gamma)
    np.testing.assert_allclose(out.fy, -3.0e3 * np.sin(gamma), rtol=1e-12)
    geo = run(params, gamma=gamma, camber_mode="geometric")
    l = np.sqrt(8.0 * R1 * DELTA)
    np.testing.assert_allclose(geo.fy, -6.0e4 * l * np.sin(gamma) / (6.0 * R1), rtol=1e-12)


def test_geometric_camber_is_recurdyn_leading_edge_slip(params):
    """Geometric mode: the friction slip is |tan α + l sin γ/(2 R1)| (RecurDyn S_αγ)."""
    alpha, gamma = np.radians(2.0), np.radians(3.0)
    out = run(params, alpha=alpha, gamma=gamma, camber_mode="geometric")
    l = np.sqrt(8.0 * R1 * DELTA)
    s_ag = abs(np.tan(alpha) + l * np.sin(gamma) / (2.0 * R1))
    assert out.diagnostics["comprehensive_slip"][0] == pytest.approx(s_ag, rel=1e-12)
    assert out.mux[0] == pytest.approx(1.0 - 0.25 * s_ag, rel=1e-12)


def test_pure_camber_saturates_toward_lean_side(params):
    big = GIM.spec.make({"CGAMMA": 2.0e5})
    out = run(big, gamma=np.radians(np.array([20.0, -20.0])))
    mu = out.mux
    np.testing.assert_allclose(out.fy, [-mu[0] * FZ, mu[1] * FZ], rtol=1e-12)
    np.testing.assert_allclose(out.diagnostics["adhesion_fraction"], 0.0)


def test_branches_agree_at_zero_slip_angle(params):
    """gim.md §14.5: α = 0 with γ ≠ 0 takes e_η from γ; α = ±0⁺ from α: no jump."""
    for gamma in np.radians([3.0, -3.0]):
        out = run(params, alpha=np.array([-1e-13, 0.0, 1e-13]), gamma=gamma,
                  kappa=np.array([0.03, 0.03, 0.03]))
        np.testing.assert_allclose(out.fy, out.fy[1], atol=1e-6)
        np.testing.assert_allclose(out.mz, out.mz[1], atol=1e-6)
        np.testing.assert_allclose(out.fx, out.fx[1], atol=1e-6)


def test_report_point_and_overturning_moment(params):
    gamma = np.radians(4.0)
    at_c = run(params, kappa=0.05, alpha=0.02, gamma=gamma)
    at_p = run(params, kappa=0.05, alpha=0.02, gamma=gamma, report_at="P")
    y_p = -(R2 - DELTA) * np.tan(gamma)
    assert at_c.mx[0] == pytest.approx(y_p * FZ)
    assert at_c.mz[0] - at_p.mz[0] == pytest.approx(-y_p * at_c.fx[0], rel=1e-12)
    disc = run(GIM.spec.make({"CARCASS_RADIUS": 0.0}), gamma=gamma)
    assert disc.mx[0] == pytest.approx(DELTA * np.tan(gamma) * FZ)


def test_sliding_direction_option(params):
    """Stress and slip directions agree for isotropic stiffness, differ otherwise."""
    iso = GIM.spec.make({"CSLIP": 6.0e4})
    kw = {"kappa": np.array([0.08, -0.1]), "alpha": np.radians([5.0, -6.0])}
    a, b = run(iso, **kw), run(iso, sliding_direction="slip", **kw)
    np.testing.assert_allclose(a.fy, b.fy, rtol=1e-12)
    np.testing.assert_allclose(a.fx, b.fx, rtol=1e-12)
    a, b = run(params, **kw), run(params, sliding_direction="slip", **kw)
    assert np.all(np.abs(a.fy - b.fy) > 1.0)
    assert np.all(np.hypot(b.fx, b.fy) <= b.mux * FZ * (1 + 1e-12))


def test_rolling_resistance_sign_and_fade(params):
    out = run(params, vx=np.array([20.0, -20.0, 0.0, 0.3]))
    e = params["ROLLING_RESISTANCE"]
    assert out.my[0] == pytest.approx(-e * FZ)
    assert out.my[1] == pytest.approx(e * FZ)
    assert out.my[2] == 0.0
    assert -e * FZ < out.my[3] < 0.0
    spun = run(params, vx=20.0, omega=-10.0)
    assert spun.my[0] == pytest.approx(e * FZ)


def test_wheel_spin_estimate_and_given(params):
    out = run(params, kappa=0.1, vx=20.0)
    assert out.omega[0] == pytest.approx(20.0 * 1.1 / (R1 - DELTA / 3.0))
    given = run(params, kappa=0.1, vx=20.0, omega=50.0)
    assert given.omega[0] == 50.0


def test_backward_travel_flips_aligning_part(params):
    fwd = run(params, alpha=0.03, vx=10.0)
    back = run(params, alpha=0.03, vx=-10.0)
    assert back.fy[0] == pytest.approx(fwd.fy[0])
    assert back.mz[0] == pytest.approx(-fwd.mz[0])
    assert back.trail[0] == pytest.approx(-fwd.trail[0])


def test_contact_length_options_and_drum(params):
    chord = run(params, alpha=0.01, contact_length="chord")
    assert chord.contact_length[0] == pytest.approx(2 * np.sqrt(2 * R1 * DELTA - DELTA**2))
    drum = run(params, alpha=0.01, curvature=1.0 / 0.8534)
    flat = run(params, alpha=0.01)
    ratio = drum.contact_length[0] / flat.contact_length[0]
    assert ratio == pytest.approx(0.8543, abs=5e-5)  # rigs.md §2, 1.707 m drum
    inside = run(params, alpha=0.01, curvature=-1.0 / 1.9)
    assert inside.contact_length[0] / flat.contact_length[0] == pytest.approx(1.0952, abs=5e-5)
    with pytest.raises(InputError, match="curvature"):
        run(params, curvature=-1.0 / 0.2)


def test_zero_and_negative_load_give_zero_forces(params):
    out = run(params, fz=np.array([0.0, -500.0]), kappa=0.1, alpha=0.1, gamma=0.05)
    for name in ("fx", "fy", "fz", "mx", "my", "mz", "kxk", "kya", "contact_length"):
        np.testing.assert_array_equal(out[name], 0.0)
    np.testing.assert_array_equal(out.rl, R1)
    assert all(np.all(np.isfinite(v)) for v in out.values())


def test_bad_inputs_and_parameters(params):
    with pytest.raises(InputError, match="non-finite"):
        as_inputs(fz=4000.0, alpha=np.nan)
    with pytest.raises(ParameterError, match="outside its bounds"):
        GIM.spec.make({"UNLOADED_RADIUS": 5.0})
    with pytest.raises(ParameterError, match="UMIN"):
        run(GIM.spec.make({"UMIN": 1.2, "UMAX": 1.0}))
    with pytest.raises(ParameterError, match="CARCASS_RADIUS"):
        run(GIM.spec.make({"CARCASS_RADIUS": 0.4}))
    with pytest.raises(InputError, match="camber_mode"):
        run(params, camber_mode="exact")


def test_vertical_model_for_position_control():
    h = np.array([0.30, 0.316, 0.33])
    d = deflection_from_height(h, 0.0, R1, R2)
    np.testing.assert_allclose(d, [0.016, 0.0, -0.014], atol=1e-15)
    fz = normal_force(d, np.array([0.1, 0.1, 0.1]), KZ, 300.0)
    assert fz[0] == pytest.approx(KZ * 0.016 + 300.0 * 0.1)
    assert fz[1] == 0.0 and fz[2] == 0.0
    ramped = normal_force(np.array([0.5e-3]), np.array([0.1]), KZ, 300.0)
    assert KZ * 0.5e-3 < ramped[0] < KZ * 0.5e-3 + 30.0
    leaning = deflection_from_height(np.array([0.30]), np.radians(5.0), R1, R2)
    assert leaning[0] == pytest.approx(R2 + (R1 - R2) * np.cos(np.radians(5.0)) - 0.30)


def test_registry_and_protocol():
    model = models.get("gim")
    assert model is GIM
    assert isinstance(model, TyreModel)
    assert model.variant == "tyrefit-gim-v1"
    assert model.traits.file_format == "tir" and model.traits.tir_format == "UATIRE"
    assert model.spec["R2"].name == "CARCASS_RADIUS"
    assert len(model.spec.groups["stiffness"]) == 3
    assert model.default_params()["CALPHA"] == 6.0e4


def test_tir_round_trip_lossless(tmp_path):
    """Gim .tir written by tyrefit reads back identically (tyrefit.io.property_files)."""
    from tyrefit.io.property_files import read_property_file, write_property_file

    params = GIM.spec.make({"CSLIP": 91234.5678901, "UMIN": 0.6123456789, "CGAMMA": 0.0})
    path = write_property_file(tmp_path / "gim.tir", GIM, params)
    model, back = read_property_file(path)
    assert model is GIM
    assert back.to_dict() == params.to_dict()
    path2 = write_property_file(tmp_path / "gim2.tir", GIM, back)
    _, again = read_property_file(path2)
    assert again.to_dict() == params.to_dict()


def test_bundled_truck_file(bundled_tyres):
    import tyrefit

    tyre = tyrefit.load(bundled_tyres / "gim_truck_315_80R22_5.tir")
    assert tyre.model is GIM
    assert tyre.params["FNOMIN"] == 35000.0
    out = tyre.evaluate(alpha=1e-5)
    assert out.fz[0] == 35000.0
    assert out.fy[0] / 1e-5 == pytest.approx(-198180.0, rel=1e-3)

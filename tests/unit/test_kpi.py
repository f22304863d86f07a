"""Tyre characteristics (``tyrefit.kpi``) against closed forms and the models' own outputs."""

from __future__ import annotations

import math

import numpy as np
import pytest

import tyrefit
from tyrefit.errors import TyrefitError
from tyrefit.kpi import FIGURE_KEYS, characteristics, load_warnings, resolve_loads
from tyrefit.tyre import Tyre


def _rows(tyre, spec=None):
    return characteristics(tyre, resolve_loads(tyre, spec))


@pytest.mark.parametrize("scale", [1.0, 0.7])
def test_brush_cornering_stiffness_and_trail_match_the_closed_forms(scale):
    tyre = tyrefit.load("brush").with_params(CONTACT_LENGTH_SCALE=scale, CALPHA=5.0e4)
    params = tyre.params
    for row in _rows(tyre, "2,6 kN"):
        # half-length of the parabolic patch from the deflection: a = s sqrt(2 R0 Fz/k_z)
        a = scale * math.sqrt(2.0 * params["UNLOADED_RADIUS"] * row["fz_n"]
                              / params["VERTICAL_STIFFNESS"])
        c_p = params["CALPHA"] / (2.0 * a * a)  # tread stiffness per length [N/m^2]
        assert row["cornering_stiffness_n_per_rad"] == pytest.approx(2.0 * c_p * a * a,
                                                                     rel=0.01)
        assert row["pneumatic_trail_m"] == pytest.approx(a / 3.0, rel=0.01)
        assert row["cornering_stiffness_per_load_per_deg"] == pytest.approx(
            row["cornering_stiffness_n_per_rad"] / row["fz_n"] * math.pi / 180.0)
        assert row["vertical_stiffness_n_per_m"] == pytest.approx(
            params["VERTICAL_STIFFNESS"], rel=1e-6)
        assert row["rolling_resistance_coefficient"] == pytest.approx(
            params["ROLLING_RESISTANCE"] / row["loaded_radius_m"], rel=1e-6)
        assert row["residual_aligning_moment_nm"] == 0.0
        assert row["peak_mu_y"] == pytest.approx(params["MU"], rel=1e-9)
        # parabolic brush: full sliding from tan(alpha) = 3 mu Fz / C_alpha (0.025 deg grid)
        onset = math.degrees(math.atan(3.0 * params["MU"] * row["fz_n"] / params["CALPHA"]))
        assert math.degrees(row["slip_angle_at_peak_mu_y_rad"]) == pytest.approx(onset, abs=0.03)
        assert row["missing"] == {}


@pytest.mark.parametrize("spec", [None, "0.5,1.5 Fz0"])
def test_mf_stiffnesses_and_trail_match_the_mf_outputs(spec):
    tyre = tyrefit.load("mf61")
    for row in _rows(tyre, spec):
        out = tyre.evaluate(fz=row["fz_n"], alpha=1e-4)
        assert row["cornering_stiffness_n_per_rad"] == pytest.approx(-out.kya[0], rel=0.005)
        assert row["longitudinal_slip_stiffness_n"] == pytest.approx(out.kxk[0], rel=0.005)
        assert row["pneumatic_trail_m"] == pytest.approx(out.trail[0], rel=0.005)
        assert row["relaxation_length_y_m"] == pytest.approx(out.sigma_y[0], rel=0.01)
        assert row["camber_stiffness_n_per_rad"] > 0  # ISO-W: thrust the way the top leans
        assert 0.5 < row["peak_mu_y"] < 2.0 and 0.5 < row["peak_mu_x"] < 2.0


def test_loads_relative_absolute_and_bad():
    tyre = tyrefit.load("mf61")
    fz0 = tyre.params["FNOMIN"]
    assert resolve_loads(tyre, "0.5, 1, 1.5 Fz0") == [("FNOMIN", fz0), ("0.5 Fz0", 0.5 * fz0),
                                                      ("1.5 Fz0", 1.5 * fz0)]
    assert [f for _, f in resolve_loads(tyre, "2,4 kN")] == [fz0, 2000.0, 4000.0]
    for bad in ("0 kN", "4 deg", "many"):
        with pytest.raises(TyrefitError):
            resolve_loads(tyre, bad)
    warnings = load_warnings(tyre, resolve_loads(tyre, "4, 20, 30 kN"))
    assert len(warnings) == 2 and "20000 N" in warnings[0] and "FZMAX" in warnings[0]
    assert load_warnings(tyrefit.load("brush"), [("x", 1e5)]) == []  # no declared range


class _NoMoments(Tyre):
    """A tyre whose model gives neither mz nor rl (nor sigma_x)."""

    def evaluate(self, **kwargs):
        out = super().evaluate(**kwargs)
        return {k: v for k, v in out.items() if k not in ("mz", "rl", "sigma_x")}


def test_missing_channels_give_reasons_not_crashes():
    base = tyrefit.load("brush")
    row = _rows(_NoMoments(base.model, base.params, base.source))[0]
    for key in ("pneumatic_trail_m", "aligning_stiffness_nm_per_rad",
                "residual_aligning_moment_nm"):
        assert row[key] is None and row["missing"][key] == "the model gives no mz"
    for key in ("loaded_radius_m", "vertical_stiffness_n_per_m",
                "rolling_resistance_coefficient"):
        assert row[key] is None and "gives no rl" in row["missing"][key]
    assert row["relaxation_length_x_m"] is None
    assert row["cornering_stiffness_n_per_rad"] == pytest.approx(6.0e4, rel=0.01)
    assert set(row["missing"]) | {k for k in FIGURE_KEYS if row[k] is not None} \
        == set(FIGURE_KEYS)


def test_every_model_gives_finite_figures_and_the_same_tyre_the_same_rows():
    for name in tyrefit.models.available():
        tyre = tyrefit.load(name)
        rows = _rows(tyre, "0.7 Fz0")
        assert len(rows) == 2 and all(r["missing"] == {} for r in rows), name
        assert all(np.isfinite(r[k]) for r in rows for k in FIGURE_KEYS), name
        assert rows[0]["cornering_stiffness_n_per_rad"] > 0, name
        assert _rows(tyrefit.load(name), "0.7 Fz0") == rows

"""Channel-selective evaluation (``outputs=``) and the per-parameter-set coefficient cache."""

from __future__ import annotations

import numpy as np
import pytest

import tyrefit
from tyrefit import models
from tyrefit.core import as_inputs
from tyrefit.errors import InputError
from tyrefit.models.mf import OUTPUTS
from tyrefit.models.mf import core as mf_core
from tyrefit.models.mf import model as mf_model

GROUPS = [("fy",), ("fx",), ("mz",), ("mx",), ("my",), ("fx", "fy"), ("fy", "mz"),
          ("kya_inst",), ("sigma_x", "sigma_y"), ("re", "omega"), ("rl",),
          ("contact_length",), ("muy", "kya"), ("mux", "kxk"), ("alpha", "fz")]
OPTIONS = [{}, {"turn_slip": True}, {"alpha_star": True}, {"limits": False}]


def _grid(params, n=300, seed=3):
    """Points with clipping, low speed, reversed travel, zero load and turn slip."""
    rng = np.random.default_rng(seed)
    fz = rng.uniform(-0.1, 2.5, n) * params["FNOMIN"]
    fz[::17] = 0.0
    vx = rng.uniform(-5.0, 40.0, n)
    vx[::23] = 0.0
    return as_inputs(fz=fz, kappa=rng.uniform(-1.2, 1.2, n), alpha=rng.uniform(-0.6, 0.6, n),
                     gamma=rng.uniform(-0.2, 0.2, n), phit=rng.uniform(-0.2, 0.2, n), vx=vx,
                     p=rng.uniform(0.7, 1.3, n) * params["INFLPRES"])


def _same(a: np.ndarray, b: np.ndarray) -> bool:
    return a.shape == b.shape and np.array_equal(a, b, equal_nan=True)


@pytest.mark.parametrize("name", ["mf52", "mf61", "mf62"])
@pytest.mark.parametrize("options", OPTIONS, ids=["default", "turn_slip", "alpha_star",
                                                  "no_limits"])
def test_selected_outputs_equal_the_full_evaluation_bit_for_bit(name, options):
    tyre = tyrefit.load(name)
    inputs = _grid(tyre.params)
    full = tyre.model.evaluate(inputs, tyre.params, **options)
    for group in [*GROUPS, *((o,) for o in OUTPUTS)]:
        part = tyre.model.evaluate(inputs, tyre.params, outputs=group, **options)
        assert list(part) == list(group)
        for channel in group:
            assert _same(part[channel], full[channel]), (name, group, channel)
        for mask, value in part.diagnostics["clipped"].items():
            assert _same(value, full.diagnostics["clipped"][mask])


def test_selected_outputs_in_chunks(monkeypatch):
    tyre = tyrefit.load("mf61")
    inputs = _grid(tyre.params, n=1000)
    full = tyre.model.evaluate(inputs, tyre.params)
    monkeypatch.setattr(mf_model, "CHUNK", 128)
    for group in (("fy",), ("mz", "alpha"), ("rl", "omega")):
        part = tyre.model.evaluate(inputs, tyre.params, outputs=group)
        assert list(part) == list(group)
        for channel in group:
            assert _same(part[channel], full[channel]), channel


def test_pure_lateral_force_skips_the_longitudinal_force_and_the_radii(monkeypatch):
    tyre = tyrefit.load("mf61")
    called = []
    for function in ("longitudinal_pure", "rolling_radius", "loaded_radius_61",
                     "aligning_factors", "relaxation", "contact_patch"):
        original = getattr(mf_core, function)

        def spy(*args, _name=function, _original=original, **kwargs):
            called.append(_name)
            return _original(*args, **kwargs)

        monkeypatch.setattr(mf_core, function, spy)
    out = tyre.model.evaluate(_grid(tyre.params), tyre.params, outputs=("fy",))
    assert called == []
    assert "omega_converged" not in out.diagnostics
    tyre.model.evaluate(_grid(tyre.params), tyre.params, outputs=("mz",))
    assert called == ["longitudinal_pure", "aligning_factors"]


def test_tyre_evaluate_passes_outputs_and_unknown_names_are_errors():
    tyre = tyrefit.load("mf61")
    out = tyre.evaluate(alpha=[-0.1, 0.1], outputs=("fy", "mz"))
    assert list(out) == ["fy", "mz"]
    np.testing.assert_array_equal(out["fy"], tyre.evaluate(alpha=[-0.1, 0.1])["fy"])
    with pytest.raises(InputError, match="did you mean 'fy'"):
        tyre.evaluate(alpha=0.1, outputs=("fyy",))


@pytest.mark.parametrize("name", [n for n in models.available() if not n.startswith("mf")])
def test_every_model_accepts_outputs(name):
    tyre = tyrefit.load(name)
    inputs = tyre.inputs(alpha=np.radians([-4.0, 1.0, 6.0]), kappa=[0.0, 0.05, -0.1])
    full = tyre.model.evaluate(inputs, tyre.params)
    part = tyre.model.evaluate(inputs, tyre.params, outputs=("fy", "mz"))
    assert list(part) == ["fy", "mz"]
    np.testing.assert_array_equal(part["fy"], full["fy"])
    np.testing.assert_array_equal(part["mz"], full["mz"])
    with pytest.raises(InputError, match="no output"):
        tyre.model.evaluate(inputs, tyre.params, outputs=("fq",))


def test_coefficients_are_built_once_per_parameter_set():
    tyre = tyrefit.load("mf61")
    spec = tyre.model.spec
    first = mf_model.coefficients(tyre.params, spec)
    assert mf_model.coefficients(tyre.params, spec) is first
    changed = tyre.params.with_values(PKY1=-20.0)
    other = mf_model.coefficients(changed, spec)
    assert other is not first and other.PKY1 == -20.0 and tyre.params["PKY1"] == first.PKY1
    equal_copy = tyre.params.with_values()  # equal values, another set: its own entry
    assert mf_model.coefficients(equal_copy, spec) is not first
    assert mf_model.coefficients(equal_copy, spec).PKY1 == first.PKY1


def _perturbed(params, name):
    value = params[name]
    return value + (1e-3 * abs(value) if value != 0.0 else 1e-3)


@pytest.mark.parametrize("name", ["mf52", "mf61", "mf62"])
@pytest.mark.parametrize("options", [{}, {"turn_slip": True}], ids=["default", "turn_slip"])
def test_parameters_per_point_equal_one_set_per_point(name, options):
    """Every coefficient that may vary per point: half the points at the set's value,
    half at a changed one, against two evaluations with one value each."""
    tyre = tyrefit.load(name)
    model, params = tyre.model, tyre.params
    inputs = _grid(params, n=40)
    base = model.evaluate(inputs, params, **options)
    half = np.arange(len(inputs)) >= 20
    assert model.per_point_parameters() <= set(model.spec)
    assert "FNOMIN" not in model.per_point_parameters()
    for parameter in sorted(model.per_point_parameters()):
        moved = _perturbed(params, parameter)
        try:
            other = params.with_values(**{parameter: moved})
        except tyrefit.errors.ParameterError:
            continue  # (a changed value outside the bounds)
        single = model.evaluate(inputs, other, **options)
        values = np.where(half, moved, params[parameter])
        both = model.evaluate_varied(inputs, params, {parameter: values}, **options)
        assert np.all(np.isfinite(values))
        for channel in OUTPUTS:
            expected = np.where(half, single[channel], base[channel])
            np.testing.assert_allclose(both[channel], expected, rtol=1e-12, atol=1e-12,
                                       err_msg=f"{parameter}: {channel}")


def test_varied_parameters_in_chunks_and_checked(monkeypatch):
    tyre = tyrefit.load("mf61")
    inputs = _grid(tyre.params, n=500)
    values = np.linspace(-40.0, -20.0, 500)
    whole = tyre.model.evaluate_varied(inputs, tyre.params, {"PKY1": values}, outputs=("fy",))
    monkeypatch.setattr(mf_model, "CHUNK", 64)
    chunks = tyre.model.evaluate_varied(inputs, tyre.params, {"PKY1": values},
                                        outputs=("fy",))
    np.testing.assert_array_equal(chunks["fy"], whole["fy"])
    one = tyre.model.evaluate(inputs.take(np.array([7])),
                              tyre.params.with_values(PKY1=values[7]), outputs=("fy",))
    np.testing.assert_allclose(whole["fy"][7], one["fy"][0], rtol=1e-13)
    with pytest.raises(InputError, match="cannot vary per point"):
        tyre.model.evaluate_varied(inputs, tyre.params, {"FNOMIN": np.full(500, 3000.0)})
    with pytest.raises(InputError, match="values for 500 points"):
        tyre.model.evaluate_varied(inputs, tyre.params, {"PKY1": values[:10]})
    assert values.flags.writeable  # the caller's array is not touched


def test_limit_checks_of_the_same_inputs_are_kept_per_limits():
    tyre = tyrefit.load("mf61")
    inputs = _grid(tyre.params, n=50)
    first = tyre.model.evaluate(inputs, tyre.params, outputs=("fy", "alpha"))
    again = tyre.model.evaluate(inputs, tyre.params, outputs=("fy", "alpha"))
    assert np.array_equal(first["fy"], again["fy"])
    assert not again["alpha"].flags.writeable  # kept arrays cannot be changed
    narrow = tyre.params.with_values(ALPMAX=0.1)  # other limits: checked anew
    clipped = tyre.model.evaluate(inputs, narrow, outputs=("fy",))
    above = inputs.alpha > 0.1
    assert above.any()
    # (points slower than VXLOW have their slip angle scaled down before the check)
    assert clipped.diagnostics["clipped"]["alpha"].sum() >= 0.8 * above.sum()
    assert not first.diagnostics["clipped"]["alpha"].any()
    fresh = tyre.model.evaluate(as_inputs(**inputs.as_dict()), narrow, outputs=("fy",))
    np.testing.assert_array_equal(fresh["fy"], clipped["fy"])
    assert not np.array_equal(fresh["fy"], first["fy"])


GROUPS_OF_PARAMETERS = [("PKY1", "PDY1"), ("QBZ1", "QDZ6", "SSZ1"), ("RBX1", "RCX1"),
                        ("RBY1", "RVY5"), ("QSX1", "QSX4"), ("QSY1", "QSY7"),
                        ("Q_FZ2", "Q_RE0", "BREFF"), ("PCFX1", "PCFY1"), ("LMUY",),
                        ("PDXP1", "QDTP1")]


@pytest.mark.parametrize("name", ["mf52", "mf61", "mf62"])
@pytest.mark.parametrize("options", [{}, {"turn_slip": True}], ids=["default", "turn_slip"])
def test_parameter_sets_in_one_call_equal_the_points_repeated(name, options):
    tyre = tyrefit.load(name)
    model, params = tyre.model, tyre.params
    inputs = _grid(params, n=30)
    allowed = model.per_point_parameters()
    for group in GROUPS_OF_PARAMETERS:
        group = [g for g in group if g in allowed]
        varied = {g: params[g] * np.array([1.0, 1.001, 0.999]) + np.array([0.0, 1e-4, 0.0])
                  for g in group}
        sets = model.evaluate_sets(inputs, params, varied, **options)
        repeated = model.evaluate_varied(inputs.take(np.tile(np.arange(30), 3)), params,
                                         {g: np.repeat(v, 30) for g, v in varied.items()},
                                         **options)
        assert list(sets) == list(repeated)
        for channel in OUTPUTS:
            assert _same(sets[channel], repeated[channel]), (group, channel)
        for mask, value in repeated.diagnostics["clipped"].items():
            assert _same(sets.diagnostics["clipped"][mask], value)
        part = model.evaluate_sets(inputs, params, varied, outputs=("mz", "fy"), **options)
        assert _same(part["mz"], sets["mz"]) and _same(part["fy"], sets["fy"])


def test_parameter_sets_of_large_inputs(monkeypatch):
    tyre = tyrefit.load("mf61")
    inputs = _grid(tyre.params, n=200)
    varied = {"QDZ1": tyre.params["QDZ1"] * np.array([1.0, 1.01])}
    small = tyre.model.evaluate_sets(inputs, tyre.params, varied, outputs=("mz",))
    monkeypatch.setattr(mf_model, "CHUNK", 64)  # (limit checks not kept above a chunk)
    large = tyre.model.evaluate_sets(inputs, tyre.params, varied, outputs=("mz",))
    np.testing.assert_array_equal(large["mz"], small["mz"])
    assert not np.array_equal(small["mz"][:200], small["mz"][200:])

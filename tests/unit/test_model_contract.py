"""The contract every registered model must satisfy (ARCHITECTURE.md, "Core abstractions").

Parametrised over ``tyrefit.models.available()``: adding a model runs these checks, its
traits included (complete, consistent with the spec, files and plan that exist).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import tyrefit
from tyrefit import models
from tyrefit.core import FILE_FORMATS, Finding, ModelTraits, TyreInputs, TyreModel, TyreOutputs
from tyrefit.fit.plan import default_plan, for_model
from tyrefit.fit.starts import recipe_for
from tyrefit.resources import tyres_dir

REQUIRED_OUTPUTS = ("fx", "fy", "fz", "mx", "my", "mz", "rl", "re", "sigma_x", "sigma_y")


@pytest.fixture(params=models.available())
def tyre(request) -> tyrefit.Tyre:
    return tyrefit.load(request.param)


def _grid(tyre: tyrefit.Tyre) -> dict[str, np.ndarray]:
    fz0 = tyre.neutral_inputs().get("fz", 4000.0)
    fz, kappa, alpha, gamma = np.meshgrid(
        fz0 * np.array([0.25, 0.5, 1.0, 1.5]),
        np.linspace(-0.6, 0.6, 7),
        np.radians(np.linspace(-14, 14, 9)),
        np.radians([-4.0, 0.0, 4.0]),
        indexing="ij",
    )
    return {"fz": fz.ravel(), "kappa": kappa.ravel(), "alpha": alpha.ravel(),
            "gamma": gamma.ravel()}


def test_protocol(tyre):
    model = tyre.model
    assert isinstance(model, TyreModel)
    assert model.name in models.available()
    assert model.title and isinstance(model.references, tuple)
    assert len(model.spec) > 0


def test_outputs_shapes_and_finite(tyre):
    out = tyre.evaluate(**_grid(tyre))
    assert isinstance(out, TyreOutputs)
    n = _grid(tyre)["fz"].size
    for name in REQUIRED_OUTPUTS:
        assert name in out, f"{tyre.name} lacks output {name}"
    for name, values in out.items():
        assert values.shape == (n,), f"{name} has shape {values.shape}"
        assert values.dtype == np.float64
        assert np.all(np.isfinite(values)), f"{tyre.name}: non-finite {name}"


def test_broadcasting(tyre):
    alpha = np.radians(np.linspace(-10, 10, 5))
    fz0 = tyre.neutral_inputs().get("fz", 4000.0)
    out = tyre.evaluate(fz=np.array([[0.5 * fz0], [fz0]]), alpha=alpha)
    assert out.fy.shape == (10,)
    ref = tyre.evaluate(fz=fz0, alpha=alpha)
    np.testing.assert_allclose(out.fy[5:], ref.fy, rtol=1e-12, atol=1e-9)


def test_scalar_matches_batch(tyre):
    grid = _grid(tyre)
    idx = np.linspace(0, grid["fz"].size - 1, 12).astype(int)
    batch = tyre.evaluate(**{k: v[idx] for k, v in grid.items()})
    for j, i in enumerate(idx):
        single = tyre.evaluate(**{k: v[i] for k, v in grid.items()})
        for name in ("fx", "fy", "mz", "mx", "my"):
            np.testing.assert_allclose(single[name], batch[name][j], rtol=1e-9, atol=1e-9,
                                       err_msg=f"{tyre.name} {name} point {i}")


def test_inputs_not_mutated(tyre):
    inputs = tyre.inputs(**_grid(tyre))
    before = {k: v.copy() for k, v in inputs.as_dict().items()}
    tyre.evaluate_inputs(inputs)
    for k, v in inputs.as_dict().items():
        np.testing.assert_array_equal(v, before[k], err_msg=k)


def test_zero_load_gives_zero_force(tyre):
    alpha = np.radians(np.linspace(-10, 10, 5))
    out = tyre.evaluate(fz=0.0, alpha=alpha, kappa=0.05, gamma=0.02)
    for name in ("fx", "fy", "mz", "mx", "my"):
        np.testing.assert_allclose(out[name], 0.0, atol=1e-9, err_msg=name)


def test_odd_symmetry_without_asymmetry_terms(tyre):
    params = tyre.params
    zero = {n: 0.0 for n in tyre.model.traits.asymmetry if n in params}
    sym = tyre.with_params(**zero)
    alpha = np.radians(np.linspace(0.5, 12, 8))
    pos = sym.evaluate(alpha=alpha)
    neg = sym.evaluate(alpha=-alpha)
    scale = np.max(np.abs(pos.fy))
    np.testing.assert_allclose(neg.fy, -pos.fy, atol=1e-9 * scale)
    kappa = np.linspace(0.01, 0.3, 8)
    pos = sym.evaluate(kappa=kappa)
    neg = sym.evaluate(kappa=-kappa)
    assert np.all(np.sign(pos.fx) == 1) and np.all(np.sign(neg.fx) == -1)


def test_inputs_dataclass_is_float64(tyre):
    inputs = tyre.inputs(fz=1000, alpha=[0.0, 0.1])
    assert isinstance(inputs, TyreInputs)
    assert all(v.dtype == np.float64 and v.shape == (2,) for v in inputs.as_dict().values())


# ------------------------------------------------------------------ traits


def test_traits_are_the_models(tyre):
    model, traits = tyre.model, tyre.model.traits
    assert isinstance(traits, ModelTraits)
    assert (traits.name, traits.title, traits.references) == (
        model.name, model.title, model.references)
    assert traits.spec is model.spec
    assert traits.family and isinstance(traits.family, str)
    assert traits.variant is None or (isinstance(traits.variant, str) and traits.variant)
    assert isinstance(traits.uses_curvature, bool)
    assert isinstance(traits.free_rolling_reference, bool)


def test_traits_name_parameters_of_the_spec(tyre):
    traits = tyre.model.traits
    spec = traits.spec
    assert traits.friction, f"{traits.name}: no friction parameters"
    assert set(traits.friction) <= set(spec), traits.friction
    assert set(traits.asymmetry) <= set(spec), traits.asymmetry
    for channel, pair in traits.valid_ranges.items():
        assert channel in TyreInputs.__dataclass_fields__, channel
        assert len(pair) == 2 and set(pair) <= set(spec), (channel, pair)


def test_start_recipe_names_parameters_of_the_spec(tyre):
    model = tyre.model
    recipe = recipe_for(model)
    spec = set(model.spec)
    for key in model.traits.start:
        if key in ("template", "limit_ranges"):
            continue
        value = getattr(recipe, key)
        names = value if isinstance(value, tuple) else (value,)
        assert set(names) <= spec, f"{model.name}: start {key} names {names}"
    assert {recipe.load, recipe.radius, *recipe.required} <= spec
    if recipe.template is not None:
        assert (tyres_dir() / recipe.template).is_file(), recipe.template
        assert tyrefit.load(tyres_dir() / recipe.template).model.traits.family == \
            model.traits.family


def test_traits_files_exist_and_are_this_model(tyre):
    traits = tyre.model.traits
    if traits.default_file is not None:
        path = tyres_dir() / traits.default_file
        assert path.is_file(), path
        assert tyrefit.load(path).model is tyre.model


def test_plan_names_parameters_of_the_model(tyre):
    model = tyre.model
    if model.traits.plan is None:
        pytest.skip(f"{model.name} has no built-in plan")
    plan = for_model(model, default_plan(model.name))
    assert plan.stages
    for stage in plan.stages:
        names = {*stage.vary, *stage.start, *stage.bounds,
                 *(n for pair in stage.ordered for n in pair)}
        assert names <= set(model.spec), (stage.name, sorted(names - set(model.spec)))


def test_file_formats_write_and_read_back(tyre, tmp_path: Path):
    traits = tyre.model.traits
    assert traits.file_format in FILE_FORMATS
    assert bool(traits.tir_formats) == (traits.file_format == "tir")
    path = tyre.save(tmp_path / f"own.{traits.file_format}")
    assert tyrefit.load(path).model is tyre.model
    for dialect in traits.tir_formats:
        path = tyre.save(tmp_path / f"{dialect}.tir", dialect=dialect)
        assert tyrefit.load(path).model is tyre.model, dialect


def test_checks_give_findings(tyre):
    checks = tyre.model.traits.checks
    if checks is None:
        pytest.skip(f"{tyre.model.name} declares no checks")
    found = list(checks(tyre.params))
    assert all(isinstance(f, Finding) for f in found)
    assert not [f for f in found if f.severity == "error"], found

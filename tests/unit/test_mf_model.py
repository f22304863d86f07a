"""Magic Formula model objects: protocol, registry, options, chunks, inputs untouched."""

from __future__ import annotations

import numpy as np
import pytest

import tyrefit
from tyrefit import models
from tyrefit.core import TyreModel, as_inputs
from tyrefit.errors import InputError
from tyrefit.models.mf import MF52, MF61, MF62, OUTPUTS, trig
from tyrefit.models.mf import model as mf_model

GLOSSARY_OUTPUTS = ["fx", "fy", "fz", "mx", "my", "mz", "kappa", "alpha", "gamma", "phit",
                    "vx", "p", "re", "rho", "contact_length", "trail", "mux", "muy", "omega",
                    "rl", "contact_width", "mzr", "cx", "cy", "cz", "kya", "sigma_x",
                    "sigma_y", "kya_inst", "kxk"]


@pytest.fixture(scope="module")
def tyre():
    return tyrefit.load("mf61")


def _grid(params, n=200, seed=1):
    rng = np.random.default_rng(seed)
    return as_inputs(fz=rng.uniform(0.2, 2.0, n) * params["FNOMIN"],
                     kappa=rng.uniform(-0.4, 0.4, n), alpha=rng.uniform(-0.3, 0.3, n),
                     gamma=rng.uniform(-0.08, 0.08, n), phit=rng.uniform(-0.1, 0.1, n),
                     vx=rng.uniform(0.5, 40.0, n), p=params["INFLPRES"])


def test_models_in_registry_satisfy_protocol():
    for name, model, version in (("mf52", MF52, "52"), ("mf61", MF61, "61"),
                                 ("mf62", MF62, "62")):
        assert models.get(name) is model
        assert isinstance(model, TyreModel)
        assert model.name == name and model.version == version
        assert model.traits.file_format == "tir" and model.references
        assert set(model.options) == {"turn_slip", "alpha_star", "limits"}
        assert model.options["limits"].default is True
        assert model.options["turn_slip"].default is False
        assert model.options["alpha_star"].default is False


@pytest.mark.parametrize("name", ["mf52", "mf61", "mf62"])
def test_default_tyres_load_and_evaluate(name):
    tyre = tyrefit.load(name)
    assert tyre.model.name == name
    out = tyre.evaluate(alpha=[-0.05, 0.0, 0.05])
    assert list(out) == GLOSSARY_OUTPUTS == list(OUTPUTS)
    assert all(np.isfinite(v).all() for v in out.values())
    neutral = tyre.neutral_inputs()
    assert neutral == {"fz": tyre.params["FNOMIN"], "vx": tyre.params["LONGVL"],
                       "p": tyre.params["INFLPRES"]}
    np.testing.assert_array_equal(out["fz"], tyre.params["FNOMIN"])


def test_options_are_validated(tyre):
    with pytest.raises(InputError, match="has no option 'turnslip'"):
        tyre.evaluate(alpha=0.1, turnslip=True)
    with pytest.raises(InputError, match="must be one of"):
        tyre.evaluate(alpha=0.1, limits="yes")
    inputs = tyre.inputs(alpha=0.1)
    with pytest.raises(InputError, match="has no option"):
        tyre.model.evaluate(inputs, tyre.params, alpha_stars=True)


def test_inputs_are_not_mutated(tyre):
    inputs = _grid(tyre.params)
    inputs = inputs.replace(fz=np.where(np.arange(len(inputs)) % 7 == 0, -50.0, inputs.fz),
                            vx=np.where(np.arange(len(inputs)) % 5 == 0, 0.3, inputs.vx))
    before = {k: v.copy() for k, v in inputs.as_dict().items()}
    for options in ({}, {"turn_slip": True, "alpha_star": True}, {"limits": False}):
        out = tyre.model.evaluate(inputs, tyre.params, **options)
        for key, value in before.items():
            np.testing.assert_array_equal(getattr(inputs, key), value, err_msg=key)
        arrays = inputs.as_dict().values()
        for name, value in out.items():  # outputs that are inputs are read-only views
            if any(np.may_share_memory(value, a) for a in arrays):
                assert not value.flags.writeable, name
        with pytest.raises(ValueError):
            out["vx"][0] = 1.0


def test_chunked_evaluation_equals_one_call(tyre, monkeypatch):
    inputs = _grid(tyre.params, n=1000)
    whole = tyre.model.evaluate(inputs, tyre.params, turn_slip=True)
    monkeypatch.setattr(mf_model, "CHUNK", 128)
    chunks = tyre.model.evaluate(inputs, tyre.params, turn_slip=True)
    for name in OUTPUTS:
        np.testing.assert_array_equal(chunks[name], whole[name], err_msg=name)
    for name, mask in whole.diagnostics["clipped"].items():
        np.testing.assert_array_equal(chunks.diagnostics["clipped"][name], mask)
    for name in ("low_speed", "omega_converged", "rl_converged"):
        np.testing.assert_array_equal(chunks.diagnostics[name], whole.diagnostics[name])


def test_scalar_and_batch_agree(tyre):
    inputs = _grid(tyre.params, n=20)
    batch = tyre.model.evaluate(inputs, tyre.params)
    for i in (0, 7, 19):
        one = tyre.model.evaluate(inputs.take(np.array([i])), tyre.params)
        for name in OUTPUTS:
            np.testing.assert_allclose(one[name], batch[name][i], rtol=1e-13, atol=1e-12,
                                       err_msg=name)


def test_pure_slip_coefficients_match_the_model(tyre):
    fz = np.array([2000.0, 6752.0, 9000.0])
    coeffs = tyre.model.pure_slip_coefficients(tyre.params, fz)
    out = tyre.evaluate(fz=fz, limits=False)
    np.testing.assert_allclose(coeffs["Kya"], out["kya"], rtol=1e-14)
    np.testing.assert_allclose(coeffs["Kxk"], out["kxk"], rtol=1e-14)
    np.testing.assert_allclose(coeffs["By"] * coeffs["Cy"] * coeffs["Dy"], coeffs["Kya"],
                               rtol=1e-9)
    np.testing.assert_allclose(coeffs["Bx"] * coeffs["Cx"] * coeffs["Dx"], coeffs["Kxk"],
                               rtol=1e-9)
    np.testing.assert_allclose(coeffs["mux"], out["mux"], rtol=1e-14)
    assert set(coeffs) == {"Bx", "Cx", "Dx", "Ex", "SHx", "SVx", "mux", "Kxk", "By", "Cy",
                           "Dy", "Ey", "SHy", "SVy", "muy", "Kya", "Kyg0"}


def test_half_angle_sine_and_cosine():
    x = np.linspace(-2 * np.pi, 2 * np.pi, 200_001)
    np.testing.assert_allclose(trig.sin(x), np.sin(x), rtol=0, atol=2.3e-16)
    np.testing.assert_allclose(trig.cos(x), np.cos(x), rtol=0, atol=2.3e-16)

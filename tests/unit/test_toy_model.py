"""A model added with one definition and one registry call runs sweep, fit and report.

The toy tyre below is defined only here: a linear brush-like model whose forces saturate
at the friction limit (``tanh``), with three fitted parameters (``KX``, ``KY``, ``MU``).
Its traits name a fit plan written to the test's folder; nothing else in tyrefit knows
about it (ARCHITECTURE.md: adding a model is its file, its traits and plan, and one
registry line).
"""

from __future__ import annotations

import json
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from click.testing import CliRunner

from tyrefit import models
from tyrefit.cli.main import cli
from tyrefit.core import FromTraits, ModelTraits, TyreInputs, TyreOutputs, select_outputs
from tyrefit.params import Param, ParameterSet, ParameterSpec
from tyrefit.tyre import Tyre

SPEC = ParameterSpec([
    Param("FNOMIN", 3000.0, "N", (1.0, 1e5)),
    Param("UNLOADED_RADIUS", 0.3, "m", (0.1, 2.0)),
    Param("VERTICAL_STIFFNESS", 2.0e5, "N/m", (1e3, 1e7)),
    Param("KX", 6.0e4, "N", (1e2, 1e7), doc="slip stiffness at FNOMIN"),
    Param("KY", 5.0e4, "N/rad", (1e2, 1e7), doc="cornering stiffness at FNOMIN"),
    Param("MU", 1.0, "-", (0.05, 5.0), doc="friction coefficient"),
    Param("RELAX", 0.3, "m", (0.0, 5.0), doc="relaxation length"),
])

PLAN = """
[plan]
model = "toy"

[[stage]]
name = "fy0"
title = "cornering stiffness and friction"
channels = ["fy"]
vary = ["KY", "MU"]
select = { classes = ["alpha_sweep"] }
primary = true

[[stage]]
name = "fx0"
title = "slip stiffness"
channels = ["fx"]
vary = ["KX"]
select = { classes = ["kappa_sweep"] }
optional = true
"""


@dataclass(frozen=True, eq=False)
class ToyTyre(FromTraits):
    """Linear stiffnesses proportional to the load, saturating at ``MU fz``; ISO-W, SI."""

    traits: ModelTraits
    options: dict = field(default_factory=dict)

    def neutral_inputs(self, params: ParameterSet) -> dict[str, float]:
        return {"fz": params["FNOMIN"], "vx": 16.7}

    def evaluate(self, inputs: TyreInputs, params: ParameterSet,
                 outputs: Sequence[str] | None = None, **options: Any) -> TyreOutputs:
        fz = np.maximum(inputs.fz, 0.0)
        load = fz / params["FNOMIN"]
        grip = np.maximum(params["MU"] * fz, 1e-9)
        kx, ky = params["KX"] * load, params["KY"] * load
        deflection = fz / params["VERTICAL_STIFFNESS"]
        rl = params["UNLOADED_RADIUS"] - deflection
        re = params["UNLOADED_RADIUS"] - deflection / 3.0
        omega = np.where(inputs.omega_given, inputs.omega,
                         inputs.vx * (1.0 + inputs.kappa) / re)
        zero = np.zeros(len(inputs))
        return select_outputs(TyreOutputs({
            "fx": grip * np.tanh(kx * inputs.kappa / grip),
            "fy": -grip * np.tanh(ky * inputs.alpha / grip),
            "fz": fz, "mx": zero, "my": -0.01 * fz * rl, "mz": zero, "rl": rl, "re": re,
            "omega": omega, "sigma_x": zero + params["RELAX"],
            "sigma_y": zero + params["RELAX"], "kxk": kx, "kya": -ky,
            "cz": zero + params["VERTICAL_STIFFNESS"],
        }), outputs)


@pytest.fixture
def toy(tmp_path: Path) -> Iterator[ToyTyre]:
    plan = tmp_path / "toy_plan.toml"
    plan.write_text(PLAN, encoding="utf-8")
    model = ToyTyre(ModelTraits(
        name="toy", title="toy linear brush tyre", family="toy", spec=SPEC,
        variant="toy-v1", file_format="toml", friction=("MU",),
        start={"cornering": ("KY",), "longitudinal": ("KX",), "lateral_friction": ("MU",),
               "vertical_stiffness": "VERTICAL_STIFFNESS"},
        plan=str(plan.resolve())))
    models.register(model)
    try:
        yield model
    finally:
        models.unregister("toy")
    assert "toy" not in models.available()


def _run(*args: object):
    result = CliRunner().invoke(cli, [str(a) for a in args], catch_exceptions=False)
    assert result.exit_code == 0, result.output
    return result


def test_toy_model_sweeps_fits_and_reports(toy: ToyTyre, tmp_path: Path):
    assert "variant: toy-v1" in _run("models", "show", "toy").output
    # the truth: the toy's defaults with other stiffness and friction, written as its
    # own property file (its traits say TOML)
    truth = Tyre(toy, SPEC.make({"KY": 6.5e4, "MU": 0.9}), source=None).save(
        tmp_path / "truth.toml")
    data = tmp_path / "cornering.csv"
    _run("sweep", truth, "--programme", "cornering", "--seed", "3", "-o", data, "-q")
    fitted, result_json = tmp_path / "fitted.toml", tmp_path / "fit.json"
    _run("fit", data, "--model", "toy", "--dynamics", "steady", "-o", fitted,
         "--json", result_json, "-q")
    result = json.loads(result_json.read_text(encoding="utf-8"))
    assert result["model"] == "toy" and result["success"]
    params = result["parameters"]
    assert result["plan"]["source"] == str(tmp_path / "toy_plan.toml")
    assert params["KY"] == pytest.approx(6.5e4, rel=0.03)
    assert params["MU"] == pytest.approx(0.9, rel=0.03)
    assert fitted.is_file()
    report = tmp_path / "report.html"
    _run("report", data, "--model", fitted, "--result", result_json, "-o", report, "-q")
    html = report.read_text(encoding="utf-8")
    assert "toy linear brush tyre" in html

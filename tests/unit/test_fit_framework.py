"""The generic staged fitter on a toy model (plans, freezing, metrics, reproducibility)."""

from __future__ import annotations

import json
from typing import ClassVar

import numpy as np
import pandas as pd
import pytest

from tyrefit.core import ModelTraits, TyreOutputs
from tyrefit.errors import ConfigError, FitError
from tyrefit.fit import FitPlan, Selector, Stage, fit
from tyrefit.fit.data import FitData
from tyrefit.fit.plan import load_plan, plan_from_dict
from tyrefit.params import Param, ParameterSpec

SPEC = ParameterSpec([
    Param("B", 8.0, "-", (0.1, 50.0), "fy0"),
    Param("C", 1.3, "-", (0.5, 2.5), "fy0"),
    Param("D", 1.0, "-", (0.1, 3.0), "fy0"),
    Param("G", 0.0, "-", (-5.0, 5.0), "camber"),
])


class Toy:
    """Fy = -D Fz sin(C atan(B alpha)) + G Fz gamma."""

    name = "toy"
    title = "toy lateral model"
    spec = SPEC
    references = ()
    options: ClassVar = {}

    @property
    def traits(self) -> ModelTraits:
        return ModelTraits(name=self.name, title=self.title, family="toy", spec=self.spec)

    def neutral_inputs(self, params):
        return {"fz": 4000.0}

    def evaluate(self, inputs, params):
        fy = (-params["D"] * inputs.fz * np.sin(params["C"] * np.arctan(params["B"]
              * inputs.alpha)) + params["G"] * inputs.fz * inputs.gamma)
        return TyreOutputs({"fy": fy})


TRUE = SPEC.make({"B": 10.0, "C": 1.4, "D": 1.1, "G": 0.8})


def _data(gammas=(0.0,), noise=0.0, seed=1) -> FitData:
    rng = np.random.default_rng(seed)
    rows = []
    seg = 0
    for fz in (2000.0, 4000.0, 6000.0):
        for gamma in gammas:
            alpha = np.radians(np.linspace(-12, 12, 41))
            rows.append(pd.DataFrame({"fz": fz, "alpha": alpha, "gamma": gamma,
                                      "segment": seg, "segment_class": "alpha_sweep"}))
            seg += 1
    frame = pd.concat(rows, ignore_index=True)
    from tyrefit.core import as_inputs

    fy = Toy().evaluate(as_inputs(**{k: frame[k].to_numpy() for k in ("fz", "alpha",
                                                                        "gamma")}), TRUE).fy
    frame["fy"] = fy * (1 + noise * rng.standard_normal(len(fy)))
    return FitData(frame, sources=({"path": "synthetic"},))


PLAN = FitPlan("toy", (Stage("fy0", ("fy",), ("B", "C", "D", "G"), title="pure lateral",
                             select=Selector(classes=("alpha_sweep",)),
                             requires={"gamma": ("G",)}),))


def test_recovers_parameters_and_freezes_unexcited():
    result = fit(Toy(), _data(), PLAN, SPEC.make())
    stage = result.stage("fy0")
    assert stage.status == "fitted" and result.success
    for name in ("B", "C", "D"):
        assert result.params[name] == pytest.approx(TRUE[name], rel=1e-6)
    assert "G" in stage.frozen and result.params["G"] == 0.0
    assert stage.metrics[0].nrmse_pct < 1e-6


def test_camber_data_unfreeze_camber_term_and_report():
    result = fit(Toy(), _data(gammas=(-0.05, 0.0, 0.05), noise=0.002), PLAN, SPEC.make())
    assert result.params["G"] == pytest.approx(0.8, rel=0.02)
    stage = result.stage("fy0")
    assert not stage.frozen
    assert all(p.stderr is not None and p.stderr > 0 for p in stage.varied)
    text = result.report()
    assert "[[Stage fy0: pure lateral]]" in text and "NRMSE" in text
    doc = json.loads(result.to_json())
    assert doc["schema"] == "tyrefit.fit-result/2"
    assert doc["stages"][0]["parameters"]["B"]["value"] == pytest.approx(10.0, rel=0.02)


def test_reproducible_with_seed():
    plan = FitPlan("toy", (PLAN.stages[0].with_changes(method="multistart", starts=3),))
    a = fit(Toy(), _data(noise=0.01), plan, SPEC.make(), seed=3)
    b = fit(Toy(), _data(noise=0.01), plan, SPEC.make(), seed=3)
    assert a.params == b.params


def test_missing_stage_data_is_an_error_or_skip():
    plan = FitPlan("toy", (PLAN.stages[0].with_changes(
        select=Selector(classes=("kappa_sweep",))),))
    with pytest.raises(FitError, match="no segment of class kappa_sweep"):
        fit(Toy(), _data(), plan, SPEC.make())
    optional = FitPlan("toy", (plan.stages[0].with_changes(optional=True),
                               PLAN.stages[0].with_changes(name="fy0_again")))
    result = fit(Toy(), _data(), optional, SPEC.make())
    assert result.stage("fy0").status == "skipped"
    assert "kappa_sweep" in result.stage("fy0").reason
    assert any("fy0 was skipped" in w for w in result.warnings)
    assert result.stage("fy0_again").status == "fitted"


def test_a_fit_where_every_stage_is_skipped_is_an_error():
    plan = FitPlan("toy", (PLAN.stages[0].with_changes(
        select=Selector(classes=("kappa_sweep",)), optional=True),))
    with pytest.raises(FitError, match="no stage of the plan found data to fit: fy0: no "
                       "qualifying data"):
        fit(Toy(), _data(), plan, SPEC.make())


def test_a_stage_after_a_skipped_stage_is_skipped():
    missing = PLAN.stages[0].with_changes(select=Selector(classes=("kappa_sweep",)),
                                          optional=True)
    plan = FitPlan("toy", (missing, PLAN.stages[0].with_changes(name="camber", vary=("G",),
                                                                after=("fy0",)),
                           PLAN.stages[0].with_changes(name="lateral")))
    result = fit(Toy(), _data(gammas=(-0.05, 0.05)), plan, SPEC.make())
    assert result.stage("camber").status == "skipped"
    assert result.stage("camber").reason == "builds on stage fy0, which was skipped"
    assert result.params["G"] == pytest.approx(0.8, rel=1e-6)  # from "lateral"
    assert result.stage("lateral").status == "fitted"


def test_after_must_name_an_earlier_stage(tmp_path):
    path = tmp_path / "plan.toml"
    path.write_text('[plan]\nmodel = "toy"\n[[stage]]\nname = "a"\nchannels = ["fy"]\n'
                    'vary = ["B"]\nafter = ["b"]\n[[stage]]\nname = "b"\n'
                    'channels = ["fy"]\nvary = ["C"]\n')
    with pytest.raises(ConfigError, match="after = 'b' is not an earlier stage"):
        load_plan(path)


def test_stages_chosen_by_name_are_required():
    plan = FitPlan("toy", (PLAN.stages[0].with_changes(optional=True),))
    assert not plan.only(["fy0"]).stages[0].optional


def test_start_outside_bounds_is_an_error():
    plan = FitPlan("toy", (PLAN.stages[0].with_changes(bounds={"B": (20.0, 30.0)}),))
    with pytest.raises(FitError, match="outside its bounds"):
        fit(Toy(), _data(), plan, SPEC.make())


def test_failed_convergence_is_reported():
    """A primary stage that does not converge fails the fit; a side stage that does not
    converge warns and keeps its start values."""
    for primary in (True, False):
        plan = FitPlan("toy", (PLAN.stages[0].with_changes(max_nfev=2, primary=primary),))
        start = SPEC.make()
        result = fit(Toy(), _data(noise=0.01), plan, start)
        assert result.success is not primary
        assert result.stage("fy0").status == "failed"
        assert "did not converge" in result.warnings[0]
        assert result.params.to_dict() == start.to_dict()


def test_plan_toml_parsing_and_errors(tmp_path):
    path = tmp_path / "plan.toml"
    path.write_text('[plan]\nmodel = "toy"\n[[stage]]\nname = "fy0"\nchannels = ["fy"]\n'
                    'vary = ["B"]\nselect = { classes = ["alpha_sweep"], abs_max = '
                    '{ kappa = "0.005" } }\n')
    plan = load_plan(path)
    assert plan.stage("fy0").select.abs_max == {"kappa": 0.005}
    with pytest.raises(ConfigError, match="did you mean 'loss'"):
        plan_from_dict({"stage": [{"name": "a", "channels": [], "vary": [], "los": "x"}]})
    with pytest.raises(ConfigError, match="unknown channel 'alhpa'"):
        plan_from_dict({"stage": [{"name": "a", "channels": [], "vary": [],
                                   "select": {"abs_max": {"alhpa": 1}}}]})
    with pytest.raises(ConfigError, match="has no parameter 'BB'"):
        fit(Toy(), _data(), FitPlan("toy", (Stage("x", ("fy",), ("BB",)),)), SPEC.make())


def test_an_ordered_pair_stays_in_order():
    """B <= BMAX = 9 is asked while the data say B = 10: the fit ends at the order's
    limit, never beyond it, and says so."""
    spec = ParameterSpec([Param("B", 8.0, "-", (0.1, 50.0), "fy0"),
                          Param("C", 1.3, "-", (0.5, 2.5), "fy0"),
                          Param("D", 1.0, "-", (0.1, 3.0), "fy0"),
                          Param("G", 0.0, "-", (-5.0, 5.0), "camber"),
                          Param("BMAX", 9.0, "-", (0.1, 50.0), "fy0")])

    class Capped(Toy):
        pass

    Capped.spec = spec
    plan = FitPlan("toy", (PLAN.stages[0].with_changes(vary=("B", "C", "D"),
                                                       ordered=(("B", "BMAX"),)),))
    result = fit(Capped(), _data(), plan, spec.make())
    assert result.params["B"] <= 9.0 + 1e-12
    assert result.params["B"] == pytest.approx(9.0, rel=1e-6)
    assert any("ended at a bound: B" in w for w in result.warnings)
    both = FitPlan("toy", (PLAN.stages[0].with_changes(vary=("B", "C", "D", "BMAX"),
                                                       ordered=(("B", "BMAX"),)),))
    free = fit(Capped(), _data(), both, spec.make())
    # the data do not depend on BMAX (it only bounds B): not identified, kept at its
    # start, and B stays in order
    assert "BMAX" in free.stage("fy0").not_identified
    assert free.params["BMAX"] == 9.0 and free.params["B"] <= free.params["BMAX"]
    reversed_start = spec.make({"B": 12.0})
    with pytest.raises(FitError, match="plan orders B <= BMAX"):
        fit(Capped(), _data(), both, reversed_start)


def test_an_exactly_collinear_pair_is_not_identified_and_keeps_its_start():
    """D and D2 enter only as their sum: the data determine the sum, not each. One of
    the pair is reported not identified and keeps its start value exactly; the other
    carries the sum, so the fit still matches the data."""
    spec = ParameterSpec([*SPEC.values(), Param("D2", 0.3, "-", (-3.0, 3.0), "fy0")])

    class Twin(Toy):
        def evaluate(self, inputs, params):
            d = params["D"] + params["D2"]
            return TyreOutputs({"fy": -d * inputs.fz * np.sin(
                params["C"] * np.arctan(params["B"] * inputs.alpha))})

    Twin.spec = spec
    plan = FitPlan("toy", (PLAN.stages[0].with_changes(vary=("B", "C", "D", "D2")),))
    start = spec.make({"D": 0.6})
    result = fit(Twin(), _data(noise=0.002), plan, start)
    stage = result.stage("fy0")
    lost = set(stage.not_identified) & {"D", "D2"}
    assert len(lost) == 1, stage.not_identified
    (name,) = lost
    assert result.params[name] == start[name]
    assert "degenerate" in stage.not_identified[name] or "correlated" in \
        stage.not_identified[name]
    assert result.params["D"] + result.params["D2"] == pytest.approx(1.1, rel=2e-3)
    assert stage.metrics[0].nrmse_pct < 0.5

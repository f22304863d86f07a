"""The fit report: figures per panel, the numbers behind them, the page, bad input."""

from __future__ import annotations

import base64
import io
import json
from dataclasses import replace
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from matplotlib.image import imread

import tyrefit
from tests.helpers.fitted_run import ALPHA_PANELS, KAPPA_PANELS, fitted_gim
from tyrefit.errors import InputError, OutputError
from tyrefit.fit.session import load_fit_data
from tyrefit.io.measurements import read_measurements
from tyrefit.report.evaluation import predict
from tyrefit.report.fit_report import build_fit_report, render_fit_report, write_fit_report
from tyrefit.report.views import VIEWS, view_rows


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    return fitted_gim(tmp_path_factory.mktemp("report"))


@pytest.fixture(scope="module")
def report(run):
    return build_fit_report(run.result, run.prepared.data, run.model, compare=[run.truth])


class _Page(HTMLParser):
    """Collects figures, images, and every referenced resource of a page."""

    def __init__(self):
        super().__init__()
        self.figures, self.images, self.references, self.tags = [], [], [], []

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        self.tags.append(tag)
        if tag == "figure":
            self.figures.append(attrs)
        if tag == "img":
            self.images.append(attrs["src"])
        for key in ("src", "href"):
            if key in attrs and not attrs[key].startswith(("data:", "#")):
                self.references.append(attrs[key])


def _parse(text: str) -> _Page:
    page = _Page()
    page.feed(text)
    page.close()
    return page


def test_one_figure_per_held_condition_with_the_condition_on_it(report):
    names = [f.name for f in report.all_figures()]
    assert names.count("fy_alpha") == ALPHA_PANELS
    assert names.count("fx_kappa") == KAPPA_PANELS
    assert names.count("envelope") == 1
    panels = {f.panel for f in report.figures["curves:fy"]}
    assert panels == {f"Fz = {fz} kN · γ = {g}° · p = 2.2 bar · V = 39.9 km/h"
                      for fz in ("2.5", "5") for g in ("0", "3")}
    for figure in report.figures["curves:fy"]:
        assert figure.panel in figure.figure.axes[0].get_title()


def test_channels_are_those_the_gim_fit_is_accountable_for(report):
    assert report.channels == ["fx", "fy", "mx", "my", "rl"]
    assert "curves:mz" not in report.figures


def test_data_series_are_the_conditioned_points(run, report):
    frame = run.prepared.data.frame
    rows = view_rows(frame, VIEWS["fy"])
    shown = np.concatenate([f.series["data"]["y"] for f in report.figures["curves:fy"]])
    assert np.allclose(np.sort(shown), np.sort(rows["fy"].to_numpy()))
    xs = np.concatenate([f.series["data"]["x"] for f in report.figures["curves:fy"]])
    assert np.allclose(np.sort(xs), np.sort(np.degrees(rows["alpha"].to_numpy())))


def test_fit_and_compared_curves_are_the_models_at_the_panel_condition(run, report):
    figure = report.figures["curves:fy"][-1]
    fit, truth = figure.series["fit"], figure.series["compare: gim"]
    rows = view_rows(run.prepared.data.frame, VIEWS["fy"])
    fz, gamma = 5000.0, np.radians(3.0)
    panel = rows[(np.abs(rows["fz"] - fz) < 300) & (np.abs(rows["gamma"] - gamma) < 0.01)]
    grid = panel[["fz", "kappa", "gamma", "vx", "p"]].median().to_dict()
    alpha = np.radians(fit["x"])
    assert np.isclose(alpha[0], panel["alpha"].min()) and alpha.size == 101
    inputs = {k: np.full(alpha.size, v) for k, v in grid.items()}
    frame = pd.DataFrame({"alpha": alpha, **inputs})
    expected = predict(run.model, run.result.params, frame, ("fy",))["fy"]
    assert np.allclose(fit["y"], expected, rtol=1e-10)
    assert np.allclose(truth["y"], predict(run.model, run.truth.params, frame, ("fy",))["fy"])
    # the fit matches the truth within a few per cent of the peak
    assert np.max(np.abs(fit["y"] - truth["y"])) < 0.02 * np.max(np.abs(truth["y"]))


def test_band_comes_from_the_covariance_and_is_the_same_from_the_json(run, report):
    fit = report.figures["curves:fy"][0].series["fit"]
    assert np.all(fit["sigma"] >= 0) and fit["sigma"].max() > 0
    assert np.allclose(fit["hi"] - fit["y"], 1.959963984540054 * fit["sigma"])
    doc = json.loads(run.result.to_json())
    from_json = build_fit_report(doc, run.prepared.data, run.model)
    again = from_json.figures["curves:fy"][0].series["fit"]
    assert np.allclose(again["sigma"], fit["sigma"], rtol=1e-6, atol=1e-9)


def test_residuals_are_data_minus_fit_at_the_data_points(run, report):
    figure = report.figures["residuals:fy"][0]
    rows = view_rows(run.prepared.data.frame, VIEWS["fy"])
    model = predict(run.model, run.result.params, rows, ("fy",))["fy"]
    expected = np.sort(rows["fy"].to_numpy() - model)
    shown = np.sort(np.concatenate([s["y"] for s in figure.series.values()]))
    assert np.allclose(shown, expected)
    assert {f.name for f in report.figures["residuals:fy"]} == {
        "residuals_fy_alpha", "residuals_fy_alpha_fz", "residuals_fy_alpha_gamma"}


def test_envelope_lines_per_slip_angle(report):
    (figure,) = report.figures["envelope"]
    assert set(figure.series) == {"α = 0° data", "α = 0° fit", "α = 0° compare: gim",
                                  "α = 4° data", "α = 4° fit", "α = 4° compare: gim"}
    fit = figure.series["α = 4° fit"]
    assert np.max(fit["y"]) < 0  # Fy < 0 for alpha > 0 in ISO-W


def test_tables_sign_checks_and_metrics(run, report):
    assert [c["ok"] for c in report.sign_checks] == [True, True, True]
    fy_check = report.sign_checks[0]
    assert fy_check["model"] < 0 and fy_check["data"] < 0
    stages = {row[0] for row in report.stage_metrics}
    assert stages == {s.name for s in run.result.stages}
    fitted = {row[0]: row for row in report.parameters}
    assert fitted["CALPHA"][6] == "fitted (pure_slip)"
    assert fitted["CALPHA"][2] == f"{run.result.stage('pure_slip').varied[1].stderr:.4g}"
    assert any("correlated above 0.95" in w for w in report.warnings)
    fy_fit = next(r for r in report.point_metrics if r[0] == "Fy" and r[1] == "fit")
    assert fy_fit[2] == len(view_rows(run.prepared.data.frame, VIEWS["fy"]))


def test_page_parses_every_image_decodes_and_nothing_is_external(report):
    text = render_fit_report(report)
    page = _parse(text)
    assert len(page.figures) == len(report.all_figures())
    assert [f["data-figure"] for f in page.figures] == [f.name for f in report.all_figures()]
    assert not page.references
    assert "script" not in page.tags and "link" not in page.tags
    for src in page.images:
        assert src.startswith("data:image/png;base64,")
        png = base64.b64decode(src.split(",", 1)[1], validate=True)
        assert png[:8] == b"\x89PNG\r\n\x1a\n"
        assert imread(io.BytesIO(png), format="png").shape[2] in (3, 4)
    assert "ISO-W" in text and "Fy &lt; 0 for α &gt; 0" in text
    assert "sha256" in text  # provenance of the data


def test_channels_the_data_lack_are_noted_not_fatal(run, tmp_path):
    frame = run.prepared.data.frame.drop(columns=["mx"])
    data = replace(run.prepared.data, frame=frame)
    report = build_fit_report(run.result, data, run.model, channels=["fy", "mx"])
    assert report.channels == ["fy"]
    assert any("'mx' was asked for, but the data do not contain it" in n for n in report.notes)
    assert "the data do not contain it" in render_fit_report(report)


def test_a_tyre_of_another_size_is_flagged(run):
    other = tyrefit.load("gim").with_params(UNLOADED_RADIUS=0.40)
    report = build_fit_report(None, run.prepared.data, other.model, params=other.params,
                              channels=["fy"])
    assert any("another tyre size" in w for w in report.warnings)
    assert any("no fit result given" in n for n in report.notes)


def test_a_result_of_another_model_is_an_error(run):
    doc = json.loads(run.result.to_json())
    mf = tyrefit.models.get("fiala")
    with pytest.raises(InputError, match="for model gim"):
        build_fit_report(doc, run.prepared.data, mf, params=tyrefit.load("fiala").params)


def test_write_is_atomic_and_refuses_what_it_must(run, tmp_path):
    out = tmp_path / "r" / "fit.html"
    written = write_fit_report(out, run.result, run.prepared.data, run.model,
                               pdf=tmp_path / "r" / "fit.pdf", channels=["fy"])
    assert written == out and out.read_text(encoding="utf-8").startswith("<!DOCTYPE html>")
    assert (tmp_path / "r" / "fit.pdf").read_bytes()[:4] == b"%PDF"
    with pytest.raises(OutputError, match="exists"):
        write_fit_report(out, run.result, run.prepared.data, run.model)
    with pytest.raises(OutputError, match="HTML"):
        write_fit_report(tmp_path / "fit.txt", run.result, run.prepared.data, run.model)
    blocked = tmp_path / "file"
    blocked.write_text("x", encoding="utf-8")
    with pytest.raises(OutputError):
        write_fit_report(blocked / "fit.html", run.result, run.prepared.data, run.model)
    assert sorted(p.name for p in (tmp_path / "r").iterdir()) == ["fit.html", "fit.pdf"]


def test_fit_cmd_call_signature_still_works(run, tmp_path):
    """``tyrefit fit --report`` calls write_fit_report(path, result, data, model,
    overwrite=...)."""
    frame = run.prepared.data.frame
    data = replace(run.prepared.data, frame=frame[frame["segment_class"] == "kappa_sweep"])
    path = write_fit_report(tmp_path / "f.html", run.result, data, run.model, overwrite=False)
    assert Path(path).read_text(encoding="utf-8").count('data-figure="fx_kappa"') == 2


class _WithoutMx:
    """The Gim model without an overturning-moment output (a plugin may lack channels)."""

    def __init__(self, base):
        self._base = base

    def __getattr__(self, name):
        return getattr(self._base, name)

    def evaluate(self, inputs, params, **options):
        from tyrefit.core import TyreOutputs

        out = self._base.evaluate(inputs, params, **options)
        return TyreOutputs({k: v for k, v in out.items() if k != "mx"}, out.diagnostics)


def test_a_compared_model_without_a_channel_is_left_out_of_that_channel(run):
    other = tyrefit.Tyre(_WithoutMx(run.model), run.truth.params, source="no_mx.toml")
    report = build_fit_report(run.result, run.prepared.data, run.model, compare=[other],
                              channels=["fy", "mx"])
    assert "compare: no_mx.toml" in report.figures["curves:fy"][0].series
    assert set(report.figures["curves:mx"][0].series) == {"data", "fit"}
    assert [r[1] for r in report.point_metrics if r[0] == "Mx"] == ["fit"]


def test_band_stays_narrow_with_near_singular_correlations():
    """MF Fy0 on the sample has |r| > 0.95 between the PEY terms: the linearised band must
    keep the cancellation between them (a Jacobian step far smaller than the standard
    errors), so at the data the band is a fraction of the residual scatter, not the
    thousands of newtons a coarse step gives."""
    from tyrefit.fit import default_plan, fit_files
    from tyrefit.resources import data_dir

    sample = data_dir() / "measurements" / "sample_round_fsae.dat"
    result = fit_files(sample, "mf61", plan=default_plan("mf61").only(["fy0"]))
    stage = result.stage("fy0")
    assert any(abs(r) > 0.95 for _, _, r in stage.correlations)
    prepared = load_fit_data([read_measurements(sample)])
    built = build_fit_report(result, prepared.data, result.tyre().model)
    rmse = stage.metrics[0].rmse
    for panel in built.figures["curves:fy"]:
        sigma = panel.series["fit"]["sigma"]
        assert 0.0 < sigma.max() < rmse, (panel.title, sigma.max(), rmse)


# --- page order, summary, grouped tables, characteristics, comparison ------------------


@pytest.fixture(scope="module")
def page(report):
    return render_fit_report(report)


def test_summary_comes_first_then_figures_then_tables(run, page):
    text = page
    summary = text.index('<section id="summary"')
    first_figure = text.index("<figure")
    assert summary < first_figure < text.index('id="parameters"') < text.index('id="kpi"')
    assert first_figure < text.index('id="warnings"') < text.index('id="provenance"')
    head = text[summary:first_figure]
    fy = next(m for m in run.result.headline if m.channel == "fy")
    assert f"{fy.nrmse_pct:.3g}" in head and "5 fitted" in head
    assert "loads 2.5, 5 kN" in head and "Most important findings" in head
    assert "UMAX–UMIN" in head  # the only finding of this fit: a strong correlation


def test_correlations_are_one_table_with_stage_parameter_partner_r(run, report, page):
    text = page
    strong = [(s.name, a, b, r) for s in run.result.stages for a, b, r in s.strong_correlations]
    assert strong and report.correlations == [[s, a, b, f"{r:+.4f}"] for s, a, b, r in strong]
    assert text.count('class="correlations"') == 1
    table = text[text.index('class="correlations"'):].split("</table>", 1)[0]
    assert "<th>partner</th>" in table and table.count("<tr>") == len(strong) + 1


def test_kpi_table_holds_the_fitted_and_compared_tyres_at_fnomin_and_the_data_loads(
        run, report, page):
    from tyrefit import kpi

    fitted = tyrefit.Tyre(run.model, run.result.params)
    fnomin = run.result.params["FNOMIN"]
    assert report.kpi_headers[2:] == [
        f"fit · FNOMIN ({fnomin / 1000:.3g} kN)", f"gim · FNOMIN ({fnomin / 1000:.3g} kN)",
        "fit · 5 kN", "gim · 5 kN"]
    expected = kpi.characteristics(fitted, [("FNOMIN", fnomin)])[0]
    row = next(r for r in report.kpi_table if r[0] == "cornering stiffness C_alpha")
    assert row[2] == kpi.shown(expected, kpi.FIGURES[0])
    assert np.isclose(report.kpi_rows[0]["cornering_stiffness_n_per_rad"],
                      expected["cornering_stiffness_n_per_rad"], rtol=1e-12)
    assert report.kpi_rows[2]["fz_n"] == pytest.approx(5000.0, rel=0.01)
    kpi_section = page[page.index('id="kpi"'):].split("</section>", 1)[0]
    assert "<details><summary>Definitions</summary>" in kpi_section
    assert kpi.FIGURES[0].definition.replace("<", "&lt;") in kpi_section


def test_compare_with_itself_shows_no_difference_and_with_another_tyre_does(run, report,
                                                                           page):
    same = tyrefit.Tyre(run.model, run.result.params, source="self.tir")
    itself = build_fit_report(run.result, run.prepared.data, run.model, compare=[same],
                              channels=["fy"])
    assert itself.compare_differences == 0
    text = render_fit_report(itself)
    assert 'class="diff"' not in text and 'id="compare-parameters"' in text
    freed = set(run.result.fitted_names())
    assert {r[0] for r in itself.compare_table} == freed
    assert report.compare_differences > 0
    marked = [r[0] for r in report.compare_table if 'class="diff"' in r[3]]
    assert len(marked) == report.compare_differences and "CALPHA" in marked
    assert page.count('<mark class="diff">') == len(marked)


def test_findings_rank_stages_then_checks_then_excitation_then_correlations(run):
    doc = json.loads(run.result.to_json())
    stages = doc["stages"]
    stages[-1].update(status="not identified", reason="no data moved it")
    stages[0]["held"] = [{"name": "PCX1", "kind": "not excited", "reason": "", "channel": "p",
                          "detail": {}}]
    doc["findings"] = [{"severity": "warning", "parameter": "PEX1", "message": "E > 1"},
                       {"severity": "error", "parameter": "PDX1", "message": "Dx <= 0"}]
    built = build_fit_report(doc, run.prepared.data, run.model, channels=["fy"])
    assert built.findings[:4] == [
        f"stage {stages[-1]['name']} not identified: no data moved it",
        "check error: PDX1: Dx <= 0", "check warning: PEX1: E > 1",
        f"stage {stages[0]['name']}: kept at start, the data do not vary p: PCX1"]
    assert "correlated above 0.95" in built.findings[-1]
    text = render_fit_report(built)
    summary = text[text.index('id="summary"'):text.index("<figure")]
    assert "check error: PDX1" in summary and "E &gt; 1" in summary
    assert "PCX1" not in summary and "1 not identified" in summary
    assert "more in the warnings below" in summary
    grouped = text[text.index('id="warnings"'):].split("</table>", 1)[0]
    assert "<td>check warning</td><td>check warning: PEX1: E &gt; 1</td>" in grouped


def test_warnings_are_grouped_per_stage_then_kind():
    from tyrefit.report.fit_report import grouped_warnings

    rows = grouped_warnings([
        "stage a: kept at start, not excited (p not varied): X",
        "sign check failed: Fy for α = +2° should be < 0",
        "stage b failed: no convergence",
        "stage a: ended at a bound: Y",
        "stage a: kept at start, not excited (vx not varied): Z",
    ])
    assert rows == [
        ["a", "kept at start: not excited", "kept at start, not excited (p not varied): X"],
        ["a", "kept at start: not excited", "kept at start, not excited (vx not varied): Z"],
        ["a", "at a bound", "ended at a bound: Y"],
        ["b", "failed", "failed: no convergence"],
        ["—", "sign check", "sign check failed: Fy for α = +2° should be < 0"]]


def test_parameter_table_has_start_change_and_verdict(run, report):
    row = next(r for r in report.parameters if r[0] == "CALPHA")
    start, value = run.result.start["CALPHA"], run.result.params["CALPHA"]
    assert row[6] == "fitted (pure_slip)" and row[7] == f"{start:.6g}"
    assert row[8] == f"{value - start:+.4g} ({100 * (value - start) / start:+.3g} %)"

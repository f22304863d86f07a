"""The fit report: one self-contained HTML page comparing model, fit and data.

:func:`build_fit_report` gathers everything an engineer looks at to trust a fit — for
each channel the fit is accountable for, the data against the fitted curve (with its
95 % band from the parameter covariance) and every compared model, one panel per held
condition; residuals against slip and against the conditions; the combined-slip
envelopes; metrics per stage and on the plotted points; the parameter table; warnings;
the axis system with sign checks; provenance — into a :class:`FitReport` whose figures
keep the arrays they plot. :func:`render_fit_report` turns it into HTML and
:func:`write_fit_report` writes it (and optionally the figures as a PDF) atomically.

The page reads like an engineer's sheet: a one-screen summary first (tyre, data, model,
the headline error per channel on every kept row, stage verdicts, the
:data:`SUMMARY_FINDINGS` most important findings), then the figures, then the tables —
metrics, parameters, for ``compare`` every tyre's parameters side by side with the
differences highlighted, the tyre characteristics of :mod:`tyrefit.kpi` at the fit's
FNOMIN and the data's held loads (definitions folded), the strongly correlated pairs as
one table — and the warnings grouped per stage and kind (:func:`grouped_warnings`).

The result may be a :class:`~tyrefit.fit.result.FitResult` (the covariance then comes
from lmfit) or the dict of a result JSON (``tyrefit fit --json``: the covariance is
rebuilt from the standard errors and correlations it stores), or None: then the report
shows the model against the data without stage statistics or bands.
"""

from __future__ import annotations

import contextlib
import math
import re
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from tyrefit import kpi
from tyrefit._version import __version__
from tyrefit.conditioning.levels import same_level_ids
from tyrefit.conventions import FRAME, GLOSSARY
from tyrefit.core import TyreModel, as_inputs
from tyrefit.errors import FitError, InputError, OutputError, did_you_mean
from tyrefit.fit.data import FitData, inputs_from
from tyrefit.fit.result import STRONG_CORRELATION, FitResult
from tyrefit.io.atomic import atomic_path, check_output
from tyrefit.params import ParameterSet
from tyrefit.report import html
from tyrefit.report.evaluation import output_channels, predict
from tyrefit.report.figures import Curve, PlotLine, ReportFigure, curve_figure, residual_figure
from tyrefit.report.uncertainty import curve_sigma, fit_covariances
from tyrefit.report.views import (
    CHANNEL_ORDER,
    HELD,
    SYMBOL,
    VIEWS,
    Panel,
    View,
    condition_label,
    envelope_panels,
    held_levels,
    panels,
    thinned,
)
from tyrefit.tyre import Tyre

#: a model whose loaded radius differs from the data's by more than this is flagged
SIZE_TOLERANCE = 0.03
#: the sign checks: (quantity, inputs, channel, expected sign, data selection)
_DEG = math.pi / 180.0
SIGN_CHECKS = (
    ("Fy for α = +2°", {"alpha": 2 * _DEG}, "fy", -1,
     ("alpha_sweep", "alpha", (1 * _DEG, 4 * _DEG), "kappa", 0.005)),
    ("Mz for α = +1°", {"alpha": 1 * _DEG}, "mz", +1,
     ("alpha_sweep", "alpha", (0.5 * _DEG, 2 * _DEG), "kappa", 0.005)),
    ("Fx for κ = +0.05", {"kappa": 0.05}, "fx", +1,
     ("kappa_sweep", "kappa", (0.02, 0.08), "alpha", 0.3 * _DEG)),
)
OUTPUT_SUFFIXES = (".html", ".htm")
#: findings shown in the summary (the rest are in the grouped warnings)
SUMMARY_FINDINGS = 3
#: two parameter values are the same when they agree to this relative tolerance
SAME_VALUE = 1e-9


@dataclass
class FitReport:
    """Everything on the page; ``figures[section]`` in page order."""

    title: str
    model: str
    summary: list[tuple[str, str]]
    channels: list[str]
    figures: dict[str, list[ReportFigure]] = field(default_factory=dict)
    sign_checks: list[dict[str, Any]] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    stage_metrics: list[list[Any]] = field(default_factory=list)
    point_metrics: list[list[Any]] = field(default_factory=list)
    parameters: list[list[Any]] = field(default_factory=list)
    parameters_note: str = ""
    provenance: list[tuple[str, str]] = field(default_factory=list)
    #: per channel on every kept row: [channel, n, RMSE, NRMSE %, R²]
    headline: list[list[Any]] = field(default_factory=list)
    #: the most important findings first (summary shows :data:`SUMMARY_FINDINGS`)
    findings: list[str] = field(default_factory=list)
    #: strongly correlated pairs: [stage, parameter, partner, r]
    correlations: list[list[Any]] = field(default_factory=list)
    #: tyre characteristics: column headers, rows [figure, unit, values...], the raw
    #: :func:`tyrefit.kpi.characteristics` rows per column, and their notes
    kpi_headers: list[str] = field(default_factory=list)
    kpi_table: list[list[Any]] = field(default_factory=list)
    kpi_rows: list[dict[str, Any]] = field(default_factory=list)
    kpi_notes: list[str] = field(default_factory=list)
    #: ``--compare``: headers and rows [parameter, unit, fit, compared...] (HTML cells,
    #: differences highlighted) and the number of differing cells
    compare_headers: list[str] = field(default_factory=list)
    compare_table: list[list[str]] = field(default_factory=list)
    compare_differences: int = 0

    def all_figures(self) -> list[ReportFigure]:
        """Every figure, in page order."""
        keys = [f"{kind}:{c}" for c in self.channels for kind in ("curves", "residuals")]
        return [f for key in [*keys, "envelope"] for f in self.figures.get(key, [])]


def write_fit_report(
    path: str | Path,
    result: FitResult | Mapping[str, Any] | None,
    data: FitData,
    model: TyreModel,
    *,
    params: ParameterSet | None = None,
    compare: Sequence[Tyre] = (),
    channels: Sequence[str] | None = None,
    overwrite: bool = False,
    pdf: str | Path | None = None,
    provenance: Mapping[str, Any] | None = None,
) -> Path:
    """Write the report of fitting ``model`` to ``data`` as one HTML file at ``path``
    (and the same figures as a PDF at ``pdf``), atomically: nothing is written unless
    everything could be built. ``params`` (default: the result's) are the parameters
    shown; ``compare`` more tyres drawn beside the fit; ``channels`` the channels to
    show (default: those the fit is accountable for); ``provenance`` adds the report's
    own inputs (``command``, ``model``, ``compare``, ``result``: paths and hashes)."""
    target = Path(path)
    if target.suffix.lower() not in OUTPUT_SUFFIXES:
        raise OutputError(f"the report is an HTML file, not '{target.suffix or target.name}'",
                          path=target, hint="name it NAME.html (and --pdf NAME.pdf)")
    targets = [target] + ([Path(pdf)] if pdf is not None else [])
    if pdf is not None and Path(pdf).suffix.lower() != ".pdf":
        raise OutputError("the figures file must end in .pdf", path=pdf)
    for t in targets:
        check_output(t, overwrite=overwrite)
    report = build_fit_report(result, data, model, params=params, compare=compare,
                              channels=channels, provenance=provenance)
    text = render_fit_report(report)
    with contextlib.ExitStack() as stack:
        tmp = stack.enter_context(atomic_path(target, overwrite=overwrite))
        if pdf is not None:
            tmp_pdf = stack.enter_context(atomic_path(pdf, overwrite=overwrite))
            write_pdf(report, tmp_pdf)
        tmp.write_text(text, encoding="utf-8")
    return target


def write_pdf(report: FitReport, path: Path) -> None:
    """Every figure of the report, one per page."""
    from matplotlib.backends.backend_pdf import PdfPages

    with PdfPages(path) as pages:
        for fig in report.all_figures():
            pages.savefig(fig.figure)


# --- building -------------------------------------------------------------------------


def build_fit_report(
    result: FitResult | Mapping[str, Any] | None,
    data: FitData,
    model: TyreModel,
    *,
    params: ParameterSet | None = None,
    compare: Sequence[Tyre] = (),
    channels: Sequence[str] | None = None,
    provenance: Mapping[str, Any] | None = None,
) -> FitReport:
    """The content of the report (see the module docstring)."""
    doc = _result_doc(result, model)
    if params is None:
        if doc is None:
            raise FitError("a report needs the fitted parameters",
                           hint="give a fit result or a parameter set")
        params = (result.params if isinstance(result, FitResult)
                  else model.spec.make(doc["parameters"]))
    frame = data.frame
    outputs = output_channels(model, params)
    report = FitReport(
        title=f"tyrefit fit report: {model.name}", model=model.name, summary=[],
        channels=[])
    report.channels = _channels(doc, frame, outputs, channels, report.notes)
    covariances = fit_covariances(doc["stages"]) if doc else []
    if doc is None:
        report.notes.append("no fit result given: the page shows the model against the "
                            "data, without stage statistics, standard errors or "
                            "uncertainty bands (pass the result JSON of 'tyrefit fit "
                            "--json')")
    elif not covariances:
        report.notes.append("the fit result holds no standard errors: the curves have no "
                            "uncertainty bands")
    if doc is not None:
        _check_same_parameters(doc, params, report.warnings)

    tyres = [("fit", model, params)] + [(f"compare: {_label(t)}", t.model, t.params)
                                        for t in compare]
    view_panels, envelope = _layout(frame, report.channels, report.notes)
    evaluation = _Evaluation(frame, view_panels, envelope, tyres, covariances,
                             report.channels)
    _curve_figures(report, view_panels, evaluation)
    _residual_figures(report, view_panels, evaluation)
    _envelope_figures(report, envelope, evaluation)
    report.point_metrics = evaluation.point_metrics(view_panels)
    report.sign_checks = _sign_checks(model, params, frame, report.warnings)
    _size_checks(frame, data.metadata, tyres, report.warnings)
    _clipping(model, params, frame, view_panels, report.warnings)
    if doc is not None:
        report.warnings += _fit_warnings(doc) + _check_lines(doc)
        report.stage_metrics = _stage_metrics(doc)
    report.parameters, report.parameters_note = _parameter_table(doc, model, params)
    if doc is not None:
        report.headline = _headline(doc)
        report.correlations = _correlations(doc)
    report.findings = _findings(doc, report.warnings)
    _kpi_table(report, frame, Tyre(model, params), compare)
    if compare:
        _compare_table(report, doc, model, params, compare)
    report.summary = _summary(doc, data, model, params, report, compare)
    report.provenance = _provenance(doc, data, provenance)
    return report


def _result_doc(result, model) -> dict[str, Any] | None:
    if result is None:
        return None
    if isinstance(result, FitResult):
        return result.to_dict()
    if not isinstance(result, Mapping) or "stages" not in result or "parameters" not in result:
        raise InputError("the fit result is not a tyrefit fit result (no 'stages' and "
                         "'parameters')", hint="give the JSON written by 'tyrefit fit --json'")
    if str(result.get("model", model.name)).lower() != model.name:
        raise InputError(f"the fit result is for model {result.get('model')}, but the model "
                         f"file is a {model.name} file",
                         hint="give the result and the fitted file of the same fit")
    return dict(result)


def _channels(doc, frame: pd.DataFrame, outputs: set[str], requested, notes) -> list[str]:
    """The channels shown: asked for, else those the fit is accountable for (every
    channel a stage that ran fitted), else those both data and model have."""
    if requested:
        wanted = list(dict.fromkeys(requested))
        unknown = [c for c in wanted if c not in VIEWS and c not in GLOSSARY]
        if unknown:
            raise InputError(f"no channel '{unknown[0]}'",
                             hint=did_you_mean(unknown[0], CHANNEL_ORDER)
                             or "channels: " + ", ".join(CHANNEL_ORDER))
    elif doc is not None:
        fitted = {c for s in doc["stages"] if s.get("status") != "skipped"
                  for c in (s.get("metrics") or {})}
        wanted = [c for c in CHANNEL_ORDER if c in fitted]
    else:
        wanted = [c for c in CHANNEL_ORDER if c in frame and c in outputs]
    shown = []
    for channel in wanted:
        if channel not in VIEWS:
            notes.append(f"channel '{channel}' has no report view (channels: "
                         f"{', '.join(CHANNEL_ORDER)})")
        elif channel not in frame:
            notes.append(f"channel '{channel}' was asked for, but the data do not contain "
                         "it: nothing to show")
        elif channel not in outputs:
            notes.append(f"channel '{channel}': the model has no such output")
        else:
            shown.append(channel)
    return shown


def _layout(frame, channels, notes) -> tuple[dict[str, list[Panel]], list[Panel]]:
    view_panels = {}
    for channel in channels:
        view = VIEWS[channel]
        found = panels(frame, view)
        if not found:
            notes.append(f"{SYMBOL[channel]}: the data have no {'/'.join(view.classes)} "
                         "segments to plot it from")
            continue
        kept, left_out = thinned(found)
        if left_out:
            notes.append(f"{SYMBOL[channel]}: {len(found)} conditions, {len(kept)} shown; "
                         "not shown: " + "; ".join(p.label for p in left_out))
        view_panels[channel] = kept
    envelope: list[Panel] = []
    if {"fx", "fy"} <= set(channels):
        envelope, left_out = thinned(envelope_panels(frame))
        if left_out:
            notes.append(f"combined-slip envelopes: {len(left_out)} conditions not shown: "
                         + "; ".join(p.label for p in left_out))
    return view_panels, envelope


class _Evaluation:
    """Every model prediction the page needs, in two batched calls per tyre (all curve
    grids at once, all data points at once), and the fitted curves' standard deviation
    (one finite-difference Jacobian over all grids)."""

    def __init__(self, frame, view_panels, envelope, tyres, covariances, channels):
        self.channels = tuple(dict.fromkeys([*channels, *(("fx", "fy") if envelope
                                                          else ())]))
        grids, points, self.grid_slices, start = [], [], {}, 0
        for key, items in [*view_panels.items(), ("envelope", envelope)]:
            for i, panel in enumerate(items):
                for j, line in enumerate(panel.lines):
                    grids.append(line.grid)
                    self.grid_slices[(key, i, j)] = slice(start, start + len(line.grid))
                    start += len(line.grid)
                    points.append(line.rows.index)
        grid = pd.concat(grids, ignore_index=True) if grids else pd.DataFrame()
        index = pd.Index(np.unique(np.concatenate([np.asarray(p) for p in points])
                                   if points else np.empty(0, dtype=int)))
        self.rows = frame.loc[index]
        self.curves, self.at_points = {}, {}
        for label, model, params in tyres:
            self.curves[label] = self._predict(model, params, grid)
            self.at_points[label] = pd.DataFrame(self._predict(model, params, self.rows),
                                                 index=self.rows.index)
        _, model, params = tyres[0]
        self.sigma = (curve_sigma(lambda p: predict(model, p, grid, self.channels), params,
                                  covariances, self.channels)
                      if covariances and len(grid) else None)
        self.labels = [label for label, _, _ in tyres]

    def _predict(self, model, params, rows: pd.DataFrame) -> dict[str, np.ndarray]:
        """The channels a (compared) model has; NaN for those it lacks."""
        have = output_channels(model, params)
        found = predict(model, params, rows, [c for c in self.channels if c in have])
        return {c: found.get(c, np.full(len(rows), np.nan)) for c in self.channels}

    def curve(self, key, channel: str, x_channel: str | None = None) -> list[Curve]:
        where = self.grid_slices[key]
        out = []
        for label in self.labels:
            y = self.curves[label][channel][where]
            if not np.isfinite(y).any():
                continue  # a compared model without this channel
            x = (self.curves[label][x_channel][where] if x_channel else None)
            sigma = (self.sigma[channel][where] if label == "fit" and self.sigma is not None
                     and x_channel is None else None)
            out.append(Curve(label, x, y, sigma))
        return out

    def residual(self, rows: pd.DataFrame, channel: str, label: str = "fit") -> np.ndarray:
        """data − model at the data points [SI]."""
        return rows[channel].to_numpy(dtype=float) - \
            self.at_points[label].loc[rows.index, channel].to_numpy()

    def point_metrics(self, view_panels) -> list[list[Any]]:
        rows_out = []
        for channel, items in view_panels.items():
            rows = pd.concat([p.rows for p in items])
            y = rows[channel].to_numpy(dtype=float)
            for label in self.labels:
                r = self.residual(rows, channel, label)
                if not np.isfinite(r).all():
                    continue
                m = channel_metrics(y, r)
                rows_out.append([SYMBOL[channel], label, m["n"], html.number(m["rmse"]),
                                 html.number(m["nrmse_pct"], 3), html.number(m["r2"], 5)])
        return rows_out


def channel_metrics(y: np.ndarray, residual: np.ndarray) -> dict[str, float]:
    """n, RMSE [unit of y], NRMSE [% of peak |y|] and R² of data ``y`` with residuals
    ``residual`` (the definitions of :class:`tyrefit.fit.result.ChannelMetrics`)."""
    n = int(y.size)
    if n == 0:
        return {"n": 0, "rmse": math.nan, "nrmse_pct": math.nan, "r2": math.nan}
    rmse = float(np.sqrt(np.mean(residual ** 2)))
    peak = float(np.max(np.abs(y)))
    ss_tot = float(np.sum((y - y.mean()) ** 2))
    return {"n": n, "rmse": rmse, "nrmse_pct": 100.0 * rmse / peak if peak > 0 else math.nan,
            "r2": 1.0 - float(np.sum(residual ** 2)) / ss_tot if ss_tot > 0 else math.nan}


def _curve_figures(report: FitReport, view_panels, evaluation: _Evaluation) -> None:
    for channel, items in view_panels.items():
        view = VIEWS[channel]
        figures = []
        for i, panel in enumerate(items):
            lines = []
            for j, line in enumerate(panel.lines):
                curves = evaluation.curve((channel, i, j), channel)
                x = line.grid[view.x].to_numpy()
                lines.append(PlotLine(line.label, line.rows[view.x].to_numpy(dtype=float),
                                      line.rows[channel].to_numpy(dtype=float),
                                      tuple(Curve(c.label, x, c.y, c.sigma) for c in curves)))
            figures.append(curve_figure(view.name, _title(view), panel.label, view.x,
                                        channel, lines))
        report.figures[f"curves:{channel}"] = figures


def _title(view: View) -> str:
    return f"{SYMBOL[view.channel]}: {view.title}"


def _residual_figures(report: FitReport, view_panels, evaluation: _Evaluation) -> None:
    for channel, items in view_panels.items():
        view = VIEWS[channel]
        groups: dict[str, list[pd.DataFrame]] = {}
        for panel in items:
            key = (condition_label({"fz": panel.condition["fz"]})
                   if "fz" in panel.condition else panel.label)
            groups.setdefault(key, []).append(panel.rows)
        merged = {k: pd.concat(v) for k, v in groups.items()}
        figures = [residual_figure(
            f"residuals_{view.name}", f"{SYMBOL[channel]} residuals against "
            f"{SYMBOL[view.x]}", view.x, channel,
            [(k, r[view.x].to_numpy(dtype=float), evaluation.residual(r, channel))
             for k, r in merged.items()])]
        rows = pd.concat(merged.values())
        for held in HELD:
            if held == view.x or held not in rows:
                continue
            levels = np.array([p.condition.get(held, math.nan) for p in items])
            if same_level_ids(levels, held).max(initial=-1) < 1:
                continue
            figures.append(residual_figure(
                f"residuals_{view.name}_{held}", f"{SYMBOL[channel]} residuals against "
                f"{SYMBOL[held]}", held, channel,
                [("data − fit", rows[held].to_numpy(dtype=float),
                  evaluation.residual(rows, channel))]))
        report.figures[f"residuals:{channel}"] = figures


def _envelope_figures(report: FitReport, envelope: list[Panel],
                      evaluation: _Evaluation) -> None:
    figures = []
    for i, panel in enumerate(envelope):
        lines = []
        for j, line in enumerate(panel.lines):
            curves = evaluation.curve(("envelope", i, j), "fy", x_channel="fx")
            lines.append(PlotLine(line.label, line.rows["fx"].to_numpy(dtype=float),
                                  line.rows["fy"].to_numpy(dtype=float), tuple(curves)))
        figures.append(curve_figure("envelope", "Combined slip: Fy against Fx along the "
                                    "slip-ratio sweeps", panel.label, "fx", "fy", lines))
    if figures:
        report.figures["envelope"] = figures


def _sign_checks(model, params, frame: pd.DataFrame, warnings: list[str]) -> list[dict]:
    """The signs of Fy, Mz and Fx for positive slips in ISO-W, from the model at its
    nominal conditions and from the data."""
    rows = pd.DataFrame([{**{"alpha": 0.0, "kappa": 0.0}, **inputs}
                         for _, inputs, _, _, _ in SIGN_CHECKS])
    values = predict(model, params, rows, ("fx", "fy", "mz"))
    out = []
    for k, (label, _, channel, expected, selection) in enumerate(SIGN_CHECKS):
        value = float(values[channel][k])
        measured = _data_sign_value(frame, channel, selection)
        ok = np.sign(value) == expected and (measured is None or np.sign(measured) == expected)
        out.append({"check": label, "channel": channel, "expected": "< 0" if expected < 0
                    else "> 0", "model": value, "data": measured, "ok": bool(ok)})
        if not ok:
            warnings.append(f"sign check failed: {label} should be {out[-1]['expected']} in "
                            f"{FRAME} (model {value:.4g}, data "
                            f"{'—' if measured is None else f'{measured:.4g}'}): check the "
                            "sign convention of the data (--convention) or of the model file")
    return out


def _data_sign_value(frame, channel, selection) -> float | None:
    cls, slip, (lo, hi), other, limit = selection
    if not {channel, slip, other, "segment_class"} <= set(frame.columns):
        return None
    s = frame[slip].to_numpy(dtype=float)
    mask = ((frame["segment_class"] == cls).to_numpy() & (s >= lo) & (s <= hi)
            & (np.abs(frame[other].to_numpy(dtype=float)) <= limit))
    if not mask.any():
        return None
    return float(np.median(frame.loc[mask, channel].to_numpy(dtype=float)))


def _size_checks(frame, metadata, tyres, warnings: list[str]) -> None:
    """Warn when a model looks like another tyre size than the data: its loaded radius
    at the free-rolling points, else its free radius against the data's nominal one, and
    its nominal load against the loads measured."""
    free = (frame.loc[frame["segment_class"] == "free_rolling"]
            if "segment_class" in frame else frame.iloc[0:0])
    nominal = (metadata.get("nominal") or {}) if isinstance(metadata, Mapping) else {}
    loads = frame["fz"].to_numpy(dtype=float) if "fz" in frame else np.empty(0)
    for label, model, params in tyres:
        name = "the fitted model" if label == "fit" else label.removeprefix("compare: ")
        if "rl" in free and len(free) and "rl" in output_channels(model, params):
            rl = free["rl"].to_numpy(dtype=float)
            model_rl = predict(model, params, free, ("rl",))["rl"]
            difference = float(np.median(np.abs(model_rl - rl) / np.abs(rl)))
            if difference > SIZE_TOLERANCE:
                warnings.append(f"{name} looks like another tyre size: its loaded radius "
                                f"differs from the measured one by {100 * difference:.1f} % "
                                f"at free rolling (its free radius "
                                f"{1e3 * Tyre(model, params).free_radius():.0f} mm)")
        elif nominal.get("UNLOADED_RADIUS"):
            r0 = Tyre(model, params).free_radius()
            data_r0 = float(nominal["UNLOADED_RADIUS"])
            if abs(r0 - data_r0) > SIZE_TOLERANCE * data_r0:
                warnings.append(f"{name} looks like another tyre size: free radius "
                                f"{1e3 * r0:.0f} mm, the data's {1e3 * data_r0:.0f} mm")
        fnomin = params.get("FNOMIN")
        if fnomin and loads.size:
            typical = float(np.median(loads))
            if not 0.25 <= typical / fnomin <= 4.0:
                warnings.append(f"{name}: nominal load FNOMIN = {fnomin:.0f} N, but the data "
                                f"are measured around {typical:.0f} N — another tyre size "
                                "or load range?")


def _clipping(model, params, frame, view_panels, warnings: list[str]) -> None:
    """Data points outside the model's valid input ranges (clipped by the model)."""
    if not view_panels:
        return
    rows = pd.concat([p.rows for items in view_panels.values() for p in items])
    rows = rows.loc[~rows.index.duplicated()]
    out = model.evaluate(as_inputs(model.neutral_inputs(params), **inputs_from(rows)), params)
    for name, mask in (out.diagnostics.get("clipped") or {}).items():
        count = int(np.count_nonzero(mask))
        if count:
            warnings.append(f"{count} of {len(rows)} plotted data points lie outside the "
                            f"model's valid range of {name} (clipped by the model: its "
                            "curves there are held at the range limit)")


def _check_same_parameters(doc, params: ParameterSet, warnings: list[str]) -> None:
    stored = doc.get("parameters") or {}
    differ = [n for n, v in stored.items() if n in params and not
              math.isclose(float(v), params[n], rel_tol=1e-9, abs_tol=1e-12)]
    if differ:
        warnings.append(f"{len(differ)} parameters of the model file differ from the fit "
                        f"result ({', '.join(differ[:8])}{', ...' if len(differ) > 8 else ''}):"
                        " the curves use the model file; the stage statistics describe "
                        "the result")


def _fit_warnings(doc) -> list[str]:
    """The fit's warnings (one line per stage and kind, as the fitter wrote them)."""
    return list(doc.get("warnings") or [])


def _stage_metrics(doc) -> list[list[Any]]:
    rows = []
    for stage in doc["stages"]:
        metrics = stage.get("metrics") or {}
        head = [stage["name"], stage.get("title", ""), stage.get("status", "")]
        if not metrics:
            rows.append([*head, stage.get("reason", ""), "", "", "", ""])
        for channel, m in metrics.items():
            rows.append([*head, channel, m.get("n"), html.number(m.get("rmse")),
                         html.number(m.get("nrmse_pct"), 3), html.number(m.get("r2"), 5)])
    return rows


def _parameter_table(doc, model, params: ParameterSet) -> tuple[list[list[Any]], str]:
    spec = model.spec
    if doc is None:
        rows = [[n, f"{params[n]:.8g}", "—", "—", _bounds(spec[n].bounds), spec[n].unit,
                 "value from the model file", "—", "—"] for n in params]
        return rows, "No fit result: the values of the model file, with their bounds."
    fitted: dict[str, tuple[str, Mapping[str, Any]]] = {}
    frozen: dict[str, tuple[str, str]] = {}
    for stage in doc["stages"]:
        if stage.get("status") == "fitted":
            for name, p in (stage.get("parameters") or {}).items():
                fitted[name] = (stage["name"], p)
                frozen.pop(name, None)
        kept = {**(stage.get("frozen") or {}), **(stage.get("not_identified") or {})}
        for name, why in kept.items():
            if name not in fitted:
                frozen[name] = (stage["name"], why)
    changed = doc.get("changed_from_start") or {}
    names = [n for n in spec if n in fitted or n in frozen or n in changed]
    rows = []
    for name in names:
        value = params[name] if name in params else float(doc["parameters"][name])
        if name in fitted:
            stage, p = fitted[name]
            err = p.get("stderr")
            rel = ("—" if err is None or value == 0 else f"{100 * abs(err / value):.3g} %")
            state = f"fitted ({stage})" + (", at a bound" if p.get("at_bound") else "")
            bounds = _bounds(p.get("bounds") or spec[name].bounds)
            err_text = "—" if err is None else f"{err:.4g}"
        else:
            stage, why = frozen.get(name, ("", "set before fitting"))
            state = (f"frozen ({stage}): {why.removeprefix('frozen at start value: ')}"
                     if stage else why)
            bounds, err_text, rel = _bounds(spec[name].bounds), "—", "—"
        start = (changed[name]["start"] if name in changed
                 else (doc.get("start") or {}).get(name, value))
        rows.append([name, f"{value:.8g}", err_text, rel, bounds, spec[name].unit, state,
                     f"{start:.6g}", _change(start, value) if name in changed else "no"])
    untouched = len(spec) - len(names)
    return rows, (f"Every parameter a stage fitted or froze, or that changed from the start "
                  f"values; {untouched} other parameters kept their start values.")


def _headline(doc) -> list[list[Any]]:
    """The error of the final parameters on every kept row, per channel."""
    return [[SYMBOL.get(c, c), m.get("n"), html.number(m.get("rmse")),
             html.number(m.get("nrmse_pct"), 3), html.number(m.get("r2"), 5)]
            for c, m in sorted((doc.get("headline") or {}).items(), key=_channel_rank)]


def _channel_rank(item: tuple[str, Any]) -> int:
    """Sort key of a ``(channel, ...)`` pair: the page's channel order, others last."""
    return CHANNEL_ORDER.index(item[0]) if item[0] in CHANNEL_ORDER else len(CHANNEL_ORDER)


def _correlations(doc) -> list[list[Any]]:
    """Every strongly correlated pair of every stage, strongest first within a stage."""
    rows = []
    for stage in doc["stages"]:
        pairs = sorted(stage.get("strong_correlations") or (), key=lambda c: -abs(c[2]))
        rows += [[stage["name"], a, b, f"{r:+.4f}"] for a, b, r in pairs]
    return rows


def _check_lines(doc) -> list[str]:
    """The errors, then the warnings, of the validity check of the fitted parameters."""
    return [f"check {severity}: {f.get('parameter') or '-'}: {f.get('message', '')}"
            for severity in ("error", "warning")
            for f in doc.get("findings") or () if f.get("severity") == severity]


def _findings(doc, warnings: Sequence[str]) -> list[str]:
    """What an engineer must see first, most important first: stages not identified or
    failed, errors and warnings of the validity check, parameters kept at start because
    the data lack excitation, the report's own checks, then strong correlations."""
    if doc is None:
        return list(warnings)
    stages = doc["stages"]
    out = [f"stage {s['name']} {s['status']}: {s.get('reason', '')}".rstrip(": ")
           for s in stages if s.get("status") in ("failed", "not identified")]
    checks = _check_lines(doc)
    out += checks
    for s in stages:
        groups: dict[str, list[str]] = {}
        for h in s.get("held") or ():
            if h.get("kind") == "not excited":
                groups.setdefault(h.get("channel") or "a condition", []).append(h["name"])
        out += [f"stage {s['name']}: kept at start, the data do not vary {channel}: "
                f"{', '.join(names)}" for channel, names in groups.items()]
    fit_lines = {*(doc.get("warnings") or ()), *checks}
    out += [w for w in warnings if w not in fit_lines]
    for s in stages:
        strong = s.get("strong_correlations") or ()
        if strong:
            a, b, r = max(strong, key=lambda c: abs(c[2]))
            out.append(f"stage {s['name']}: {len(strong)} parameter pairs correlated above "
                       f"{STRONG_CORRELATION:g} (strongest {a}–{b}, r = {r:+.3f})")
    return out


def _kpi_table(report: FitReport, frame: pd.DataFrame, fitted: Tyre,
               compare: Sequence[Tyre]) -> None:
    """The characteristics of the fitted and each compared tyre side by side, at the
    fit's FNOMIN and the data's held load levels."""
    (nominal,) = kpi.resolve_loads(fitted, None)
    loads = [nominal] + [(f"{fz / 1000:.3g} kN", fz) for fz in held_levels(frame, "fz")
                         if not math.isclose(fz, nominal[1], rel_tol=0.01)]
    tyres = [("fit", fitted)] + [(_label(t), t) for t in compare]
    per_tyre = [kpi.characteristics(t, loads) for _, t in tyres]
    report.kpi_headers = ["figure", "unit"]
    report.kpi_rows = []
    for j, (label, fz) in enumerate(loads):
        for (name, _), rows in zip(tyres, per_tyre, strict=True):
            report.kpi_headers.append(f"{name} · {label}"
                                      + (f" ({fz / 1000:.3g} kN)" if label == "FNOMIN" else ""))
            report.kpi_rows.append(rows[j])
    report.kpi_table = [[f.label, f.unit, *(kpi.shown(row, f) for row in report.kpi_rows)]
                        for f in kpi.FIGURES]
    notes = [w for _, t in tyres for w in kpi.load_warnings(t, loads)]
    notes += [f"{name} at {row['load']}: {n}" for (name, _), rows in zip(tyres, per_tyre,
                                                                          strict=True)
              for row in rows for n in row["notes"]]
    report.kpi_notes = notes


def _compare_table(report: FitReport, doc, model, params: ParameterSet,
                   compare: Sequence[Tyre]) -> None:
    """Every tyre's parameters side by side: those the fit freed and any that differ."""
    freed = {name for s in (doc or {}).get("stages", ()) if s.get("status") == "fitted"
             for name in s.get("parameters") or ()}

    def same(name: str, other: ParameterSet) -> bool:
        return name not in other or math.isclose(params[name], other[name],
                                                 rel_tol=SAME_VALUE, abs_tol=1e-12)

    names = [n for n in params if n in freed or not all(same(n, t.params) for t in compare)]
    report.compare_headers = ["parameter", "unit", "fit", *(_label(t) for t in compare)]
    rows, differences = [], 0
    for name in names:
        cells = []
        for t in compare:
            if name not in t.params:
                cells.append("— (not a parameter of this model)")
            elif same(name, t.params):
                cells.append(html.escape(f"{t.params[name]:.8g}"))
            else:
                cells.append(html.highlight(f"{t.params[name]:.8g}"))
                differences += 1
        unit = model.spec[name].unit if name in model.spec else ""
        rows.append([html.escape(name), html.escape(unit),
                     html.escape(f"{params[name]:.8g}"), *cells])
    report.compare_table, report.compare_differences = rows, differences


def _change(start: float, value: float) -> str:
    """``value - start`` and, for a non-zero start, the same in per cent of it."""
    delta = value - start
    return f"{delta:+.4g}" + (f" ({100 * delta / start:+.3g} %)" if start else "")


def _bounds(bounds) -> str:
    lo, hi = (None if b is None else float(b) for b in bounds)
    text = ("-inf" if lo is None or math.isinf(lo) else f"{lo:.4g}",
            "inf" if hi is None or math.isinf(hi) else f"{hi:.4g}")
    return f"[{text[0]}, {text[1]}]"


def _label(tyre: Tyre) -> str:
    return Path(tyre.source).name if tyre.source else tyre.model.name


def _summary(doc, data: FitData, model, params, report: FitReport, compare) -> list:
    """The one-screen summary's key–value rows (the headline and findings beside it)."""
    status = ("no fit result" if doc is None else
              ("success" if doc.get("success") else "FAILED: a stage failed or the "
               "validity check found an error"))
    names = [Path(str(s.get("path"))).name for s in data.sources if s.get("path")]
    loads = held_levels(data.frame, "fz")
    meta = data.metadata if isinstance(data.metadata, Mapping) else {}
    tyre = next((str(meta[k]) for k in ("tyre", "tireid", "tyre_id") if meta.get(k)),
                Path(str(params.meta["source"])).name if params.meta.get("source")
                else f"fitted {model.name} parameters")
    rows = [("tyre", tyre),
            ("model", f"{model.name} ({model.title})" if model.title else model.name),
            ("data", f"{', '.join(names) or 'in memory'}: {len(data.frame)} conditioned "
                     "points" + (f"; loads {', '.join(f'{fz / 1000:.3g}' for fz in loads)}"
                                 " kN" if loads else "")),
            ("fit", status)]
    if doc is not None:
        counts = {v: sum(s.get("status") == v for s in doc["stages"])
                  for v in ("fitted", "not identified", "skipped", "failed")}
        rows.append(("stages", ", ".join(f"{n} {v}" for v, n in counts.items()
                                         if n or v != "failed")))
    rows += [("channels shown", ", ".join(SYMBOL[c] for c in report.channels) or "none"),
             ("compared with", ", ".join(_label(t) for t in compare) or "—"),
             ("warnings", str(len(report.warnings)))]
    return rows


def _provenance(doc, data: FitData, extra: Mapping[str, Any] | None) -> list[tuple[str, str]]:
    extra = dict(extra or {})
    rows = [("report made by", f"tyrefit {__version__} on "
             f"{time.strftime('%Y-%m-%dT%H:%M:%S%z')}")]
    if extra.get("command"):
        rows.append(("report command", str(extra["command"])))
    for source in data.sources:
        rows.append(("data", f"{source.get('path')} ({source.get('format')}), sha256 "
                             f"{source.get('sha256', '—')}"))
    for key in ("model", "result"):
        item = extra.get(key)
        if item:
            rows.append((key + " file", f"{item.get('path')}, sha256 {item.get('sha256')}"))
    for item in extra.get("compare") or ():
        rows.append(("compared file", f"{item.get('path')}, sha256 {item.get('sha256')}"))
    if doc is not None:
        fit = doc.get("provenance") or {}
        for key in ("command", "plan", "start", "dynamics", "seed", "tyrefit_version", "date"):
            if key in fit:
                value = fit[key]
                if isinstance(value, Mapping):
                    value = ", ".join(f"{k} {v}" for k, v in value.items())
                rows.append((f"fit {key}", str(value)))
    return rows


# --- rendering ------------------------------------------------------------------------


def render_fit_report(report: FitReport) -> str:
    """The report as one HTML document (images inline as base64 PNG, no script): the
    summary, then the figures, then the tables and the grouped warnings."""
    body = [_render_summary(report)]
    for channel in report.channels:
        figures = report.figures.get(f"curves:{channel}", [])
        if not figures:
            continue
        view = VIEWS[channel]
        parts = [html.paragraph("Data points, the fitted curve with its 95 % band (from the "
                                "parameter covariance) and each compared model; one panel "
                                "per held condition.")]
        parts.append(_figure_block(figures))
        residuals = report.figures.get(f"residuals:{channel}", [])
        if residuals:
            parts.append(html.section("Residuals (data − fit)", _figure_block(residuals),
                                      level=3))
        body.append(html.section(_title(view), *parts, ident=f"channel-{channel}"))
    if report.figures.get("envelope"):
        body.append(html.section("Combined-slip envelopes", html.paragraph(
            "Fy against Fx along each slip-ratio sweep, one line per slip angle: data "
            "points and model curves."), _figure_block(report.figures["envelope"]),
            ident="envelopes"))
    body += _render_tables(report)
    body.append(html.section("Provenance", html.table(["", ""], report.provenance),
                             ident="provenance"))
    return html.page(report.title, body)


def _render_summary(report: FitReport) -> str:
    parts = [html.table(["", ""], report.summary)]
    if report.headline:
        parts.append(html.section("Error on every kept row (final parameters)", html.table(
            ["channel", "n", "RMSE", "NRMSE [% of peak]", "R²"], report.headline,
            numeric=(1, 2, 3, 4)), level=3))
    shown = report.findings[:SUMMARY_FINDINGS]
    more = len(report.findings) - len(shown)
    parts.append(html.section(
        "Most important findings",
        html.bullet_list(shown, "warning") if shown else html.paragraph(
            "nothing to flag: every stage fitted, no check finding, no warning", "note"),
        html.paragraph(f"{more} more in the warnings below", "note") if more > 0 else "",
        level=3))
    return html.section("Summary", *parts, ident="summary", cls="summary")


def _render_tables(report: FitReport) -> list[str]:
    """The tables after the figures: metrics, parameters, comparison, characteristics,
    correlations, grouped warnings and notes, axis system."""
    body = []
    metrics = []
    if report.stage_metrics:
        metrics.append(html.section("Per stage (on each stage's own points)", html.table(
            ["stage", "title", "verdict", "channel", "n", "RMSE", "NRMSE [% of peak]", "R²"],
            report.stage_metrics, numeric=(4, 5, 6, 7)), level=3))
    if report.point_metrics:
        metrics.append(html.section("On the plotted points", html.table(
            ["channel", "model", "n", "RMSE", "NRMSE [% of peak]", "R²"],
            report.point_metrics, numeric=(2, 3, 4, 5)), level=3))
    if metrics:
        body.append(html.section("Metrics", *metrics, ident="metrics"))
    if report.parameters:
        body.append(html.section("Parameters", html.paragraph(report.parameters_note),
                                 html.table(["parameter", "value", "standard error",
                                             "relative", "bounds", "unit", "verdict",
                                             "start", "change"], report.parameters,
                                            numeric=(1, 2, 3, 7, 8)), ident="parameters"))
    if report.compare_headers:
        n = len(report.compare_headers)
        body.append(html.section("Parameters of every tyre", html.paragraph(
            "The parameters the fit freed and any that differ between the tyres; values "
            f"that differ from the fit are highlighted ({report.compare_differences})."),
            html.table(report.compare_headers, report.compare_table,
                       numeric=tuple(range(2, n)), raw=tuple(range(n))),
            ident="compare-parameters"))
    if report.kpi_headers:
        n = len(report.kpi_headers)
        body.append(html.section(
            "Tyre characteristics", html.paragraph(
                "From each model through the virtual flat track at zero slip, zero camber, "
                "the tyre's nominal speed and pressure (tyrefit kpi), at the fit's FNOMIN "
                "and the data's held loads."),
            html.table(report.kpi_headers, report.kpi_table, numeric=tuple(range(2, n))),
            html.bullet_list(report.kpi_notes, "note"),
            html.details("Definitions", html.table(
                ["figure", "definition"], [[f.label, f.definition] for f in kpi.FIGURES])),
            ident="kpi"))
    if report.correlations:
        body.append(html.section("Parameter correlations", html.paragraph(
            f"Pairs correlated above |r| = {STRONG_CORRELATION:g} (near-singular: the data "
            "determine their combination, not each one)."), html.table(
            ["stage", "parameter", "partner", "r"], report.correlations, numeric=(3,),
            attrs={"class": "correlations"}), ident="correlations"))
    if report.warnings or report.notes:
        body.append(html.section(
            "Warnings and notes", html.table(["stage", "kind", "warning"],
                                             grouped_warnings(report.warnings))
            if report.warnings else "",
            html.bullet_list(report.notes, "note"), ident="warnings"))
    body.append(html.section("Axis system and sign checks", html.paragraph(
        f"All quantities are in {FRAME} (TYDEX W-axis): x forward, y left, z up, so a "
        "loaded tyre has Fz > 0; SI units, angles in degrees on the plots. For positive "
        "slips: Fy < 0 for α > 0, Mz > 0 (aligning) for small α > 0, Fx > 0 (driving) for "
        "κ > 0. κ = (ΩR_e − V_x)/|V_x|, tan α = V_sy/|V_x|."),
        html.table(["check", "expected", "model (nominal load)", "data (median)", "ok"],
                   [[c["check"], c["expected"], html.number(c["model"]),
                     html.number(c["data"]), html.status("pass" if c["ok"] else "fail")]
                    for c in report.sign_checks], numeric=(2, 3), raw=(4,)),
        ident="axes"))
    return body


#: (kind, pattern) of a warning, first match wins
_WARNING_KINDS = (
    ("check error", "check error:"),
    ("check warning", "check warning:"),
    ("sign check", "sign check"),
    ("kept at start: not excited", "kept at start, not excited"),
    ("kept at start: not identified", "kept at start, not identified"),
    ("at a bound", "at a bound"),
    ("correlation", "correlated above"),
    ("skipped", "was skipped"),
    ("failed", "failed"),
    ("not identified", "not identified"),
    ("tyre size", "another tyre size"),
    ("valid range", "valid range"),
    ("parameters differ", "differ from the fit result"),
)
_STAGE_PREFIX = re.compile(r"^stage (\S+?)(?::\s*|\s+)(.*)$", re.DOTALL)


def grouped_warnings(warnings: Sequence[str]) -> list[list[str]]:
    """Rows ``[stage, kind, warning]``: the warnings grouped per stage (in order of first
    appearance; ``—`` for the report's own checks, last) and kind."""
    groups: dict[tuple[str, str], list[str]] = {}
    for text in warnings:
        match = _STAGE_PREFIX.match(text)
        stage, rest = (match.group(1), match.group(2)) if match else ("—", text)
        kind = next((k for k, pattern in _WARNING_KINDS if pattern in text), "other")
        groups.setdefault((stage, kind), []).append(rest)
    first = {stage: i for i, (stage, _) in reversed(list(enumerate(groups)))}
    keys = sorted(groups, key=lambda k: (k[0] == "—", first[k[0]]))
    return [[stage, kind, line] for stage, kind in keys for line in groups[(stage, kind)]]


def _figure_block(figures: Sequence[ReportFigure]) -> str:
    return '<div class="figures">' + "".join(
        html.figure(f.png(), f"{f.title} — {f.panel}" if f.panel else f.title,
                    attrs={"class": "panel", "data-figure": f.name, "data-panel": f.panel})
        for f in figures) + "</div>"


"""Fit results: frozen, typed, with a text report (lmfit style), JSON and back.

A stage ends with one verdict: ``fitted`` (its free parameters determined by the data),
``not identified`` (it ran, but the data do not determine it: it keeps its start values),
``skipped`` (no qualifying data, or a stage it builds on was skipped) or ``failed`` (the
optimiser did not converge; it keeps its start values). Parameters a stage kept at their
start values are listed as :class:`Held` with the reason as data: *not excited* (the
condition their term needs was not varied: a load term at one held load) or *not
identified* (the fit could not determine them).
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from tyrefit.params import ParameterSet

STRONG_CORRELATION = 0.95
SCHEMA = "tyrefit.fit-result/2"
VERDICTS = ("fitted", "not identified", "skipped", "failed")


@dataclass(frozen=True)
class ChannelMetrics:
    """Goodness of fit of one channel (on a stage's points, or on all kept rows)."""

    channel: str
    n: int
    rmse: float
    nrmse_pct: float  # RMSE as % of the channel's peak |value| in the data
    r2: float
    peak: float

    def to_dict(self) -> dict[str, Any]:
        return {"n": self.n, "rmse": _num(self.rmse), "nrmse_pct": _num(self.nrmse_pct),
                "r2": _num(self.r2), "peak": _num(self.peak)}

    @classmethod
    def from_dict(cls, channel: str, doc: Mapping[str, Any]) -> ChannelMetrics:
        return cls(channel, int(doc.get("n", 0)), _float(doc.get("rmse")),
                   _float(doc.get("nrmse_pct")), _float(doc.get("r2")),
                   _float(doc.get("peak")))


@dataclass(frozen=True)
class VariedParameter:
    """A parameter a stage fitted: value, standard error, start and bounds."""

    name: str
    value: float
    stderr: float | None
    start: float
    bounds: tuple[float, float]
    at_bound: bool


@dataclass(frozen=True)
class Held:
    """A parameter a stage kept at its start value, and why.

    ``kind``: ``not excited`` (``channel`` names the condition the data did not vary,
    ``detail`` how many held levels or what slip span were found and needed) or ``not
    identified`` (``detail["test"]``: ``stderr``, ``correlation``, ``singular`` or
    ``stage``)."""

    name: str
    kind: str
    reason: str
    channel: str | None = None
    detail: Mapping[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        return {"name": self.name, "kind": self.kind, "reason": self.reason,
                "channel": self.channel, "detail": dict(self.detail)}

    @classmethod
    def from_dict(cls, doc: Mapping[str, Any]) -> Held:
        return cls(str(doc["name"]), str(doc["kind"]), str(doc.get("reason", "")),
                   doc.get("channel"), dict(doc.get("detail") or {}))


@dataclass(frozen=True)
class Covariance:
    """Covariance matrix of named parameters (SI units of the parameters)."""

    names: tuple[str, ...]
    matrix: np.ndarray

    def stderr(self) -> np.ndarray:
        return np.sqrt(np.clip(np.diag(self.matrix), 0.0, None))

    def correlations(self) -> tuple[tuple[str, str, float], ...]:
        """Every pair's correlation coefficient."""
        sigma = self.stderr()
        out = []
        for i, a in enumerate(self.names):
            for k in range(i + 1, len(self.names)):
                if sigma[i] > 0 and sigma[k] > 0:
                    r = float(self.matrix[i, k] / (sigma[i] * sigma[k]))
                    if math.isfinite(r):
                        out.append((a, self.names[k], max(-1.0, min(1.0, r))))
        return tuple(out)

    def to_dict(self) -> dict[str, Any]:
        return {"names": list(self.names),
                "matrix": [[_num(float(x)) for x in row] for row in self.matrix]}

    @classmethod
    def from_dict(cls, doc: Mapping[str, Any] | None) -> Covariance | None:
        if not doc:
            return None
        matrix = np.array([[_float(x) for x in row] for row in doc["matrix"]], dtype=float)
        return cls(tuple(doc["names"]), matrix.reshape(len(doc["names"]), -1))


@dataclass(frozen=True)
class StageResult:
    """What one stage did (``status``: one of :data:`VERDICTS`)."""

    name: str
    title: str
    status: str
    reason: str = ""
    n_points: int = 0
    segments: tuple[int, ...] = ()
    metrics: tuple[ChannelMetrics, ...] = ()
    varied: tuple[VariedParameter, ...] = ()
    held: tuple[Held, ...] = ()
    covariance: Covariance | None = None
    nfev: int = 0
    success: bool = True
    message: str = ""
    seconds: float = 0.0
    selection: str = ""
    primary: bool = False
    raw: Any = field(default=None, compare=False, repr=False)

    @property
    def frozen(self) -> dict[str, str]:
        """Parameters kept at their start values because the data do not excite them."""
        return {h.name: h.reason for h in self.held if h.kind == "not excited"}

    @property
    def not_identified(self) -> dict[str, str]:
        """Parameters kept at their start values because the fit could not determine them."""
        return {h.name: h.reason for h in self.held if h.kind == "not identified"}

    @property
    def correlations(self) -> tuple[tuple[str, str, float], ...]:
        return self.covariance.correlations() if self.covariance is not None else ()

    @property
    def strong_correlations(self) -> tuple[tuple[str, str, float], ...]:
        """Parameter pairs with |correlation| > 0.95 (near-singular)."""
        return tuple(c for c in self.correlations if abs(c[2]) > STRONG_CORRELATION)

    def to_dict(self) -> dict[str, Any]:
        return {
            "name": self.name, "title": self.title, "status": self.status,
            "reason": self.reason, "n_points": self.n_points, "segments": list(self.segments),
            "selection": self.selection, "primary": self.primary,
            "metrics": {m.channel: m.to_dict() for m in self.metrics},
            "parameters": {p.name: {"value": p.value, "stderr": _num(p.stderr),
                                    "start": p.start, "bounds": [_num(b) for b in p.bounds],
                                    "at_bound": p.at_bound} for p in self.varied},
            "frozen": self.frozen,
            "not_identified": self.not_identified,
            "held": [h.to_dict() for h in self.held],
            "covariance": self.covariance.to_dict() if self.covariance is not None else None,
            "correlations": [[a, b, r] for a, b, r in self.correlations],
            "strong_correlations": [[a, b, r] for a, b, r in self.strong_correlations],
            "nfev": self.nfev, "success": self.success, "message": self.message,
            "seconds": round(self.seconds, 4),
        }

    @classmethod
    def from_dict(cls, doc: Mapping[str, Any]) -> StageResult:
        varied = tuple(
            VariedParameter(name, float(p["value"]), _float(p.get("stderr"), None),
                            float(p["start"]),
                            tuple(_float(b, math.inf if i else -math.inf)
                                  for i, b in enumerate(p.get("bounds") or (None, None))),
                            bool(p.get("at_bound", False)))
            for name, p in (doc.get("parameters") or {}).items())
        held = tuple(Held.from_dict(h) for h in doc.get("held") or ())
        return cls(
            name=str(doc["name"]), title=str(doc.get("title", "")), status=str(doc["status"]),
            reason=str(doc.get("reason", "")), n_points=int(doc.get("n_points", 0)),
            segments=tuple(int(s) for s in doc.get("segments") or ()),
            metrics=tuple(ChannelMetrics.from_dict(c, m)
                          for c, m in (doc.get("metrics") or {}).items()),
            varied=varied, held=held, covariance=Covariance.from_dict(doc.get("covariance")),
            nfev=int(doc.get("nfev", 0)), success=bool(doc.get("success", True)),
            message=str(doc.get("message", "")), seconds=float(doc.get("seconds", 0.0)),
            selection=str(doc.get("selection", "")), primary=bool(doc.get("primary", False)))


@dataclass(frozen=True)
class FitResult:
    """The result of :func:`tyrefit.fit.fit`: final parameters and every stage's story.

    ``headline``: per channel, the error of the final parameters on every kept row of
    the data (not on the binned points); ``findings``: what the validity check of the
    fitted parameters found (the checks of ``tyrefit check``)."""

    model: str
    params: ParameterSet
    start: ParameterSet
    stages: tuple[StageResult, ...]
    plan: dict[str, Any]
    provenance: dict[str, Any]
    warnings: tuple[str, ...] = ()
    headline: tuple[ChannelMetrics, ...] = ()
    findings: tuple[dict[str, Any], ...] = ()

    def tyre(self):
        """The fitted tyre (a :class:`tyrefit.Tyre`: evaluate it, ``save`` it)."""
        from tyrefit.models import get
        from tyrefit.tyre import Tyre

        return Tyre(get(self.model), self.params)

    @property
    def success(self) -> bool:
        """True when no primary stage failed and the fitted parameters pass the
        validity check (no error finding)."""
        return not self.failed_stages and not self.errors

    @property
    def failed_stages(self) -> list[StageResult]:
        """Failed stages that make the fit fail: primary ones (the stages of the channels
        the data are mainly about, and stages asked for by name)."""
        return [s for s in self.stages if s.status == "failed" and s.primary]

    @property
    def errors(self) -> list[dict[str, Any]]:
        """Validity findings of severity ``error``."""
        return [f for f in self.findings if f.get("severity") == "error"]

    def stage(self, name: str) -> StageResult:
        for s in self.stages:
            if s.name == name:
                return s
        raise KeyError(name)

    def fitted_names(self) -> list[str]:
        """Every parameter some stage fitted (and kept)."""
        return [p.name for s in self.stages if s.status == "fitted" for p in s.varied]

    def counts(self) -> dict[str, int]:
        """Number of stages per verdict."""
        return {v: sum(s.status == v for s in self.stages) for v in VERDICTS}

    def to_dict(self) -> dict[str, Any]:
        changed = self.start.diff(self.params)
        return {
            "schema": SCHEMA,
            "model": self.model,
            "success": self.success,
            "headline": {m.channel: m.to_dict() for m in self.headline},
            "stages": [s.to_dict() for s in self.stages],
            "parameters": self.params.to_dict(),
            "start": self.start.to_dict(),
            "changed_from_start": {k: {"start": a, "fitted": b} for k, (a, b) in
                                   changed.items()},
            "findings": [dict(f) for f in self.findings],
            "plan": self.plan,
            "provenance": self.provenance,
            "warnings": list(self.warnings),
        }

    @classmethod
    def from_dict(cls, doc: Mapping[str, Any]) -> FitResult:
        """The result a :meth:`to_json` document describes (schema 1 or 2)."""
        from tyrefit.models import get

        model = get(str(doc["model"]))
        params = model.spec.make(dict(doc["parameters"]))
        start_values = doc.get("start") or {
            **dict(doc["parameters"]),
            **{k: v["start"] for k, v in (doc.get("changed_from_start") or {}).items()}}
        return cls(model=model.name, params=params, start=model.spec.make(dict(start_values)),
                   stages=tuple(StageResult.from_dict(s) for s in doc.get("stages") or ()),
                   plan=dict(doc.get("plan") or {}),
                   provenance=dict(doc.get("provenance") or {}),
                   warnings=tuple(doc.get("warnings") or ()),
                   headline=tuple(ChannelMetrics.from_dict(c, m)
                                  for c, m in (doc.get("headline") or {}).items()),
                   findings=tuple(dict(f) for f in doc.get("findings") or ()))

    def to_json(self, indent: int = 2) -> str:
        return json.dumps(self.to_dict(), indent=indent, default=_json_default)

    def summary(self) -> str:
        """A short summary: headline errors on all kept rows, verdicts, grouped warnings."""
        counts = self.counts()
        lines = [f"fit {self.model}: {'success' if self.success else 'FAILED'}; stages: "
                 + ", ".join(f"{n} {v}" for v, n in counts.items() if n)]
        if self.headline:
            lines.append("error on all kept rows: " + ", ".join(
                f"{m.channel} {m.nrmse_pct:.2f} % of peak (R² {m.r2:.3f}, {m.n} rows)"
                for m in self.headline))
        for s in self.stages:
            if s.status == "fitted" and not s.held:
                continue
            line = f"  {s.name}: {s.status}"
            if s.reason:
                line += f" ({s.reason})"
            held = _grouped_held(s.held)
            if held:
                line += "; kept at start: " + "; ".join(held)
            lines.append(line)
        for f in self.findings:
            lines.append(f"  check {f.get('severity', '')}: {f.get('parameter') or '-'}: "
                         f"{f.get('message', '')}")
        strong = [(s.name, len(s.strong_correlations)) for s in self.stages
                  if s.strong_correlations]
        if strong:
            lines.append("  strongly correlated pairs (|r| > 0.95): " + ", ".join(
                f"{name} {n}" for name, n in strong) + " (see the report or --json)")
        return "\n".join(lines)

    def report(self) -> str:
        """A readable fixed-section text report, one block per stage."""
        counts = self.counts()
        lines = [f"[[tyrefit fit: model {self.model}]]",
                 f"    status   = {'success' if self.success else 'FAILED'}",
                 f"    stages   = {len(self.stages)} ("
                 + ", ".join(f"{n} {v}" for v, n in counts.items()) + ")"]
        for key in ("inputs", "start", "plan", "tyrefit_version"):
            if key in self.provenance:
                lines.append(f"    {key:<8} = {_short(self.provenance[key])}")
        if self.headline:
            lines.append("[[Headline]] (final parameters, every kept row)")
            lines += [_metric_line(m) for m in self.headline]
        for s in self.stages:
            lines += ["", f"[[Stage {s.name}: {s.title}]]  {s.status.upper()}"]
            if s.reason:
                lines.append(f"    reason   = {s.reason}")
            if s.status == "skipped" and not s.held:
                continue
            lines += [f"    data     = {s.n_points} points ({s.selection})",
                      f"    nfev     = {s.nfev}   success = {s.success}   "
                      f"time = {s.seconds:.2f} s",
                      f"    message  = {s.message}"]
            if s.metrics:
                lines.append("[[Metrics]]")
                lines += [_metric_line(m) for m in s.metrics]
            if s.varied:
                lines.append("[[Variables]]")
            for p in s.varied:
                err = "" if p.stderr is None else f" +/- {p.stderr:.4g}"
                rel = ("" if p.stderr is None or p.value == 0
                       else f" ({abs(p.stderr / p.value) * 100:.2f}%)")
                flag = "  AT BOUND" if p.at_bound else ""
                lines.append(f"    {p.name:<10} = {p.value:.8g}{err}{rel} "
                             f"(init = {p.start:.6g}){flag}")
            for kind in ("not excited", "not identified"):
                held = [h for h in s.held if h.kind == kind]
                if held:
                    lines.append(f"[[Kept at start: {kind}]]")
                    lines += [f"    {h.name:<10} {h.reason}" for h in held]
            strong = s.strong_correlations
            if strong:
                lines.append("[[Correlations]] (|C| > 0.95, near-singular)")
                lines += [f"    C({a}, {b}) = {r:+.4f}" for a, b, r in strong]
        if self.findings:
            lines += ["", "[[Validity check of the fitted parameters]]"]
            lines += [f"    {f.get('severity', '').upper():<8} {f.get('parameter') or '-':<8} "
                      f"{f.get('message', '')}" for f in self.findings]
        if self.warnings:
            lines += ["", "[[Warnings]]"] + [f"    {w}" for w in self.warnings]
        return "\n".join(lines)


def _metric_line(m: ChannelMetrics) -> str:
    return (f"    {m.channel:<6} RMSE = {m.rmse:.6g}   NRMSE = {m.nrmse_pct:.3f} % of peak "
            f"{m.peak:.6g}   R² = {m.r2:.6f}   n = {m.n}")


def _grouped_held(held: tuple[Held, ...]) -> list[str]:
    """Held parameters grouped by kind and the condition or test behind it."""
    groups: dict[str, list[str]] = {}
    for h in held:
        if h.kind == "not excited":
            key = f"{h.channel} not varied" if h.channel else "not excited"
        else:
            key = f"not identified ({h.detail.get('test', 'fit')})"
        groups.setdefault(key, []).append(h.name)
    return [f"{key}: {', '.join(names)}" for key, names in groups.items()]


def _num(x: float | None) -> float | None:
    if x is None:
        return None
    return None if not math.isfinite(x) else float(x)


def _float(x: Any, default: float | None = math.nan) -> float | None:
    return default if x is None else float(x)


def _short(value: Any) -> str:
    text = json.dumps(value, default=_json_default) if not isinstance(value, str) else value
    return text if len(text) < 160 else text[:157] + "..."


def _json_default(value: Any) -> Any:
    if hasattr(value, "tolist"):
        return value.tolist()
    return str(value)

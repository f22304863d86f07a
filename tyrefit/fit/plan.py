"""Fit plans as data: a :class:`FitPlan` is an ordered list of :class:`Stage`.

A stage names the data it uses (a :class:`Selector` over conditioned segments), the
channels it fits, the parameters it frees, start values and bounds, per-channel scaling,
the loss, and the method. Plans are TOML files; a fittable model names its built-in
default in its traits (``traits.plan``, a file in ``tyrefit/fit/plans/``). Quantities
in plans may carry units (``"0.3 deg"``); they are parsed once into SI.

A plan file looks like::

    [plan]
    model = "mf61"            # or a family (traits.family): "mf" is mf52/mf61/mf62

    [[stage]]
    name = "fx0"
    title = "pure longitudinal force"
    channels = ["fx"]
    vary = ["PCX1", "PDX1", "PDX2", "PKX1"]
    select = { classes = ["kappa_sweep"], abs_max = { alpha = "0.3 deg" } }
    loss = "soft_l1"
    relaxation = ["LONGITUDINAL_STIFFNESS"]   # also freed when the data are transient
    optional = true           # skipped (with the reason) when no data qualify
    after = ["fy0"]           # skipped when one of these earlier stages was skipped
    ordered = [["PDX2", "PDX1"]]   # pairs kept low <= high during the fit
    primary = true            # a stage of a channel the data are mainly about: its
                              # failure fails the fit (other stages warn and keep starts)
    [stage.requires]          # parameters kept at their start values unless the data
    fz = ["PDX2"]             # hold >= 2 levels of that channel (held channels fz,
    kappa = ["PKX1"]          # gamma, p, vx) or span a slip range (kappa, alpha, phit)
    [stage.quadratic]         # terms quadratic in the channel: >= 3 held levels
    p = ["PPX4"]

A stage that is not ``optional`` and finds no qualifying data is an error; so is a fit in
which every stage was skipped. Stages chosen by name (``tyrefit fit --stages``) are
required. ``after`` names the earlier stages whose results a stage builds on (Mz0 on
Fy0, combined Fx on Fx0): without them it would fit its parameters around start values
that were never fitted, so it is skipped too; a name not in the plan is ignored (the
start file then stands in for that stage).

With transient data (finite-rate sweeps, the rig's ``--transient`` mode or
``tyrefit fit --dynamics transient``) every stage that fits forces or moments is evaluated
through the relaxation-length model on the unbinned time series, and its ``relaxation``
parameters are fitted with it. ``transient = true`` marks a stage that needs such data.
``once = true`` marks a start-value stage (a few parameters first, from a template) that
a transient fit's later passes, which start from fitted values, do not repeat.
"""

from __future__ import annotations

import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from importlib import resources
from pathlib import Path
from typing import Any

from tyrefit import models
from tyrefit.core import TyreModel
from tyrefit.errors import ConfigError, did_you_mean
from tyrefit.units import parse_quantity

LOSSES = ("linear", "soft_l1", "huber", "cauchy")
METHODS = ("least_squares", "multistart", "differential_evolution")
SCALINGS = ("peak", "load", "none")
EXCITATION_CHANNELS = ("fz", "gamma", "p", "vx", "kappa", "alpha", "phit")


@dataclass(frozen=True)
class Selector:
    """Which conditioned points a stage uses.

    ``classes``: segment classes that qualify (empty: every kept segment);
    ``abs_max`` / ``abs_min``: limits on |channel| in SI (e.g. |alpha| <= 0.3 deg);
    ``max_points``: a cap (points are thinned evenly, deterministically).
    """

    classes: tuple[str, ...] = ()
    abs_max: Mapping[str, float] = field(default_factory=dict)
    abs_min: Mapping[str, float] = field(default_factory=dict)
    max_points: int | None = None

    def describe(self) -> str:
        parts = []
        if self.classes:
            parts.append("segments " + "/".join(self.classes))
        parts += [f"|{k}| <= {v:.4g}" for k, v in self.abs_max.items()]
        parts += [f"|{k}| >= {v:.4g}" for k, v in self.abs_min.items()]
        return ", ".join(parts) or "all kept points"


@dataclass(frozen=True)
class Stage:
    """One fit stage (see the module docstring for the TOML form)."""

    name: str
    channels: tuple[str, ...]
    vary: tuple[str, ...]
    title: str = ""
    select: Selector = field(default_factory=Selector)
    start: Mapping[str, float] = field(default_factory=dict)
    bounds: Mapping[str, tuple[float, float]] = field(default_factory=dict)
    scale: str | Mapping[str, float] = "peak"
    loss: str = "soft_l1"
    method: str = "least_squares"
    starts: int = 8
    optional: bool = False
    after: tuple[str, ...] = ()
    ordered: tuple[tuple[str, str], ...] = ()
    requires: Mapping[str, tuple[str, ...]] = field(default_factory=dict)
    quadratic: Mapping[str, tuple[str, ...]] = field(default_factory=dict)
    primary: bool = False
    options: Mapping[str, Any] = field(default_factory=dict)
    transient: bool = False
    relaxation: tuple[str, ...] = ()
    once: bool = False
    max_nfev: int | None = None

    def with_changes(self, **changes: Any) -> Stage:
        return replace(self, **changes)


@dataclass(frozen=True)
class FitPlan:
    """An ordered list of stages for one model (or model family)."""

    model: str
    stages: tuple[Stage, ...]
    source: str = "built-in"

    def stage(self, name: str) -> Stage:
        for s in self.stages:
            if s.name == name:
                return s
        raise ConfigError(f"plan has no stage '{name}'",
                          hint=did_you_mean(name, [s.name for s in self.stages]))

    def names(self) -> list[str]:
        return [s.name for s in self.stages]

    def only(self, names: list[str]) -> FitPlan:
        """The plan restricted to some stages (in plan order). Stages asked for by name
        are required and primary: one without qualifying data is an error, not a skip,
        and one that fails fails the fit."""
        for n in names:
            self.stage(n)
        return replace(self, stages=tuple(replace(s, optional=False, primary=True)
                                          for s in self.stages if s.name in names))

    def to_dict(self) -> dict[str, Any]:
        """A JSON-friendly description (for results and provenance)."""
        return {
            "model": self.model, "source": self.source,
            "stages": [{"name": s.name, "channels": list(s.channels), "vary": list(s.vary),
                        "select": s.select.describe(), "loss": s.loss, "method": s.method,
                        "optional": s.optional, "after": list(s.after),
                        "primary": s.primary,
                        "transient": s.transient}
                       for s in self.stages],
        }


_STAGE_KEYS = {"name", "title", "channels", "vary", "select", "start", "bounds", "scale",
               "loss", "method", "starts", "optional", "after", "ordered", "requires",
               "quadratic", "primary",
               "options", "transient", "relaxation", "once", "max_nfev"}
_SELECT_KEYS = {"classes", "abs_max", "abs_min", "max_points"}


def load_plan(path: str | Path) -> FitPlan:
    """Read a plan TOML file (strict keys, errors name the file and stage)."""
    path = Path(path)
    if not path.is_file():
        raise ConfigError("no such plan file", path=path)
    try:
        doc = tomllib.loads(path.read_text(encoding="utf-8"))
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise ConfigError(f"not valid TOML: {exc}", path=path) from None
    try:
        return plan_from_dict(doc, source=str(path))
    except ConfigError as exc:
        raise exc.located(path=path) from None


def plan_from_dict(doc: Mapping[str, Any], source: str = "dict") -> FitPlan:
    """Build a :class:`FitPlan` from the parsed TOML structure."""
    unknown = set(doc) - {"plan", "stage"}
    if unknown:
        key = sorted(unknown)[0]
        raise ConfigError(f"unknown top-level key '{key}'",
                          hint=did_you_mean(key, ["plan", "stage"]))
    head = doc.get("plan", {})
    model = str(head.get("model", ""))
    raw_stages = doc.get("stage", [])
    if not raw_stages:
        raise ConfigError("the plan has no [[stage]] entries")
    stages = tuple(_stage(raw, i) for i, raw in enumerate(raw_stages))
    names = [s.name for s in stages]
    dupes = {n for n in names if names.count(n) > 1}
    if dupes:
        raise ConfigError(f"stage name '{sorted(dupes)[0]}' is used twice")
    for i, stage in enumerate(stages):
        for name in stage.after:
            if name not in names[:i]:
                raise ConfigError(f"stage '{stage.name}': after = '{name}' is not an earlier "
                                  "stage of the plan", hint=did_you_mean(name, names[:i]))
    return FitPlan(model=model, stages=stages, source=source)


def _stage(raw: Mapping[str, Any], index: int) -> Stage:
    where = f"stage {index + 1}"
    if not isinstance(raw, Mapping):
        raise ConfigError(f"{where} is not a table")
    for key in raw:
        if key not in _STAGE_KEYS:
            raise ConfigError(f"{where}: unknown key '{key}'",
                              hint=did_you_mean(key, _STAGE_KEYS))
    for key in ("name", "channels", "vary"):
        if key not in raw:
            raise ConfigError(f"{where}: missing '{key}'",
                              hint='a stage needs name, channels and vary, e.g. name = "fy0", '
                              'channels = ["fy"], vary = ["PDY1", "PKY1"]')
    name = str(raw["name"])
    where = f"stage '{name}'"
    loss = str(raw.get("loss", "soft_l1"))
    method = str(raw.get("method", "least_squares"))
    _choice(where, "loss", loss, LOSSES)
    _choice(where, "method", method, METHODS)
    scale = raw.get("scale", "peak")
    if isinstance(scale, str):
        _choice(where, "scale", scale, SCALINGS)
    elif isinstance(scale, Mapping):
        scale = {str(k): float(v) for k, v in scale.items()}
    else:
        raise ConfigError(f"{where}: scale must be one of {SCALINGS} or a table of numbers")
    requires = _excitation(raw, "requires", where)
    quadratic = _excitation(raw, "quadratic", where)
    bounds = {}
    for pname, pair in dict(raw.get("bounds", {})).items():
        if not (isinstance(pair, list) and len(pair) == 2):
            raise ConfigError(f"{where}: bounds.{pname} must be [low, high]")
        lo, hi = float(pair[0]), float(pair[1])
        if not lo < hi:
            raise ConfigError(f"{where}: bounds.{pname} = [{lo}, {hi}] is empty")
        bounds[str(pname)] = (lo, hi)
    return Stage(
        name=name,
        title=str(raw.get("title", "")),
        channels=tuple(str(c) for c in raw["channels"]),
        vary=tuple(str(v) for v in raw["vary"]),
        select=_selector(raw.get("select", {}), where),
        start={str(k): float(v) for k, v in dict(raw.get("start", {})).items()},
        bounds=bounds,
        scale=scale,
        loss=loss,
        method=method,
        starts=int(raw.get("starts", 8)),
        optional=bool(raw.get("optional", False)),
        after=tuple(str(n) for n in raw.get("after", ())),
        ordered=_ordered(raw.get("ordered", ()), where),
        requires=requires,
        quadratic=quadratic,
        primary=bool(raw.get("primary", False)),
        options=dict(raw.get("options", {})),
        transient=bool(raw.get("transient", False)),
        relaxation=tuple(str(n) for n in raw.get("relaxation", ())),
        once=bool(raw.get("once", False)),
        max_nfev=int(raw["max_nfev"]) if "max_nfev" in raw else None,
    )


def _excitation(raw: Mapping[str, Any], key: str, where: str
                ) -> dict[str, tuple[str, ...]]:
    out = {}
    for channel, names in dict(raw.get(key, {})).items():
        if channel not in EXCITATION_CHANNELS:
            raise ConfigError(f"{where}: {key}.{channel}: not an excitation channel",
                              hint=did_you_mean(channel, EXCITATION_CHANNELS))
        out[channel] = tuple(str(n) for n in names)
    return out


def _ordered(raw: Any, where: str) -> tuple[tuple[str, str], ...]:
    pairs = []
    for pair in raw:
        if not (isinstance(pair, list) and len(pair) == 2):
            raise ConfigError(f"{where}: ordered must be a list of [low, high] name pairs",
                              hint='e.g. ordered = [["UMIN", "UMAX"]]')
        pairs.append((str(pair[0]), str(pair[1])))
    return tuple(pairs)


def _selector(raw: Mapping[str, Any], where: str) -> Selector:
    for key in raw:
        if key not in _SELECT_KEYS:
            raise ConfigError(f"{where}: select: unknown key '{key}'",
                              hint=did_you_mean(key, _SELECT_KEYS))

    def limits(table: Mapping[str, Any]) -> dict[str, float]:
        from tyrefit.conventions import GLOSSARY

        out = {}
        for channel, value in table.items():
            if channel not in GLOSSARY:
                raise ConfigError(f"{where}: select: unknown channel '{channel}'",
                                  hint=did_you_mean(channel, GLOSSARY))
            out[channel] = parse_quantity(str(value), GLOSSARY[channel].dimension)[0]
        return out

    cap = raw.get("max_points")
    return Selector(
        classes=tuple(str(c) for c in raw.get("classes", ())),
        abs_max=limits(raw.get("abs_max", {})),
        abs_min=limits(raw.get("abs_min", {})),
        max_points=int(cap) if cap is not None else None,
    )


def _choice(where: str, key: str, value: str, choices: tuple[str, ...]) -> None:
    if value not in choices:
        raise ConfigError(f"{where}: {key} = '{value}' is not one of {', '.join(choices)}",
                          hint=did_you_mean(value, choices))


def default_plan(model_name: str) -> FitPlan:
    """The built-in plan of model ``model_name`` (``traits.plan``: a file name in
    ``tyrefit/fit/plans/`` or an absolute path; error if the model has none)."""
    name = models.get(model_name).traits.plan
    if name is None:
        fittable = [n for n in models.available() if models.get(n).traits.plan]
        raise ConfigError(f"model '{model_name}' has no built-in fit plan",
                          hint="fittable models: " + ", ".join(sorted(fittable))
                          + "; or pass --plan FILE")
    if Path(name).is_absolute():
        return load_plan(name)
    text = resources.files("tyrefit.fit.plans").joinpath(name).read_text(encoding="utf-8")
    return plan_from_dict(tomllib.loads(text), source=f"built-in {name}")


def for_model(model: TyreModel, plan: FitPlan) -> FitPlan:
    """A family plan (``model = "mf"``, a ``traits.family``) names parameters of every
    member; keep the ones this member has. Names no member knows stay, so that typos
    are still caught."""
    family = plan.model.lower()
    if not family or family == model.name or models.is_model_name(family):
        return plan
    members = [m for m in map(models.get, models.available()) if m.traits.family == family]
    known = set().union(*(set(m.spec) for m in members)) if members else set()

    def keep(name: str) -> bool:
        return name in model.spec or name not in known

    stages = tuple(
        s.with_changes(
            vary=tuple(n for n in s.vary if keep(n)),
            start={k: v for k, v in s.start.items() if keep(k)},
            bounds={k: v for k, v in s.bounds.items() if keep(k)},
            requires={c: tuple(n for n in names if keep(n))
                      for c, names in s.requires.items()})
        for s in plan.stages)
    return replace(plan, stages=stages)

"""Start values for a fit: nominal values checked before fitting, and model-aware guesses.

Nominal values (FNOMIN, UNLOADED_RADIUS, NOMPRES, LONGVL for the Magic Formula; each
model's own names for them, such as guo_xu's R0) come, in this order, from options, a
start file, or the data (:func:`tyrefit.conditioning.suggest_nominals`); a missing one is
an error with a suggestion. Geometry (WIDTH, RIM_RADIUS, ...) comes from options, a start
file, or the data's metadata (a tyre size such as "205/60 R15" or "18.0x6.0-10" in a
title: :func:`geometry_from_size`); what still comes from the template is named in a
warning note (:class:`StartNote`). Magic Formula validity ranges cover the data with a
margin and are never narrower than the start's (:func:`_ranges`). Without a start file
the model's template is scaled to the data: the parameters proportional to the cornering
and slip stiffness and to the friction are multiplied by the ratio of the value the data
show (slope at the origin, peak force / load at the nominal load) to the value the model
gives at the same points. Each model's traits say which parameters those are
(``traits.start``, the values of a :class:`StartRecipe`: :func:`recipe_for`); no
per-model code.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from dataclasses import dataclass, fields
from typing import Any

import numpy as np
import pandas as pd

from tyrefit.core import TyreModel, as_inputs
from tyrefit.errors import ConfigError, FitError, did_you_mean
from tyrefit.fit.data import FitData, inputs_from
from tyrefit.params import ParameterSet


@dataclass(frozen=True)
class StartRecipe:
    """Which parameters carry the nominal values and the stiffness/friction magnitudes;
    ``geometry``: geometry and inertia items a template or the defaults supply (flagged
    unless given); ``radius_scaled``: lengths scaled with the free radius when the start
    is the template (they must stay below it, or keep their ratio to it)."""

    load: str = "FNOMIN"
    radius: str | None = "UNLOADED_RADIUS"
    pressure: tuple[str, ...] = ()
    speed: str | None = None
    cornering: tuple[str, ...] = ()
    longitudinal: tuple[str, ...] = ()
    lateral_friction: tuple[str, ...] = ()
    longitudinal_friction: tuple[str, ...] = ()
    vertical_stiffness: str | None = None
    template: str | None = None
    limit_ranges: bool = False
    required: tuple[str, ...] = ("FNOMIN", "UNLOADED_RADIUS")
    geometry: tuple[str, ...] = ()
    radius_scaled: tuple[str, ...] = ()


@dataclass(frozen=True)
class StartNote:
    """A note on the start values. ``kind``: ``nominal`` (where a nominal value came
    from), ``geometry`` (given or read geometry), ``template_geometry`` (geometry and
    inertia items that came from the template: ``severity`` ``warning``), ``radius``
    (lengths scaled with the free radius), ``ranges`` (validity ranges), ``scaled``
    (template scaled to the data), ``ignored`` (a given value the model has no place
    for); ``parameters``: the names it concerns. ``str(note)`` is its text."""

    text: str
    kind: str
    parameters: tuple[str, ...] = ()
    severity: str = "info"

    def __str__(self) -> str:
        return self.text


def recipe_for(model: TyreModel) -> StartRecipe:
    """The start recipe the model's traits declare (``traits.start``; empty: the
    defaults)."""
    values = dict(model.traits.start)
    known = {f.name for f in fields(StartRecipe)}
    for key in values:
        if key not in known:
            raise ConfigError(f"model '{model.name}': unknown start-recipe item '{key}'",
                              hint=did_you_mean(key, known) or "items: " + ", ".join(known))
    return StartRecipe(**values)


#: slip windows for the small-slip slope and the pure-slip selections
_SLOPE_ALPHA = math.radians(1.5)
_SLOPE_KAPPA = 0.015
_PURE_KAPPA = 0.005
_PURE_ALPHA = math.radians(0.3)

#: smallest written slip ranges, |kappa| [-] and |alpha| [rad]: the limit mode clips the
#: inputs to KPUMIN..KPUMAX and ALPMIN..ALPMAX, so ranges shrunk to small-slip data would
#: clip every simulation (a wheel locks at kappa = -1)
MIN_SLIP_RANGE = {"kappa": 1.0, "alpha": 0.5}
#: margin around the data's slip, camber and pressure extents (fraction of the extent)
RANGE_MARGIN = 0.1
#: written load range: [0.5 min, 1.3 max] of the data's loads
LOAD_RANGE = (0.5, 1.3)


def template_params(model: TyreModel) -> ParameterSet:
    """The parameter set a fit starts from when no start file is given."""
    from tyrefit.tyre import default_params

    recipe = recipe_for(model)
    if recipe.template is None:
        return default_params(model)
    from tyrefit.io.property_files import read_property_file
    from tyrefit.resources import tyres_dir

    _, template = read_property_file(tyres_dir() / recipe.template)
    values = {n: template[n] for n in template if n in model.spec}
    return model.spec.make(values, meta={"source": f"template {recipe.template}"})


def prepare_start(
    model: TyreModel,
    data: FitData,
    start: ParameterSet | None,
    *,
    nominal: Mapping[str, float] | None = None,
    suggestions: Mapping[str, Mapping] | None = None,
    geometry: Mapping[str, float] | None = None,
) -> tuple[ParameterSet, list[StartNote]]:
    """Start parameters for fitting ``model`` to ``data``, and notes saying where each
    nominal value came from, which guesses were made and which geometry came from the
    template.

    ``nominal``: FNOMIN, UNLOADED_RADIUS, NOMPRES, LONGVL in SI (or the model's own names
    for them, such as guo_xu's R0); ``suggestions``: what the data suggest
    (:func:`tyrefit.conditioning.suggest_nominals`); ``geometry``: WIDTH, RIM_RADIUS,
    RIM_WIDTH, ASPECT_RATIO, ... in SI (for example :func:`geometry_from_size`), taking
    precedence over the geometry the data's metadata state (:func:`geometry_from_metadata`:
    a tyre size in a TTC-like title, TYDEX constants), which replaces the template's but
    not a start file's. A radius the tyre size determines is the last resort for the free
    radius, after the options, the start file and the data.
    """
    recipe = recipe_for(model)
    notes: list[StartNote] = []
    params = start if start is not None else template_params(model)
    if start is not None and set(model.spec) - set(start):
        raise FitError("the start file is not for model " + model.name,
                       hint="use a start file of the same model (and version)")
    read = geometry_from_metadata(data.metadata)
    given_geometry = dict(geometry or {})
    values = _nominal_values(model, recipe, params, start is not None, nominal or {},
                             suggestions or {}, {**read, **given_geometry}, notes)
    values.update(_geometry_values(model, recipe, params, start is None, given_geometry, read,
                                   notes))
    if start is None:
        values.update(_radius_scaled(recipe, params, values, notes))
        values.update(_measured_stiffness(model, recipe, suggestions or {}, notes))
    params = params.with_values(**values)
    if recipe.limit_ranges:
        ranges = _ranges(params, data.frame, start_file=start is not None)
        params = params.with_values(**ranges)
        notes.append(StartNote(
            "validity ranges: " + ", ".join(f"{n} = {v:.4g}" for n, v in ranges.items())
            + (" (the start file's widened to cover the data)" if start is not None else
               " (the template's slip and camber ranges widened to cover the data; loads "
               "and pressures from the data)"), "ranges", tuple(ranges)))
    if start is None:
        params = _scale_to_data(model, recipe, params, data.frame, notes)
    return params, notes


def _slots(recipe: StartRecipe) -> tuple[tuple[str, str | None], ...]:
    """(generic name as in options and suggestions, the model's name) of each nominal."""
    return (("FNOMIN", recipe.load), ("UNLOADED_RADIUS", recipe.radius),
            ("LONGVL", recipe.speed), ("NOMPRES", recipe.pressure[0] if recipe.pressure
                                       else None))


def _nominal_values(model, recipe, params, from_file, nominal, suggestions, geometry,
                    notes) -> dict[str, float]:
    out = {}
    slots = [(key, name) for key, name in _slots(recipe) if name and name in model.spec]
    known = {k for pair in slots for k in pair}
    for key in nominal:
        if key not in known:
            notes.append(StartNote(f"{key} = {nominal[key]:.6g} given, but model {model.name} "
                                   "has no such nominal value: ignored", "ignored", (key,),
                                   "warning"))
    for key, name in slots:
        given = nominal.get(name, nominal.get(key))
        if given is not None:
            out[name] = float(given)
            source = "given"
        elif from_file and name not in params.defaulted:
            source = "start file"
        elif key in suggestions:
            out[name] = float(suggestions[key]["value"])
            source = suggestions[key]["source"]
        elif key in geometry:
            out[name] = float(geometry[key])
            source = "tyre size"
        elif name in recipe.required:
            raise FitError(
                f"the nominal value {name} is needed and neither the options, a start file "
                "nor the data give it",
                hint=_nominal_hint(key))
        else:
            source = "template default"
        notes.append(StartNote(f"{name} = {out.get(name, params[name]):.6g} ({source})",
                               "nominal", (name,)))
    for extra in recipe.pressure[1:]:
        if recipe.pressure[0] in out and extra in model.spec:
            out[extra] = out[recipe.pressure[0]]
    return out


def _nominal_hint(name: str) -> str:
    return {
        "UNLOADED_RADIUS": "pass --r0 (the free radius in m), a --start file, or data with "
        "the loaded radius rl at free rolling at two or more loads",
        "FNOMIN": "pass --fnomin (the rated load in N) or a --start file",
    }.get(name, f"pass it as an option or in a --start file ({name})")


def _geometry_values(model, recipe, params, from_template, given, read, notes
                     ) -> dict[str, float]:
    """Geometry items given (first) or read from the data (not over a start file's), and a
    warning naming the template's geometry and inertia items that nothing replaced."""
    out = {}
    for source, values in (("given", given), ("from the data", read)):
        for name, value in values.items():
            if name in out or name in (recipe.radius, "UNLOADED_RADIUS") or (
                    source != "given" and not from_template and name in params
                    and name not in params.defaulted):
                continue
            if name in model.spec:
                out[name] = float(value)
                notes.append(StartNote(f"{name} = {out[name]:.6g} ({source})", "geometry",
                                       (name,)))
            elif source == "given":
                notes.append(StartNote(f"{name} = {float(value):.6g} given, but model "
                                       f"{model.name} has no such parameter: ignored",
                                       "ignored", (name,), "warning"))
    if from_template:
        kept = tuple(n for n in recipe.geometry if n in model.spec and n not in out)
        if kept:
            notes.append(StartNote(
                "geometry and inertia from the template, not from this tyre: "
                + ", ".join(kept) + " (give them as geometry options or in a start file, "
                "or check them before the file is used)", "template_geometry", kept,
                "warning"))
    return out


def _measured_stiffness(model, recipe, suggestions, notes) -> dict[str, float]:
    """The vertical stiffness the data measured (spring-rate ramps) as the start value."""
    name = recipe.vertical_stiffness
    found = suggestions.get("VERTICAL_STIFFNESS")
    if not name or name not in model.spec or found is None:
        return {}
    notes.append(StartNote(f"{name} = {found['value']:.6g} ({found['source']})", "nominal",
                           (name,)))
    return {name: float(found["value"])}


def _radius_scaled(recipe, params, values, notes) -> dict[str, float]:
    """The template's ``radius_scaled`` lengths times new radius / template radius."""
    if recipe.radius not in values or values[recipe.radius] == params[recipe.radius]:
        return {}
    ratio = values[recipe.radius] / params[recipe.radius]
    out = {n: params[n] * ratio for n in recipe.radius_scaled if n in params
           and n not in values}
    if out:
        notes.append(StartNote(
            ", ".join(f"{n} = {v:.4g}" for n, v in out.items()) + f" (the template's, "
            f"scaled with {recipe.radius})", "radius", tuple(out)))
    return out


def _ranges(params: ParameterSet, frame: pd.DataFrame, start_file: bool) -> dict[str, float]:
    """Magic Formula validity ranges: the data with a margin, never narrower than the
    start's slip and camber ranges (the start file's or the template's), nor than
    :data:`MIN_SLIP_RANGE`; loads and pressures cover the data, the nominal values and,
    with a start file, its ranges."""
    out = {}

    def extent(channel: str) -> tuple[float, float] | None:
        if channel not in frame:
            return None
        x = frame[channel].to_numpy(dtype=float)
        x = x[np.isfinite(x)]
        return (float(x.min()), float(x.max())) if x.size else None

    def cover(lo_name: str, hi_name: str, *spans: tuple[float, float] | None) -> None:
        spans = tuple(s for s in spans if s is not None)
        if lo_name in params and hi_name in params and spans:
            out[lo_name] = min(s[0] for s in spans)
            out[hi_name] = max(s[1] for s in spans)

    def padded(span: tuple[float, float] | None, floor: float) -> tuple[float, float] | None:
        if span is None:
            return None
        lo, hi = span
        pad = RANGE_MARGIN * max(hi - lo, abs(hi), abs(lo), floor)
        return lo - pad, hi + pad

    def declared(lo_name: str, hi_name: str) -> tuple[float, float] | None:
        return (params[lo_name], params[hi_name]) if lo_name in params else None

    for channel, lo_name, hi_name in (("kappa", "KPUMIN", "KPUMAX"),
                                      ("alpha", "ALPMIN", "ALPMAX")):
        least = MIN_SLIP_RANGE[channel]
        cover(lo_name, hi_name, padded(extent(channel), 0.0), (-least, least),
              declared(lo_name, hi_name))
    cover("CAMMIN", "CAMMAX", padded(extent("gamma"), 0.05), declared("CAMMIN", "CAMMAX"))
    loads = extent("fz")
    if loads is not None:
        loads = (max(LOAD_RANGE[0] * loads[0], 0.0), LOAD_RANGE[1] * loads[1])
    nominal_load = (params["FNOMIN"], params["FNOMIN"]) if "FNOMIN" in params else None
    cover("FZMIN", "FZMAX", loads, nominal_load,
          declared("FZMIN", "FZMAX") if start_file else None)
    pressures = padded(extent("p"), 0.0)
    if pressures is not None or start_file:
        nominal_p = [(params[n], params[n]) for n in ("NOMPRES", "INFLPRES") if n in params]
        cover("PRESMIN", "PRESMAX", pressures, *nominal_p,
              declared("PRESMIN", "PRESMAX") if start_file else None)
    return out


def _scale_to_data(model, recipe, params, frame, notes, rounds: int = 3):
    fz0 = params[recipe.load]
    lateral = _pure(frame, "alpha_sweep", "kappa", _PURE_KAPPA, fz0, "fy")
    longitudinal = _pure(frame, "kappa_sweep", "alpha", _PURE_ALPHA, fz0, "fx")
    for _ in range(rounds):
        changes = {}
        for rows, x, y, stiff, fric in ((lateral, "alpha", "fy", recipe.cornering,
                                         recipe.lateral_friction),
                                        (longitudinal, "kappa", "fx", recipe.longitudinal,
                                         recipe.longitudinal_friction)):
            if rows is None:
                continue
            pred = model.evaluate(as_inputs(model.neutral_inputs(params),
                                            **inputs_from(rows)), params)[y]
            meas = rows[y].to_numpy(dtype=float)
            xs = rows[x].to_numpy(dtype=float)
            window = _SLOPE_ALPHA if x == "alpha" else _SLOPE_KAPPA
            ratio = _ratio(_slope(xs, meas, window), _slope(xs, pred, window))
            changes.update(_scaled(model, params, stiff, ratio))
            peak = _ratio(np.max(np.abs(meas)), np.max(np.abs(pred)))
            changes.update(_scaled(model, params, fric, abs(peak) if peak else None))
        if not changes:
            break
        params = params.with_values(**changes)
    if lateral is None and longitudinal is None:
        notes.append(StartNote("no pure-slip sweeps to scale the template with: starting "
                               "from the template values", "scaled"))
    else:
        scaled = [*recipe.cornering, *recipe.longitudinal, *recipe.lateral_friction,
                  *recipe.longitudinal_friction]
        notes.append(StartNote(
            "template scaled to the data (slope at the origin and peak at "
            f"{fz0:.0f} N): " + ", ".join(f"{n} = {params[n]:.4g}" for n in scaled
                                          if n in params), "scaled",
            tuple(n for n in scaled if n in params)))
    return params


def _pure(frame, cls, other, limit, fz0, channel):
    if channel not in frame or "segment_class" not in frame:
        return None
    rows = frame.loc[frame["segment_class"] == cls]
    if other in rows:
        rows = rows.loc[np.abs(rows[other].to_numpy(dtype=float)) <= limit]
    if len(rows) < 5:
        return None
    fz = rows["fz"].to_numpy(dtype=float)
    level = fz[np.argmin(np.abs(fz - fz0))]
    rows = rows.loc[np.abs(fz - level) <= 0.1 * max(abs(level), 1.0)]
    return rows if len(rows) >= 5 else None


def _slope(x: np.ndarray, y: np.ndarray, window: float) -> float | None:
    near = np.abs(x) <= window
    if near.sum() < 3 or np.ptp(x[near]) <= 0:
        return None
    return float(np.polyfit(x[near], y[near], 1)[0])


def _ratio(measured: float | None, predicted: float | None) -> float | None:
    if measured is None or predicted is None or predicted == 0 or not math.isfinite(
            measured / predicted):
        return None
    return measured / predicted


def _scaled(model, params, names, ratio) -> dict:
    if ratio is None:
        return {}
    out = {}
    for name in names:
        if name not in params:
            continue
        lo, hi = model.spec[name].bounds
        r = abs(ratio) if lo >= 0 else ratio
        value = params[name] * min(max(r, -20.0), 20.0)
        if lo <= value <= hi and math.isfinite(value):
            out[name] = value
    return out


#: geometry items of the data's metadata (TYDEX constants), besides the tyre size
_METADATA_GEOMETRY = ("WIDTH", "ASPECT_RATIO", "RIM_RADIUS", "RIM_WIDTH")
INCH = 0.0254
#: metric sizes: width [mm] / aspect ratio [%] or overall diameter [mm], construction
#: letters (R, ZR, B, D or '-'), rim diameter [in]: "205/60 R15", "270/650R18"
_METRIC_SIZE = re.compile(r"(?<![\d.])(\d{3})\s*/\s*(\d{2,3})\s*(?:Z?R|B|D|-)\s*"
                          r"(\d{2}(?:\.\d)?)(?![\d.])", re.IGNORECASE)
#: inch sizes: overall diameter x section width - rim diameter [in]: "18.0x6.0-10"
_INCH_SIZE = re.compile(r"(?<![\d.])(\d{2}(?:\.\d+)?)\s*[x\u00d7]\s*(\d{1,2}(?:\.\d+)?)"
                        r"\s*(?:-|R)\s*(\d{2}(?:\.\d)?)(?![\d.])", re.IGNORECASE)


def geometry_from_size(text: str) -> dict[str, float]:
    """WIDTH [m], ASPECT_RATIO [-], RIM_RADIUS [m] and UNLOADED_RADIUS [m] (the nominal
    design radius) of the first tyre size in ``text``; {} when it names none.

    Metric sizes ``205/60 R15``, ``255/55R20``, ``315/80 R22.5`` (width in mm, aspect
    ratio in %, rim diameter in inches; ``270/650 R18``: overall diameter in mm) and inch
    sizes ``18.0x6.0-10``, ``20.5x7.0-13``, ``18x7.5-10`` (overall diameter x section
    width - rim diameter, inches) are understood.
    """
    metric = _METRIC_SIZE.search(text)
    inch = _INCH_SIZE.search(text)
    if metric and (not inch or metric.start() <= inch.start()):
        width = float(metric.group(1)) / 1000.0
        rim = float(metric.group(3)) * INCH / 2.0
        second = float(metric.group(2))
        radius = second / 2000.0 if second >= 200 else rim + width * second / 100.0
    elif inch:
        radius = float(inch.group(1)) * INCH / 2.0
        width = float(inch.group(2)) * INCH
        rim = float(inch.group(3)) * INCH / 2.0
    else:
        return {}
    if not 0.0 < rim < radius or width <= 0.0:
        return {}
    return {"WIDTH": width, "ASPECT_RATIO": (radius - rim) / width, "RIM_RADIUS": rim,
            "UNLOADED_RADIUS": radius}


def geometry_from_metadata(metadata: Mapping[str, Any]) -> dict[str, float]:
    """Geometry the measurement metadata state, SI: the tyre size in ``title`` (TTC-like
    files: :func:`geometry_from_size`), overridden by the file's nominal values
    (``nominal``: TYDEX constants RIM_RADIUS, RIM_WIDTH, UNLOADED_RADIUS)."""
    out = geometry_from_size(str(metadata.get("title") or ""))
    nominal = metadata.get("nominal") or {}
    out.update({k: float(v) for k, v in nominal.items()
                if k in (*_METADATA_GEOMETRY, "UNLOADED_RADIUS") and v is not None})
    return out

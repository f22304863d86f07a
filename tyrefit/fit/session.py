"""From measurement files to a finished fit: read, condition, start, fit.

The library path behind ``tyrefit fit`` (and the validation suite), so that the command
stays thin: :func:`load_fit_data` reads and conditions every file (binned sweeps for the
steady stages, the unbinned series for transient stages) and :func:`run_fit` prepares
the start values and runs the plan.
"""

from __future__ import annotations

import hashlib
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from tyrefit.conditioning import condition, suggest_nominals
from tyrefit.conditioning.dynamics import detect_dynamics
from tyrefit.core import TyreModel
from tyrefit.fit.data import FitData
from tyrefit.fit.fitter import fit
from tyrefit.fit.plan import FitPlan
from tyrefit.fit.result import FitResult
from tyrefit.fit.starts import StartNote, prepare_start
from tyrefit.io.measurement import Measurement
from tyrefit.params import ParameterSet

#: conditioning used for fitting: outliers removed, up and down passes averaged, sweeps
#: binned along slip
DEFAULT_POINTS_PER_CURVE = 40


@dataclass(frozen=True)
class PreparedData:
    """Conditioned fit data and what the data suggest as nominal values."""

    data: FitData
    suggestions: dict[str, dict]
    notes: list[str]


def file_sha256(path: str | Path) -> str:
    """The sha256 of a file (provenance)."""
    digest = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def load_fit_data(
    measurements: Sequence[Measurement],
    *,
    points_per_curve: int | None = DEFAULT_POINTS_PER_CURVE,
    average_passes: bool = True,
    lowpass_hz: float | None = None,
    allow_mixed: bool = False,
    conditioning: Mapping[str, Any] | None = None,
    outlier_channels: Sequence[str] | None = None,
) -> PreparedData:
    """Condition every measurement once, bin its sweeps (binned rows for steady stages,
    the unbinned ones for transient stages) and join them into one :class:`FitData`
    (each file its own time series). Files of different tyres (:func:`tyre_identity`)
    are an error unless ``allow_mixed``. ``conditioning``: more keyword arguments of
    :func:`~tyrefit.conditioning.condition` (outliers, selection, remove_offsets);
    ``outlier_channels``: the channels judged for outliers (the fit's)."""
    extra = {**(conditioning or {})}
    if outlier_channels is not None:
        extra["outlier_channels"] = tuple(outlier_channels)
    parts, notes = [], []
    suggestions: dict[str, dict] = {}
    identities: list[tuple[str, dict[str, Any]]] = []
    for m in measurements:
        series = condition(m, lowpass_hz=lowpass_hz, **extra)
        binned = series.binned(points_per_curve, average_passes)
        source = {"path": str(m.source) if m.source else None, "format": m.format}
        if m.source and Path(m.source).is_file():
            source["sha256"] = file_sha256(m.source)
        dynamics = detect_dynamics(series, points_per_curve or DEFAULT_POINTS_PER_CURVE)
        part = FitData.from_conditioned(binned, series, source, dynamics=dynamics)
        if dynamics.source != "recorded":
            notes.append(f"{Path(str(m.source)).name if m.source else 'data'}: "
                         f"{dynamics.describe()}")
        parts.append(part)
        notes += [f"{Path(str(m.source)).name if m.source else 'data'}: {n}"
                  for n in binned.notes]
        suggested = suggest_nominals(binned)
        for key, value in suggested.items():
            suggestions.setdefault(key, value)
        identities.append((str(m.source or "data"), tyre_identity(m, suggested)))
    if not allow_mixed:
        _same_tyre(identities)
    return PreparedData(FitData.concat(parts), suggestions, notes)


#: free radii of one tyre in two files differ by less than this (relative)
RADIUS_TOLERANCE = 0.03


def tyre_identity(measurement: Measurement, suggested: Mapping[str, Mapping] | None = None
                  ) -> dict[str, Any]:
    """What a measurement says about its tyre: ``id`` (a tyre id in the metadata),
    ``made_from`` (the property file a virtual rig ran), ``size`` (a tyre size in the
    title), ``radius`` [m] (a declared unloaded radius, else the one the data suggest)."""
    from tyrefit.fit.starts import geometry_from_metadata

    meta = measurement.metadata
    out: dict[str, Any] = {}
    for key in ("tyre_id", "tireid", "tire_id", "tyre"):
        if meta.get(key):
            out["id"] = str(meta[key]).strip()
            break
    if meta.get("parameters_sha256"):
        out["made_from"] = str(meta["parameters_sha256"])
    geometry = geometry_from_metadata(meta)
    if geometry.get("WIDTH") and geometry.get("RIM_RADIUS"):
        out["size"] = (round(geometry["WIDTH"], 4), round(geometry["RIM_RADIUS"], 4))
    radius = (meta.get("nominal") or {}).get("UNLOADED_RADIUS") or (
        (suggested or {}).get("UNLOADED_RADIUS") or {}).get("value")
    if radius:
        out["radius"] = float(radius)
    return out


def _same_tyre(identities: list[tuple[str, dict[str, Any]]]) -> None:
    """Refuse files whose tyre ids, source tyre files, sizes or free radii differ."""
    from tyrefit.errors import InputError

    if len(identities) < 2:
        return
    first_name, first = identities[0]
    for name, other in identities[1:]:
        for key, what in (("id", "tyre id"), ("made_from", "tyre property file"),
                          ("size", "tyre size")):
            if key in first and key in other and first[key] != other[key]:
                raise InputError(
                    f"{Path(first_name).name} and {Path(name).name} are of different tyres "
                    f"({what} {first[key]} and {other[key]})", path=name,
                    hint="fit each tyre on its own, or pass --allow-mixed (allow_mixed=True) "
                    "to fit them as one")
        a, b = first.get("radius"), other.get("radius")
        if a and b and abs(a - b) > RADIUS_TOLERANCE * max(a, b):
            raise InputError(
                f"{Path(first_name).name} and {Path(name).name} look like different tyres "
                f"(free radius {a * 1000:.1f} mm and {b * 1000:.1f} mm)", path=name,
                hint="fit each tyre on its own, or pass --allow-mixed (allow_mixed=True) "
                "to fit them as one")


def run_fit(
    model: TyreModel,
    prepared: PreparedData,
    plan: FitPlan,
    start: ParameterSet | None,
    *,
    nominal: Mapping[str, float] | None = None,
    geometry: Mapping[str, float] | None = None,
    seed: int = 0,
    dynamics: str = "auto",
    progress: Callable[[str], None] | None = None,
    provenance: Mapping[str, Any] | None = None,
) -> tuple[FitResult, list[StartNote]]:
    """Prepare start values and fit; returns the result and the start notes (template
    geometry flagged among them)."""
    start_params, notes = prepare_start(model, prepared.data, start, nominal=nominal,
                                        suggestions=prepared.suggestions, geometry=geometry)
    result = fit(model, prepared.data, plan, start_params, seed=seed, dynamics=dynamics,
                 progress=progress, provenance=provenance)
    return result, notes


@dataclass(frozen=True)
class FitRun:
    """A finished fit with what it was fitted to: the result, the conditioned data and
    the notes of conditioning and start values."""

    result: FitResult
    data: FitData
    conditioning_notes: list[str]
    start_notes: list[StartNote]


def fit_measurements(
    measurements: Sequence[Measurement],
    model: TyreModel,
    plan: FitPlan,
    start: ParameterSet | None = None,
    *,
    nominal: Mapping[str, float] | None = None,
    geometry: Mapping[str, float] | None = None,
    points_per_curve: int | None = DEFAULT_POINTS_PER_CURVE,
    average_passes: bool = True,
    lowpass_hz: float | None = None,
    allow_mixed: bool = False,
    seed: int = 0,
    dynamics: str = "auto",
    progress: Callable[[str], None] | None = None,
    provenance: Mapping[str, Any] | None = None,
    conditioning: Mapping[str, Any] | None = None,
) -> FitRun:
    """Condition, start and fit measurements already read (the path behind both
    ``tyrefit fit`` and :func:`fit_files`); outliers are judged on the channels the
    plan's stages fit. ``conditioning``: more keyword arguments of
    :func:`~tyrefit.conditioning.condition`."""
    fitted = tuple(dict.fromkeys(c for stage in plan.stages for c in stage.channels))
    prepared = load_fit_data(measurements, points_per_curve=points_per_curve,
                             average_passes=average_passes, lowpass_hz=lowpass_hz,
                             allow_mixed=allow_mixed, conditioning=conditioning,
                             outlier_channels=fitted)
    result, notes = run_fit(model, prepared, plan, start, nominal=nominal, geometry=geometry,
                            seed=seed, dynamics=dynamics, progress=progress,
                            provenance=provenance)
    return FitRun(result, prepared.data, prepared.notes, notes)


def fit_files(
    paths: str | Path | Sequence[str | Path],
    model: str | None = None,
    *,
    start: str | Path | None = None,
    plan: FitPlan | str | Path | None = None,
    format: str | None = None,
    mapping: str | Path | None = None,
    convention: str | None = None,
    side: str | None = None,
    nominal: Mapping[str, float] | None = None,
    geometry: Mapping[str, float] | None = None,
    allow_mixed: bool = False,
    seed: int = 0,
    dynamics: str = "auto",
    progress: Callable[[str], None] | None = None,
) -> FitResult:
    """Read, condition and fit measurement files: ``tyrefit fit`` from Python.

    ``model``: a registered name (default: the model of ``start``); ``start``: a
    property file with start values; ``plan``: a :class:`FitPlan` or a plan TOML
    (default: the model's built-in plan); ``format``, ``mapping``, ``convention``,
    ``side``: how to read the files (see :func:`tyrefit.io.measurements.read_measurements`);
    ``nominal``: FNOMIN, UNLOADED_RADIUS, NOMPRES, LONGVL in SI (or the model's own names);
    ``geometry``: WIDTH, RIM_RADIUS, ... in SI; ``allow_mixed``: fit files of different
    tyres together. ``result.tyre()`` is the fitted tyre; ``result.success`` is False when
    a primary stage failed or the fitted parameters fail the file check
    (``result.findings``).
    """
    from tyrefit.io.formats import read_measurements

    tyre_model, start_params, plan = resolve_fit(model, start, plan)
    files = [paths] if isinstance(paths, (str, Path)) else list(paths)
    measurements = [read_measurements(p, format=format, mapping=mapping,
                                      convention=convention, side=side) for p in files]
    return fit_measurements(measurements, tyre_model, plan, start_params, nominal=nominal,
                            geometry=geometry, allow_mixed=allow_mixed, seed=seed,
                            dynamics=dynamics, progress=progress,
                            provenance={"plan": plan.source,
                                        "start": str(start) if start else "template"}).result


def resolve_fit(model: str | None, start: str | Path | None,
                plan: FitPlan | str | Path | None
                ) -> tuple[TyreModel, ParameterSet | None, FitPlan]:
    """The model to fit (``model``, else the model of the ``start`` property file), the
    start parameters (None: from the model's template) and the plan (given, a plan
    TOML, or the model's built-in one)."""
    from tyrefit import models
    from tyrefit.errors import InputError
    from tyrefit.fit.plan import default_plan, load_plan
    from tyrefit.io.property_files import read_property_file

    start_params = None
    if start is not None:
        start_model, start_params = read_property_file(start)
        if model and models.get(model).name != start_model.name:
            raise InputError(f"the start file is a {start_model.name} file, but the model "
                             f"to fit is {model}", path=start,
                             hint="give a start file of the model version you fit")
        model = model or start_model.name
    if not model:
        raise InputError("which model should be fitted?",
                         hint="give a model (--model / model=: mf61, mf62, mf52, gim, "
                         "guo_xu, fiala) or a start file (--start / start=)")
    tyre_model = models.get(model)
    if plan is None:
        plan = default_plan(tyre_model.name)
    elif not isinstance(plan, FitPlan):
        plan = load_plan(plan)
    return tyre_model, start_params, plan

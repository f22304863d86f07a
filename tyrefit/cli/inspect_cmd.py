"""``tyrefit inspect``: what a measurement file holds, and which fit stages it can feed.

The held levels and segments come from :func:`tyrefit.conditioning.condition` (the one
held-level detector); the fit stages are a dry run of the chosen model's fit plan on the
data (:func:`tyrefit.fit.qualify.preview`): the same selectors and identifiability rules
``tyrefit fit`` applies, without fitting anything.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import click
import numpy as np

from tyrefit.cli.common import json_flag_option, note, overwrite_option, quiet_option
from tyrefit.cli.data_options import conditioning_options, measurement_options, read_data
from tyrefit.conditioning import SEGMENT_CLASSES, ConditionedData, condition, suggest_nominals
from tyrefit.conditioning.dynamics import detect_dynamics
from tyrefit.conditioning.levels import LEVEL_CHANNELS
from tyrefit.conditioning.thermal import thermal_summary
from tyrefit.conventions import FRAME, GLOSSARY
from tyrefit.errors import InputError, did_you_mean
from tyrefit.fit.qualify import StagePreview, preview
from tyrefit.fit.session import load_fit_data, resolve_fit
from tyrefit.io.measurement import Measurement
from tyrefit.units import from_si, parse_quantity

#: unit each channel is shown in (SI otherwise)
DISPLAY_UNITS = {"alpha": "deg", "gamma": "deg", "p": "kPa", "vx": "km/h", "fz": "N",
                 "rl": "mm", "re": "mm", "omega": "rpm"}
NOMINAL_UNITS = {"FNOMIN": "N", "NOMPRES": "kPa", "LONGVL": "km/h", "UNLOADED_RADIUS": "m",
                 "RIM_RADIUS": "m", "RIM_WIDTH": "m"}
_CORE = ("t", "fz", "alpha", "kappa", "gamma", "p", "vx", "fx", "fy", "mz", "mx", "my", "rl",
         "re")


@click.command("inspect")
@click.argument("data", type=click.Path(path_type=Path))
@measurement_options
@conditioning_options
@json_flag_option
@click.option("--segments", "list_segments", is_flag=True,
              help="List every segment with why it was kept or dropped.")
@click.option("--plot", type=click.Path(dir_okay=False, path_type=Path),
              help="Draw the channels over time with the segments shaded (PNG, SVG or PDF).")
@click.option("--tolerance", "tolerances", multiple=True, metavar="CHANNEL=VALUE",
              help="Level resolution, e.g. 'fz=150 N', 'gamma=0.2 deg', 'p=5 kPa', "
              "'vx=1 km/h' (default: 100 N / 3 % of the largest value, 0.25 deg, "
              "3 kPa / 3 %, 0.5 m/s / 3 %, or four times the noise of the smoothed "
              "channel if larger). For the levels and segments shown; the stage dry run "
              "conditions the data as 'tyrefit fit' does.")
@click.option("--min-hold", type=float, default=1.0, show_default=True,
              help="Shortest hold [s] that makes a level.")
@click.option("--model", "model_name", metavar="NAME", default="mf61", show_default=True,
              help="Model whose fit plan is dry-run on the data: mf61, mf62, mf52, gim, "
              "guo_xu, fiala.")
@click.option("--plan", "plan_path", type=click.Path(path_type=Path), metavar="FILE",
              help="Fit plan TOML to dry-run instead of the model's built-in plan.")
@overwrite_option
@quiet_option
def inspect(data: Path, fmt, mapping, convention, side, conditioning, as_json: bool,
            list_segments: bool,
            plot: Path | None, tolerances: tuple[str, ...], min_hold: float,
            model_name: str, plan_path: Path | None, overwrite: bool, quiet: bool) -> None:
    """Summarise measurement file DATA: channels, levels, segments, feedable fit stages.

    Shows the channels and units found, the sign convention assumed, the held levels of
    load, camber, pressure and speed (set points, however the run drifts around them),
    the slip ranges and the segments by class. Then it dry-runs the fit plan of --model
    on the data: for every stage whether it fits or is skipped and why, on how many
    points, and which parameters would stay at their start values and why (for example
    the pressure terms of a run held at one pressure). Nothing is fitted.

    \b
    Examples:
      tyrefit inspect data/measurements/sample_raw_fsae.dat   (the bundled raw run)
      tyrefit inspect run12.dat
      tyrefit inspect run12.mat --outliers off
      tyrefit inspect run12.dat --segments --plot run12.png
      tyrefit inspect run12.dat --model gim
      tyrefit inspect run12.dat --model mf62 --plan my_plan.toml
      tyrefit inspect lab.csv --mapping lab.toml --json
      tyrefit inspect run12.dat --tolerance "fz=150 N" --min-hold 2
    """
    measurement = read_data(data, fmt, mapping, convention, side, quiet=True)
    conditioned = condition(measurement, tolerances=_parse_tolerances(tolerances),
                            min_hold_time=min_hold, **conditioning)
    stages = stage_preview(measurement, model_name, plan_path, conditioning)
    report = inspect_report(conditioned, model_name, stages)
    if plot is not None:
        from tyrefit.report.inspect_plot import inspect_figure, save_figure

        figure, _ = inspect_figure(conditioned)
        save_figure(figure, plot, overwrite=overwrite)
        note(f"figure written to {plot}", quiet or as_json)
    if as_json:
        click.echo(json.dumps(report, indent=2))
        return
    click.echo(render_text(report, list_segments=list_segments))


def stage_preview(measurement: Measurement, model_name: str,
                  plan_path: Path | None = None,
                  conditioning: dict[str, Any] | None = None) -> list[StagePreview]:
    """Dry run of a fit plan (``plan_path``, else the built-in plan of ``model_name``) on
    ``measurement``, prepared as ``tyrefit fit`` prepares it (``conditioning``: the
    conditioning options)."""
    model, _, plan = resolve_fit(model_name, None, plan_path)
    channels = tuple(dict.fromkeys(c for stage in plan.stages for c in stage.channels))
    return preview(model, plan, load_fit_data([measurement], conditioning=conditioning,
                                              outlier_channels=channels).data)


def inspect_report(conditioned: ConditionedData, model_name: str,
                   stages: list[StagePreview]) -> dict[str, Any]:
    """Everything ``inspect`` shows, as one JSON-ready dict (``stages``: the dry run of
    the plan of ``model_name``, by stage name)."""
    m = conditioned.measurement
    summary = conditioned.summary()
    segments = conditioned.segments
    counts = {cls: {"total": int((segments["class"] == cls).sum()),
                    "kept": int(((segments["class"] == cls) & segments["kept"]).sum())}
              for cls in SEGMENT_CLASSES}
    t = m.data["t"].to_numpy() if "t" in m.data.columns else None
    return {
        "file": str(m.source) if m.source else None,
        "format": m.format,
        "rows": len(m),
        "time": None if t is None or t.size == 0 else {
            "start": float(t[0]), "stop": float(t[-1]),
            "sample_rate": float(conditioned.sample_rate)},
        "convention": {"source": m.metadata.get("source_convention", FRAME),
                       "frame": FRAME, "side": m.metadata.get("source_side", "left")},
        "channels": _channels(m),
        "missing_channels": [c for c in _CORE if not m.has(c)],
        "notes": [*m.notes, *conditioned.notes],
        "levels": summary["levels"],
        "level_details": summary["level_details"],
        "ranges": {name: _range(m, name) for name in ("alpha", "kappa", "gamma", "fz")
                   if m.has(name)},
        "segments": summary["segments"],
        "segment_counts": counts,
        "conditioning": {key: summary[key] for key in ("rules", "vertical",
                                                       "detected_offsets")},
        "dynamics": detect_dynamics(conditioned).as_dict(),
        "thermal": thermal_summary(conditioned),
        "model": model_name,
        "stages": {s.name: s.as_dict() for s in stages},
        "nominal": suggest_nominals(conditioned),
    }


def render_text(report: dict[str, Any], *, list_segments: bool = False) -> str:
    """The terminal summary of :func:`inspect_report`."""
    lines = [f"file      {report['file']}  ({report['format']}, {report['rows']} rows)"]
    if report["time"]:
        tm = report["time"]
        lines.append(f"time      {tm['start']:.2f} .. {tm['stop']:.2f} s at "
                     f"{tm['sample_rate']:.4g} Hz")
    conv = report["convention"]
    lines.append(f"frame     {conv['source']} in the file → {conv['frame']} (tyre side "
                 f"{conv['side']})")
    lines.append("channels  " + ", ".join(
        f"{c['name']}" + (f" ← {c['source']} [{c['source_unit']}]"
                          if c["source"] and c["source"] != c["name"] else "")
        for c in report["channels"]))
    if report["missing_channels"]:
        lines.append("missing   " + ", ".join(report["missing_channels"]))
    lines.append("")
    lines.append("levels")
    for name in LEVEL_CHANNELS:
        detail = report["level_details"].get(name)
        unit = DISPLAY_UNITS.get(name, GLOSSARY[name].unit)
        if detail is None:
            lines.append(f"  {name:<6} not measured")
            continue
        shown = ", ".join(
            f"{_show(name, v)} ({c} rows in {_show(name, lo)}..{_show(name, hi)})"
            for v, c, lo, hi in zip(detail["values"], detail["counts"], detail["lower"],
                                    detail["upper"], strict=True)) or "none held"
        lines.append(f"  {name:<6} [{unit}] {shown}; tolerance "
                     f"{_show(name, detail['tolerance'])}")
    if report["ranges"]:
        lines.append("ranges    " + ", ".join(
            f"{k} {_show(k, lo)} .. {_show(k, hi)} {DISPLAY_UNITS.get(k, GLOSSARY[k].unit)}"
            for k, (lo, hi) in report["ranges"].items()))
    lines.append("")
    counts = report["segment_counts"]
    total = sum(v["total"] for v in counts.values())
    kept = sum(v["kept"] for v in counts.values())
    lines.append(f"segments  {total} ({kept} kept): " + ", ".join(
        f"{k} {v['total']}" + (f" ({v['kept']} kept)" if v["kept"] != v["total"] else "")
        for k, v in counts.items() if v["total"]))
    if list_segments:
        for s in report["segments"]:
            lines.append(f"  {s['id']:>4} {s['class']:<13} {s['start']:9.2f} .. "
                         f"{s['stop']:9.2f} s  {'kept   ' if s['kept'] else 'dropped'}  "
                         f"{s['reason'].removeprefix('kept: ').removeprefix('dropped: ')}")
    lines.append(f"dynamics  {report['dynamics']['reason']}")
    lines.extend(thermal_lines(report["thermal"], per_sweep=list_segments))
    lines.append("")
    lines.append(f"fit stages of {report['model']} (dry run: nothing fitted)")
    for name, stage in report["stages"].items():
        points = f"{stage['n_points']} points" if stage["status"] == "fits" else ""
        lines.append(f"  {name:<15} {stage['status']:<8} {points:<12} "
                     f"{stage['title'] or ''}".rstrip())
        if stage["reason"]:
            lines.append(f"  {'':<15} {stage['reason']}")
        for why, names in _by_reason(stage["frozen"]).items():
            lines.append(f"  {'':<15} stays at start: {', '.join(names)} ({why})")
    if report["nominal"]:
        lines.append("")
        lines.append("nominal values")
        for key, info in report["nominal"].items():
            unit = NOMINAL_UNITS.get(key, "")
            value = from_si(info["value"], unit) if unit else info["value"]
            lines.append(f"  {key:<16} {value:.6g} {unit}  ({info['source']})")
    if report["notes"]:
        lines.append("")
        lines.append("notes")
        lines.extend(f"  - {text}" for text in report["notes"])
    return "\n".join(lines)


def thermal_lines(thermal: dict[str, Any], *, per_sweep: bool = False) -> list[str]:
    """The pressure and temperature lines of ``inspect`` (:func:`thermal_summary`):
    per held pressure level its range and largest drift within a sweep; the temperatures
    over the run (min/median/max) and the tread temperature per sweep (every sweep when
    ``per_sweep``, else the spread of their medians and the coldest)."""
    lines = [""] if thermal["pressure"] or thermal["temperature"] else []
    for entry in thermal["pressure"]:
        level = ("not held" if entry["level"] is None
                 else f"level {from_si(entry['level'], 'kPa'):.4g}")
        text = (f"pressure  [kPa] {level}: {from_si(entry['min'], 'kPa'):.4g} .. "
                f"{from_si(entry['max'], 'kPa'):.4g}")
        if entry["drift_per_sweep"] is not None:
            text += (f"; drift per sweep up to {from_si(entry['drift_per_sweep'], 'kPa'):+.3g}"
                     f" (segment {entry['drift_sweep']}, {entry['sweeps']} sweeps)")
        lines.append(text)
    temperature = thermal["temperature"]
    if not temperature:
        return lines
    shown = [("tread", temperature["tread"])] if temperature["tread"] else []
    shown += list(temperature["channels"].items())
    lines.append("temperature [°C] min/median/max over the run: " + ", ".join(
        f"{name} {_triple(r)}" for name, r in shown))
    sweeps = temperature["sweeps"]
    if not sweeps:
        return lines
    if per_sweep:
        lines.extend(f"  {s['id']:>4} {s['class']:<13} {s['start']:9.2f} s  tread "
                     f"{_triple(s)} °C, drift {s['drift']:+.3g}" for s in sweeps)
        return lines
    medians = [s["median"] for s in sweeps]
    coldest = min(sweeps, key=lambda s: s["median"])
    worst = max(sweeps, key=lambda s: abs(s["drift"]))
    lines.append(f"  per sweep ({len(sweeps)}): tread medians {min(medians):.3g} .. "
                 f"{max(medians):.3g}; coldest segment {coldest['id']} at "
                 f"{coldest['start']:.1f} s ({_triple(coldest)}); drift within a sweep up "
                 f"to {worst['drift']:+.3g} (segment {worst['id']}); --segments lists all")
    return lines


def _triple(r: dict[str, Any]) -> str:
    return "/".join("-" if r[k] is None else f"{r[k]:.3g}" for k in ("min", "median", "max"))


def _by_reason(frozen: dict[str, str]) -> dict[str, list[str]]:
    """Frozen parameters grouped by why they stay at their start values."""
    out: dict[str, list[str]] = {}
    for name, why in frozen.items():
        out.setdefault(why, []).append(name)
    return out


def _channels(m: Measurement) -> list[dict[str, Any]]:
    sources = m.metadata.get("source_columns", {})
    units = m.metadata.get("source_units", {})
    out = []
    for name in m.channels:
        column = m.data[name]
        if column.dtype.kind != "f":
            continue
        values = column.to_numpy()
        finite = values[np.isfinite(values)]
        source = sources.get(name)
        out.append({"name": name, "unit": m.unit(name), "source": source,
                    "source_unit": units.get(source) if source else None,
                    "min": float(finite.min()) if finite.size else None,
                    "max": float(finite.max()) if finite.size else None})
    return out


def _range(m: Measurement, name: str) -> list[float]:
    values = m.data[name].to_numpy()
    finite = values[np.isfinite(values)]
    return [float(finite.min()), float(finite.max())]


def _show(name: str, value: float) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "-"
    unit = DISPLAY_UNITS.get(name)
    shown = from_si(value, unit) if unit else value
    return f"{shown:.4g}"


def _parse_tolerances(pairs: tuple[str, ...]) -> dict[str, float]:
    out: dict[str, float] = {}
    for pair in pairs:
        name, sep, text = pair.partition("=")
        name = name.strip()
        if not sep or name not in LEVEL_CHANNELS:
            raise InputError(f"cannot read --tolerance '{pair}'",
                             hint=did_you_mean(name, LEVEL_CHANNELS)
                             or "write CHANNEL=VALUE with CHANNEL one of "
                             + ", ".join(LEVEL_CHANNELS))
        out[name], _ = parse_quantity(text, GLOSSARY[name].dimension)
    return out

"""``tyrefit eval``: evaluate a tyre at given operating points."""

from __future__ import annotations

import itertools
import re

import click
import numpy as np
import pandas as pd

from tyrefit.cli.common import (
    note,
    overwrite_option,
    parse_model_options,
    quiet_option,
    refuse_nonfinite,
    resolve_tyre,
)
from tyrefit.conventions import GLOSSARY, INPUT_CHANNELS
from tyrefit.errors import InputError, did_you_mean
from tyrefit.units import parse_values

_DEFAULT_COLUMNS = ("fx", "fy", "mz", "mx", "my")


def _single(name: str, help_text: str):
    return click.option(f"--{name}", "scalar_" + name, metavar="VALUES",
                        help=help_text + " Bare numbers are SI; a list '1,2 kN' or a range "
                        "'a:b:step unit' makes a grid axis.")


@click.command("eval")
@click.argument("tyre", required=False, metavar="[TYRE]")
@click.option("--inputs", "inputs_path", type=click.Path(),
              help="CSV of operating points: columns fz kappa alpha gamma phit vx p "
              "[omega curvature] (ISO-W, SI, radians).")
@click.option("--grid", multiple=True, metavar="NAME=VALUES",
              help="A grid axis, e.g. 'alpha=-15:15:1 deg' or 'fz=2,4,6 kN'. Several "
              "--grid options form a full factorial grid.")
@_single("fz", "Vertical load [N], e.g. '4000' or '4 kN'.")
@_single("kappa", "Longitudinal slip [-].")
@_single("alpha", "Slip angle [rad], e.g. '3 deg'.")
@_single("gamma", "Inclination angle [rad], e.g. '2 deg'.")
@_single("phit", "Turn slip [1/m].")
@_single("vx", "Speed [m/s], e.g. '60 km/h'.")
@_single("p", "Inflation pressure [Pa], e.g. '2.4 bar'.")
@click.option("--angle-unit", type=click.Choice(["rad", "deg"]), default="rad",
              show_default=True, help="Unit of alpha and gamma in the --inputs CSV.")
@click.option("--turn-slip", is_flag=True, help="Magic Formula: include turn slip (phit).")
@click.option("--alpha-star", is_flag=True, help="Magic Formula: use alpha* = tan(alpha).")
@click.option("--no-limits", is_flag=True,
              help="Magic Formula: do not clip inputs to the .tir ranges.")
@click.option("--option", "model_options", multiple=True, metavar="KEY=VALUE",
              help="Any other model option, e.g. 'mz_length=width' (see "
              "'tyrefit models show NAME').")
@click.option("--columns", help="Output columns to print, comma-separated "
              f"(default: {','.join(_DEFAULT_COLUMNS)}; 'all' for every output).")
@click.option("-o", "--output", type=click.Path(dir_okay=False),
              help="Write inputs and all outputs to this CSV or Parquet file.")
@overwrite_option
@quiet_option
def eval_cmd(tyre, inputs_path, grid, angle_unit, turn_slip, alpha_star, no_limits,
             model_options, columns, output, overwrite, quiet, **scalars) -> None:
    """Evaluate TYRE (a property file or a model name; default: the bundled MF 6.1 tyre)
    at operating points from --inputs, --grid and the single-value options.

    Everything is ISO-W (a positive slip angle gives a negative fy), SI and radians.
    Without -o a table is printed.

    \b
    Examples:
      tyrefit eval --grid "alpha=-12:12:1 deg" --fz 4000
      tyrefit eval tyre.tir --grid "kappa=-0.3:0.3:0.05" --grid "fz=2,4,6 kN"
      tyrefit eval gim --inputs points.csv -o out.csv
    """
    tyre_obj = resolve_tyre(tyre)
    values = _operating_points(inputs_path, grid, scalars, angle_unit)
    _check_magnitudes(values)
    options = parse_model_options(model_options)
    if turn_slip:
        options["turn_slip"] = True
    if alpha_star:
        options["alpha_star"] = True
    if no_limits:
        options["limits"] = False
    out = tyre_obj.evaluate(**values, **options)
    clipped = out.diagnostics.get("clipped", {})
    counts = {k: int(np.count_nonzero(v)) for k, v in clipped.items() if np.any(v)}
    if counts:
        note("note: inputs clipped to the property file's ranges at "
             + ", ".join(f"{k}: {n} point(s)" for k, n in counts.items())
             + " (--no-limits switches this off)", quiet)
    unloaded = int(np.count_nonzero(np.broadcast_to(values["fz"], out["fx"].shape) <= 0)) \
        if "fz" in values else 0
    if unloaded:
        note(f"note: fz <= 0 at {unloaded} point(s): the tyre is off the ground there, so "
             "its forces and moments are zero (ISO-W: fz > 0 is a loaded tyre)", quiet)
    frame = _result_frame(tyre_obj, values, out)
    refuse_nonfinite(frame, tyre_obj, f"evaluating {tyre_obj.source or tyre_obj.name}")
    if output:
        from tyrefit.io.formats import write_measurements

        meta = {"source": "tyrefit eval", "model": tyre_obj.name,
                "tyre": tyre_obj.source, "options": {k: v for k, v in options.items()}}
        path = write_measurements(output, frame, to="native", metadata=meta,
                                  overwrite=overwrite)
        note(f"wrote {len(frame)} points to {path}", quiet)
        return
    click.echo(_table(frame, values, columns))


def _operating_points(inputs_path, grid, scalars, angle_unit) -> dict[str, np.ndarray]:
    axes: dict[str, np.ndarray] = {}
    for item in grid:
        name, sep, spec = item.partition("=")
        name = name.strip()
        if not sep:
            raise InputError(f"cannot read --grid '{item}'", hint="write NAME=VALUES, "
                             "e.g. 'alpha=-12:12:1 deg'")
        axes[_input_name(name)] = _values(_input_name(name), spec, f"--grid '{item}'")
    for key, spec in scalars.items():
        if spec is None:
            continue
        name = key.removeprefix("scalar_")
        if name in axes:
            raise InputError(f"'{name}' is given twice (--{name} and --grid)")
        axes[name] = _values(name, spec, f"--{name} {spec}")
    if inputs_path:
        from tyrefit.io.points import read_points

        points = read_points(inputs_path, angle_unit=angle_unit)
        clash = sorted(set(points) & set(axes))
        if clash:
            raise InputError(f"'{clash[0]}' is given both in --inputs and on the command line")
        n = len(next(iter(points.values())))
        for name, vals in axes.items():
            if vals.size != 1:
                raise InputError(f"with --inputs, --{name} must be a single value, "
                                 f"not {vals.size}")
            points[name] = np.full(n, vals[0])
        return points
    if not axes:
        raise InputError("no operating points", hint="give --inputs FILE, or --grid "
                         "'alpha=-12:12:1 deg' and/or single values such as --fz 4000")
    names = list(axes)
    mesh = list(itertools.product(*(axes[n] for n in names)))
    arr = np.asarray(mesh, dtype=float).reshape(-1, len(names))
    return {n: arr[:, i] for i, n in enumerate(names)}


def _values(name: str, spec: str, where: str) -> np.ndarray:
    """The SI values of ``spec``; angles written without a unit are radians, and refused
    when they are too large to be (the same rule as for --inputs files)."""
    from tyrefit.io.points import ANGLE_LIMITS, degrees_suspected

    values = parse_values(spec, GLOSSARY[name].dimension)
    if not re.search(r"[A-Za-z°]", spec):
        i = degrees_suspected(name, values)
        if i is not None:
            raise InputError(
                f"{where}: {name} = {values[i]:g} rad is implausible (|{name}| > "
                f"{ANGLE_LIMITS[name]:.3g} rad): these look like degrees",
                hint=f"angles without a unit are radians; write the unit, e.g. "
                f"'{spec} deg'")
    return values


#: largest magnitude [SI] of an operating-point input a tyre can meet; beyond it the
#: number is a typo or a unit slip, and the model's answer would be meaningless
INPUT_LIMITS = {"fz": 1e6, "vx": 300.0, "omega": 3e3, "p": 1e7, "phit": 1e3,
                "curvature": 1e3, "kappa": 1e3}


def _check_magnitudes(values: dict[str, np.ndarray]) -> None:
    if "p" in values and np.any(np.asarray(values["p"]) <= 0):
        raise InputError("the inflation pressure p must be positive (gauge pressure of an "
                         "inflated tyre)", hint="e.g. --p '2.2 bar'")
    for name, limit in INPUT_LIMITS.items():
        if name in values:
            arr = np.asarray(values[name], dtype=float)
            big = np.flatnonzero(np.abs(arr) > limit)
            if big.size:
                raise InputError(
                    f"{name} = {arr[big[0]]:g} {GLOSSARY[name].unit} is beyond any tyre "
                    f"(|{name}| <= {limit:g} {GLOSSARY[name].unit}; {big.size} point(s))",
                    hint="check the value and its unit")


def _input_name(name: str) -> str:
    if name not in INPUT_CHANNELS:
        raise InputError(f"unknown input '{name}'", hint=did_you_mean(name, INPUT_CHANNELS)
                         or "inputs: " + " ".join(INPUT_CHANNELS))
    return name


def _result_frame(tyre, values, out) -> pd.DataFrame:
    n = len(out["fx"])
    data = {}
    neutral = tyre.neutral_inputs()
    for name in INPUT_CHANNELS:
        if name in values:
            data[name] = np.broadcast_to(values[name], (n,))
        elif name in neutral:
            data[name] = np.full(n, neutral[name])
    for name, arr in out.items():
        if name in INPUT_CHANNELS and name in data:
            continue
        data[name] = arr
    return pd.DataFrame(data, copy=False)  # the arrays as they are: no second copy


def _table(frame: pd.DataFrame, values, columns: str | None) -> str:
    varying = [n for n in values if np.ptp(np.atleast_1d(values[n])) > 0] or list(values)
    if columns == "all":
        cols = list(frame.columns)
    else:
        wanted = columns.split(",") if columns else list(_DEFAULT_COLUMNS)
        missing = [c for c in wanted if c not in frame.columns]
        if missing:
            raise InputError(f"no output column '{missing[0]}'",
                             hint=did_you_mean(missing[0], frame.columns))
        cols = [c for c in varying if c not in wanted] + wanted
    shown = frame[cols].copy()
    for c in ("alpha", "gamma"):
        if c in shown:
            shown[c + " [deg]"] = np.degrees(shown.pop(c))
            shown.insert(0, c + " [deg]", shown.pop(c + " [deg]"))
    units = {c: GLOSSARY[c].unit for c in shown.columns if c in GLOSSARY}
    shown.columns = [f"{c} [{units[c]}]" if c in units else c for c in shown.columns]
    return shown.to_string(index=False, float_format=lambda x: f"{x:.6g}")

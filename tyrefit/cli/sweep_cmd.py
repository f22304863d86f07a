"""``tyrefit sweep``: run a tyre on a virtual rig through a test programme."""

from __future__ import annotations

import sys
from pathlib import Path

import click

from tyrefit.cli.common import (
    note,
    overwrite_option,
    parse_model_options,
    quiet_option,
    refuse_nonfinite,
    resolve_tyre,
)
from tyrefit.errors import InputError, OutputError

DEFAULT_RIG = "flat_track"
DEFAULT_PROGRAMME = "cornering"
_NATIVE_SUFFIXES = (".csv", ".parquet", ".pq")
#: lab units of the rig channels the TTC layout has no column of its own for
TTC_UNITS = {"alpha_set": "deg", "gamma_set": "deg", "p_set": "kPa", "vs_set": "kph",
             "vs": "kph", "fz_set": "N"}


@click.command("sweep")
@click.argument("tyre", required=False, metavar="[TYRE]")
@click.option("--model", "model_name", metavar="NAME",
              help="Tyre model to run with its default parameters (when TYRE is not given), "
              "or the model TYRE must be.")
@click.option("--rig", default=None, metavar="R",
              help=f"Rig name (bundled: see 'tyrefit rigs') or rig file [default: the "
              f"programme's rig, else {DEFAULT_RIG}].")
@click.option("--programme", "--program", "programme_name", default=DEFAULT_PROGRAMME,
              show_default=True, metavar="P", help="Programme name or programme file.")
@click.option("--set", "overrides", multiple=True, metavar="KEY=VALUE",
              help="Override one rig setting, e.g. --set drum.radius=0.854 or "
              "--set measurement.noise.fy=5 (bare numbers are SI). Repeatable.")
@click.option("-o", "--output", type=click.Path(dir_okay=False),
              help="Map file: .csv (+ .meta.json sidecar) or .parquet for --format native; "
              "any name for --format ttc [default: <programme>_<rig>.csv here].")
@click.option("--format", "fmt", type=click.Choice(["native", "ttc"]), default=None,
              help="native: ISO-W, SI, glossary names; ttc: TTC-like layout, SAE, lab "
              "units [default: the rig's output format].")
@click.option("--precision", type=click.IntRange(min=1), default=None, metavar="DIGITS",
              help="Significant digits of the numbers in a --format ttc file, like a lab "
              "logger [default: all, so the file reads back exactly].")
@click.option("--plot", type=click.Path(dir_okay=False),
              help="Plot file: map.png / map.svg (one file per figure, map_<figure>.png) or "
              "map.pdf (all figures, one page each) [default without -o: "
              "<programme>_<rig>.png here].")
@click.option("--steady/--transient", "steady", default=None,
              help="Steady-state tyre at every sample, or relaxation-length dynamics "
              "(finite-rate sweeps show hysteresis) [default: the programme's mode].")
@click.option("--seed", type=int, default=None, help="Seed of the sensor noise.")
@click.option("--ideal", is_flag=True, help="Perfect sensors: no noise, offset, crosstalk, "
              "filter or quantisation.")
@click.option("--clip", is_flag=True,
              help="Clip set points to the tyre's valid range instead of warning.")
@click.option("--option", "model_options", multiple=True, metavar="KEY=VALUE",
              help="A model evaluation option, e.g. 'turn_slip=true'.")
@overwrite_option
@quiet_option
def sweep(tyre, model_name, rig, programme_name, overrides, output, fmt, precision, plot,
          steady, seed, ideal, clip, model_options, overwrite, quiet) -> None:
    """Run TYRE (a property file or a model name; default: the bundled MF 6.1 tyre) on a
    virtual rig through a test programme and write the force-moment map a lab would.

    The map holds every channel — set points, measured load, slips computed from the
    rig's kinematics (kappa from the calibrated effective rolling radius, sr from the
    loaded radius), angles, speeds, forces, moments, radii — with metadata naming the
    model, parameter-file hash, rig, programme, convention and units.

    \b
    Examples:
      tyrefit sweep                                  cornering map of the default tyre
      tyrefit sweep tyre.tir --programme full_characterisation -o run.parquet
      tyrefit sweep --rig drum --set drum.radius=1.0 --programme rolling_resistance
      tyrefit sweep --programme consortium_cornering --format ttc -o round1.dat
      tyrefit sweep --programme consortium_round --set measurement.realism=lab -o raw.dat
    """
    from tyrefit.io.atomic import check_output
    from tyrefit.io.formats import write_measurements
    from tyrefit.io.measurement import sidecar_path
    from tyrefit.report.map_plots import figure_paths, map_figures, save_figures
    from tyrefit.rig import find_programme, find_rig, simulate

    tyre_obj = _tyre(tyre, model_name)
    programme = find_programme(programme_name)
    rig_obj = find_rig(rig or programme.rig or DEFAULT_RIG, overrides)
    fmt = fmt or rig_obj.output_format
    default_stem = f"{programme.name}_{rig_obj.name}"
    map_path = Path(output) if output else Path(f"{default_stem}.csv")
    plot_path = Path(plot) if plot else (None if output else Path(f"{default_stem}.png"))
    _check_map_path(map_path, fmt)
    targets = [map_path] + ([sidecar_path(map_path)] if fmt == "native"
                            and map_path.suffix.lower() == ".csv" else [])
    if plot_path is not None:
        figure_paths(plot_path, [])
    for target in targets:
        check_output(target, overwrite=overwrite)
    mode = None if steady is None else ("steady" if steady else "transient")
    run = _run(simulate, tyre_obj, rig_obj, programme, mode, seed, clip, ideal,
               parse_model_options(model_options), quiet)
    for line in run.notes:
        note(line, quiet)
    refuse_nonfinite(run.data, tyre_obj, f"the {programme.name} programme on "
                     f"{tyre_obj.source or tyre_obj.name}")
    figures = map_figures(run.with_set_points(), run.metadata["steps"]) if plot_path else []
    if plot_path is not None:
        for target in figure_paths(plot_path, [f.name for f in figures]):
            check_output(target, overwrite=overwrite)
    written = write_measurements(map_path, run.to_measurement(), to=fmt,
                                 units=TTC_UNITS if fmt == "ttc" else None,
                                 precision=precision if fmt == "ttc" else None,
                                 overwrite=overwrite)
    click.echo(f"wrote {len(run.data)} samples ({run.data['t'].iloc[-1]:.1f} s of rig "
               f"time, {run.metadata['mode']}) to {written.resolve()}")
    if plot_path is not None:
        for path in save_figures(figures, plot_path, overwrite=overwrite):
            click.echo(f"wrote plot {path.resolve()}")
        if not figures:
            note("note: no plots: the programme has no slip-angle or slip sweeps", quiet)


def _tyre(tyre: str | None, model_name: str | None):
    from tyrefit import models
    from tyrefit.tyre import load

    if model_name and not tyre:
        models.get(model_name)
        return load(model_name)
    tyre_obj = resolve_tyre(tyre)
    if model_name and tyre_obj.model.name != models.get(model_name).name:
        raise InputError(f"{tyre} is a {tyre_obj.model.name} tyre, not {model_name}",
                         hint="drop --model, or give a property file of that model")
    return tyre_obj


def _check_map_path(path: Path, fmt: str) -> None:
    if fmt == "native" and path.suffix.lower() not in _NATIVE_SUFFIXES:
        raise OutputError(f"a native map is .csv or .parquet, not '{path.suffix or path.name}'",
                          path=path, hint="name the output map.csv or map.parquet, or pass "
                          "--format ttc")


def _run(simulate, tyre, rig, programme, mode, seed, clip, ideal, options, quiet):
    if quiet:
        return simulate(tyre, rig, programme, mode=mode, seed=seed, clip=clip, ideal=ideal,
                        model_options=options)
    with click.progressbar(length=1000, label=f"{programme.name} on {rig.name}",
                           file=sys.stderr) as bar:
        done = [0]

        def progress(fraction: float, label: str) -> None:
            step = int(fraction * 1000) - done[0]
            if step > 0:
                bar.update(step)
                done[0] += step

        return simulate(tyre, rig, programme, mode=mode, seed=seed, clip=clip, ideal=ideal,
                        model_options=options, progress=progress)

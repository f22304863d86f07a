"""``tyrefit fit``: identify model parameters from lab measurements."""

from __future__ import annotations

import sys
from pathlib import Path

import click

from tyrefit.cli.common import (
    distinct_outputs,
    json_file_option,
    note,
    overwrite_option,
    quiet_option,
    write_json,
)
from tyrefit.cli.data_options import conditioning_options, measurement_options, read_data
from tyrefit.errors import ResultCheckError
from tyrefit.units import parse_quantity

_NOMINAL_OPTIONS = (("fnomin", "FNOMIN", "force"), ("r0", "UNLOADED_RADIUS", "length"),
                    ("nompres", "NOMPRES", "pressure"), ("longvl", "LONGVL", "speed"))


@click.command("fit")
@click.argument("data", nargs=-1, required=True, type=click.Path())
@click.option("--model", "model_name", metavar="NAME",
              help="Model to fit: mf61, mf62, mf52, gim, guo_xu, fiala (default: the model "
              "of --start).")
@click.option("--start", "start_path", type=click.Path(),
              help="Start values from this property file (same model and version).")
@click.option("--plan", "plan_path", type=click.Path(),
              help="Fit plan TOML (default: the model's built-in plan).")
@click.option("--stages", help="Run only these stages of the plan, comma-separated "
              "(each must find data: an error, not a skip).")
@measurement_options
@conditioning_options
@click.option("--fnomin", metavar="LOAD", help="Nominal load FNOMIN, e.g. '4 kN'.")
@click.option("--r0", metavar="RADIUS", help="Unloaded radius, e.g. '316 mm'.")
@click.option("--nompres", metavar="PRESSURE", help="Nominal pressure, e.g. '2.2 bar'.")
@click.option("--longvl", metavar="SPEED", help="Reference speed, e.g. '60 km/h'.")
@click.option("--points-per-curve", type=click.IntRange(5, 10_000), default=40,
              show_default=True, help="Bin each sweep to this many points along slip.")
@click.option("--no-average", is_flag=True,
              help="Do not average up and down sweeps (keeps the hysteresis).")
@click.option("--lowpass", "lowpass_hz", type=float, metavar="HZ",
              help="Zero-phase low-pass filter cutoff before fitting.")
@click.option("--dynamics", type=click.Choice(["auto", "steady", "transient"]),
              default="auto", show_default=True,
              help="transient: fit forces through the relaxation-length model on the time "
              "series (and fit relaxation terms); steady: fit the steady model to binned, "
              "up/down-averaged sweeps; auto: transient when the file says it is.")
@click.option("--width", metavar="LENGTH", help="Tyre width WIDTH, e.g. '7.5 in' (else from "
              "the data's tyre size, else the template's, flagged).")
@click.option("--rim-radius", metavar="LENGTH", help="Rim radius RIM_RADIUS, e.g. '5 in'.")
@click.option("--rim-width", metavar="LENGTH", help="Rim width RIM_WIDTH, e.g. '7 in'.")
@click.option("--aspect-ratio", type=float, metavar="RATIO",
              help="Aspect ratio ASPECT_RATIO (section height / width), e.g. 0.55.")
@click.option("--tyre-size", metavar="SIZE", help="Tyre size giving width, aspect ratio and "
              "rim radius, e.g. '205/60 R15' or '18x7.5-10'.")
@click.option("--allow-mixed", is_flag=True,
              help="Fit files of different tyres (tyre id, size or free radius) together.")
@click.option("--seed", type=int, default=0, show_default=True,
              help="Seed for multi-start and global stages (fits are reproducible).")
@click.option("-o", "--output", type=click.Path(dir_okay=False),
              help="Fitted property file (.tir for MF, Gim, Fiala; .toml for the others). "
              "Default: <first data file>_<model>.<ext> in the current folder.")
@click.option("--dialect", type=click.Choice(["MF_05", "PAC2002", "MF_61", "MF_62"]),
              help="Magic Formula .tir dialect to write (default: the model's own).")
@json_file_option("the full result (stages, metrics, parameters, provenance)")
@click.option("--report", "report_path", type=click.Path(dir_okay=False),
              help="Write an HTML report comparing data and fit.")
@overwrite_option
@click.option("-v", "--verbose", is_flag=True,
              help="Print the full report (every stage, parameter and correlation) on stdout.")
@quiet_option
def fit_cmd(data, model_name, start_path, plan_path, stages, fmt, mapping, convention, side,
            conditioning, fnomin, r0, nompres, longvl, points_per_curve, no_average,
            lowpass_hz, dynamics, width, rim_radius, rim_width, aspect_ratio, tyre_size,
            allow_mixed, seed, output, dialect, json_path, report_path, overwrite, verbose,
            quiet) -> None:
    """Fit a tyre model to measurement files DATA (native, TTC-like, TYDEX, or any CSV
    with --mapping), stage by stage, and write the fitted property file.

    The data are read into ISO-W/SI, split into segments, binned along slip with up and
    down sweeps averaged, and each stage of the plan fits its parameter group on the
    segments that qualify (see 'tyrefit inspect DATA --model M'). Every stage ends with a
    verdict: fitted; not identified (the data cannot determine it: a parameter with a
    standard error above ten times its size, one of a pair correlated beyond 0.99, or a
    stage whose fit explains less than half the data's variance keeps its start values);
    skipped (no qualifying data: a cornering run alone keeps the longitudinal terms); or
    failed. Terms whose condition the data hold at one level only (pressure terms at one
    pressure, load terms at one load: drift within a sweep is not a level) keep their
    start values. Each file, and each gap in a file's time, is its own time series.

    A short summary goes to stderr: the error of the fitted model on every kept row, the
    verdicts, and what kept its start value, grouped; the full report with -v, in --json
    and --report. Exit status 3, with no fitted file written, when a primary stage (Fx0,
    Fy0, or a stage named with --stages) fails or the fitted parameters fail the checks
    of 'tyrefit check'; 1 for files of different tyres (unless --allow-mixed).

    \b
    Examples:
      tyrefit fit data/measurements/sample_raw_fsae.dat --model mf61 -o raw_fit.tir
      tyrefit fit corner.dat drivebrake.dat --model mf61 -o fitted.tir
      tyrefit fit lab.csv --mapping lab.toml --model gim --r0 316mm --json result.json
      tyrefit fit map.csv --start base.tir --stages fy0,mz0 -v
      tyrefit fit run.dat --model mf61 --tyre-size 18x7.5-10 --report fit.html
      tyrefit fit raw.dat --model mf61 --keep 60: --drop 12 --where temp_surface=50:90
    """
    from tyrefit.fit.session import file_sha256, fit_measurements, resolve_fit
    from tyrefit.io.atomic import check_output

    model, start, plan = resolve_fit(model_name, start_path, plan_path)
    if stages:
        plan = plan.only([s.strip() for s in stages.split(",") if s.strip()])
    nominal = {}
    for key, name, dim in _NOMINAL_OPTIONS:
        value = locals()[key]
        if value is not None:
            nominal[name] = parse_quantity(value, dim)[0]
    geometry = _geometry(tyre_size, WIDTH=width, RIM_RADIUS=rim_radius, RIM_WIDTH=rim_width)
    if aspect_ratio is not None:
        geometry["ASPECT_RATIO"] = aspect_ratio
    ext = f".{model.traits.file_format}"
    output = output or f"{Path(data[0]).stem}_{model.name}{ext}"
    distinct_outputs(**{"-o": output, "--json": json_path, "--report": report_path})
    for path in (output, json_path, report_path):
        if path and path != "-":
            check_output(path, overwrite=overwrite)

    measurements = [read_data(p, fmt, mapping, convention, side, quiet=quiet) for p in data]
    provenance = {"command": "tyrefit " + " ".join(sys.argv[1:]) if sys.argv else "",
                  "plan": plan.source,
                  "start": ({"path": start_path, "sha256": file_sha256(start_path)}
                            if start_path else "template")}
    run = fit_measurements(measurements, model, plan, start, nominal=nominal,
                           geometry=geometry, points_per_curve=points_per_curve,
                           average_passes=not no_average, lowpass_hz=lowpass_hz,
                           allow_mixed=allow_mixed, seed=seed, dynamics=dynamics,
                           progress=None if quiet else lambda m: note(m),
                           provenance=provenance, conditioning=conditioning)
    result = run.result
    for text in run.conditioning_notes:
        note(f"conditioning: {text}", quiet)
    fitted = set(result.fitted_names())
    for start_note in run.start_notes:
        if start_note.kind == "template_geometry":
            names = [n for n in start_note.parameters if n not in fitted]
            if names:
                note("WARNING start: from the template, not measured or given for this "
                     f"tyre: {', '.join(names)} (give --tyre-size, --width, --rim-radius, "
                     "--rim-width, --aspect-ratio or a --start file)", quiet)
            continue
        prefix = "WARNING start" if start_note.severity == "warning" else "start"
        note(f"{prefix}: {start_note}", quiet)
    if verbose:
        click.echo(result.report())
    note(result.summary(), quiet)
    if json_path and write_json(result.to_json(), json_path, overwrite=overwrite):
        note(f"wrote the result to {json_path}", quiet)
    if not result.success:
        why = []
        if result.failed_stages:
            why.append("stage(s) " + ", ".join(s.name for s in result.failed_stages)
                       + " did not converge")
        if result.errors:
            why.append("the fitted parameters fail the file check ("
                       + "; ".join(f"{f.get('parameter') or '-'}: {f['message']}"
                                   for f in result.errors[:3]) + ")")
        raise ResultCheckError("; ".join(why) + "; no fitted file written",
                               hint="see the summary above (-v for the full report); try "
                               "--plan with other start values or bounds, or --start")
    from tyrefit.io.property_files import write_property_file

    kwargs = {"dialect": dialect} if dialect else {}
    written = write_property_file(output, model, result.params, overwrite=overwrite,
                                  **kwargs)
    note(f"wrote the fitted {model.name} parameters to {written}", quiet)
    if report_path:
        from tyrefit.report.fit_report import write_fit_report

        write_fit_report(report_path, result, run.data, model, overwrite=overwrite)
        note(f"wrote the report to {report_path}", quiet)


def _geometry(tyre_size: str | None, **lengths: str | None) -> dict[str, float]:
    """Geometry given on the command line [SI]: a tyre size, then the lengths given
    (parameter name → quantity text)."""
    from tyrefit.errors import InputError
    from tyrefit.fit.starts import geometry_from_size

    out: dict[str, float] = {}
    if tyre_size:
        out = geometry_from_size(tyre_size)
        if not out:
            raise InputError(f"cannot read the tyre size '{tyre_size}'",
                             hint="write e.g. '205/60 R15', '255/55R20' or '18x7.5-10'")
    for name, text in lengths.items():
        if text:
            out[name] = parse_quantity(text, "length")[0]
    return out

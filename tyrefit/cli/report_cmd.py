"""``tyrefit report``: an HTML page comparing a fitted tyre (and others) with the data."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import click

from tyrefit.cli.common import note, overwrite_option, quiet_option
from tyrefit.cli.data_options import conditioning_options, measurement_options, read_data
from tyrefit.errors import InputError


@click.command("report")
@click.argument("data_args", metavar="[DATA]...", nargs=-1,
                type=click.Path())
@click.option("-d", "--data", "data_opts", multiple=True, type=click.Path(),
              help="A measurement file (repeatable; or give the files as arguments).")
@click.option("--model", "model_file", required=True, metavar="TYRE",
              help="The fitted property file (.tir, .toml), or a model name (with --result: "
              "the result's fitted parameters; without: the model's defaults).")
@click.option("--compare", multiple=True, metavar="TYRE",
              help="Another property file or model name to draw beside the fit "
              "(repeatable).")
@click.option("--result", "result_path", type=click.Path(path_type=Path),
              help="The fit result JSON of 'tyrefit fit --json': stage metrics, standard "
              "errors, uncertainty bands, warnings and provenance.")
@click.option("--channels", metavar="LIST",
              help="Channels to show, comma-separated (fx, fy, mz, mx, my, rl, re; default: "
              "those the fit is accountable for).")
@measurement_options
@conditioning_options
@click.option("--points-per-curve", type=click.IntRange(5, 10_000), default=40,
              show_default=True, help="Bin each sweep to this many points (as the fit).")
@click.option("--no-average", is_flag=True,
              help="Do not average up and down sweeps (as 'tyrefit fit --no-average').")
@click.option("--lowpass", "lowpass_hz", type=float, metavar="HZ",
              help="Zero-phase low-pass filter cutoff (as 'tyrefit fit --lowpass').")
@click.option("-o", "--output", required=True, type=click.Path(dir_okay=False, path_type=Path),
              help="The HTML report, e.g. reports/NAME.html.")
@click.option("--pdf", type=click.Path(dir_okay=False, path_type=Path),
              help="Also write the figures as one PDF.")
@overwrite_option
@quiet_option
def report(data_args, data_opts, model_file, compare, result_path, channels, fmt, mapping,
           convention, side, conditioning, points_per_curve, no_average, lowpass_hz, output,
           pdf, overwrite, quiet) -> None:
    """Write one self-contained HTML page (figures inline, no network) comparing the
    fitted tyre --model, and every --compare tyre, with the measurements DATA.

    The data are read and conditioned as 'tyrefit fit' does. The page shows, for each
    channel the fit is accountable for, the data against the fitted curve and the
    compared models with one panel per held condition (load, camber, pressure, speed),
    residuals against slip and condition, combined-slip envelopes, metrics, and — with
    --result — stage metrics, the parameter table with standard errors, 95 % bands from
    the covariance, warnings and the fit's provenance.

    \b
    Examples:
      tyrefit report lab.dat --model fitted.tir --result fit.json -o reports/fit.html
      tyrefit report --data a.csv --data b.csv --model fitted.tir --compare base.tir \\
          -o reports/compare.html --pdf reports/compare.pdf
    """
    from tyrefit.fit.session import file_sha256, load_fit_data
    from tyrefit.io.atomic import check_output
    from tyrefit.report.fit_report import write_fit_report
    from tyrefit.tyre import load

    paths = [*data_args, *data_opts]
    if not paths:
        raise InputError("no measurement files given",
                         hint="give DATA files as arguments or with --data FILE")
    for target in (output, pdf):
        if target is not None:
            check_output(target, overwrite=overwrite)
    tyre = load(model_file)
    compared = [load(c) for c in compare]
    result = _read_result(result_path) if result_path else None
    measurements = [read_data(p, fmt, mapping, convention, side, quiet=quiet) for p in paths]
    prepared = load_fit_data(measurements, points_per_curve=points_per_curve,
                             average_passes=not no_average, lowpass_hz=lowpass_hz,
                             allow_mixed=True, conditioning=conditioning)
    provenance = {"command": "tyrefit " + " ".join(sys.argv[1:]) if sys.argv else ""}
    if Path(model_file).is_file():
        provenance["model"] = {"path": model_file, "sha256": file_sha256(model_file)}
    if result_path:
        provenance["result"] = {"path": str(result_path), "sha256": file_sha256(result_path)}
    provenance["compare"] = [{"path": c, "sha256": file_sha256(c)} for c in compare
                             if Path(c).is_file()]
    wanted = [c.strip() for c in channels.split(",") if c.strip()] if channels else None
    # a model name with a result: the fitted parameters are the result's
    params = None if result is not None and not Path(model_file).is_file() else tyre.params
    written = write_fit_report(output, result, prepared.data, tyre.model, params=params,
                               compare=compared, channels=wanted, overwrite=overwrite,
                               pdf=pdf, provenance=provenance)
    note(f"wrote the report to {written}" + (f" and the figures to {pdf}" if pdf else ""),
         quiet)
    click.echo(str(written))


def _read_result(path: Path) -> dict:
    """A fit result JSON (``tyrefit fit --json``), checked for its schema."""
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise InputError("no such fit result file", path=path) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot read the fit result: {exc}", path=path) from None
    except json.JSONDecodeError as exc:
        raise InputError(f"not valid JSON: {exc.msg}", path=path, line=exc.lineno,
                         column=exc.colno) from None
    if not isinstance(doc, dict) or not str(doc.get("schema", "")).startswith(
            "tyrefit.fit-result/"):
        raise InputError("not a tyrefit fit result (no schema 'tyrefit.fit-result/2')",
                         path=path, hint="give the JSON written by 'tyrefit fit --json'")
    return doc

"""``tyrefit check``: lint a tyre property file (``.tir`` or tyrefit TOML)."""

from __future__ import annotations

import json

import click

from tyrefit.cli.common import json_flag_option
from tyrefit.io.tir.lint import LintReport, lint_property_file

_LABEL = {"error": "ERROR", "warning": "WARNING", "info": "INFO"}
#: more defaulted parameters than this are summarised in one line (without --verbose)
GROUP_DEFAULTS = 8


@click.command("check")
@click.argument("tyre", type=click.Path(), metavar="TYRE")
@json_flag_option
@click.option("-q", "--quiet", is_flag=True,
              help="Only errors and warnings (no INFO lines).")
@click.option("-v", "--verbose", is_flag=True,
              help="One line per parameter that took a default (else one summary line "
              f"when more than {GROUP_DEFAULTS} did).")
def check(tyre: str, as_json: bool, quiet: bool, verbose: bool) -> None:
    """Lint a tyre property file (.tir, or tyrefit's TOML for models without one).

    Reports parse errors, the equation set chosen and why, parameters that took
    defaults, suspicious signs and ranges (ISO-W), and the model's coefficient checks.
    One line per finding: SEVERITY  PARAMETER  message (line N), then a summary.

    \b
    Exit status: 0 sound (warnings allowed), 3 errors found, 1 file cannot be read
    or is not a property file.
    """
    report = lint_property_file(tyre)
    if as_json:
        click.echo(json.dumps(report.to_dict(), indent=2))
    else:
        _print(report, quiet, verbose)
    if not report.sound:
        click.get_current_context().exit(3)


def _print(report: LintReport, quiet: bool, verbose: bool) -> None:
    shown = [f for f in report.findings if not (quiet and f.severity == "info")]
    defaulted = [f for f in shown if f.details.get("check") == "default"]
    if len(defaulted) > GROUP_DEFAULTS and not verbose:
        shown = [f for f in shown if f not in defaulted]
    width = max([len(f.parameter or "-") for f in shown] + [1])
    for f in shown:
        where = f" (line {f.line})" if f.line is not None else ""
        click.echo(f"{_LABEL[f.severity]:<8} {f.parameter or '-':<{width}}  "
                   f"{f.message}{where}")
    if len(defaulted) > GROUP_DEFAULTS and not verbose:
        names = ", ".join(f.parameter or "-" for f in defaulted)
        click.echo(f"{_LABEL['info']:<8} {'-':<{width}}  {len(defaulted)} parameters are "
                   f"not in the file and take their defaults (-v lists the values): {names}")
    model = f"model {report.model}" if report.model else "no model"
    verdict = "sound" if report.sound else "has errors"
    click.echo(f"{report.source}: {verdict} ({model}): {report.count('error')} errors, "
               f"{report.count('warning')} warnings, {report.count('info')} notes")

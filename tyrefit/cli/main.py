"""``tyrefit``: the click group. Commands live one per module and load lazily."""

from __future__ import annotations

import errno
import importlib
import sys
import warnings

import click

from tyrefit._version import __version__
from tyrefit.errors import TyrefitError

#: command name -> "module:function" (loaded only when used, so --help stays fast)
COMMANDS: dict[str, str] = {
    "models": "tyrefit.cli.models_cmd:models",
    "eval": "tyrefit.cli.eval_cmd:eval_cmd",
    "check": "tyrefit.cli.check_cmd:check",
    "sweep": "tyrefit.cli.sweep_cmd:sweep",
    "rigs": "tyrefit.cli.rigs_cmd:rigs",
    "convert": "tyrefit.cli.convert_cmd:convert",
    "inspect": "tyrefit.cli.inspect_cmd:inspect",
    "fit": "tyrefit.cli.fit_cmd:fit_cmd",
    "report": "tyrefit.cli.report_cmd:report",
    "validate": "tyrefit.cli.validate_cmd:validate",
    "kpi": "tyrefit.cli.kpi_cmd:kpi",
}


class TyrefitGroup(click.Group):
    """Lazy subcommands; user errors become one line on stderr and exit status 1 (or 3)."""

    def list_commands(self, ctx: click.Context) -> list[str]:
        return list(COMMANDS)

    def get_command(self, ctx: click.Context, cmd_name: str) -> click.Command | None:
        target = COMMANDS.get(cmd_name)
        if target is None:
            return None
        module_name, _, attr = target.partition(":")
        return getattr(importlib.import_module(module_name), attr)

    def invoke(self, ctx: click.Context):
        # numpy's floating-point warnings from tyrefit's own arithmetic are not for users:
        # the commands refuse non-finite results with a message instead
        warnings.filterwarnings("ignore", category=RuntimeWarning, module=r"tyrefit\.")
        try:
            return super().invoke(ctx)
        except TyrefitError as exc:
            click.echo(f"tyrefit: error: {exc}", err=True)
            ctx.exit(exc.exit_code)
        except OSError as exc:  # the file system refused: full disk, size limit, name
            click.echo(f"tyrefit: error: {os_error_text(exc)}", err=True)
            ctx.exit(1)


#: what to do about the file-system errors users meet
_OS_HINTS = {errno.ENOSPC: "free some space or write elsewhere",
             errno.EFBIG: "the file exceeds the size limit of this system or shell "
             "(ulimit -f); write less or elsewhere",
             errno.ENAMETOOLONG: "use a shorter file name",
             errno.EACCES: "check the permissions, or write elsewhere",
             errno.EROFS: "the file system is read-only; write elsewhere"}


def os_error_text(exc: OSError) -> str:
    """One line for an :class:`OSError`: the file, what the system said, what to do.
    Nothing partial is left: outputs are written to temporary files first."""
    where = f"{exc.filename}: " if exc.filename else ""
    text = f"{where}{exc.strerror or exc}"
    hint = _OS_HINTS.get(exc.errno)
    return text + " (nothing was written" + (f"; hint: {hint})" if hint else ")")


@click.group(cls=TyrefitGroup, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="tyrefit")
@click.option("-q", "--quiet", is_flag=True,
              help="Nothing on stderr but errors, for every command (as each command's -q).")
@click.option("-v", "--verbose", is_flag=True,
              help="The most detail each command has (as fit -v, check -v).")
@click.pass_context
def cli(ctx: click.Context, quiet: bool, verbose: bool) -> None:
    """tyrefit: a virtual tyre test rig and parameter-identification toolkit.

    Everything inside is ISO-W (TYDEX W-axis: x forward, y left, z up, fz > 0 for a
    loaded tyre), SI units and radians; files in other conventions and units are
    converted at the boundary.

    \b
    Typical use:
      tyrefit sweep                          cornering map of the default tyre
      tyrefit models                         list the tyre models
      tyrefit eval mf61 --grid "alpha=-12:12:1 deg" --fz 4000
      tyrefit check my_tyre.tir              lint a property file
      tyrefit inspect run.dat                what a lab file holds, which fit
                                             stages it can feed
      tyrefit fit run.dat --model mf61 -o fitted.tir --report fit.html
      tyrefit validate                       the validation report

    A sample measurement to try 'inspect' and 'fit' on ships in the source tree:
    data/measurements/sample_round_fsae.dat.

    Run 'tyrefit COMMAND --help' for the options of a command.
    """
    ctx.obj = {"quiet": quiet, "verbose": verbose}
    given = {k: True for k, v in (("quiet", quiet), ("verbose", verbose)) if v}
    if given:  # the commands' own -q / -v default to the group's
        ctx.default_map = {name: dict(given) for name in COMMANDS}


def main() -> None:
    """Console-script entry point."""
    sys.exit(cli.main(prog_name="tyrefit", standalone_mode=True))

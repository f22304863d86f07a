"""Options and helpers shared by the commands (same meaning everywhere)."""

from __future__ import annotations

import click

from tyrefit.errors import InputError
from tyrefit.resources import default_tyre_path

overwrite_option = click.option(
    "--overwrite", is_flag=True, help="Replace output files that already exist."
)
quiet_option = click.option("-q", "--quiet", is_flag=True, help="No progress or notes on stderr.")


def resolve_tyre(tyre: str | None):
    """Load TYRE (file or model name), or the bundled default tyre when omitted."""
    from tyrefit.tyre import load

    return load(tyre if tyre else default_tyre_path())


def parse_model_options(pairs: tuple[str, ...]) -> dict[str, object]:
    """``("mz_length=width", "limits=false")`` → {"mz_length": "width", "limits": False}."""
    out: dict[str, object] = {}
    for pair in pairs:
        key, sep, value = pair.partition("=")
        if not sep or not key.strip():
            raise InputError(f"cannot read option '{pair}'", hint="write KEY=VALUE")
        out[key.strip()] = _typed(value.strip())
    return out


def _typed(text: str) -> object:
    low = text.lower()
    if low in ("true", "yes", "on"):
        return True
    if low in ("false", "no", "off"):
        return False
    for cast in (int, float):
        try:
            return cast(text)
        except ValueError:
            pass
    return text


def global_flag(name: str) -> bool:
    """The value of the group option ``tyrefit -q`` / ``tyrefit -v`` (False outside a
    command line)."""
    ctx = click.get_current_context(silent=True)
    obj = ctx.find_root().obj if ctx is not None else None
    return bool(obj.get(name)) if isinstance(obj, dict) else False


def note(message: str, quiet: bool = False) -> None:
    """A note for the user on stderr (suppressed by the command's -q or ``tyrefit -q``)."""
    if not (quiet or global_flag("quiet")):
        click.echo(message, err=True)


def refuse_nonfinite(frame, tyre, what: str) -> None:
    """Raise, naming the channels and the tyre file's check errors, when ``frame`` (the
    numbers about to be written or printed) holds NaN or infinite values: a command
    never reports non-finite numbers with exit 0."""
    import numpy as np

    counts = {}
    for name in frame.columns:
        column = frame[name].to_numpy()
        if column.dtype.kind == "f":
            bad = int(np.count_nonzero(~np.isfinite(column)))
            if bad:
                counts[name] = bad
    if not counts:
        return
    shown = ", ".join(f"{k} at {v} of {len(frame)} points" for k, v in
                      list(counts.items())[:6]) + (", ..." if len(counts) > 6 else "")
    raise InputError(f"{what} gives non-finite values ({shown}); nothing written",
                     hint=_check_errors(tyre))


def _check_errors(tyre) -> str:
    """What ``tyrefit check`` says is wrong with the tyre's file, as a hint."""
    source = getattr(tyre, "source", None)
    default = ("check the tyre's parameters and the options (values out of physical "
               "range give undefined results)")
    if not source or not str(source).lower().endswith(".tir"):
        return default
    from tyrefit.io.tir.lint import lint_tir

    try:
        errors = [f for f in lint_tir(source).findings if f.severity == "error"]
    except InputError:
        return default
    if not errors:
        return default + f"; 'tyrefit check {source}' finds no error"
    return (f"'tyrefit check {source}' finds: "
            + "; ".join(f.message for f in errors[:3])
            + (f" (and {len(errors) - 3} more)" if len(errors) > 3 else ""))


#: ``--json`` on commands whose output is the JSON itself (check, inspect, models, rigs,
#: validate): print one JSON object on stdout instead of text
json_flag_option = click.option(
    "--json", "as_json", is_flag=True,
    help="Print one JSON object on stdout instead of text (for scripts).")


def json_file_option(what: str):
    """``--json FILE`` on commands that also write other outputs (fit): the JSON to a
    file, or with ``--json -`` to stdout."""
    return click.option("--json", "json_path", metavar="FILE|-",
                        help=f"Write {what} as JSON to FILE ('-': to stdout).")


def write_json(text: str, target: str, *, overwrite: bool = False) -> str | None:
    """Write ``text`` to ``target`` atomically, or print it when ``target`` is ``-``;
    returns the path written (None for stdout)."""
    if target == "-":
        click.echo(text)
        return None
    from tyrefit.io.atomic import atomic_open

    with atomic_open(target, "w", overwrite=overwrite, encoding="utf-8") as fh:
        fh.write(text if text.endswith("\n") else text + "\n")
    return target


def distinct_outputs(**paths: str | None) -> None:
    """Refuse two outputs of one command that name the same file (before anything runs)."""
    from pathlib import Path

    seen: dict[Path, str] = {}
    for option, path in paths.items():
        if not path or path == "-":
            continue
        key = Path(path).expanduser().resolve()
        if key in seen:
            raise InputError(f"{seen[key]} and {option} name the same file: {path}",
                             hint="give each output its own file name")
        seen[key] = option

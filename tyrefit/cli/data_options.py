"""Options shared by every command that reads measurements (``--format``, ``--mapping``,
``--convention``, ``--side``), and the reader behind them; options shared by every
command that conditions them (``--outliers``, ``--keep``, ``--drop``, ``--where``,
``--remove-offsets``).

Use ``@measurement_options`` on a command taking ``fmt``, ``mapping``, ``convention`` and
``side`` keyword arguments, then ``read_data(path, fmt, mapping, convention, side)``:
it reads the file, prints what the importer did to stderr and returns the
:class:`~tyrefit.io.measurements.Measurement`.

Use ``@conditioning_options`` on a command taking a ``conditioning`` keyword argument:
it receives the keyword arguments of :func:`tyrefit.conditioning.condition` the options
ask for (:func:`conditioning_kwargs`; only those given, so each command keeps its own
defaults).
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path
from typing import Any

import click

from tyrefit.cli.common import note
from tyrefit.conventions import CONVENTIONS
from tyrefit.io.formats import FORMATS, read_measurements
from tyrefit.io.measurement import Measurement


def measurement_options(command: Callable) -> Callable:
    """Add ``--format``, ``--mapping``, ``--convention`` and ``--side`` to a command."""
    options = [
        click.option("--format", "fmt", type=click.Choice(FORMATS), default=None,
                     help="Layout of the measurement file (default: detected, and the "
                     "choice printed)."),
        click.option("--mapping", type=click.Path(dir_okay=False, path_type=Path),
                     help="TOML mapping file for any other CSV (implies --format mapped)."),
        click.option("--convention", metavar="NAME",
                     help="Sign convention of the file read, overriding the layout's "
                     f"default ({', '.join(CONVENTIONS)}; TTC-like files default to SAE)."),
        click.option("--side", type=click.Choice(["left", "right"]), default=None,
                     help="Tyre side of the measurement; a right tyre is mirrored to the "
                     "left (the frame of .tir files)."),
    ]
    for option in reversed(options):
        command = option(command)
    return command


def read_data(path: str | Path, fmt: str | None, mapping: Path | None,
              convention: str | None, side: str | None, *,
              quiet: bool = False) -> Measurement:
    """Read a measurement file with the shared options; notes go to stderr."""
    measurement = read_measurements(path, format=fmt, mapping=mapping,
                                    convention=convention, side=side)
    for text in measurement.notes:
        note(f"{Path(path).name}: {text}", quiet)
    return measurement


def conditioning_options(command: Callable) -> Callable:
    """Add ``--outliers``, ``--keep``, ``--drop``, ``--where`` and ``--remove-offsets``;
    the command gets them as one ``conditioning`` dict (:func:`conditioning_kwargs`)."""
    options = [
        click.option("--outliers", "outliers", metavar="off|SIGMA", default=None,
                     help="Outlier test per channel (Hampel, after the wheel's "
                     "once-per-revolution ripple is removed): 'off', or the threshold in "
                     "sigma (default 5; convert: off)."),
        click.option("--keep", "keep", multiple=True, metavar="T0:T1",
                     help="Keep only rows in this time window [s]; either end may be left "
                     "open (':250', '10:'); repeatable."),
        click.option("--drop", "drop", multiple=True, metavar="ID",
                     help="Drop these segments (ids as 'tyrefit inspect --segments' lists "
                     "them); repeatable or comma-separated."),
        click.option("--where", "where", multiple=True, metavar="CHANNEL=LO:HI",
                     help="Keep only rows with the channel in [LO, HI], in its own unit "
                     "(SI; degC for temperatures) or with a unit: 'temp_surface=50:90', "
                     "'alpha=-5:5 deg'; repeatable."),
        click.option("--remove-offsets", "remove_offsets", is_flag=True, default=None,
                     help="Subtract the load-cell offsets found at free rolling "
                     "(extrapolated to zero load; they are reported either way)."),
    ]

    @functools.wraps(command)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        kwargs["conditioning"] = conditioning_kwargs(
            kwargs.pop("outliers"), kwargs.pop("keep"), kwargs.pop("drop"),
            kwargs.pop("where"), kwargs.pop("remove_offsets"))
        return command(*args, **kwargs)

    for option in reversed(options):
        wrapper = option(wrapper)
    return wrapper


def conditioning_kwargs(outliers: str | None, keep: tuple[str, ...] = (),
                        drop: tuple[str, ...] = (), where: tuple[str, ...] = (),
                        remove_offsets: bool | None = None) -> dict[str, Any]:
    """The keyword arguments of :func:`tyrefit.conditioning.condition` the options give
    (``outliers``: "off" or a threshold [sigma]; ``selection``; ``remove_offsets``)."""
    from tyrefit.conditioning import parse_selection

    out: dict[str, Any] = {}
    if outliers is not None:
        text = outliers.strip().lower()
        if text == "off":
            out["outliers"] = False
        else:
            try:
                sigma = float(text)
            except ValueError:
                sigma = float("nan")
            if not sigma > 0:
                from tyrefit.errors import InputError

                raise InputError(f"cannot read --outliers '{outliers}'",
                                 hint="give 'off' or a threshold in sigma, e.g. --outliers 6")
            out["outliers"] = sigma
    selection = parse_selection(keep=keep, drop=drop, where=where)
    if selection:
        out["selection"] = selection
    if remove_offsets:
        out["remove_offsets"] = True
    return out


def select_measurement(measurement: Measurement, conditioning: dict[str, Any]
                       ) -> Measurement:
    """``measurement`` with only the rows the conditioning options keep (for commands
    that pass the data on rather than fit them: the selection, outliers only when asked
    for, offsets removed when asked for; other segments' rows stay). Unchanged when no
    option was given."""
    if not conditioning:
        return measurement
    from tyrefit.conditioning import condition

    conditioned = condition(measurement, include_dropped=True,
                            **{"outliers": False, **conditioning})
    data = conditioned.data
    drop = conditioning.get("selection")
    if drop is not None and drop.drop:
        data = data.loc[~data["segment"].isin(drop.drop)]
    columns = [c for c in measurement.data.columns if c in data.columns]
    return replace(measurement, data=data[columns].reset_index(drop=True),
                   notes=[*measurement.notes, *conditioned.notes])

"""``tyrefit convert``: read any supported measurement file, write it in another layout."""

from __future__ import annotations

from pathlib import Path

import click

from tyrefit.cli.common import note, overwrite_option, quiet_option
from tyrefit.cli.data_options import (
    conditioning_options,
    measurement_options,
    read_data,
    select_measurement,
)
from tyrefit.conventions import CONVENTIONS, FRAME
from tyrefit.errors import InputError
from tyrefit.io.formats import WRITE_FORMATS, write_measurements

_DEFAULT_CONVENTION = {"native": FRAME, "ttc": "SAE", "tydex": FRAME, "mat": "SAE"}


@click.command("convert")
@click.argument("input_path", metavar="IN", type=click.Path(path_type=Path))
@click.option("-o", "--output", required=True, type=click.Path(dir_okay=False,
                                                                path_type=Path),
              help="File to write (.csv or .parquet for native, .mat for mat).")
@measurement_options
@conditioning_options
@click.option("--to", "to", type=click.Choice(WRITE_FORMATS), default="native",
              show_default=True, help="Layout to write.")
@click.option("--to-convention", metavar="NAME",
              help="Sign convention to write (default: the layout's own: native and tydex "
              f"ISO-W, ttc and mat SAE; one of {', '.join(CONVENTIONS)}).")
@click.option("--to-side", type=click.Choice(["left", "right"]), default=None,
              help="Write the data mirrored for a right-side tyre.")
@click.option("--units", "units", multiple=True, metavar="CHANNEL=UNIT",
              help="Unit of a channel in the output (ttc, tydex and mat), e.g. 'vx=mph' "
              "or 'p=psi'; repeat for several.")
@overwrite_option
@quiet_option
def convert(input_path: Path, output: Path, fmt, mapping, convention, side, conditioning,
            to: str,
            to_convention: str | None, to_side: str | None, units: tuple[str, ...],
            overwrite: bool, quiet: bool) -> None:
    """Convert measurement file IN to another layout, unit set and sign convention.

    The file is read into tyrefit's frame (ISO-W, SI; every conversion is printed on
    stderr) and written as --to says: native (default) shows exactly what tyrefit
    understood. --convention is the sign convention of IN; --to-convention the one of
    the output. IN may be native CSV/Parquet, TTC-like text, TYDEX .tdx, MATLAB .mat
    (consortium channel arrays; v7.3 needs pip install 'tyrefit[mat73]'), a CSV whose
    header cells carry their units (Fy[N], FZ (kN), alpha_deg) or, with --mapping, any
    other CSV. --to mat writes the consortium .mat layout (TTC names and units, a
    channel struct with names and units). --keep, --drop, --where (and --outliers,
    --remove-offsets when given) select the rows written, by the segments of 'tyrefit
    inspect'; every other row is written as read.

    \b
    Examples:
      tyrefit convert run12.dat -o run12.csv
      tyrefit convert run12.dat -o run12.tdx --to tydex
      tyrefit convert B1965run12.mat -o run12.csv
      tyrefit convert sweep_units.csv -o sweep.mat --to mat
      tyrefit convert lab.csv --mapping lab.toml -o lab.dat --to ttc --units vx=mph
      tyrefit convert raw.dat -o measured.csv --keep 60: --drop 3,7
    """
    measurement = read_data(input_path, fmt, mapping, convention, side, quiet=quiet)
    if conditioning:
        read = len(measurement.notes)
        measurement = select_measurement(measurement, conditioning)
        for text in measurement.notes[read:]:
            note(f"{input_path.name}: {text}", quiet)
    target_convention = to_convention or _DEFAULT_CONVENTION[to]
    path = write_measurements(output, measurement, to=to, convention=target_convention,
                              units=_parse_units(units), side=to_side, overwrite=overwrite)
    note(f"{path.name}: written as {to}, {target_convention}", quiet)
    click.echo(f"{path}: {to}, {target_convention}, {len(measurement)} rows, "
               f"{len(measurement.channels)} channels")


def _parse_units(pairs: tuple[str, ...]) -> dict[str, str]:
    out: dict[str, str] = {}
    for pair in pairs:
        name, sep, unit = pair.partition("=")
        if not sep or not name.strip() or not unit.strip():
            raise InputError(f"cannot read --units '{pair}'", hint="write CHANNEL=UNIT, "
                             "e.g. vx=mph")
        out[name.strip()] = unit.strip()
    return out

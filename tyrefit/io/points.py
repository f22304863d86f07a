"""Operating-point CSV files for ``tyrefit eval``: native columns, checked strictly.

Columns (any order): ``fz kappa alpha gamma phit vx p omega curvature`` — ISO-W, SI,
radians (or degrees for ``alpha``/``gamma`` when declared). ``fz`` is required; other
missing columns take the tyre's neutral values.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from tyrefit.conventions import INPUT_CHANNELS
from tyrefit.errors import InputError, did_you_mean
from tyrefit.io.input_files import require_file

_ANGLES = ("alpha", "gamma")


def read_points(path: str | Path, *, angle_unit: str = "rad") -> dict[str, np.ndarray]:
    """Read an operating-point CSV into SI arrays by channel name.

    Errors name the file, the CSV line (header = line 1) and the column.
    """
    path = Path(path)
    require_file(path, "a CSV of operating points")
    raw = path.read_bytes()
    if not raw.strip():
        raise InputError("empty file", path=path, hint="the first line must name the columns")
    if b"\x00" in raw[:4096]:
        raise InputError("binary file, not a CSV of operating points", path=path)
    header = _text_frame(path, nrows=0)
    names = [c for c in header.columns if c and not c.startswith("Unnamed")]
    unknown = [c for c in names if c not in INPUT_CHANNELS]
    if unknown:
        c = unknown[0]
        raise InputError(
            f"unknown column '{c}'", path=path, line=1, column=c,
            hint=did_you_mean(c, INPUT_CHANNELS)
            or "inputs are " + " ".join(INPUT_CHANNELS) + " (ISO-W, SI)",
        )
    if "fz" not in names:
        raise InputError("missing column 'fz'", path=path, line=1, column="fz",
                         hint="every operating point needs a vertical load fz [N]")
    out = _fast_numbers(path, names)
    if out is None:
        out = _checked_numbers(_text_frame(path).loc[:, names], path)
    if len(out["fz"]) == 0:
        raise InputError("no data rows", path=path)
    for name in _ANGLES:
        if name in out:
            out[name] = _angle_to_rad(out[name], angle_unit, path, name)
    return out


def _text_frame(path: Path, nrows: int | None = None) -> pd.DataFrame:
    try:
        frame = pd.read_csv(path, dtype=str, skipinitialspace=True, keep_default_na=False,
                            nrows=nrows)
    except (pd.errors.ParserError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot read as CSV: {exc}", path=path) from None
    frame.columns = [str(c).strip() for c in frame.columns]
    return frame


def _fast_numbers(path: Path, names: list[str]) -> dict[str, np.ndarray] | None:
    """The columns as floats when every cell is a finite number (omega may be missing);
    None when any cell is not, so the checking reader can say where (a file of 10⁶
    points reads in about a second this way instead of about ten)."""
    try:
        frame = pd.read_csv(path, usecols=lambda c: str(c).strip() in names,
                            skipinitialspace=True, dtype=np.float64)
    except (ValueError, pd.errors.ParserError):
        return None
    frame.columns = [str(c).strip() for c in frame.columns]
    out = {name: frame[name].to_numpy() for name in names}
    for name, values in out.items():
        finite = np.isfinite(values) if name != "omega" else ~np.isinf(values)
        if not finite.all():
            return None
    return out


def _checked_numbers(frame: pd.DataFrame, path: Path) -> dict[str, np.ndarray]:
    """The text columns of ``frame`` as floats; the first bad cell is an error naming its
    line and column."""
    out: dict[str, np.ndarray] = {}
    for name in frame.columns:
        text = frame[name].str.strip()
        values = pd.to_numeric(text, errors="coerce").to_numpy(dtype=float)
        bad = np.isnan(values) | np.isinf(values)
        if name == "omega":
            bad = np.isinf(values) | (np.isnan(values) & ~text.str.lower().isin(
                ["", "nan"]).to_numpy())
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            cell = text.iloc[i]
            what = "empty cell" if cell in ("", "nan", "NaN") else f"'{cell}' is not a number"
            raise InputError(f"{what} ({int(bad.sum())} bad value(s) in this column)",
                             path=path, line=i + 2, column=name,
                             hint="fill or remove the operating points with missing values")
        out[name] = values
    return out


#: largest plausible magnitude [rad] of an angle input; beyond it radians look like degrees
#: (slip angles up to 90 deg and a margin, as the reference evaluates; camber 1 rad)
ANGLE_LIMITS = {"alpha": np.pi / 2 + 0.2, "gamma": 1.0}


def degrees_suspected(name: str, values: np.ndarray) -> int | None:
    """Index of the first value of angle input ``name`` [rad] too large to be radians."""
    limit = ANGLE_LIMITS.get(name)
    if limit is None:
        return None
    big = np.flatnonzero(np.abs(values) > limit)
    return int(big[0]) if big.size else None


def _angle_to_rad(values: np.ndarray, unit: str, path: Path, name: str) -> np.ndarray:
    if unit == "deg":
        return np.radians(values)
    i = degrees_suspected(name, values)
    if i is not None:
        raise InputError(
            f"{name} = {values[i]:g} rad is implausible (|{name}| > "
            f"{ANGLE_LIMITS[name]:.3g} rad): these look like degrees",
            path=path, line=i + 2, column=name,
            hint="pass --angle-unit deg, or convert the column to radians",
        )
    return values

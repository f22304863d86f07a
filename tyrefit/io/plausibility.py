"""Unit and sign plausibility checks shared by every measurement reader.

Called by :func:`tyrefit.io.measurement.build_measurement` on the SI values of a file,
still in its source convention (:func:`check_plausibility`) and after the conversion to
ISO-W (:func:`check_lateral_sign`). A failed check raises :class:`InputError` naming the
column, the first implausible file line and the likely unit or sign mistake.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from pathlib import Path

import numpy as np

from tyrefit.conventions import FRAME, sign
from tyrefit.errors import InputError
from tyrefit.units import get_unit

#: beyond these magnitudes [SI] a value is taken as a unit mistake
ANGLE_LIMIT = 1.0            # rad: |alpha|, |gamma| above 57 deg
KAPPA_LIMIT = 2.0            # -: a slip ratio of 200 %
PRESSURE_RANGE = (2.0e4, 2.5e6)   # Pa: 20 kPa .. 25 bar
SPEED_LIMIT = 120.0          # m/s (432 km/h)
LOADED_FZ = 50.0             # N: samples with |fz| above this count as loaded
RADIUS_RANGE = (0.05, 2.5)   # m: loaded / effective rolling radius of any tyre
KN_AS_N = 20.0               # N: a peak |fz| below this looks like kN declared as N


def check_plausibility(
    values: Mapping[str, np.ndarray],
    declared: Mapping[str, tuple[str, str]],
    *,
    convention: str,
    path: Path | None = None,
    line_of: Callable[[int], int | None] | None = None,
) -> None:
    """Catch the usual unit and sign mistakes; raise :class:`InputError` naming the column.

    ``values``: SI values, still in the source ``convention``; ``declared``: name →
    (source column, declared unit); ``line_of(row)``: the file line of a data row, so the
    error names the first implausible row. Checks: slip/inclination angles beyond ±1 rad
    (degrees declared as rad), |kappa| > 2 (percent declared as ratio), pressure outside
    20 kPa – 25 bar (psi or bar declared as kPa), speed above 120 m/s (km/h declared as
    m/s), a peak load below 20 N (kN declared as N), a peak load above 300 kN with
    horizontal forces under 2 % of it (N declared as kN) and horizontal forces above 50
    times the load, radii outside 5 cm – 2.5 m (mm declared as cm or m), and the sign of
    the load against the convention (SAE: FZ < 0 when loaded).
    """
    for name in ("alpha", "gamma"):
        peak = _peak(values.get(name))
        if peak is not None and peak > ANGLE_LIMIT:
            src, unit = declared[name]
            raise InputError(
                f"'{src}' ({name}) reaches {peak:.4g} rad after converting from '{unit}': "
                "angles beyond ±1 rad (57 deg) are not plausible",
                path=path, line=_first_line(np.abs(values[name]) > ANGLE_LIMIT, line_of),
                column=src, hint="the column is probably in degrees: declare its unit as "
                "'deg'")
    peak = _peak(values.get("kappa"))
    if peak is not None and peak > KAPPA_LIMIT:
        src, unit = declared["kappa"]
        raise InputError(
            f"'{src}' (kappa) reaches {peak:.4g} after converting from '{unit or '-'}': a "
            "slip ratio beyond ±2 is not plausible",
            path=path, line=_first_line(np.abs(values["kappa"]) > KAPPA_LIMIT, line_of),
            column=src, hint="if the column is in percent, declare its unit '%'")
    _check_pressure(values.get("p"), declared, path, line_of)
    peak = _peak(values.get("vx"))
    if peak is not None and peak > SPEED_LIMIT:
        src, unit = declared["vx"]
        raise InputError(
            f"'{src}' (vx) reaches {peak:.4g} m/s after converting from '{unit}': faster "
            "than any tyre rig",
            path=path, line=_first_line(np.abs(values["vx"]) > SPEED_LIMIT, line_of),
            column=src, hint="the column is probably in km/h: declare 'km/h'")
    for name in ("rl", "re"):
        _check_radius(values.get(name), name, declared, path, line_of)
    peak = _peak(values.get("fz"))
    if peak is not None and 0.0 < peak < KN_AS_N:
        src, unit = declared["fz"]
        raise InputError(
            f"'{src}' (fz) never exceeds {peak:.4g} N after converting from '{unit}': no "
            "row carries a tyre load", path=path, column=src,
            hint="the column is probably in kN: declare its unit as 'kN'")
    _check_force_ratio(values, declared, path)
    _check_load_sign(values.get("fz"), declared, convention, path, line_of)


#: peak loads [N] above this are checked against the horizontal forces (a load in N
#: declared as kN reads as meganewtons)
HEAVY_FZ = 3e5
#: a friction-like ratio peak |Fx|, |Fy| / peak Fz outside this range means one of the
#: force columns has the wrong unit (tyres give about 0.3 to 3; a unit slip is 1000x)
FORCE_RATIO = (0.02, 50.0)


def _check_force_ratio(values: Mapping[str, np.ndarray],
                       declared: Mapping[str, tuple[str, str]], path: Path | None) -> None:
    """A load and horizontal forces in units a factor 1000 apart (N declared as kN)."""
    fz = _peak(values.get("fz"))
    horizontal = [(n, _peak(values.get(n))) for n in ("fx", "fy") if n in values]
    horizontal = [(n, p) for n, p in horizontal if p]
    if not fz or not horizontal:
        return
    name, peak = max(horizontal, key=lambda item: item[1])
    ratio = peak / fz
    lo, hi = FORCE_RATIO
    if ratio < lo and fz > HEAVY_FZ:
        src, unit = declared["fz"]
        raise InputError(
            f"'{src}' (fz) reaches {fz:.4g} N after converting from '{unit}', and the "
            f"largest horizontal force is only {ratio:.2g} of it ({name} {peak:.4g} N)",
            path=path, column=src,
            hint="the load column is probably in N: declare its unit as 'N'")
    if ratio > hi:
        src, unit = declared[name]
        raise InputError(
            f"'{src}' ({name}) reaches {peak:.4g} N after converting from '{unit}', "
            f"{ratio:.3g} times the peak load ({fz:.4g} N): no tyre does that",
            path=path, column=src,
            hint=f"check the units of '{src}' and of the load column (N or kN?)")


def _check_radius(r: np.ndarray | None, name: str, declared: Mapping[str, tuple[str, str]],
                  path: Path | None, line_of: Callable[[int], int | None] | None) -> None:
    if r is None:
        return
    r, step = _sample(r)
    with np.errstate(invalid="ignore"):
        usable = np.isfinite(r) & (r > 0)
    if not usable.any():
        return
    typical = float(np.median(r[usable]))
    low, high = RADIUS_RANGE
    if low <= typical <= high:
        return
    src, unit = declared[name]
    outside = usable & ((r < low) if typical < low else (r > high))
    likely = "m or cm" if typical < low else "mm or cm"
    raise InputError(
        f"'{src}' ({name}) is about {typical:.4g} m after converting from '{unit}': no tyre "
        f"has that radius", path=path, line=_first_line(outside, line_of, step), column=src,
        hint=f"the column is probably in {likely}: declare its unit")


def _peak(x: np.ndarray | None) -> float | None:
    if x is None or x.size == 0:
        return None
    with np.errstate(invalid="ignore"):
        high, low = np.nanmax(x), np.nanmin(x)
    return None if np.isnan(high) else float(max(abs(high), abs(low)))


def _first_line(mask: np.ndarray, line_of: Callable[[int], int | None] | None,
                step: int = 1) -> int | None:
    """File line of the first True row of ``mask`` (a mask over every ``step``-th row)."""
    rows = np.flatnonzero(mask)
    return None if rows.size == 0 else row_line(line_of, int(rows[0]) * step)


def _sample(x: np.ndarray, size: int = 200_000) -> tuple[np.ndarray, int]:
    """Every k-th value of ``x``, about ``size`` of them, and k (plausibility needs no
    more)."""
    step = max(1, x.size // size)
    return x[::step], step


def _check_pressure(p: np.ndarray | None, declared: Mapping[str, tuple[str, str]],
                    path: Path | None,
                    line_of: Callable[[int], int | None] | None) -> None:
    if p is None:
        return
    p, step = _sample(p)
    with np.errstate(invalid="ignore"):
        usable = np.isfinite(p) & (p > 0)
    if not usable.any():
        return
    typical = float(np.median(p[usable]))
    src, unit = declared["p"]
    low, high = PRESSURE_RANGE
    if typical < low:
        shown = typical / get_unit(unit).factor
        raise InputError(
            f"'{src}' (p) is about {typical / 1e3:.4g} kPa after converting from '{unit}': "
            "too low for an inflated tyre",
            path=path, line=_first_line(usable & (p < low), line_of, step), column=src,
            hint=f"values near {shown:.4g} look like psi ({shown:.4g} psi = "
            f"{shown * 6.894757:.4g} kPa) or bar: declare the unit 'psi' or 'bar'")
    if typical > high:
        raise InputError(
            f"'{src}' (p) is about {typical / 1e3:.4g} kPa after converting from '{unit}': "
            "too high for a tyre",
            path=path, line=_first_line(usable & (p > high), line_of, step), column=src,
            hint="the values are probably in Pa: declare the unit 'Pa'")


def _check_load_sign(fz: np.ndarray | None, declared: Mapping[str, tuple[str, str]],
                     convention: str, path: Path | None,
                     line_of: Callable[[int], int | None] | None) -> None:
    if fz is None:
        return
    fz, step = _sample(fz)
    loaded = np.isfinite(fz) & (np.abs(fz) > LOADED_FZ)
    if not loaded.any():
        return
    wrong = loaded & (fz * sign(convention, "fz") < 0)
    share_negative = float(np.count_nonzero(wrong) / np.count_nonzero(loaded))
    if share_negative < 0.5:
        return
    src = declared["fz"][0]
    raw_sign = "positive" if convention == "SAE" else "negative"
    expected = "FZ < 0" if convention == "SAE" else "FZ > 0"
    other = "ISO-W (or adapted-SAE)" if convention == "SAE" else "SAE"
    raise InputError(
        f"'{src}' is {raw_sign} in {share_negative:.0%} of the loaded rows, but the file is "
        f"read as {convention}, where a loaded tyre has {expected}",
        path=path, line=_first_line(wrong, line_of, step), column=src,
        hint=f"if the file uses another sign convention pass --convention {other.split()[0]}"
        " (the table of conventions is in tyrefit.conventions)")


#: the convention that differs from the key only in the sign of the slip angle
_ALPHA_REVERSED = {"ISO-W": "adapted-ISO", "ISO": "adapted-ISO", "adapted-ISO": "ISO-W"}
#: slip angles [rad] below which Fy is nearly linear in alpha (4 deg)
LINEAR_ALPHA = 0.07
#: correlation of Fy with alpha (ISO-W) above which the slip-angle sign is taken as wrong
SIGN_CORRELATION = 0.5


def check_lateral_sign(
    internal: Mapping[str, np.ndarray],
    declared: Mapping[str, tuple[str, str]],
    *,
    convention: str,
    path: Path | None = None,
) -> None:
    """Check that the lateral force opposes the slip angle after conversion to ISO-W.

    In ISO-W ``Fy ≈ −C_α·α`` for small slip angles (``gim.md`` "Definitions"), so loaded
    rows with |alpha| < 4 deg must show a negative correlation of fy with alpha. A clearly
    positive one means the file defines the slip angle with the other sign (Pacejka's
    "adapted" conventions, or a lab's own). Needs at least 50 such rows spread over more
    than ±0.5 deg; otherwise nothing is checked.
    """
    alpha, fy, fz = (internal.get(n) for n in ("alpha", "fy", "fz"))
    if alpha is None or fy is None or fz is None:
        return
    alpha, step = _sample(np.asarray(alpha, dtype=np.float64))
    fy = np.asarray(fy, dtype=np.float64)[::step]
    fz = np.asarray(fz, dtype=np.float64)[::step]
    with np.errstate(invalid="ignore"):
        use = (np.isfinite(alpha) & np.isfinite(fy) & np.isfinite(fz) & (fz > LOADED_FZ)
               & (np.abs(alpha) < LINEAR_ALPHA))
    if np.count_nonzero(use) < 50:
        return
    a, f = alpha[use] - alpha[use].mean(), fy[use] - fy[use].mean()
    spread_a, spread_f = float(np.sqrt(np.mean(a * a))), float(np.sqrt(np.mean(f * f)))
    if spread_a < np.radians(0.5) or spread_f == 0.0:
        return
    correlation = float(np.mean(a * f)) / (spread_a * spread_f)
    if correlation <= SIGN_CORRELATION:
        return
    src_alpha, src_fy = declared["alpha"][0], declared["fy"][0]
    partner = _ALPHA_REVERSED.get(convention)
    other = f"pass --convention {partner}, or " if partner else ""
    raise InputError(
        f"'{src_fy}' grows with '{src_alpha}' (correlation {correlation:+.2f} at slip angles "
        f"below 4 deg) after reading the file as {convention}; in {FRAME} the lateral force "
        "opposes the slip angle",
        path=path, column=src_alpha,
        hint=f"the file defines the slip angle with the other sign: {other}read it with a "
        "mapping file that sets invert = true on the slip-angle column")


def row_line(line_of: Callable[[int], int | None] | None, row: int) -> int | None:
    """The file line of data row ``row`` (None without a ``line_of``)."""
    return None if line_of is None else line_of(row)

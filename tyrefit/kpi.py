"""Tyre characteristics (KPIs) of a tyre model at chosen loads: plain numbers, SI inside.

Every figure is computed through the model's steady-state evaluation
(:meth:`tyrefit.tyre.Tyre.evaluate`, so any model works), at zero slip, zero
inclination, the tyre's neutral speed and pressure, unless the figure sweeps a slip.
Slopes are central differences with a step of :data:`STEP` (rad for angles, - for the
slip ratio); the slip stiffnesses are the largest slope within ±:data:`WINDOW` of zero
slip (the centre of the curve, equal to the slope at zero without offsets); the
vertical stiffness differences the loaded radius at ±:data:`LOAD_STEP` of the load.
Peaks are searched on a grid (:data:`ALPHA_GRID`, :data:`KAPPA_GRID`) kept inside the
tyre's valid range where it declares one.

Signs are ISO-W (``tyrefit.conventions``): the cornering stiffness is ``-dFy/dα``
(positive), the camber stiffness ``-dFy/dγ`` (positive when the camber thrust points the
way the wheel's top leans), the aligning stiffness ``dMz/dα`` (positive when aligning).

:func:`characteristics` returns one row per tyre and load: a dict with ``tyre``,
``model``, ``load`` (the load as asked), ``fz_n`` and one key per :data:`FIGURES` entry
(None where the model cannot give it), ``missing`` (figure key → reason) and ``notes``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from tyrefit.rig.programme import parse_values
from tyrefit.rig.ranges import valid_ranges
from tyrefit.rig.schedule import nominal_values
from tyrefit.tyre import Tyre

#: central-difference step of the slopes at zero slip [rad for alpha and gamma, - for kappa]
STEP = 1.0e-5
#: relative load step of the vertical stiffness (loaded radius at (1 ± LOAD_STEP) Fz)
LOAD_STEP = 0.01
#: slip-angle grid of the peak search [rad]: ±30 deg at 0.025 deg
ALPHA_GRID = np.radians(np.linspace(-30.0, 30.0, 2401))
#: slip-ratio grid of the peak search [-]: ±1 at 0.0005
KAPPA_GRID = np.linspace(-1.0, 1.0, 4001)
#: half-width of the slip windows in which the slip stiffnesses are the largest slope
#: [rad, -]: the centre of the curve, where a horizontal shift (MF SHx, SHy) puts it
WINDOW = 0.01
_WINDOW = STEP * np.arange(-round(WINDOW / STEP), round(WINDOW / STEP) + 1)
_ZERO = _WINDOW.size // 2 - 1  # index of slip 0 among the window's interior slopes
#: C_alpha/Fz of a radial passenger tyre [1/rad], the reference of the plausibility note
PASSENGER_CALPHA_PER_LOAD = 8.5


@dataclass(frozen=True)
class Figure:
    """One characteristic: its JSON/CSV key (quantity and SI unit), the label and unit it
    is shown in (``scale`` multiplies the SI value for display), and its definition."""

    key: str
    label: str
    unit: str
    scale: float
    definition: str


_DIFF = f"central difference, step {STEP:g}"
FIGURES: tuple[Figure, ...] = (
    Figure("cornering_stiffness_n_per_rad", "cornering stiffness C_alpha", "N/rad", 1.0,
           f"the largest -dFy/dalpha within |alpha| <= {WINDOW:g} rad at kappa = 0, "
           f"gamma = 0 ({_DIFF} rad): the slope at the centre of the curve, which a "
           "horizontal shift (MF SHy) moves off alpha = 0"),
    Figure("cornering_stiffness_per_load_per_rad", "C_alpha/Fz", "1/rad", 1.0,
           "cornering stiffness over the load (about 8.5 /rad for a radial passenger tyre)"),
    Figure("cornering_stiffness_per_load_per_deg", "C_alpha/Fz per degree", "1/deg",
           1.0, "cornering stiffness over the load, per degree of slip angle"),
    Figure("longitudinal_slip_stiffness_n", "slip stiffness C_kappa", "N", 1.0,
           f"the largest dFx/dkappa within |kappa| <= {WINDOW:g} at alpha = 0 ({_DIFF}): "
           "the slope at the centre of the curve (MF SHx moves it off kappa = 0)"),
    Figure("camber_stiffness_n_per_rad", "camber stiffness", "N/rad", 1.0,
           f"-dFy/dgamma at gamma = 0, alpha = 0 ({_DIFF} rad; ISO-W, positive when "
           "the thrust points the way the top leans)"),
    Figure("peak_mu_y", "peak mu_y", "-", 1.0,
           "largest |Fy|/Fz of a slip-angle sweep at kappa = 0 (within ±30 deg and the "
           "tyre's valid range, 0.025 deg grid)"),
    Figure("slip_angle_at_peak_mu_y_rad", "alpha at peak mu_y", "deg", 180.0 / math.pi,
           "the slip angle of the smallest magnitude at which |Fy|/Fz reaches its peak "
           "(signed, ISO-W)"),
    Figure("peak_mu_x", "peak mu_x", "-", 1.0,
           "largest |Fx|/Fz of a slip-ratio sweep at alpha = 0 (within ±1 and the tyre's "
           "valid range, 0.0005 grid)"),
    Figure("slip_ratio_at_peak_mu_x", "kappa at peak mu_x", "-", 1.0,
           "the slip ratio of the smallest magnitude at which |Fx|/Fz reaches its peak "
           "(signed: > 0 driving, < 0 braking)"),
    Figure("pneumatic_trail_m", "pneumatic trail (small slip)", "mm", 1000.0,
           "-(dMz/dalpha)/(dFy/dalpha), both slopes at alpha = 0: the limit of "
           "-(Mz - Mz0)/(Fy - Fy0) as alpha -> 0 (Mz0, Fy0 at alpha = 0)"),
    Figure("aligning_stiffness_nm_per_rad", "aligning stiffness", "N m/rad", 1.0,
           f"dMz/dalpha at alpha = 0 ({_DIFF} rad; positive = aligning)"),
    Figure("residual_aligning_moment_nm", "residual Mz at alpha = 0", "N m", 1.0,
           "Mz at alpha = 0, kappa = 0, gamma = 0 (conicity and ply-steer)"),
    Figure("rolling_resistance_coefficient", "rolling-resistance coefficient", "-", 1.0,
           "-My/(Fz rl) at zero slip: the rolling-resistance force at the contact over "
           "the load"),
    Figure("relaxation_length_x_m", "relaxation length sigma_x", "mm", 1000.0,
           "the model's longitudinal relaxation length at zero slip"),
    Figure("relaxation_length_y_m", "relaxation length sigma_y", "mm", 1000.0,
           "the model's lateral relaxation length at zero slip"),
    Figure("loaded_radius_m", "loaded radius rl", "mm", 1000.0,
           "wheel centre to road at zero slip"),
    Figure("effective_radius_m", "effective rolling radius re", "mm", 1000.0,
           "free-rolling speed over wheel spin, vx/omega, at zero slip"),
    Figure("vertical_stiffness_n_per_m", "vertical stiffness", "N/m", 1.0,
           f"dFz/d(deflection) = -dFz/drl from rl at (1 ± {LOAD_STEP:g}) Fz"),
)
FIGURE_KEYS = tuple(f.key for f in FIGURES)

def tyre_label(tyre: Tyre) -> str:
    """The name a tyre is shown under: its file name, or the model name."""
    source = tyre.source or tyre.name
    return Path(source).name if source != tyre.name else tyre.name


def resolve_loads(tyre: Tyre, spec: str | None) -> list[tuple[str, float]]:
    """``(label, fz [N])`` of the loads to evaluate: the nominal load (``"FNOMIN"``),
    then each value of ``spec`` (``"2,4,6 kN"`` or ``"0.5,1,1.5 Fz0"``; bare numbers are
    newtons), a relative ``1 Fz0`` counted once. Raises
    :class:`~tyrefit.errors.ConfigError` on unreadable or non-positive loads."""
    from tyrefit.errors import ConfigError

    nominal = nominal_values(tyre)
    loads = [("FNOMIN", nominal["fz"])]
    for q in parse_values(spec, "fz") if spec else ():
        if q.relative_to and q.si == 1.0:
            continue
        value = q.resolve(nominal)
        if not value > 0.0:
            raise ConfigError(f"--fz {spec}: the load {q} is not positive",
                              hint="loads are positive in ISO-W, e.g. '2,4,6 kN'")
        loads.append((str(q), value))
    return loads


def load_warnings(tyre: Tyre, loads: Sequence[tuple[str, float]]) -> list[str]:
    """One warning per load outside the tyre's valid load range (FZMIN..FZMAX)."""
    bounds = valid_ranges(tyre).get("fz")
    if bounds is None:
        return []
    lo, hi = bounds
    return [f"{tyre_label(tyre)}: load {label} = {fz:.0f} N is outside the tyre's valid "
            f"range FZMIN..FZMAX = {lo:.0f}..{hi:.0f} N; computed anyway, the model may "
            "clip it" for label, fz in loads if not lo <= fz <= hi]


def characteristics(tyre: Tyre, loads: Sequence[tuple[str, float]]) -> list[dict]:
    """One row (module docstring) per load of ``loads`` (``(label, fz [N])``)."""
    fz = np.asarray([f for _, f in loads], dtype=float)
    grids = {"alpha": _grid(tyre, "alpha", ALPHA_GRID), "kappa": _grid(tyre, "kappa", KAPPA_GRID)}
    design, parts = _design(grids)
    out = tyre.evaluate(fz=(fz[:, None] * design[None, :, 0]).ravel(),
                        **{name: np.tile(design[:, j], fz.size)
                           for j, name in enumerate(("alpha", "kappa", "gamma"), start=1)})
    shape = (fz.size, design.shape[0])
    channels = {k: np.asarray(v, dtype=float).reshape(shape) for k, v in out.items()
                if np.ndim(v) == 1 and np.size(v) == shape[0] * shape[1]}
    rows = []
    for i, (label, load) in enumerate(loads):
        row = {"tyre": tyre_label(tyre), "model": tyre.name, "load": label, "fz_n": load}
        values, missing = _figures({k: v[i] for k, v in channels.items()}, parts, load,
                                   grids)
        row.update({key: values.get(key) for key in FIGURE_KEYS})
        row["missing"] = missing
        row["notes"] = _notes(values, grids)
        rows.append(row)
    return rows


def _design(grids: Mapping[str, np.ndarray]) -> tuple[np.ndarray, dict[str, slice]]:
    """Operating points of one load, columns ``(fz factor, alpha, kappa, gamma)``, and
    the slice of each part: ``base`` (zero slip), ``gamma`` (±STEP), ``fz`` (±LOAD_STEP),
    ``alpha_window``/``kappa_window`` (±WINDOW at STEP), ``alpha``/``kappa`` (peak grids)."""
    def points(n: int, **columns: np.ndarray | float) -> np.ndarray:
        block = np.zeros((n, 4))
        block[:, 0] = columns.pop("fz", 1.0)
        for j, name in enumerate(("alpha", "kappa", "gamma"), start=1):
            block[:, j] = columns.get(name, 0.0)
        return block

    blocks = {
        "base": points(1),
        "gamma": points(2, gamma=np.array([-STEP, STEP])),
        "fz": points(2, fz=np.array([1.0 - LOAD_STEP, 1.0 + LOAD_STEP])),
        "alpha_window": points(_WINDOW.size, alpha=_WINDOW),
        "kappa_window": points(_WINDOW.size, kappa=_WINDOW),
        "alpha": points(grids["alpha"].size, alpha=grids["alpha"]),
        "kappa": points(grids["kappa"].size, kappa=grids["kappa"]),
    }
    parts, start = {}, 0
    for name, block in blocks.items():
        parts[name] = slice(start, start + block.shape[0])
        start += block.shape[0]
    return np.vstack(list(blocks.values())), parts


def _grid(tyre: Tyre, channel: str, grid: np.ndarray) -> np.ndarray:
    """``grid`` kept inside the tyre's valid range of ``channel`` (and its edges added)."""
    bounds = valid_ranges(tyre).get(channel)
    if bounds is None:
        return grid
    lo, hi = max(bounds[0], grid[0]), min(bounds[1], grid[-1])
    return np.unique(np.concatenate([[lo], grid[(grid > lo) & (grid < hi)], [hi]]))


def _figures(ch: Mapping[str, np.ndarray], parts: Mapping[str, slice], fz: float,
             grids: Mapping[str, np.ndarray]) -> tuple[dict[str, float], dict[str, str]]:
    """The figures of one load from its evaluated channels (``ch[name]`` over the
    design points of :func:`_design`), and the reason of each figure it cannot give."""
    values: dict[str, float] = {}
    missing: dict[str, str] = {}

    def slopes(name: str, part: str) -> np.ndarray:
        f = ch[name][parts[part]]
        return (f[2:] - f[:-2]) / (2.0 * STEP)

    def at(name: str, part: str, index: int = 0) -> float:
        return float(ch[name][parts[part]][index])

    def put(keys: tuple[str, ...], needs: tuple[str, ...], compute) -> None:
        absent = [n for n in needs if n not in ch]
        if absent:
            missing.update({k: f"the model gives no {absent[0]}" for k in keys})
            return
        for key, value in zip(keys, compute(), strict=True):
            if isinstance(value, str):
                missing[key] = value
            elif not math.isfinite(value):
                missing[key] = "not finite: the model cannot give it here"
            else:
                values[key] = float(value) + 0.0  # no -0.0 in tables

    def cornering():
        c = float(np.max(-slopes("fy", "alpha_window")))
        return c, c / fz, c / fz * math.pi / 180.0

    def aligning():
        k_mz = float(slopes("mz", "alpha_window")[_ZERO])
        c = -float(slopes("fy", "alpha_window")[_ZERO])
        trail = k_mz / c if c != 0.0 else "no cornering stiffness to divide by"
        return trail, k_mz, at("mz", "base")

    def vertical():
        d_rl = at("rl", "fz", 0) - at("rl", "fz", 1)
        return (2.0 * LOAD_STEP * fz / d_rl if d_rl > 0.0
                else "the loaded radius does not fall with load",)

    put(FIGURE_KEYS[0:3], ("fy",), cornering)
    put(("longitudinal_slip_stiffness_n",), ("fx",),
        lambda: (float(np.max(slopes("fx", "kappa_window"))),))
    put(("camber_stiffness_n_per_rad",), ("fy",),
        lambda: (-(at("fy", "gamma", 1) - at("fy", "gamma", 0)) / (2.0 * STEP),))
    put(("peak_mu_y", "slip_angle_at_peak_mu_y_rad"), ("fy",),
        lambda: _peak(ch["fy"][parts["alpha"]], grids["alpha"], fz))
    put(("peak_mu_x", "slip_ratio_at_peak_mu_x"), ("fx",),
        lambda: _peak(ch["fx"][parts["kappa"]], grids["kappa"], fz))
    put(("pneumatic_trail_m", "aligning_stiffness_nm_per_rad",
         "residual_aligning_moment_nm"), ("mz", "fy"), aligning)
    put(("rolling_resistance_coefficient",), ("my", "rl"),
        lambda: (-at("my", "base") / (fz * at("rl", "base")),))
    put(("relaxation_length_x_m",), ("sigma_x",), lambda: (at("sigma_x", "base"),))
    put(("relaxation_length_y_m",), ("sigma_y",), lambda: (at("sigma_y", "base"),))
    put(("loaded_radius_m",), ("rl",), lambda: (at("rl", "base"),))
    put(("effective_radius_m",), ("re",), lambda: (at("re", "base"),))
    put(("vertical_stiffness_n_per_m",), ("rl",), vertical)
    return values, missing


def _peak(force: np.ndarray, slip: np.ndarray, fz: float) -> tuple[float, float]:
    """``(peak |F|/Fz, slip)``: the slip of smallest magnitude reaching the peak (a
    plateau gives its start; between equal magnitudes the positive slip)."""
    mu = np.abs(force) / fz
    top = float(np.max(mu))
    at = np.flatnonzero(mu >= top * (1.0 - 1e-9))
    best = at[np.lexsort((-slip[at], np.round(np.abs(slip[at]), 12)))[0]]
    return top, float(slip[best])


def _notes(values: Mapping[str, float], grids: Mapping[str, np.ndarray]) -> list[str]:
    """Plausibility notes: C_alpha/Fz against a passenger tyre, peaks at a grid edge."""
    notes = []
    ratio = values.get("cornering_stiffness_per_load_per_rad")
    if ratio is not None and not 0.6 <= ratio / PASSENGER_CALPHA_PER_LOAD <= 1.6:
        notes.append(f"C_alpha/Fz = {ratio:.3g} /rad is {ratio / PASSENGER_CALPHA_PER_LOAD:.2g}"
                     f" x the ~{PASSENGER_CALPHA_PER_LOAD:g} /rad of a radial passenger tyre "
                     "(a plausibility note, not an error)")
    for key, grid, what in (("slip_angle_at_peak_mu_y_rad", grids["alpha"], "mu_y"),
                            ("slip_ratio_at_peak_mu_x", grids["kappa"], "mu_x")):
        slip = values.get(key)
        if slip is not None and slip in (grid[0], grid[-1]):
            notes.append(f"peak {what}: no peak inside the slip range searched; the "
                         "largest value is at its edge")
    return notes


def shown(row: Mapping, figure: Figure) -> str:
    """The value of ``figure`` in ``row`` as displayed (its unit), or why it is absent."""
    value = row.get(figure.key)
    if value is None:
        return "n/a: " + row.get("missing", {}).get(figure.key, "not computed")
    value *= figure.scale
    return f"{value:.0f}" if abs(value) >= 1e4 else f"{value:.4g}"

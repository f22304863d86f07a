"""Figures of a force-moment map (the output of ``tyrefit sweep``).

The plots people expect from a map, each a builder that returns a :class:`MapFigure`
(the matplotlib figure **and** the arrays it drew, in display units, so tests compare
numbers rather than pixels):

* :func:`fy_alpha` / :func:`mz_alpha` — Fy–α and Mz–α from the slip-angle sweeps, one
  panel per inclination;
* :func:`fx_kappa` — Fx–κ from the slip sweeps, one panel per slip angle;
* :func:`friction_ellipse` — Fy against Fx from the slip sweeps at fixed slip angles,
  one panel per load (the combined-slip envelope);
* :func:`carpet` — the Gough carpet: Mz against Fy, one panel per held inclination, with
  lines of constant load and of constant slip angle.

Every held condition of a sweep (the step's ``condition`` in the metadata: load,
inclination, pressure, speed, the other slip) that varies among the figure's sweeps is
drawn: load as colour on a sequential scale, then line style, then marker, and what is
left as further panels; each axis carries a compact legend (one entry per colour, line
style and marker level) and every line is labelled with its full combination. Held
conditions that do not vary are named once in the figure title.

The data are a map in the native frame (ISO-W, SI: a positive slip angle gives a
negative Fy) with the ``step`` column and the metadata's ``steps`` table that say which
samples belong to which sweep. Display units: N, N·m, deg, kN, kPa, km/h in legends.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib.lines import Line2D

from tyrefit.errors import OutputError
from tyrefit.io.atomic import atomic_path, check_output

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

FORMATS = (".png", ".svg", ".pdf")
_DEG = 180.0 / np.pi
_FRAME_NOTE = "ISO-W: x forward, y left, z up (Fy < 0 for α > 0)"
#: held condition → (symbol, display scale, unit, rounding digits of the SI level)
_CONDITIONS = {
    "fz": ("Fz", 1e-3, " kN", 0),
    "gamma": ("γ", _DEG, "°", 6),
    "alpha": ("α", _DEG, "°", 6),
    "kappa": ("κ", 1.0, "", 6),
    "p": ("p", 1e-3, " kPa", 0),
    "vs": ("V", 3.6, " km/h", 3),
}
_LINESTYLES = ("-", "--", ":", "-.", (0, (6, 1, 1, 1, 1, 1)), (0, (9, 3)))
_MARKERS = ("o", "s", "^", "v", "D", "P", "X")
_MARKS_PER_LINE = 12


@dataclass
class MapFigure:
    """A figure and what it plotted: ``series[panel][line] = {"x": ..., "y": ...}``
    (display units; NaN where the line breaks between sweeps that are not contiguous).

    ``held`` names the conditions that do not vary (``{"vs": "V = 40 km/h"}``, shown in
    the title); ``encoding`` says how each varying condition is drawn (``"colour"``,
    ``"linestyle"``, ``"marker"`` or ``"panel"``).
    """

    name: str
    figure: Figure
    series: dict[str, dict[str, dict[str, np.ndarray]]] = field(default_factory=dict)
    held: dict[str, str] = field(default_factory=dict)
    encoding: dict[str, str] = field(default_factory=dict)


def _label(key: str, value: float) -> str:
    symbol, scale, unit, _ = _CONDITIONS.get(key, (key, 1.0, "", 6))
    shown = value * scale
    return f"{symbol} = {0.0 if abs(shown) < 5e-13 else shown:.3g}{unit}"


def _labels(keys: Sequence[str], values: Sequence[float]) -> str:
    return ", ".join(_label(k, v) for k, v in zip(keys, values, strict=True))


@dataclass
class _Sweeps:
    """The sweeps of one channel: held levels per step (SI, rounded) and row positions."""

    held: dict[int, dict[str, float]]
    rows: dict[int, np.ndarray]

    def levels(self, key: str) -> list[float]:
        return sorted({h[key] for h in self.held.values() if key in h})

    def conditions(self) -> list[str]:
        """The held conditions every sweep names, in display order."""
        helds = list(self.held.values())
        common = set(helds[0]).intersection(*helds[1:]) if helds else set()
        return [k for k in _CONDITIONS if k in common] + sorted(common - set(_CONDITIONS))

    def only(self, steps: Sequence[int]) -> _Sweeps:
        return _Sweeps({s: self.held[s] for s in steps}, {s: self.rows[s] for s in steps})


def _sweeps(data: pd.DataFrame, steps: Sequence[Mapping[str, Any]], channel: str) -> _Sweeps:
    rows = data.groupby("step", sort=True).indices
    held = {}
    for s in steps:
        if s.get("kind") == "sweep" and s.get("channel") == channel and s["step"] in rows:
            held[s["step"]] = {k: round(float(v), _CONDITIONS.get(k, ("", 1, "", 6))[3])
                               for k, v in (s.get("condition") or {}).items() if k != channel}
    return _Sweeps(held, {s: rows[s] for s in held})


@dataclass
class _Layout:
    """How the held conditions of one figure are drawn."""

    panel_keys: list[str]
    colour: str
    styles: list[str]  # [linestyle key, marker key], as many as vary
    held: dict[str, str]
    levels: dict[str, list[float]]  # of the colour and style keys, over the figure

    @property
    def encoding(self) -> dict[str, str]:
        drawn = {self.colour: "colour"} | dict(zip(self.styles, ("linestyle", "marker"),
                                                   strict=False))
        return drawn | {k: "panel" for k in self.panel_keys}


def _layout(sweeps: _Sweeps, panel: str, colour: str, preference: Sequence[str],
            styled: bool = True) -> _Layout:
    keys = sweeps.conditions()
    varying = [k for k in keys if len(sweeps.levels(k)) > 1]
    held = {k: _label(k, sweeps.levels(k)[0]) for k in keys
            if k not in varying and k not in (panel, colour)}
    panel_keys, styles = [panel], []
    order = [k for k in preference if k in varying] + [k for k in varying
                                                       if k not in preference]
    for key in order:
        if key in (panel, colour):
            continue
        room = (_LINESTYLES, _MARKERS)[len(styles)] if styled and len(styles) < 2 else ()
        if len(sweeps.levels(key)) <= len(room):
            styles.append(key)
        else:
            panel_keys.append(key)
    levels = {k: sweeps.levels(k) for k in [colour, *styles]}
    return _Layout(panel_keys, colour, styles, held, levels)


def _panels(n: int, title: str, xlabel: str, ylabel: str, held: Mapping[str, str]):
    cols = min(n, 3)
    rows = int(np.ceil(n / cols))
    width = 6.4 if cols == 1 else 4.6 * cols + 0.6
    figure, axes = plt.subplots(rows, cols, figsize=(width, 3.8 * rows + 1.0), squeeze=False)
    for ax in axes.ravel()[n:]:
        ax.set_visible(False)
    for ax in axes.ravel()[:n]:
        ax.grid(True, linewidth=0.3)
        ax.axhline(0.0, color="0.6", linewidth=0.5)
        ax.axvline(0.0, color="0.6", linewidth=0.5)
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylabel)
        ax.locator_params(nbins=6)
    fixed = f" — {', '.join(held.values())}" if held else ""
    figure.suptitle(f"{title}{fixed}\n{_FRAME_NOTE}", fontsize="medium")
    return figure, list(axes.ravel()[:n])


def _colours(levels: Sequence[float], cmap: str) -> Callable[[float], Any]:
    """A sequential colour scale over the levels' values (not their count)."""
    scale = plt.get_cmap(cmap)
    low, high = min(levels), max(levels)
    if high == low:
        return lambda value: scale(0.45)
    return lambda value: scale(0.85 * (value - low) / (high - low))


def _joined(sweeps: _Sweeps, ids: Sequence[int], x: np.ndarray,
            y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """x and y along the sweeps in step order, NaN between sweeps that do not follow on."""
    ids = sorted(ids)
    pieces = []
    for previous, step in zip([None, *ids[:-1]], ids, strict=True):
        if previous is not None and step != previous + 1:
            pieces.append(np.array([-1]))
        pieces.append(sweeps.rows[step])
    at = np.concatenate(pieces)
    gap = at < 0
    xs, ys = x[at], y[at]
    xs[gap] = np.nan
    ys[gap] = np.nan
    return xs, ys


def _legend(ax: Axes, layout: _Layout, present: Sequence[tuple[float, ...]],
            colour_of: Callable[[float], Any], extra: Sequence[Line2D] = ()) -> None:
    """One entry per colour level, line style level and marker level in this axis."""
    handles = [Line2D([], [], color=colour_of(v), label=_label(layout.colour, v))
               for v in sorted({line[0] for line in present})]
    for i, key in enumerate(layout.styles):
        levels = sorted({line[1 + i] for line in present})
        for v in levels:
            index = layout.levels[key].index(v)
            look = ({"linestyle": _LINESTYLES[index]} if i == 0
                    else {"linestyle": "none", "marker": _MARKERS[index]})
            handles.append(Line2D([], [], color="0.2", label=_label(key, v), **look))
    ax.legend(handles=[*handles, *extra], fontsize="x-small",
              ncol=2 if len(handles) + len(extra) > 8 else 1)


def _look(layout: _Layout, line: tuple[float, ...], n: int) -> dict[str, Any]:
    look: dict[str, Any] = {}
    if layout.styles:
        look["linestyle"] = _LINESTYLES[layout.levels[layout.styles[0]].index(line[1])]
    if len(layout.styles) > 1:
        levels = layout.levels[layout.styles[1]]
        index, every = levels.index(line[2]), max(1, n // _MARKS_PER_LINE)
        # staggered, so the markers of lines that lie on top of each other all show
        look |= {"marker": _MARKERS[index], "markersize": 3.5,
                 "markevery": (index * every // len(levels), every)}
    return look


def _grouped(sweeps: _Sweeps, layout: _Layout
             ) -> dict[tuple[float, ...], dict[tuple[float, ...], list[int]]]:
    """Step ids per panel and line (tuples of held levels), both sorted."""
    lines = [layout.colour, *layout.styles]
    groups: dict[tuple[float, ...], dict[tuple[float, ...], list[int]]] = {}
    for step, held in sweeps.held.items():
        panel = tuple(held[k] for k in layout.panel_keys)
        groups.setdefault(panel, {}).setdefault(tuple(held[k] for k in lines), []).append(step)
    return {p: dict(sorted(groups[p].items())) for p in sorted(groups)}


def _curves(data: pd.DataFrame, sweeps: _Sweeps, layout: _Layout, x: str, y: str,
            xscale: float, name: str, title: str, xlabel: str, ylabel: str,
            cmap: str = "viridis") -> MapFigure | None:
    if not sweeps.held or not {layout.colour, *layout.panel_keys} <= set(sweeps.conditions()):
        return None
    xs_all = data[x].to_numpy(dtype=float) * xscale
    ys_all = data[y].to_numpy(dtype=float)
    groups = _grouped(sweeps, layout)
    figure, axes = _panels(len(groups), title, xlabel, ylabel, layout.held)
    result = MapFigure(name, figure, held=layout.held, encoding=layout.encoding)
    colour_of = _colours(layout.levels[layout.colour], cmap)
    for ax, (panel, lines) in zip(axes, groups.items(), strict=True):
        panel_label = _labels(layout.panel_keys, panel)
        ax.set_title(panel_label, fontsize="medium")
        series = result.series.setdefault(panel_label, {})
        for line, ids in lines.items():
            xs, ys = _joined(sweeps, ids, xs_all, ys_all)
            label = _labels([layout.colour, *layout.styles], line)
            ax.plot(xs, ys, linewidth=1.0, color=colour_of(line[0]), label=label,
                    **_look(layout, line, len(xs)))
            series[label] = {"x": xs, "y": ys}
        _legend(ax, layout, list(lines), colour_of)
    figure.tight_layout()
    return result


def fy_alpha(data: pd.DataFrame, steps: Sequence[Mapping[str, Any]]) -> MapFigure | None:
    """Fy [N] against α [deg] from the slip-angle sweeps (None without any)."""
    sweeps = _sweeps(data, steps, "alpha")
    return _curves(data, sweeps, _layout(sweeps, "gamma", "fz", ("p", "vs", "kappa")),
                   "alpha", "fy", _DEG, "fy_alpha", "Lateral force against slip angle",
                   "slip angle α [deg]", "lateral force Fy [N]")


def mz_alpha(data: pd.DataFrame, steps: Sequence[Mapping[str, Any]]) -> MapFigure | None:
    """Mz [N·m] against α [deg] from the slip-angle sweeps (None without any)."""
    sweeps = _sweeps(data, steps, "alpha")
    return _curves(data, sweeps, _layout(sweeps, "gamma", "fz", ("p", "vs", "kappa")),
                   "alpha", "mz", _DEG, "mz_alpha", "Aligning moment against slip angle",
                   "slip angle α [deg]", "aligning moment Mz [N·m]")


def fx_kappa(data: pd.DataFrame, steps: Sequence[Mapping[str, Any]]) -> MapFigure | None:
    """Fx [N] against κ [-] from the slip sweeps, one panel per slip angle."""
    sweeps = _sweeps(data, steps, "kappa")
    return _curves(data, sweeps, _layout(sweeps, "alpha", "fz", ("gamma", "p", "vs")),
                   "kappa", "fx", 1.0, "fx_kappa",
                   "Longitudinal force against longitudinal slip", "longitudinal slip κ [-]",
                   "longitudinal force Fx [N]")


def friction_ellipse(data: pd.DataFrame,
                     steps: Sequence[Mapping[str, Any]]) -> MapFigure | None:
    """Fy [N] against Fx [N] along the slip sweeps at fixed slip angles, one panel per
    load, the slip angle as colour (only the conditions with sweeps at two or more slip
    angles; None without any)."""
    sweeps = _sweeps(data, steps, "kappa")
    if "alpha" not in sweeps.conditions():
        return None
    angles: dict[tuple, set[float]] = {}
    for held in sweeps.held.values():
        angles.setdefault(_without(held, "alpha"), set()).add(held["alpha"])
    sweeps = sweeps.only([s for s, held in sweeps.held.items()
                          if len(angles[_without(held, "alpha")]) >= 2])
    return _curves(data, sweeps, _layout(sweeps, "fz", "alpha", ("gamma", "p", "vs")),
                   "fx", "fy", 1.0, "friction_ellipse",
                   "Combined slip: Fy–Fx envelope at fixed slip angles",
                   "longitudinal force Fx [N]", "lateral force Fy [N]", cmap="plasma")


def _without(held: Mapping[str, float], key: str) -> tuple:
    return tuple(sorted((k, v) for k, v in held.items() if k != key))


def carpet(data: pd.DataFrame, steps: Sequence[Mapping[str, Any]],
           alphas_deg: Sequence[float] = (-10, -6, -4, -2, -1, 0, 1, 2, 4, 6, 10),
           ) -> MapFigure | None:
    """Gough carpet: Mz [N·m] against Fy [N] along each load's slip-angle sweep (the
    widest one), crossed by lines of constant slip angle; one panel per held inclination
    and per level of every other varying condition (panels with one load are left out;
    None without any two-load panel)."""
    sweeps = _sweeps(data, steps, "alpha")
    if not sweeps.held or not {"fz", "gamma"} <= set(sweeps.conditions()):
        return None
    layout = _layout(sweeps, "gamma", "fz", (), styled=False)
    groups = {p: lines for p, lines in _grouped(sweeps, layout).items() if len(lines) >= 2}
    if not groups:
        return None
    alpha = data["alpha"].to_numpy(dtype=float) * _DEG
    fy, mz = data["fy"].to_numpy(dtype=float), data["mz"].to_numpy(dtype=float)
    figure, axes = _panels(len(groups), "Gough carpet: aligning moment against lateral "
                           "force", "lateral force Fy [N]", "aligning moment Mz [N·m]",
                           layout.held)
    result = MapFigure("carpet", figure, held=layout.held, encoding=layout.encoding)
    colour_of = _colours(layout.levels["fz"], "viridis")
    iso_alpha = Line2D([], [], color="0.45", linewidth=0.7, linestyle="--",
                       label="constant α")
    for ax, (panel, lines) in zip(axes, groups.items(), strict=True):
        panel_label = _labels(layout.panel_keys, panel)
        ax.set_title(panel_label, fontsize="medium")
        series = result.series.setdefault(panel_label, {})
        at: dict[float, list[tuple[float, float]]] = {a: [] for a in alphas_deg}
        for (fz,), ids in lines.items():
            widest = max(ids, key=lambda s: np.ptp(alpha[sweeps.rows[s]]))
            rows = sweeps.rows[widest]
            rows = rows[np.argsort(alpha[rows], kind="stable")]
            a = alpha[rows]
            ax.plot(fy[rows], mz[rows], linewidth=1.0, color=colour_of(fz),
                    label=_label("fz", fz))
            series[_label("fz", fz)] = {"x": fy[rows], "y": mz[rows]}
            for level in alphas_deg:
                if a[0] <= level <= a[-1]:
                    at[level].append((float(np.interp(level, a, fy[rows])),
                                      float(np.interp(level, a, mz[rows]))))
        for level, points in at.items():
            if len(points) >= 2:
                xs, ys = (np.array(v) for v in zip(*points, strict=True))
                ax.plot(xs, ys, color="0.45", linewidth=0.7, linestyle="--",
                        label=f"α = {level:g}°")
                ax.annotate(f"{level:g}°", (xs[-1], ys[-1]), fontsize="x-small", color="0.3")
                series[f"α = {level:g}°"] = {"x": xs, "y": ys}
        _legend(ax, layout, list(lines), colour_of, extra=[iso_alpha])
    figure.tight_layout()
    return result


BUILDERS = (fy_alpha, mz_alpha, fx_kappa, friction_ellipse, carpet)


def map_figures(data: pd.DataFrame, steps: Sequence[Mapping[str, Any]]) -> list[MapFigure]:
    """Every figure the map has data for, in a fixed order."""
    figures = []
    for build in BUILDERS:
        built = build(data, steps)
        if built is not None:
            figures.append(built)
    return figures


def figure_paths(path: str | Path, names: Sequence[str]) -> list[Path]:
    """Where :func:`save_figures` writes: ``map.pdf`` (one multi-page file) or
    ``map_<figure>.png`` / ``.svg`` (one file per figure)."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in FORMATS:
        raise OutputError(f"plots are written as {', '.join(FORMATS)}, not '{path.suffix}'",
                          path=path, hint="for example --plot map.png or --plot map.pdf")
    if suffix == ".pdf":
        return [path]
    return [path.with_name(f"{path.stem}_{name}{path.suffix}") for name in names]


def save_figures(figures: Sequence[MapFigure], path: str | Path, *,
                 overwrite: bool = False) -> list[Path]:
    """Write the figures (atomic; every target is checked before anything is written)."""
    if not figures:
        return []
    targets = figure_paths(path, [f.name for f in figures])
    for target in targets:
        check_output(target, overwrite=overwrite)
    if targets[0].suffix.lower() == ".pdf":
        from matplotlib.backends.backend_pdf import PdfPages

        with atomic_path(targets[0], overwrite=overwrite) as tmp, \
                PdfPages(tmp) as pdf:
            for fig in figures:
                pdf.savefig(fig.figure)
    else:
        for fig, target in zip(figures, targets, strict=True):
            with atomic_path(target, overwrite=overwrite) as tmp:
                fig.figure.savefig(tmp, format=target.suffix[1:], dpi=120)
    for fig in figures:
        plt.close(fig.figure)
    return targets

"""The ``tyrefit inspect --plot`` figure: channels over time, segments shaded by class.

:func:`inspect_figure` returns the matplotlib figure and the arrays it plotted (time and
channel values in display units, segment spans), so tests and reports can check what
was drawn. Long runs are thinned to ``max_points`` per channel for drawing. Lines break
at time gaps (:func:`gap_breaks`: a step longer than :data:`GAP_FACTOR` times the median
step): a NaN is drawn after the last sample before each gap. When the run carries
temperature channels, one panel shows them with the pressure on a second axis (instead
of a pressure panel of its own).
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np

from tyrefit.conditioning.thermal import temperature_channels
from tyrefit.errors import OutputError
from tyrefit.io.atomic import atomic_path
from tyrefit.units import from_si

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.figure import Figure

    from tyrefit.conditioning import ConditionedData

#: channel → (axis label, display unit)
PANELS = {"fz": ("Fz", "N"), "alpha": ("alpha", "deg"), "kappa": ("kappa", "-"),
          "gamma": ("gamma", "deg"), "p": ("p", "kPa"), "vx": ("vx", "km/h"),
          "fx": ("Fx", "N"), "fy": ("Fy", "N"), "mz": ("Mz", "N*m"), "mx": ("Mx", "N*m"),
          "my": ("My", "N*m")}
CLASS_COLOURS = {"alpha_sweep": "#4c72b0", "kappa_sweep": "#dd8452", "combined": "#55a868",
                 "camber_sweep": "#8172b3", "free_rolling": "#cccccc", "warm_up": "#c44e52",
                 "transition": "#ffffff", "step": "#da8bc3"}
#: shade of a segment class without a colour of its own
OTHER_CLASS_COLOUR = "#999999"
FORMATS = (".png", ".svg", ".pdf")
#: a time step longer than this many median steps is a gap
GAP_FACTOR = 3.0
#: line colours of the temperature channels, in turn
TEMPERATURE_COLOURS = ("tab:red", "tab:orange", "tab:brown", "tab:gray", "tab:green",
                       "tab:purple")


def gap_breaks(t: np.ndarray, stride: int = 1) -> np.ndarray:
    """Indices into ``t[::stride]`` after which a time gap follows: a step of the full
    series longer than :data:`GAP_FACTOR` times its median step lies between the sample
    and the next one drawn."""
    steps = np.diff(t)
    if steps.size == 0:
        return np.zeros(0, dtype=np.int64)
    gap = steps > GAP_FACTOR * float(np.median(steps))
    before = np.concatenate([[0], np.cumsum(gap)])  # gaps before each sample
    drawn = before[::stride]
    return np.flatnonzero(np.diff(drawn) > 0)


def with_breaks(values: np.ndarray, breaks: np.ndarray) -> np.ndarray:
    """``values`` (float) with a NaN inserted after each index in ``breaks``."""
    return np.insert(np.asarray(values, dtype=np.float64), breaks + 1, np.nan)


def inspect_figure(conditioned: ConditionedData, channels: list[str] | None = None,
                   max_points: int = 20000) -> tuple[Figure, dict[str, Any]]:
    """Stacked time plots of ``channels`` (default: those of :data:`PANELS` present),
    and a temperature panel (with the pressure) when the run has temperatures."""
    data = conditioned.measurement.data
    names = [c for c in (channels or list(PANELS)) if c in data.columns]
    temperatures = temperature_channels(data) if channels is None else []
    if temperatures:
        names = [c for c in names if c != "p"]
    if "t" not in data.columns or not (names or temperatures):
        raise OutputError("nothing to plot: the measurement needs t and at least one of "
                          + ", ".join(PANELS))
    stride = max(1, int(np.ceil(data.shape[0] / max_points)))
    full_t = data["t"].to_numpy(dtype=np.float64)
    breaks = gap_breaks(full_t, stride)
    t = with_breaks(full_t[::stride], breaks)
    panels = len(names) + (1 if temperatures else 0)
    figure, axes = plt.subplots(panels, 1, sharex=True,
                                figsize=(11, 1.6 * panels + 1), squeeze=False)
    spans = conditioned.segments[["start", "stop", "class", "kept"]]
    arrays: dict[str, Any] = {"t": t, "segments": spans.to_dict("records"),
                              "gaps": int(breaks.size)}

    def shown(name: str, unit: str) -> np.ndarray:
        values = with_breaks(data[name].to_numpy()[::stride], breaks)
        return from_si(values, unit) if unit and unit != "-" else values

    for ax in axes[:, 0]:
        for start, stop, cls in zip(spans["start"], spans["stop"], spans["class"],
                                    strict=True):
            if cls != "transition":
                ax.axvspan(start, stop, color=CLASS_COLOURS.get(cls, OTHER_CLASS_COLOUR),
                           alpha=0.25, linewidth=0)
        ax.grid(True, linewidth=0.3)
    for ax, name in zip(axes[:, 0], names, strict=False):
        label, unit = PANELS.get(name, (name, ""))
        arrays[name] = shown(name, unit)
        ax.plot(t, arrays[name], linewidth=0.6, color="black")
        ax.set_ylabel(f"{label} [{unit}]")
    if temperatures:
        ax = axes[-1, 0]
        arrays["temperature"] = {name: shown(name, "") for name in temperatures}
        for i, (name, values) in enumerate(arrays["temperature"].items()):
            ax.plot(t, values, linewidth=0.8, label=name,
                    color=TEMPERATURE_COLOURS[i % len(TEMPERATURE_COLOURS)])
        ax.set_ylabel("temperature [°C]")
        ax.legend(loc="upper left", fontsize="x-small", frameon=False)
        if "p" in data.columns:
            arrays["p"] = shown("p", "kPa")
            twin = ax.twinx()
            twin.plot(t, arrays["p"], linewidth=0.6, color="tab:blue")
            twin.set_ylabel("p [kPa]", color="tab:blue")
    axes[-1, 0].set_xlabel("t [s]")
    classes = [c for c in CLASS_COLOURS if c != "transition"]
    classes += sorted(set(spans["class"]) - set(CLASS_COLOURS))
    handles = [plt.Rectangle((0, 0), 1, 1, color=CLASS_COLOURS.get(c, OTHER_CLASS_COLOUR),
                             alpha=0.4) for c in classes]
    figure.legend(handles, classes, loc="upper center", bbox_to_anchor=(0.5, 0.975),
                  ncol=min(len(classes), 8), fontsize="small", frameon=False)
    source = conditioned.measurement.source
    figure.suptitle(f"{source.name if source else 'measurement'} (ISO-W)", y=0.995,
                    fontsize="medium")
    figure.tight_layout(rect=(0, 0, 1, 0.95))
    return figure, arrays


def save_figure(figure: Figure, path: str | Path, *, overwrite: bool = False) -> Path:
    """Write ``figure`` as PNG, SVG or PDF (chosen by the extension), atomically."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in FORMATS:
        raise OutputError(f"cannot write a figure as '{suffix or path.name}'", path=path,
                          hint="use .png, .svg or .pdf")
    with atomic_path(path, overwrite=overwrite) as tmp:
        figure.savefig(tmp, format=suffix[1:], dpi=120)
    plt.close(figure)
    return path

"""Set points against the machine's limits (errors) and the tyre's valid range (warnings).

* The rig's ``[limits]`` are what the machine can do: a programme beyond them is a
  :class:`~tyrefit.errors.ConfigError` naming the run and step.
* The tyre's valid range is where its parameters were fitted (``.tir`` validity
  sections: ``FZMIN/FZMAX``, ``KPUMIN/KPUMAX``, ``ALPMIN/ALPMAX``, ``CAMMIN/CAMMAX``,
  ``PRESMIN/PRESMAX``; the model's ``traits.valid_ranges`` name the ones it has). A
  programme beyond it gives a note naming the range; with ``clip=True`` the set points
  are clipped to it instead.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from tyrefit.core import RANGE_PARAMETERS
from tyrefit.errors import ConfigError
from tyrefit.rig.schedule import Schedule
from tyrefit.tyre import Tyre

_DISPLAY = {"fz": ("N", 1.0), "kappa": ("", 1.0), "alpha": ("deg", math.pi / 180),
            "gamma": ("deg", math.pi / 180), "p": ("kPa", 1e3), "vs": ("km/h", 1 / 3.6)}


def valid_ranges(tyre: Tyre) -> dict[str, tuple[float, float]]:
    """The tyre's valid range per set-point channel (SI), where its model declares one
    (``traits.valid_ranges``) and its parameters give a low below the high."""
    out = {}
    for ch, (lo, hi) in tyre.model.traits.valid_ranges.items():
        low, high = tyre.params.get(lo), tyre.params.get(hi)
        if low is not None and high is not None and low < high:
            out[ch] = (float(low), float(high))
    return out


def show(channel: str, value: float) -> str:
    """A set-point value in the unit people read it in (``"12 deg"``)."""
    unit, factor = _DISPLAY.get(channel, ("", 1.0))
    return f"{value / factor:.4g} {unit}".rstrip()


def check_limits(schedule: Schedule, limits: Mapping[str, float], rig_name: str) -> None:
    """Raise :class:`ConfigError` where a set point exceeds the machine's limits."""
    table = (("vs", "max_speed", "speed"), ("alpha", "max_alpha", "slip angle"),
             ("gamma", "max_gamma", "inclination"), ("fz", "max_fz", "load"))
    for ch, key, what in table:
        limit = limits[key]
        values = schedule.channels[ch]
        finite = np.isfinite(values)
        if not finite.any() or not math.isfinite(limit):
            continue
        peak_at = int(np.argmax(np.where(finite, np.abs(values), -np.inf)))
        if abs(values[peak_at]) > limit:
            seg = schedule.steps[int(schedule.step[peak_at])]
            raise ConfigError(
                f"the programme asks for a {what} of {show(ch, values[peak_at])} in "
                f"'{seg.label()}', beyond the {what} limit {show(ch, limit)} of rig "
                f"'{rig_name}'", hint=f"lower it in the programme or raise [limits] {key}")


def apply_valid_ranges(schedule: Schedule, ranges: Mapping[str, tuple[float, float]],
                       clip: bool) -> list[str]:
    """Notes for set points outside ``ranges``; with ``clip`` they are clipped (in place)."""
    notes = []
    for ch, (lo, hi) in ranges.items():
        values = schedule.channels.get(ch)
        if values is None:
            continue
        finite = np.isfinite(values)
        outside = finite & ((values < lo) | (values > hi))
        count = int(np.count_nonzero(outside))
        if not count:
            continue
        seen = values[finite]
        names = RANGE_PARAMETERS.get(ch, ("min", "max"))
        span = (f"{ch} from {show(ch, float(seen.min()))} to {show(ch, float(seen.max()))}")
        valid = f"[{show(ch, lo)}, {show(ch, hi)}] ({names[0]}/{names[1]})"
        if clip:
            values[outside] = np.clip(values[outside], lo, hi)
            notes.append(f"warning: {count} set points of {span} clipped to the tyre's "
                         f"valid range {valid}")
        else:
            notes.append(f"warning: the programme sweeps {span}, outside the tyre's valid "
                         f"range {valid} at {count} samples (use --clip to clip the set "
                         "points to the range)")
    return notes

"""Nominal values a conditioned run suggests: FNOMIN, NOMPRES, LONGVL, UNLOADED_RADIUS,
and the vertical stiffness of its spring-rate ramps."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # pragma: no cover
    from tyrefit.conditioning import ConditionedData


def suggest_nominals(conditioned: ConditionedData) -> dict[str, dict]:
    """Nominal values the data suggest (USER_NEEDS #7), each with how it was found.

    FNOMIN: the middle held load level; NOMPRES: the pressure level with most samples;
    LONGVL: the speed level with most samples; UNLOADED_RADIUS: the loaded radius of the
    spring-rate ramps at zero load (:mod:`~tyrefit.conditioning.ramps`), else at free
    rolling extrapolated linearly to zero load; VERTICAL_STIFFNESS [N/m]: from the
    ramps. Values from the file's metadata come first.
    """
    out: dict[str, dict] = {}
    given = conditioned.measurement.metadata.get("nominal") or {}
    for key, value in given.items():
        if value is not None:
            out[key] = {"value": float(value), "source": "file metadata"}
    levels = conditioned.levels
    if "FNOMIN" not in out and "fz" in levels and len(levels["fz"]):
        values = levels["fz"].values
        out["FNOMIN"] = {"value": float(values[(values.size - 1) // 2]),
                         "source": "middle held load level"}
    for key, channel in (("NOMPRES", "p"), ("LONGVL", "vx")):
        if key not in out and channel in levels and len(levels[channel]):
            lv = levels[channel]
            out[key] = {"value": float(lv.values[int(np.argmax(lv.counts))]),
                        "source": f"most used {channel} level"}
    vertical = conditioned.vertical
    if vertical is not None:
        ramps = (f"spring-rate ramps ({vertical.n} rows, {vertical.fz_range[0]:.0f}-"
                 f"{vertical.fz_range[1]:.0f} N)")
        out.setdefault("UNLOADED_RADIUS", {
            "value": vertical.free_radius, "source": f"rl of the {ramps} at zero load"})
        out["VERTICAL_STIFFNESS"] = {"value": vertical.stiffness, "source": ramps}
    if "UNLOADED_RADIUS" not in out:
        radius = _unloaded_radius(conditioned)
        if radius is not None:
            out["UNLOADED_RADIUS"] = {"value": radius, "source": "rl at free rolling "
                                      "extrapolated to zero load"}
    return out


def _unloaded_radius(conditioned: ConditionedData) -> float | None:
    data = conditioned.data
    if "rl" not in data.columns or "fz" not in data.columns:
        return None
    free = data.loc[data["segment_class"] == "free_rolling"]
    loads = conditioned.segments.loc[conditioned.segments["class"] == "free_rolling", "fz"]
    if free.empty or loads.dropna().nunique() < 2:
        return None
    slope, intercept = np.polyfit(free["fz"].to_numpy(), free["rl"].to_numpy(), 1)
    return float(intercept) if slope < 0 else None

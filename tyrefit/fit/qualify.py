"""Which data feed a stage, and which of its parameters they excite: the one definition.

The fitter (:mod:`tyrefit.fit.fitter`) and ``tyrefit inspect --model`` both call
:func:`qualify`: the stage's :class:`~tyrefit.fit.plan.Selector` picks the rows, and a
parameter listed under the stage's ``requires`` (``quadratic``) is *not excited* unless
the rows hold at least 2 (3) held levels of its channel (fz, gamma, p, vx: drift within a
sweep is not a level) or span :data:`~tyrefit.fit.data.SLIP_SPAN` of its slip channel.
:func:`preview` dry-runs a whole plan.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import pandas as pd

from tyrefit.core import TyreModel
from tyrefit.fit.data import HELD_CHANNELS, SLIP_SPAN, FitData, excitation
from tyrefit.fit.plan import FitPlan, Stage
from tyrefit.fit.result import Held


@dataclass(frozen=True)
class Qualification:
    """A stage's rows, the parameters they do not excite, and why the stage cannot run
    (``reason``, empty when it can)."""

    rows: pd.DataFrame
    held: dict[str, Held]
    reason: str = ""

    @property
    def free(self) -> bool:
        return not self.reason


@dataclass(frozen=True)
class StagePreview:
    """What a stage of a plan would do with some data (``status``: fits or skipped)."""

    name: str
    title: str
    status: str
    reason: str
    n_points: int
    frozen: dict[str, str] = field(default_factory=dict)

    def as_dict(self) -> dict:
        return {"name": self.name, "title": self.title, "status": self.status,
                "reason": self.reason, "n_points": self.n_points, "frozen": dict(self.frozen)}


def qualify(stage: Stage, data: FitData) -> Qualification:
    """The rows ``stage`` fits and what they excite (see the module doc)."""
    empty = data.frame.iloc[0:0]
    if stage.transient and data.metadata.get("mode") == "steady":
        return Qualification(empty, {}, "the data are steady-state: they hold no relaxation "
                             "information")
    rows, why_empty = data.select(stage.select, stage.channels, series=stage.transient)
    if rows.empty:
        return Qualification(rows, {}, "no qualifying data: "
                             + (why_empty or stage.select.describe()))
    held = not_excited(stage, rows)
    if all(n in held for n in stage.vary):
        return Qualification(rows, held, "the data excite none of the stage's parameters")
    return Qualification(rows, held)


def not_excited(stage: Stage, rows: pd.DataFrame) -> dict[str, Held]:
    """The stage's parameters whose excitation ``rows`` lack."""
    found = excitation(rows)
    held: dict[str, Held] = {}
    for needed, table in ((2, stage.requires), (3, stage.quadratic)):
        for channel, names in table.items():
            if channel in HELD_CHANNELS:
                levels = int(found.get(channel, 0))
                if levels >= needed:
                    continue
                reason = (f"the data hold {levels} level{'s' * (levels != 1)} of {channel}; "
                          f"its term needs {needed}")
                detail = {"levels": levels, "needed": needed}
            else:
                span = found.get(channel, 0.0)
                if span >= SLIP_SPAN[channel]:
                    continue
                reason = (f"{channel} spans {_show(channel, span)}; its term needs a sweep "
                          f"of at least {_show(channel, SLIP_SPAN[channel])}")
                detail = {"span": span, "needed": SLIP_SPAN[channel]}
            for name in names:
                if name in stage.vary and name not in held:
                    held[name] = Held(name, "not excited", reason, channel, detail)
    return held


def preview(model: TyreModel, plan: FitPlan, data: FitData) -> list[StagePreview]:
    """Dry-run the stages of ``plan`` for ``model`` on ``data``: which would fit, on how
    many points, with which parameters kept at their start values; which would be
    skipped and why (no qualifying data, or a stage they build on skipped)."""
    from tyrefit.fit.plan import for_model
    from tyrefit.fit.transient import relaxation_stage

    plan = for_model(model, plan)
    stages = list(plan.stages)
    transient = data.metadata.get("mode") == "transient"
    relax = relaxation_stage(model, plan) if transient else None
    if relax is not None:
        stages.append(relax)
    out: list[StagePreview] = []
    skipped: set[str] = set()
    for stage in stages:
        after = [n for n in stage.after if n in skipped]
        if after:
            out.append(StagePreview(stage.name, stage.title, "skipped",
                                    f"builds on stage {after[0]}, which is skipped", 0))
            skipped.add(stage.name)
            continue
        q = qualify(stage, data)
        frozen = {n: h.reason for n, h in q.held.items()}
        if q.reason:
            skipped.add(stage.name)
        out.append(StagePreview(stage.name, stage.title, "skipped" if q.reason else "fits",
                                q.reason, len(q.rows), frozen))
    return out


def _show(channel: str, value: float) -> str:
    return f"{math.degrees(value):.3g} deg" if channel == "alpha" else f"{value:.3g}"

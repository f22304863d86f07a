"""Selection of the rows to condition: time windows, segment ids, channel windows.

A :class:`Selection` is applied after the run is segmented (segment ids stay those
``tyrefit inspect`` lists, whatever else is selected):

* ``keep``: time windows ``(t0, t1)`` [s] (either end open: None); rows outside every
  window are left out (none given: all rows);
* ``drop``: segment ids; those segments are dropped whole;
* ``where``: channel windows (:class:`Window`, in the channel's own unit: SI, or °C for
  temperatures as the glossary says); rows outside any window are left out (a missing
  value is outside).

Text forms (the CLI's): ``--keep 10:250`` (``:250``, ``10:``), ``--drop 3,7``,
``--where temp_surface=50:90``, ``--where "alpha=-5:5 deg"``; :func:`parse_selection`
reads them.
"""

from __future__ import annotations

import re
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
import pandas as pd

from tyrefit.conventions import GLOSSARY
from tyrefit.errors import InputError, did_you_mean
from tyrefit.units import get_unit

_NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_WINDOW = re.compile(rf"^\s*(?P<lo>{_NUMBER})?\s*:\s*(?P<hi>{_NUMBER})?\s*(?P<unit>[^\d\s:].*)?$")


@dataclass(frozen=True)
class Window:
    """Rows where ``lo <= channel <= hi`` (None: open) [the channel's unit]."""

    channel: str
    lo: float | None
    hi: float | None
    text: str = ""

    def contains(self, x: np.ndarray) -> np.ndarray:
        inside = np.isfinite(x)
        if self.lo is not None:
            inside &= x >= self.lo
        if self.hi is not None:
            inside &= x <= self.hi
        return inside


@dataclass(frozen=True)
class Selection:
    """Time windows to keep [s], segment ids to drop, channel windows (module doc)."""

    keep: tuple[tuple[float | None, float | None], ...] = ()
    drop: tuple[int, ...] = ()
    where: tuple[Window, ...] = ()

    def __bool__(self) -> bool:
        return bool(self.keep or self.drop or self.where)

    def as_dict(self) -> dict[str, object]:
        """Plain values for the options record and JSON."""
        return {"keep": [list(w) for w in self.keep], "drop": list(self.drop),
                "where": [{"channel": w.channel, "lo": w.lo, "hi": w.hi} for w in self.where]}


@dataclass(frozen=True)
class SelectionResult:
    """Rows kept by a :class:`Selection` and what each rule left out: ``rows`` (mask),
    ``per_segment`` (rows left out per segment id), ``left_out`` (rule → rows)."""

    rows: np.ndarray
    per_segment: np.ndarray
    left_out: dict[str, int]


def parse_selection(keep: Iterable[str] = (), drop: Iterable[str] = (),
                    where: Iterable[str] = ()) -> Selection:
    """A :class:`Selection` from the text forms of the module doc."""
    return Selection(keep=tuple(parse_time_window(t) for t in keep),
                     drop=tuple(i for text in drop for i in parse_ids(text)),
                     where=tuple(parse_where(t) for t in where))


def parse_time_window(text: str) -> tuple[float | None, float | None]:
    """``"T0:T1"`` [s] (either end may be left out) → (t0, t1)."""
    m = _WINDOW.match(str(text))
    if not m or (m.group("unit") and m.group("unit").strip() not in ("s", "sec")):
        raise InputError(f"cannot read the time window '{text}'",
                         hint="write T0:T1 in seconds, e.g. 10:250, :250 or 10:")
    lo, hi = _number(m.group("lo")), _number(m.group("hi"))
    if lo is not None and hi is not None and hi <= lo:
        raise InputError(f"the time window '{text}' is empty (T1 <= T0)",
                         hint="write T0:T1 with T0 < T1")
    return lo, hi


def parse_ids(text: str) -> list[int]:
    """``"3,7"`` → [3, 7] (segment ids)."""
    out = []
    for part in str(text).split(","):
        part = part.strip()
        if not part:
            continue
        if not part.isdigit():
            raise InputError(f"cannot read the segment id '{part}'",
                             hint="give the segment ids 'tyrefit inspect --segments' "
                             "lists, e.g. --drop 3 or --drop 3,7")
        out.append(int(part))
    return out


def parse_where(text: str) -> Window:
    """``"CHANNEL=LO:HI [unit]"`` → :class:`Window` in the channel's own unit (bare
    numbers are in that unit already)."""
    name, sep, rest = str(text).partition("=")
    name = name.strip()
    m = _WINDOW.match(rest) if sep else None
    if not name or not m or (m.group("lo") is None and m.group("hi") is None):
        raise InputError(f"cannot read the window '{text}'",
                         hint="write CHANNEL=LO:HI with an optional unit, e.g. "
                         "temp_surface=50:90 or 'alpha=-5:5 deg'")
    lo, hi = _number(m.group("lo")), _number(m.group("hi"))
    unit = (m.group("unit") or "").strip()
    if unit:
        u = get_unit(unit)
        entry = GLOSSARY.get(name)
        if entry is not None and u.dimension != entry.dimension:
            raise InputError(f"'{unit}' is a unit of {u.dimension}, but {name} is a "
                             f"{entry.dimension}", hint=f"give {name} in a unit of "
                             f"{entry.dimension} (its own: {entry.unit})")
        lo = None if lo is None else lo * u.factor + u.offset
        hi = None if hi is None else hi * u.factor + u.offset
    if lo is not None and hi is not None and hi < lo:
        raise InputError(f"the window '{text}' is empty (HI < LO)", hint="write LO:HI")
    return Window(name, lo, hi, str(text).strip())


def apply_selection(frame: pd.DataFrame, selection: Selection, labels: np.ndarray,
                    n_segments: int, *, source: object = None) -> SelectionResult:
    """The rows of ``frame`` (segment id per row: ``labels``) that ``selection`` keeps;
    ``--drop`` is not applied here (it drops segments: see :func:`check_drop`)."""
    n = frame.shape[0]
    rows = np.ones(n, dtype=bool)
    left_out: dict[str, int] = {}
    if selection.keep:
        t = frame["t"].to_numpy()
        inside = np.zeros(n, dtype=bool)
        for lo, hi in selection.keep:
            inside |= Window("t", lo, hi).contains(t)
        left_out["keep"] = int(np.count_nonzero(~inside))
        rows &= inside
    for window in selection.where:
        if window.channel not in frame.columns:
            raise InputError(f"--where names channel '{window.channel}', which the "
                             "measurement does not have", path=source,
                             hint=did_you_mean(window.channel, list(frame.columns))
                             or "channels: " + ", ".join(map(str, frame.columns)))
        inside = window.contains(frame[window.channel].to_numpy(dtype=np.float64))
        left_out[f"where {window.text or window.channel}"] = int(np.count_nonzero(
            rows & ~inside))
        rows &= inside
    per_segment = np.bincount(labels[~rows], minlength=n_segments)
    return SelectionResult(rows, per_segment, left_out)


def check_drop(selection: Selection, n_segments: int, *, source: object = None) -> None:
    """Refuse ``--drop`` ids that are not segments of the run."""
    unknown = [i for i in selection.drop if not 0 <= i < n_segments]
    if unknown:
        raise InputError(f"--drop {', '.join(map(str, unknown))}: the run has segments "
                         f"0..{n_segments - 1} only", path=source,
                         hint="see 'tyrefit inspect --segments' for the segment ids")


def _number(text: str | None) -> float | None:
    return None if text is None else float(text)

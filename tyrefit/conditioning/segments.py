"""Split a run into segments and classify each one.

Segment classes (:data:`SEGMENT_CLASSES`) — the vocabulary the selectors of the fit plans
(:mod:`tyrefit.fit.plan`) use:

================  =========================================================================
alpha_sweep       slip-angle sweep at free rolling (median |κ| ≤ ``kappa_zero``)
kappa_sweep       slip-ratio sweep at α ≈ 0 (median |α| ≤ ``alpha_zero``)
combined          slip-ratio sweep at a fixed α ≠ 0, or slip-angle sweep at a fixed κ ≠ 0
camber_sweep      inclination moving while load, pressure and speed are held
free_rolling      held at α ≈ 0, κ ≈ 0
spring_rate       load ramps at zero slip (vertical stiffness and free radius from RL:
                  :mod:`~tyrefit.conditioning.ramps`)
warm_up           tyre conditioning: fast repeated slip sweeps (``warmup_reversals`` or more
                  swings of at least ``warmup_swing`` of their span, at ``warmup_rate_*`` or
                  faster), or a measurement sweep on a cold tyre (tread ``cold_margin``
                  below the median of the measurement sweeps)
transition        load/pressure/speed between levels, set-point moves and holds at a slip
                  other than zero, slip motions too short or too small for a sweep
step              a fast slip step followed by a hold (relaxation tests)
================  =========================================================================

How (all times in seconds, thresholds in :class:`SegmentationSettings`):

1. *Blocks*: runs of constant held levels of Fz, p, V (and γ, see
   :mod:`tyrefit.conditioning.levels`). Rows where Fz, p or V is between levels are
   transitions — or spring-rate ramps when Fz covers ``spring_min_span`` of the run's
   largest load for ``min_sweep_time``, up and down (a one-way load change is a
   transition), with α and κ held at zero; rows where only γ is
   between levels are a camber sweep if γ covers at least ``min_sweep_gamma`` for
   ``min_sweep_time``, else a transition.
2. *Slip activity* inside a block: α and κ are smoothed (``smooth_time``) and called
   *moving* where their range over a centred ``move_window`` exceeds ``alpha_hold`` /
   ``kappa_hold``. Runs of the state (held / α moving / κ moving / both) shorter than
   ``blip_time`` are absorbed by their neighbours.
3. Each run is classified from which slip moves, the median of the other one against
   ``alpha_zero`` = 0.3° and ``kappa_zero`` = 0.005 (the pure-slip thresholds of
   ``mf_fitting.md`` §2), its duration, span and number of direction reversals — only
   swings of at least ``warmup_swing`` of the run's span count, so the jitter of a held
   slip (several small reversals on a κ plateau) is no reversal. A sweep must reverse at
   least once or cross zero (a one-way set-point ramp is a transition).
4. Neighbouring transitions (and free-rolling or warm-up runs) are joined; with a tread
   temperature (``temp``), sweeps run on a cold tyre become ``warm_up``; every segment
   gets ``kept`` and a ``reason``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pandas as pd
from scipy import signal

from tyrefit.conditioning.filters import (
    moving_average,
    rolling_range,
    run_bounds,
    segment_median,
    window_samples,
)

SEGMENT_CLASSES: dict[str, str] = {
    "alpha_sweep": "slip-angle sweep at free rolling (kappa ≈ 0)",
    "kappa_sweep": "slip-ratio sweep at alpha ≈ 0",
    "combined": "slip-ratio sweep at fixed alpha ≠ 0, or slip-angle sweep at fixed kappa ≠ 0",
    "camber_sweep": "inclination sweep with load, pressure and speed held",
    "free_rolling": "held at alpha ≈ 0 and kappa ≈ 0",
    "spring_rate": "load ramps at zero slip (vertical stiffness, free radius)",
    "warm_up": "tyre conditioning: fast repeated sweeps, or a sweep on a cold tyre",
    "transition": "level changes, set-point moves and holds, too-short motions",
    "step": "fast slip step followed by a hold (relaxation)",
}
#: classes that carry fit data (kept when long enough)
DATA_CLASSES = frozenset({"alpha_sweep", "kappa_sweep", "combined", "camber_sweep",
                          "free_rolling", "step", "spring_rate"})
SWEEP_CLASSES = frozenset({"alpha_sweep", "kappa_sweep", "combined", "camber_sweep"})
_JOINABLE = frozenset({"transition", "free_rolling", "warm_up"})
_DEG = math.pi / 180.0

TABLE_COLUMNS = ("id", "class", "start", "stop", "row_start", "row_stop", "n", "n_dropped",
                 "fz", "gamma", "p", "vx", "swept", "alpha_min", "alpha_max", "alpha_median",
                 "kappa_min", "kappa_max", "kappa_median", "gamma_min", "gamma_max", "kept",
                 "reason")


@dataclass(frozen=True)
class SegmentationSettings:
    """Thresholds of the segmentation (SI units, radians, seconds)."""

    smooth_time: float = 0.2
    move_window: float = 0.5
    alpha_hold: float = 0.1 * _DEG
    kappa_hold: float = 0.002
    blip_time: float = 0.3
    min_sweep_time: float = 2.0
    min_sweep_alpha: float = 2.0 * _DEG
    min_sweep_kappa: float = 0.02
    min_sweep_gamma: float = 1.0 * _DEG
    alpha_zero: float = 0.3 * _DEG
    kappa_zero: float = 0.005
    warmup_reversals: int = 6
    warmup_swing: float = 0.4
    warmup_rate_alpha: float = 5.0 * _DEG
    warmup_rate_kappa: float = 0.2
    cold_margin: float = 20.0
    spring_min_span: float = 0.5
    step_max_time: float = 1.0
    step_rate_alpha: float = 20.0 * _DEG
    step_rate_kappa: float = 0.5
    step_min_alpha: float = 0.5 * _DEG
    step_min_kappa: float = 0.01
    step_hold: float = 1.0
    min_points: int = 10


#: |Fx| / Fz below which a segment without a slip-ratio channel rolls freely (rolling
#: resistance is 1-2 % of the load; a slip ratio of 0.01 gives about 10 %)
FREE_ROLLING_FX = 0.05

@dataclass
class _Segment:
    start: int
    stop: int
    cls: str
    reason: str
    swept: str = ""


def segment_run(
    t: np.ndarray,
    channels: dict[str, np.ndarray],
    level_index: dict[str, np.ndarray],
    level_values: dict[str, np.ndarray],
    settings: SegmentationSettings | None = None,
) -> tuple[np.ndarray, pd.DataFrame]:
    """Segment a run → (segment id per row, segment table).

    ``t`` [s] increasing; ``channels``: ``alpha`` [rad], ``kappa`` [-], ``gamma`` [rad]
    (any may be missing), and ``fx``, ``fz`` [N] (optional: without a ``kappa``
    channel, a segment counts as free rolling when its |Fx| is below
    :data:`FREE_ROLLING_FX` of Fz; Fz also tells spring-rate ramps), ``temp`` [°C]
    (optional tread temperature: cold sweeps); ``level_index``: per-row level index
    (-1 between levels) of the level channels present, ``level_values`` their level values [SI].
    """
    s = settings or SegmentationSettings()
    n = t.size
    if n == 0:
        return np.empty(0, dtype=np.int64), pd.DataFrame(columns=list(TABLE_COLUMNS))
    dt = float(np.median(np.diff(t))) if n > 1 else 1.0
    ctx = _Context(t, channels, level_index, s, dt)
    block = ctx.block_codes()
    starts, stops = run_bounds(block)
    plan: list[tuple[str, int, int, list[tuple[int, int, int]]]] = []
    for a, b in zip(starts, stops, strict=True):
        code = block[a]
        if code == -1:
            plan.append(("levels", a, b, []))
        elif code % ctx.gamma_base == 0 and "gamma" in level_index:
            plan.append(("camber", a, b, []))
        else:
            plan.append(("slip", a, b, ctx.slip_runs(a, b)))
    ctx.prepare_medians([run for kind, _, _, runs in plan if kind == "slip" for run in runs])
    segments: list[_Segment] = []
    for kind, a, b, runs in plan:
        if kind == "levels":
            segments.append(ctx.load_ramp(a, b)
                            or _Segment(a, b, "transition", ctx.between_levels(a, b)))
        elif kind == "camber":
            segments.append(ctx.camber_or_transition(a, b))
        else:
            segments.extend(ctx.slip_segments(runs))
    segments = _merge_ramps(_join(segments), ctx)
    _place_warm_ups(segments)
    if "temp" in channels:
        _cold_sweeps(segments, channels["temp"], s, ctx.condition_key)
    labels = np.empty(n, dtype=np.int64)
    for i, seg in enumerate(segments):
        labels[seg.start:seg.stop] = i
    return labels, ctx.table(segments, labels, level_index, level_values)


class _Context:
    """Smoothed signals and thresholds shared by the classification steps."""

    def __init__(self, t, channels, level_index, s: SegmentationSettings, dt: float):
        self.t, self.s, self.dt = t, s, dt
        self.n = t.size
        self.level_index = level_index
        ns, nw = window_samples(s.smooth_time, dt), window_samples(s.move_window, dt)
        self.has = {k: k in channels for k in ("alpha", "kappa", "gamma")}
        self.raw = channels
        self.smooth = {k: moving_average(channels[k], ns) for k in channels
                       if k in ("alpha", "kappa", "gamma")}
        zeros = np.zeros(self.n, dtype=bool)
        self.moving_a = (rolling_range(self.smooth["alpha"], nw) > s.alpha_hold
                         if self.has["alpha"] else zeros)
        self.moving_k = (rolling_range(self.smooth["kappa"], nw) > s.kappa_hold
                         if self.has["kappa"] else zeros)
        self.blip = window_samples(s.blip_time, dt)
        self.n_smooth = ns
        fz = channels.get("fz")
        self.fz_max = float(np.nanpercentile(np.abs(fz), 99.0)) if fz is not None and (
            fz.size) else 0.0
        g = level_index.get("gamma")
        self.gamma_base = int(g.max()) + 2 if g is not None and g.size else 1

    # --- blocks of held levels --------------------------------------------------------

    def block_codes(self) -> np.ndarray:
        code = np.zeros(self.n, dtype=np.int64)
        bad = np.zeros(self.n, dtype=bool)
        for name in ("fz", "p", "vx"):
            idx = self.level_index.get(name)
            if idx is None:
                continue
            code = code * (int(idx.max()) + 1 if idx.size else 1) + np.maximum(idx, 0)
            bad |= idx < 0
        g = self.level_index.get("gamma")
        code = code * self.gamma_base + (g + 1 if g is not None else 1)
        code[bad] = -1
        return _absorb_blips(code, self.blip, fill=-1)

    def condition_key(self, seg: _Segment) -> tuple:
        """What a sweep measures: class, swept channel, the held level of each level
        channel, and the other slip (in steps of the pure-slip thresholds)."""
        levels = tuple(int(np.bincount(idx[seg.start:seg.stop] + 1).argmax()) - 1
                       for _, idx in sorted(self.level_index.items()))
        other = {"alpha": ("kappa", self.s.kappa_zero), "kappa": ("alpha", self.s.alpha_zero)}
        name, step = other.get(seg.swept, ("", 1.0))
        held = (round(float(np.median(self.raw[name][seg.start:seg.stop])) / step)
                if name in self.raw else 0)
        return seg.cls, seg.swept, levels, held

    def between_levels(self, a: int, b: int) -> str:
        names = [name for name in ("fz", "p", "vx", "gamma")
                 if name in self.level_index
                 and np.mean(self.level_index[name][a:b] < 0) > 0.5]
        if not names:
            return "levels settling"
        return ", ".join(names) + " between levels"

    def load_ramp(self, a: int, b: int) -> _Segment | None:
        """A spring-rate segment if Fz ramps over ``spring_min_span`` of the run's
        largest load for ``min_sweep_time`` or longer while α and κ stay at zero."""
        s = self.s
        duration = (b - a) * self.dt
        if "fz" not in self.raw or duration < s.min_sweep_time or self.fz_max <= 0.0:
            return None
        f = moving_average(self.raw["fz"][a:b], self.n_smooth)
        lo, hi = float(f.min()), float(f.max())
        if hi - lo < s.spring_min_span * self.fz_max:
            return None
        for name, zero, span in (("alpha", s.alpha_zero, s.min_sweep_alpha),
                                 ("kappa", s.kappa_zero, s.min_sweep_kappa)):
            if self.has[name]:
                x = self.smooth[name][a:b]
                if abs(float(np.median(x))) > zero or float(np.ptp(x)) > span / 2:
                    return None
        if not self.has["kappa"] and not self._rolling_fx(a, b):
            return None
        if _swing_count(f[::window_samples(0.1, self.dt)], 0.4 * (hi - lo)) == 0:
            return None          # a one-way load change (loading up at the start)
        return self.ramp_segment(a, b)

    def ramping(self, seg: _Segment) -> bool:
        """Whether a free-rolling or transition segment is a load ramp at zero slip (its
        load moves by ``RAMP_MOVE`` of the run's largest load or more)."""
        if seg.cls not in ("free_rolling", "transition") or "fz" not in self.raw:
            return False
        a, b = seg.start, seg.stop
        f = moving_average(self.raw["fz"][a:b], self.n_smooth)
        if float(np.ptp(f)) < RAMP_MOVE * self.fz_max:
            return False
        return all(not self.has[name] or abs(float(np.median(self.smooth[name][a:b])))
                   <= zero for name, zero in (("alpha", self.s.alpha_zero),
                                              ("kappa", self.s.kappa_zero)))

    def ramp_segment(self, a: int, b: int) -> _Segment:
        """The ``spring_rate`` segment [a, b) with its reason."""
        f = moving_average(self.raw["fz"][a:b], self.n_smooth)
        lo, hi = float(f.min()), float(f.max())
        ramps = _swing_count(f[::window_samples(0.1, self.dt)], 0.4 * (hi - lo)) + 1
        return _Segment(a, b, "spring_rate", f"spring-rate ramps: fz {lo:.0f}..{hi:.0f} N "
                        f"at zero slip ({ramps} ramps in {(b - a) * self.dt:.1f} s)", "fz")

    def camber_or_transition(self, a: int, b: int) -> _Segment:
        s = self.s
        g = self.smooth["gamma"][a:b]
        span = float(g.max() - g.min()) if g.size else 0.0
        duration = (b - a) * self.dt
        if duration >= s.min_sweep_time and span >= s.min_sweep_gamma:
            return _Segment(a, b, "camber_sweep",
                            f"camber sweep {g.min() / _DEG:.1f}..{g.max() / _DEG:.1f} deg",
                            "gamma")
        return _Segment(a, b, "transition", f"gamma between levels ({duration:.1f} s)")

    # --- slip activity inside a block -------------------------------------------------

    def slip_runs(self, a: int, b: int) -> list[tuple[int, int, int]]:
        """Runs (start, stop, state) of slip activity in the block [a, b).

        State 0: both held, 1: alpha moving, 2: kappa moving, 3: both moving.
        """
        state = self.moving_a[a:b].astype(np.int64) + 2 * self.moving_k[a:b]
        state = _absorb_blips(state, self.blip, fill=None)
        starts, stops = run_bounds(state)
        return [(a + x, a + y, int(state[x])) for x, y in zip(starts, stops, strict=True)]

    def prepare_medians(self, runs: list[tuple[int, int, int]]) -> None:
        """Medians of the smoothed alpha and kappa over every run, in one pass."""
        self.medians: dict[tuple[int, int], dict[str, float]] = {}
        if not runs:
            return
        labels = np.full(self.n, -1, dtype=np.int64)
        for i, (a, b, _) in enumerate(runs):
            labels[a:b] = i
        values = {name: segment_median(self.smooth[name], labels + 1)
                  for name in ("alpha", "kappa") if self.has[name]}
        starts = np.array([a for a, _, _ in runs], dtype=np.int64)
        values = {name: v[starts] for name, v in values.items()}
        for i, (a, b, _) in enumerate(runs):
            self.medians[(a, b)] = {name: float(v[i]) for name, v in values.items()}

    def slip_segments(self, runs: list[tuple[int, int, int]]) -> list[_Segment]:
        """Classify the slip runs of one block (a fast jump and its hold make a step)."""
        out: list[_Segment] = []
        i = 0
        while i < len(runs):
            start, stop, st = runs[i]
            nxt = runs[i + 1] if i + 1 < len(runs) else None
            jump = self._step_jump(start, stop, st)
            if jump and nxt is not None and nxt[2] == 0 and (
                    (nxt[1] - nxt[0]) * self.dt >= self.s.step_hold):
                out.append(_Segment(start, nxt[1], "step",
                                    f"{jump}, hold {(nxt[1] - nxt[0]) * self.dt:.1f} s",
                                    "alpha" if st == 1 else "kappa"))
                i += 2
                continue
            out.append(self._classify(start, stop, st))
            i += 1
        return out

    def _median(self, name: str, a: int, b: int) -> float:
        if not self.has[name]:
            return math.nan
        cached = self.medians.get((a, b), {}).get(name)
        return float(np.median(self.smooth[name][a:b])) if cached is None else cached

    def _step_jump(self, a: int, b: int, st: int) -> str | None:
        s = self.s
        if st not in (1, 2) or (b - a) * self.dt > s.step_max_time:
            return None
        if st == 1:
            name, minimum, rate = "alpha", s.step_min_alpha, s.step_rate_alpha
        else:
            name, minimum, rate = "kappa", s.step_min_kappa, s.step_rate_kappa
        x = self.smooth[name]
        before, after = float(x[a]), float(x[b - 1])
        if abs(after - before) < minimum or self._peak_rate(name, a, b) < rate:
            return None
        if name == "alpha":
            return f"slip-angle step {before / _DEG:.2f} → {after / _DEG:.2f} deg"
        return f"slip-ratio step {before:.3f} → {after:.3f}"

    def _peak_rate(self, name: str, a: int, b: int) -> float:
        """Largest |dx/dt| of the lightly smoothed (3-sample) signal in [a, b)."""
        x = moving_average(self.raw[name][a:b], 3)
        return float(np.max(np.abs(np.diff(x)))) / self.dt if x.size > 1 else 0.0

    def _classify(self, a: int, b: int, st: int) -> _Segment:
        s = self.s
        duration = (b - a) * self.dt
        a_med, k_med = self._median("alpha", a, b), self._median("kappa", a, b)
        # a file without a slip-angle channel is a test that does not set one; without a
        # slip-ratio channel, a segment whose Fx is that of rolling resistance rolls freely
        alpha_zero = not self.has["alpha"] or abs(a_med) <= s.alpha_zero
        kappa_zero = (abs(k_med) <= s.kappa_zero if self.has["kappa"]
                      else self._rolling_fx(a, b))
        at_kappa = (f"kappa {k_med:.4f}" if self.has["kappa"]
                    else "free rolling (no kappa channel; |Fx| small)" if kappa_zero
                    else "unknown slip ratio (no kappa channel; |Fx| large)")
        at_alpha = (f"alpha {a_med / _DEG:.2f} deg" if self.has["alpha"]
                    else "zero slip angle (no alpha channel)")
        if st == 0:
            if not self.has["alpha"] and not self.has["kappa"]:
                return _Segment(a, b, "transition", "hold; no alpha and no kappa channel to "
                                "tell free rolling")
            if alpha_zero and kappa_zero:
                return _Segment(a, b, "free_rolling", f"free rolling at {at_alpha}, "
                                f"{at_kappa}")
            return _Segment(a, b, "transition", f"set-point hold at {at_alpha}, {at_kappa}")
        if st == 3:
            name = "alpha" if self._span("alpha", a, b) / s.min_sweep_alpha >= (
                self._span("kappa", a, b) / s.min_sweep_kappa) else "kappa"
        else:
            name = "alpha" if st == 1 else "kappa"
        reversals, rate = self._swings(name, a, b)
        fast = rate >= (s.warmup_rate_alpha if name == "alpha" else s.warmup_rate_kappa)
        if reversals >= s.warmup_reversals and fast:
            shown = (f"{rate / _DEG:.1f} deg/s" if name == "alpha" else f"{rate:.2f} /s")
            return _Segment(a, b, "warm_up", f"fast repeated {name} sweeps ({reversals} "
                            f"reversals at {shown} in {duration:.1f} s): tyre conditioning",
                            name)
        if duration < s.min_sweep_time:
            return _Segment(a, b, "transition", f"{name} moving for {duration:.1f} s only "
                            f"(a sweep needs {s.min_sweep_time:.1f} s)")
        span = self._span(name, a, b)
        minimum = s.min_sweep_alpha if name == "alpha" else s.min_sweep_kappa
        x = self.smooth[name][a:b]
        lo, hi = float(x.min()), float(x.max())
        if span < minimum:
            return _Segment(a, b, "transition", f"{name} range {_fmt(name, lo)}.."
                            f"{_fmt(name, hi)} too small for a sweep")
        if reversals == 0 and not (lo < -minimum / 2 and hi > minimum / 2):
            return _Segment(a, b, "transition", f"one-way {name} ramp {_fmt(name, x[0])} → "
                            f"{_fmt(name, x[-1])} (no reversal, does not cross zero)")
        sweep = f"{name} {_fmt(name, lo)}..{_fmt(name, hi)}"
        if st == 3:
            return _Segment(a, b, "combined", f"alpha and kappa both moving ({sweep})", name)
        if name == "alpha":
            if kappa_zero:
                return _Segment(a, b, "alpha_sweep", f"slip-angle sweep {sweep} at "
                                f"{at_kappa}", name)
            return _Segment(a, b, "combined", f"slip-angle sweep {sweep} at {at_kappa}",
                            name)
        if alpha_zero:
            return _Segment(a, b, "kappa_sweep", f"slip-ratio sweep {sweep} at {at_alpha}",
                            name)
        return _Segment(a, b, "combined", f"slip-ratio sweep {sweep} at {at_alpha}", name)

    def _rolling_fx(self, a: int, b: int) -> bool:
        """Whether median |Fx| in [a, b) is below :data:`FREE_ROLLING_FX` of median Fz
        (True without both channels: nothing says the wheel is driven or braked)."""
        if "fx" not in self.raw or "fz" not in self.raw:
            return True
        fx = np.abs(self.raw["fx"][a:b])
        fz = np.abs(self.raw["fz"][a:b])
        return bool(np.median(fx) <= FREE_ROLLING_FX * max(float(np.median(fz)), 1.0))

    def _span(self, name: str, a: int, b: int) -> float:
        if not self.has[name]:
            return 0.0
        x = self.smooth[name][a:b]
        return float(x.max() - x.min())

    def _swings(self, name: str, a: int, b: int) -> tuple[int, float]:
        """Direction reversals of the smoothed signal (sampled every ~0.1 s) that swing
        by ``warmup_swing`` of its span or more, and the rate along those swings [1/s]:
        the jitter of a held slip neither reverses nor adds rate."""
        if not self.has[name]:
            return 0, 0.0
        x = self.smooth[name][a:b:window_samples(0.1, self.dt)]
        if x.size < 3:
            return 0, 0.0
        hold = self.s.alpha_hold if name == "alpha" else self.s.kappa_hold
        extremes = _extremes(x, max(self.s.warmup_swing * float(np.ptp(x)), hold))
        path = x[np.concatenate([[0], extremes, [x.size - 1]])]
        return int(extremes.size), float(np.abs(np.diff(path)).sum()) / (
            (b - a) * self.dt)

    # --- the table --------------------------------------------------------------------

    def table(self, segments: list[_Segment], labels: np.ndarray,
              level_index: dict[str, np.ndarray],
              level_values: dict[str, np.ndarray]) -> pd.DataFrame:
        s = self.s
        starts = np.array([g.start for g in segments], dtype=np.int64)
        stops = np.array([g.stop for g in segments], dtype=np.int64)
        rows: dict[str, object] = {
            "id": np.arange(len(segments)),
            "class": [g.cls for g in segments],
            "start": self.t[starts],
            "stop": np.where(stops < self.n, self.t[np.minimum(stops, self.n - 1)],
                             self.t[-1] + self.dt),
            "row_start": starts, "row_stop": stops, "n": stops - starts,
            "n_dropped": np.zeros(len(segments), dtype=np.int64),
        }
        for name in ("fz", "gamma", "p", "vx"):
            rows[name] = _segment_level(level_index.get(name), level_values.get(name),
                                        starts, stops)
        rows["swept"] = [g.swept for g in segments]
        for name in ("alpha", "kappa", "gamma"):
            keys = ("min", "max", "median") if name != "gamma" else ("min", "max")
            if not self.has[name]:
                for key in keys:
                    rows[f"{name}_{key}"] = np.full(len(segments), np.nan)
                continue
            x = self.smooth[name]
            rows[f"{name}_min"] = np.minimum.reduceat(x, starts)
            rows[f"{name}_max"] = np.maximum.reduceat(x, starts)
            if "median" in keys:
                rows[f"{name}_median"] = segment_median(x, labels)[starts]
        kept, reasons = [], []
        for g in segments:
            ok = g.cls in DATA_CLASSES and g.stop - g.start >= s.min_points
            kept.append(ok)
            if g.cls in DATA_CLASSES and not ok:
                reasons.append(f"dropped: {g.reason}; only {g.stop - g.start} rows "
                               f"(< {s.min_points})")
            else:
                reasons.append(("kept: " if ok else "dropped: ") + g.reason)
        rows["kept"] = np.array(kept, dtype=bool)
        rows["reason"] = reasons
        return pd.DataFrame(rows, columns=list(TABLE_COLUMNS))


def _extremes(x: np.ndarray, prominence: float) -> np.ndarray:
    """Indices of the peaks and troughs of ``x`` standing out by ``prominence``, in order."""
    peaks, _ = signal.find_peaks(x, prominence=prominence)
    troughs, _ = signal.find_peaks(-x, prominence=prominence)
    return np.sort(np.concatenate([peaks, troughs]))


def _swing_count(x: np.ndarray, prominence: float) -> int:
    return int(_extremes(x, prominence).size) if x.size >= 3 else 0


#: longest free-rolling or transition stretch between two spring-rate segments that
#: joins them (the turn of a ramp through a held load) [s]
RAMP_JOIN_TIME = 3.0
#: a free-rolling or transition stretch next to a ramp whose load moves by this share of
#: the run's largest load is part of the ramps
RAMP_MOVE = 0.08


def _merge_ramps(segments: list[_Segment], ctx: _Context) -> list[_Segment]:
    """Join spring-rate segments with the stretches around and between them that are
    part of the ramps: free-rolling or transition segments at zero slip whose load moves
    by ``RAMP_MOVE`` of the run's largest load or more, and short ones (``RAMP_JOIN_TIME``)
    between two ramps (a ramp turning at a held load makes the detector see a level)."""
    if not any(g.cls == "spring_rate" for g in segments):
        return segments
    ramp = [g.cls == "spring_rate" or ctx.ramping(g) for g in segments]
    for i in range(1, len(segments) - 1):
        short = (segments[i].stop - segments[i].start) * ctx.dt <= RAMP_JOIN_TIME
        if (short and segments[i].cls in ("free_rolling", "transition")
                and segments[i - 1].cls == "spring_rate"
                and segments[i + 1].cls == "spring_rate"):
            ramp[i] = True
    out: list[_Segment] = []
    i = 0
    while i < len(segments):
        j = i
        while j < len(segments) and ramp[j]:
            j += 1
        if j > i and any(g.cls == "spring_rate" for g in segments[i:j]):
            out.append(ctx.ramp_segment(segments[i].start, segments[j - 1].stop))
            i = j
        else:
            out.extend(segments[i:max(j, i + 1)])
            i = max(j, i + 1)
    return out


def _place_warm_ups(segments: list[_Segment]) -> None:
    """Say where each warm-up stands: at the run's start, or before the sweeps after it."""
    seen_sweep = False
    for i, seg in enumerate(segments):
        if seg.cls in SWEEP_CLASSES:
            seen_sweep = True
        elif seg.cls == "warm_up":
            where = ("at the run's start" if not seen_sweep else
                     "before the sweeps that follow" if any(
                         g.cls in SWEEP_CLASSES for g in segments[i + 1:]) else
                     "after the last sweep")
            seg.reason = f"{seg.reason}, {where}"


def _cold_sweeps(segments: list[_Segment], temp: np.ndarray,
                 s: SegmentationSettings, key) -> None:
    """Sweeps whose median tread temperature lies ``cold_margin`` or more below the
    median of the sweeps' medians are cold. A cold sweep whose condition (``key``: class,
    swept channel, held levels, the other slip) a warm sweep measures again becomes
    ``warm_up`` (the warm one stands for it); one that nothing repeats is kept, and its
    reason says it was cold (dropping it would lose its condition altogether)."""
    sweeps = [g for g in segments if g.cls in SWEEP_CLASSES]
    if len(sweeps) < 2:
        return
    medians = np.array([np.nanmedian(temp[g.start:g.stop]) if np.isfinite(
        temp[g.start:g.stop]).any() else np.nan for g in sweeps])
    if not np.isfinite(medians).any():
        return
    reference = float(np.nanmedian(medians))
    threshold = reference - s.cold_margin
    warm = medians[np.isfinite(medians) & (medians >= threshold)]
    if warm.size == 0:
        return
    warm_keys = {key(g) for g, m in zip(sweeps, medians, strict=True)
                 if not (np.isfinite(m) and m < threshold)}
    for seg, median in zip(sweeps, medians, strict=True):
        if np.isfinite(median) and median < threshold:
            cold = (f"cold tyre: tread {median:.0f} °C, measurement sweeps "
                    f"{warm.min():.0f}–{warm.max():.0f} °C (cold below "
                    f"{threshold:.0f} °C: {s.cold_margin:g} K under their median "
                    f"{reference:.0f} °C)")
            if key(seg) in warm_keys:
                seg.reason = (f"{cold}, measured again warm; was {seg.cls}: {seg.reason}")
                seg.cls = "warm_up"
            else:
                seg.reason = (f"{seg.reason}; {cold}: kept, as no warm sweep repeats "
                              "its condition (its grip may be low)")


def _segment_level(index: np.ndarray | None, values: np.ndarray | None,
                   starts: np.ndarray, stops: np.ndarray) -> np.ndarray:
    """Level value of each segment: the level held by most of its rows (at least half),
    else NaN."""
    out = np.full(starts.size, np.nan)
    if index is None or values is None or values.size == 0:
        return out
    for i, (a, b) in enumerate(zip(starts, stops, strict=True)):
        counts = np.bincount(index[a:b] + 1, minlength=values.size + 1)[1:]
        best = int(np.argmax(counts))
        if counts[best] * 2 >= b - a:
            out[i] = values[best]
    return out


def _absorb_blips(labels: np.ndarray, min_len: int, fill: int | None) -> np.ndarray:
    """Give runs shorter than ``min_len`` to their neighbours.

    A short run between two runs of one label takes that label; otherwise it takes
    ``fill`` (or, if ``fill`` is None, the label of the run before it).
    """
    labels = labels.copy()
    if min_len <= 1 or labels.size == 0:
        return labels
    for _ in range(3):
        starts, stops = run_bounds(labels)
        short = np.flatnonzero((stops - starts) < min_len)
        if short.size == 0:
            break
        for i in short:
            prev_label = labels[starts[i] - 1] if i > 0 else None
            next_label = labels[stops[i]] if stops[i] < labels.size else None
            if prev_label is not None and prev_label == next_label:
                labels[starts[i]:stops[i]] = prev_label
            elif fill is not None:
                labels[starts[i]:stops[i]] = fill
            elif prev_label is not None:
                labels[starts[i]:stops[i]] = prev_label
            elif next_label is not None:
                labels[starts[i]:stops[i]] = next_label
    return labels


def _join(segments: list[_Segment]) -> list[_Segment]:
    """Join neighbouring transitions, free-rolling and warm-up segments of one class."""
    out: list[_Segment] = []
    for seg in segments:
        if out and seg.cls == out[-1].cls and seg.cls in _JOINABLE:
            last = out[-1]
            reason = last.reason if seg.reason in last.reason else (
                f"{last.reason}; {seg.reason}")
            out[-1] = _Segment(last.start, seg.stop, seg.cls, reason, last.swept)
        else:
            out.append(seg)
    return out


def _fmt(name: str, value: float) -> str:
    return f"{value / _DEG:.1f} deg" if name in ("alpha", "gamma") else f"{value:.3f}"

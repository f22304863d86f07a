"""Is a run steady or transient? Relaxation, not any up/down difference, says.

A finite-rate sweep lags through the tyre's relaxation length σ: the force follows the
slip with the time constant τ = σ/V, so a pass at slip rate r sees the steady curve
shifted along slip by the lag δ = τ·r, behind in the direction it moves. The up and
down passes of a sweep then differ by a *shift* of 2δ: antisymmetric about the sweep
direction, largest where the curve is steep (near zero slip), vanishing at saturation.
Heating, pressure or load drift between the passes change the grip instead: a *scale*
across the whole curve. :func:`detect_dynamics` takes the mode a file records (a virtual
rig writes it) or else decides from the sweeps (:func:`compare_passes`):

1. the up/down difference (:func:`sweep_hysteresis`, fraction of peak) must exceed
   :data:`HYSTERESIS_THRESHOLD`;
2. the sample rate must resolve relaxation: the sample step ``dt`` must be below τ/3
   (:data:`RESOLUTION_FACTOR`) for τ = σ_max/V, σ_max = :data:`SIGMA_MAX` the longest
   relaxation length of a road-vehicle tyre and V the median speed of the sweeps
   (40 km/h: τ ≤ 54 ms, so a step below 18 ms — 100 Hz resolves it, 50 Hz and 5 Hz do
   not);
3. a slip lag must explain the difference: the best shift between consecutive passes
   explains at least :data:`EXPLAINED_MIN` of the squared difference and more than the
   best scale factor does, it is a lag (the later pass behind in its own direction, not
   ahead), and the relaxation length it implies, σ = δ·V/r, lies within
   :data:`SIGMA_PLAUSIBLE`.

Otherwise the run is steady, and the reason says which rule decided and, when the
file carries them, how tread temperature, pressure and load changed between the passes.
Only passes at similar rates (within :data:`RATE_RATIO`) are compared: a fast ramp to a
sweep's start lags through the lab's filter, not the tyre.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import asdict, dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
import pandas as pd

from tyrefit.conditioning.binning import bin_sweeps
from tyrefit.conditioning.thermal import tread_temperature

if TYPE_CHECKING:  # pragma: no cover
    from tyrefit.conditioning import ConditionedData

#: up/down difference of a sweep's force, as a fraction of its peak, above which a run
#: without a recorded mode may be transient
HYSTERESIS_THRESHOLD = 0.02
#: passes of one segment are compared only when their rates differ by less than this
RATE_RATIO = 2.0
#: longest relaxation length [m] of a road-vehicle tyre (car tyres 0.1-0.6 m)
SIGMA_MAX = 0.6
#: the sample step must be below τ/RESOLUTION_FACTOR, τ = SIGMA_MAX/V
RESOLUTION_FACTOR = 3.0
#: relaxation lengths [m] an estimated lag may imply and still be relaxation
SIGMA_PLAUSIBLE = (0.03, 1.5)
#: smallest share of the squared up/down difference a lag must explain
EXPLAINED_MIN = 0.5
#: largest shift searched between two passes, as a fraction of their overlap
MAX_SHIFT = 0.15
#: changes between passes worth naming: tread temperature [°C], pressure and load [-]
DRIFT_NAMED = {"temperature": 2.0, "p": 0.01, "fz": 0.01}
MODES = ("steady", "transient")
_KINDS = {"alpha_sweep": ("fy", "alpha"), "kappa_sweep": ("fx", "kappa")}


@dataclass(frozen=True)
class PassComparison:
    """How the consecutive passes of a run's slip sweeps differ, pooled over the pairs.

    ``hysteresis``: median largest up/down difference [fraction of peak];
    ``explained_lag`` / ``explained_scale``: share of the squared difference the best
    slip shift / the best scale factor explains [-]; ``lag``: median lag per pass, by
    swept channel (rad for α, - for κ), positive when behind; ``sigma``: median
    relaxation length the lags imply [m]; ``scale``: median size of the scale factor
    between the passes (≥ 1, a factor or its inverse) [-]; ``speed`` [m/s], ``rate``
    (by swept channel, [rad/s] or [1/s]): medians over the pairs; ``drift``: median
    change from the earlier to the later pass of tread temperature [°C], pressure [Pa]
    and load [N] (those measured; its size alone for the channels in ``alternating``,
    whose change goes back and forth);
    ``levels``: their median levels; ``pairs``: number of pass pairs compared.
    """

    hysteresis: float
    explained_lag: float
    explained_scale: float
    lag: dict[str, float]
    sigma: float | None
    scale: float
    speed: float | None
    rate: dict[str, float]
    drift: dict[str, float]
    alternating: tuple[str, ...]
    levels: dict[str, float]
    pairs: int

    def as_dict(self) -> dict[str, Any]:
        """Plain values for JSON."""
        return asdict(self)


@dataclass(frozen=True)
class Dynamics:
    """The mode of a run (``steady`` or ``transient``), where it came from (``recorded``
    in the file, or ``hysteresis``: decided from the sweeps), the up/down difference
    [fraction of peak], the reason in words, whether the sample rate resolves relaxation
    (None: not known), and the pass comparison behind the decision."""

    mode: str
    source: str
    hysteresis: float | None = None
    reason: str = ""
    resolvable: bool | None = None
    comparison: PassComparison | None = field(default=None, compare=False)

    def describe(self) -> str:
        """The mode and why, in one sentence (printed by ``inspect`` and ``fit``)."""
        if self.source == "recorded":
            return f"{self.mode} (recorded in the file)"
        return f"{self.mode}: {self.reason}"

    def as_dict(self) -> dict[str, Any]:
        """Plain values for JSON."""
        return {"mode": self.mode, "source": self.source, "hysteresis": self.hysteresis,
                "reason": self.describe(), "resolvable": self.resolvable,
                "comparison": None if self.comparison is None else
                self.comparison.as_dict()}


def detect_dynamics(series: ConditionedData, points_per_curve: int = 40) -> Dynamics:
    """The dynamics of an unbinned conditioned run (rules in the module doc)."""
    recorded = series.measurement.metadata.get("mode")
    if recorded in MODES:
        return Dynamics(str(recorded), "recorded", reason="recorded in the file")
    comparison = compare_passes(series, points_per_curve)
    dt = 1.0 / series.sample_rate
    if comparison is None:
        return Dynamics("steady", "hysteresis", 0.0,
                        "no slip sweep with up and down passes to compare")
    level = comparison.hysteresis
    resolvable, resolution = _resolution(dt, comparison.speed)
    differ = f"up/down sweeps differ by {100 * level:.1f} % of peak"
    if level <= HYSTERESIS_THRESHOLD:
        return Dynamics("steady", "hysteresis", level,
                        f"{differ} (at most {100 * HYSTERESIS_THRESHOLD:g} %)", resolvable,
                        comparison)
    lag, why = _is_lag(comparison)
    if resolvable is False:
        return Dynamics("steady", "hysteresis", level, f"{resolution}; {differ} ({why})",
                        resolvable, comparison)
    if lag:
        unchecked = "" if resolvable else f"; {resolution}"
        return Dynamics("transient", "hysteresis", level,
                        f"{differ}, and relaxation explains it: {why}{unchecked}",
                        resolvable, comparison)
    return Dynamics("steady", "hysteresis", level, f"{differ}, but not by relaxation: {why}",
                    resolvable, comparison)


def sweep_hysteresis(series: ConditionedData, points_per_curve: int) -> float:
    """Median over slip sweeps of the largest up/down difference of Fy (α sweeps) or Fx
    (κ sweeps) at the same binned slip, as a fraction of the sweep's peak (0 if none)."""
    comparison = compare_passes(series, points_per_curve)
    return 0.0 if comparison is None else comparison.hysteresis


def compare_passes(series: ConditionedData, points_per_curve: int = 40
                   ) -> PassComparison | None:
    """Compare the consecutive passes of every kept slip sweep of an unbinned
    conditioned run: the largest difference, the best slip shift and the best scale
    factor between them, and the drift between them (None: no pair to compare)."""
    data, table = series.data, series.segments
    sweeps = table.loc[table["class"].isin(list(_KINDS)) & table["kept"]]
    if sweeps.empty:
        return None
    rows = data.loc[data["segment"].isin(sweeps["id"])]
    tread = tread_temperature(rows)
    if tread is not None:
        rows = rows.assign(_tread=tread)
    passes = bin_sweeps(rows, table, points_per_curve=points_per_curve,
                        average_passes=False, dt=1.0 / series.sample_rate)
    classes = table.set_index("id")["class"]
    pairs = []
    for seg, group in passes.groupby("segment"):
        channel, swept = _KINDS[classes.at[seg]]
        if channel not in group or group["pass"].nunique() < 2:
            continue
        peak = max(float(np.max(np.abs(group[channel]))), 1e-9)
        span = float(np.ptp(group[swept]))
        curves = [_Pass.of(g, swept, channel) for _, g in group.groupby("pass")
                  if len(g) > 3]
        for a, b in itertools.pairwise(curves):
            pair = _compare(a, b, peak, span, points_per_curve)
            if pair is not None:
                pairs.append({**pair, "swept": swept})
    return _pool(pairs) if pairs else None


# --- internals ------------------------------------------------------------------------


@dataclass(frozen=True)
class _Pass:
    """One binned pass: slip and force sorted by slip, direction (+1 rising slip), rate
    [per s], and the pass means of speed, tread temperature, pressure and load."""

    x: np.ndarray
    y: np.ndarray
    direction: float
    rate: float
    means: dict[str, float]

    @classmethod
    def of(cls, binned: pd.DataFrame, swept: str, channel: str) -> _Pass:
        x, y, t = (binned[c].to_numpy() for c in (swept, channel, "t"))
        order = np.argsort(x)
        duration = float(np.ptp(t)) if t.size > 1 else 0.0
        rate = float(np.ptp(x)) / duration if duration > 0 else np.inf
        direction = float(np.sign(x[np.argmax(t)] - x[np.argmin(t)])) or 1.0
        means = {name: float(np.nanmean(binned[column].to_numpy()))
                 for name, column in (("vx", "vx"), ("temperature", "_tread"), ("p", "p"),
                                      ("fz", "fz")) if column in binned
                 and np.isfinite(binned[column].to_numpy()).any()}
        return cls(x[order], y[order], direction, rate, means)


def _compare(a: _Pass, b: _Pass, peak: float, span: float, n: int) -> dict | None:
    """Difference, best shift and best scale of pass ``b`` on the earlier pass ``a``."""
    lo, hi = max(a.x[0], b.x[0]), min(a.x[-1], b.x[-1])
    if hi - lo < 0.3 * span or a.direction == b.direction:
        return None  # the passes hardly overlap, or they are not an up and a down pass
    if max(a.rate, b.rate) > RATE_RATIO * min(a.rate, b.rate):
        return None  # a fast positioning ramp, not the other pass of a sweep
    grid = np.linspace(lo, hi, 2 * n)
    diff = np.interp(grid, a.x, a.y) - np.interp(grid, b.x, b.y)
    hysteresis = float(np.max(np.abs(diff))) / peak
    # b(x) ≈ a(x + s): the wider pass is the one shifted (so zero slip, where a lag
    # shows most, stays in the comparison); shifted points outside it are left out
    limit = MAX_SHIFT * (hi - lo)
    shifts = np.linspace(-limit, limit, 241)
    fixed, moved, sign = (b, a, 1.0) if np.ptp(a.x) >= np.ptp(b.x) else (a, b, -1.0)
    where = grid[None, :] + sign * shifts[:, None]
    inside = (where >= moved.x[0]) & (where <= moved.x[-1])
    target = np.interp(grid, fixed.x, fixed.y) / peak
    squares = np.where(inside, (target[None, :] - np.interp(where, moved.x, moved.y) / peak)
                       ** 2, 0.0)
    residual = squares.sum(axis=1) / np.maximum(inside.sum(axis=1), 1)
    best = int(np.argmin(residual))
    shift = shifts[best] + _vertex(residual, best) * (shifts[1] - shifts[0])
    a0, yb = np.interp(grid, a.x, a.y) / peak, np.interp(grid, b.x, b.y) / peak
    scale = float(a0 @ yb / (a0 @ a0)) if a0 @ a0 > 0 else 1.0
    # a lag δ behind each pass's own direction: a(x) = F(x − d_a δ), b(x) = F(x − d_b δ)
    lag = shift / (a.direction - b.direction)
    rate = 0.5 * (a.rate + b.rate)
    speed = 0.5 * (a.means.get("vx", np.nan) + b.means.get("vx", np.nan))
    drift = {k: b.means[k] - a.means[k] for k in ("temperature", "p", "fz")
             if k in a.means and k in b.means}
    levels = {k: 0.5 * (a.means[k] + b.means[k]) for k in drift}
    return {"hysteresis": hysteresis, "d0": float(np.mean((yb - a0) ** 2)),
            "r_lag": float(np.min(residual)), "r_scale": float(np.mean((yb - scale * a0) ** 2)),
            "lag": float(lag), "scale": scale, "rate": rate, "speed": abs(speed),
            "sigma": abs(speed) * lag / rate if np.isfinite(speed) and rate > 0 else np.nan,
            "drift": drift, "levels": levels}


def _vertex(values: np.ndarray, i: int) -> float:
    """Offset [steps] of the parabola's vertex through values[i-1:i+2] (0 at an end)."""
    if i == 0 or i == values.size - 1:
        return 0.0
    left, mid, right = values[i - 1], values[i], values[i + 1]
    curvature = left - 2.0 * mid + right
    return float(0.5 * (left - right) / curvature) if curvature > 0 else 0.0


def _pool(pairs: list[dict]) -> PassComparison:
    frame = pd.DataFrame(pairs)
    d0 = float(frame["d0"].sum())

    def explained(residual: str) -> float:
        return 1.0 - float(frame[residual].sum()) / d0 if d0 > 0 else 0.0

    sigma = frame["sigma"].to_numpy()
    speed = frame["speed"].to_numpy()
    drift = pd.DataFrame(list(frame["drift"]))
    levels = pd.DataFrame(list(frame["levels"]))
    changes = {k: _median_change(drift[k].to_numpy()) for k in drift}
    return PassComparison(
        hysteresis=float(frame["hysteresis"].median()),
        explained_lag=explained("r_lag"), explained_scale=explained("r_scale"),
        lag={k: float(g["lag"].median()) for k, g in frame.groupby("swept")},
        sigma=float(np.nanmedian(sigma)) if np.isfinite(sigma).any() else None,
        scale=float(np.exp(np.median(np.abs(np.log(np.abs(frame["scale"]) + 1e-12))))),
        speed=float(np.nanmedian(speed)) if np.isfinite(speed).any() else None,
        rate={k: float(g["rate"].median()) for k, g in frame.groupby("swept")},
        drift={k: changes[k][0] for k in changes},
        alternating=tuple(k for k in changes if not changes[k][1]),
        levels={k: float(levels[k].median()) for k in levels},
        pairs=len(frame))


def _median_change(change: np.ndarray) -> tuple[float, bool]:
    """Median size of a change between passes, signed when every pair agrees in sign,
    and whether they do (False: it goes back and forth)."""
    change = change[np.isfinite(change)]
    if change.size == 0:
        return 0.0, True
    size = float(np.median(np.abs(change)))
    signs = np.unique(np.sign(change))
    return (size * float(signs[0]), True) if signs.size == 1 else (size, False)


def _resolution(dt: float, speed: float | None) -> tuple[bool | None, str]:
    """Whether a sample step ``dt`` [s] resolves relaxation at ``speed`` [m/s], and why."""
    if speed is None or not speed > 0:
        return None, "speed not measured: the sample rate's resolution is not checked"
    tau = SIGMA_MAX / speed
    limit = tau / RESOLUTION_FACTOR
    text = (f"τ = σ/V ≤ {1e3 * tau:.0f} ms at {speed:.3g} m/s for σ ≤ {SIGMA_MAX:g} m, "
            f"and a sample step below τ/{RESOLUTION_FACTOR:g} = {1e3 * limit:.0f} ms is "
            "needed")
    if dt < limit:
        return True, f"sample step {1e3 * dt:.3g} ms resolves relaxation ({text})"
    return False, (f"sample rate {1.0 / dt:.3g} Hz cannot resolve relaxation (step "
                   f"{1e3 * dt:.3g} ms; {text})")


def _is_lag(c: PassComparison) -> tuple[bool, str]:
    """Whether a slip lag explains the up/down difference, and the words saying how much
    a lag and a scale factor explain (and, when it is no lag, what drifted)."""
    speed = "" if c.speed is None else f" at {c.speed:.3g} m/s"
    sigma = "" if c.sigma is None or c.sigma <= 0 else f", σ ≈ {c.sigma:.2g} m{speed}"
    lag = ", ".join(_show_lag(k, v, c.rate[k]) for k, v in c.lag.items())
    shares = (f"a slip lag of {lag} per pass{sigma} explains "
              f"{_percent(c.explained_lag)} of it, a scale factor of {c.scale:.3g} between "
              f"passes {_percent(c.explained_scale)}")
    lo, hi = SIGMA_PLAUSIBLE
    if c.explained_lag < EXPLAINED_MIN or c.explained_lag <= c.explained_scale:
        return False, shares + _drift_text(c)
    if not all(v > 0 for v in c.lag.values()):
        return False, shares + " (but the later pass leads: no lag)" + _drift_text(c)
    if c.sigma is not None and not lo <= c.sigma <= hi:
        return False, (shares + f" (but σ ≈ {c.sigma:.2g} m is no relaxation length: "
                       f"{lo:g}-{hi:g} m)" + _drift_text(c))
    return True, shares


def _percent(share: float) -> str:
    return f"{100 * max(share, 0.0):.0f} %"


def _show_lag(swept: str, lag: float, rate: float) -> str:
    if swept == "alpha":
        return f"{math.degrees(lag):.2g} deg (α at {math.degrees(rate):.2g} deg/s)"
    return f"{lag:.2g} (κ at {rate:.2g} /s)"


def _drift_text(c: PassComparison) -> str:
    """'; the difference follows tread temperature (+12 °C between passes), ...'"""
    named = []
    sign = {k: "±" if k in c.alternating else ("+" if v >= 0 else "−")
            for k, v in c.drift.items()}
    if abs(c.drift.get("temperature", 0.0)) >= DRIFT_NAMED["temperature"]:
        named.append(f"tread temperature ({sign['temperature']}"
                     f"{abs(c.drift['temperature']):.2g} °C)")
    for key, label, unit, scale in (("p", "pressure", "kPa", 1e-3), ("fz", "load", "N", 1.0)):
        level = abs(c.levels.get(key, 0.0))
        if level > 0 and abs(c.drift.get(key, 0.0)) >= DRIFT_NAMED[key] * level:
            size = abs(c.drift[key])
            named.append(f"{label} ({sign[key]}{scale * size:.3g} {unit}, "
                         f"{sign[key]}{100 * size / level:.1f} %)")
    if not named:
        return ""
    return "; the difference follows " + ", ".join(named) + " between passes"

"""The held-level detector on rude synthetic channels: drift, ripple, noise, slow ramps, gaps.

Each channel holds set points the way a lab run does (REAL_RUNS.md): slip sweeps inside a
hold make the load dip at high slip, load control drifts a few per cent, the load cell
carries noise and a once-per-revolution ripple, set points change along ramps, and rows
go missing. Drift inside a hold is not a level; a set-point change is.
"""

from __future__ import annotations

import math
import time

import numpy as np
import pandas as pd
import pytest
from helpers.synthetic_runs import RunSpec, synthetic_run

from tyrefit.conditioning import LEVEL_COLUMNS, condition, held_level_count
from tyrefit.conditioning.filters import run_bounds
from tyrefit.conditioning.levels import detect_levels, same_level_ids
from tyrefit.errors import InputError
from tyrefit.io.measurements import Measurement

DEG = math.pi / 180.0


def held_channel(levels, *, rate=50.0, hold=24.0, drift=0.03, slip_dip=0.0, noise=0.01,
                 ripple=0.02, ramp_time=1.5, gaps=0, spring_ramp=None, wander=None, seed=0):
    """A channel holding ``levels`` in turn for ``hold`` s each, with ramps of
    ``ramp_time`` s between them; inside a hold: a drift of ±``drift`` (relative; a
    sinusoid of period ``wander`` s, by default ``hold``), a dip of ``slip_dip``
    (relative) at the peaks of slip sweeps of 6 s period, noise and an 8 Hz ripple
    (relative), ``gaps`` stretches of 5-60 missing rows, and optionally a spring-rate ramp
    (lo, hi, seconds) first. Returns (values, time step, true level of
    each row or NaN on ramps)."""
    rng = np.random.default_rng(seed)
    dt = 1.0 / rate
    parts, truth = [], []
    if spring_ramp is not None:
        lo, hi, seconds = spring_ramp
        for a, b, n in ((lo, hi, seconds), (hi, levels[0], 2.0)):
            parts.append(np.linspace(a, b, int(n * rate)))
            truth.append(np.full(int(n * rate), np.nan))
    previous = None
    for level in levels:
        if previous is not None:
            parts.append(np.linspace(previous, level, int(ramp_time * rate)))
            truth.append(np.full(int(ramp_time * rate), np.nan))
        t = np.arange(int(hold * rate)) * dt
        slip = np.sin(2 * np.pi * t / 6.0)
        drifting = np.sin(2 * np.pi * t / (wander or hold) + rng.uniform(0, 2 * np.pi))
        parts.append(level * (1 + drift * drifting - slip_dip * slip**2))
        truth.append(np.full(t.size, float(level)))
        previous = level
    x, truth = np.concatenate(parts), np.concatenate(truth)
    t = np.arange(x.size) * dt
    x = x + np.abs(x) * (noise * rng.normal(size=x.size) + ripple * np.sin(2 * np.pi * 8 * t))
    keep = np.ones(x.size, dtype=bool)
    for start in rng.integers(0, x.size - 100, gaps):
        keep[start:start + rng.integers(5, 60)] = False
    return x[keep], dt, truth[keep]


def _runs(index: np.ndarray) -> list[int]:
    """The sequence of levels visited (runs of one index, between-level runs left out)."""
    starts, _ = run_bounds(index)
    visited = index[starts]
    visited = visited[visited >= 0]
    return visited[np.r_[True, visited[1:] != visited[:-1]]].tolist()


def test_two_set_points_220_n_apart_with_drift_and_slow_ramps_are_two():
    x, dt, truth = held_channel([676.0, 896.0, 676.0, 896.0], slip_dip=0.03)
    levels, index = detect_levels(x, dt, channel="fz")
    np.testing.assert_allclose(levels.values, [676, 896], rtol=0.03)
    assert _runs(index) == [0, 1, 0, 1]
    held = np.isfinite(truth)
    assert np.mean(index[held] >= 0) > 0.97                 # drift is not between levels
    assigned = held & (index >= 0)
    assert np.array_equal(index[assigned], (truth[assigned] > 800).astype(int))


@pytest.mark.parametrize(("loads", "ramp_time"), [((535.0, 760.0, 535.0), 3.0),
                                                 ((1000.0, 1200.0, 1000.0), 2.0)])
def test_neighbouring_loads_joined_by_slow_ramps_stay_apart(loads, ramp_time):
    x, dt, truth = held_channel(list(loads), slip_dip=0.05, ramp_time=ramp_time, seed=1)
    levels, index = detect_levels(x, dt, channel="fz")
    np.testing.assert_allclose(levels.values, sorted(set(loads)), rtol=0.04)
    assert _runs(index) == [0, 1, 0]
    # every held row sits at its own set point, never at the other one
    held = np.isfinite(truth) & (index >= 0)
    nearest = np.argmin(np.abs(truth[held, None] - levels.values[None, :]), axis=1)
    assert np.array_equal(index[held], nearest)
    assert np.mean(np.isfinite(truth) & (index >= 0)) / np.mean(np.isfinite(truth)) > 0.97


def test_one_310_n_level_dipping_at_high_slip_is_one_level():
    x, dt, _ = held_channel([310.0], hold=60.0, slip_dip=0.15, noise=0.02, ripple=0.05,
                            rate=100.0, gaps=20, seed=2)
    levels, index = detect_levels(x, dt, channel="fz")
    assert len(levels) == 1 and levels.values[0] == pytest.approx(287.0, rel=0.04)
    assert np.mean(index == 0) > 0.99


@pytest.mark.parametrize(("wander", "slip_dip"), [(3.0, 0.0), (5.3, 0.0), (8.0, 0.0),
                                                  (5.3, 0.04)])
def test_a_load_oscillating_around_its_set_point_is_one_level(wander, slip_dip):
    """0.5/1.0/1.5 Fz0 held for one 14 s sweep each, twice, wandering ±3 % in a sinusoid
    of 3-8 s period (and sagging at high slip): a sinusoid dwells at its extremes, so
    each load shows two peaks; they are one set point, not two."""
    loads = [3376.0, 6752.0, 10128.0] * 2
    x, dt, truth = held_channel(loads, rate=100.0, hold=14.0, wander=wander,
                                slip_dip=slip_dip, ramp_time=0.3, seed=8)
    levels, index = detect_levels(x, dt, channel="fz")
    np.testing.assert_allclose(levels.values, np.array(loads[:3]) * (1 - slip_dip / 2),
                               rtol=0.02)
    assert _runs(index) == [0, 1, 2, 0, 1, 2]
    held = np.isfinite(truth)
    assert np.mean(index[held] >= 0) > 0.97
    assigned = held & (index >= 0)
    assert np.array_equal(np.array(loads[:3])[index[assigned]], truth[assigned])


def test_neighbouring_oscillating_loads_stay_apart():
    """6000 and 6752 N, each oscillating ±3 % (5 s period) for one 12 s sweep at a time:
    the channel swings between the two peaks of each load, but moves between the loads
    only once per change of condition: two levels."""
    x, dt, truth = held_channel([6000.0, 6752.0] * 3, rate=100.0, hold=12.0, wander=5.0,
                                seed=9)
    levels, index = detect_levels(x, dt, channel="fz")
    np.testing.assert_allclose(levels.values, [6000, 6752], rtol=0.01)
    assert _runs(index) == [0, 1, 0, 1, 0, 1]
    held = np.isfinite(truth) & (index >= 0)
    assert np.array_equal(index[held], (truth[held] > 6400).astype(int))
    assert np.mean(index[np.isfinite(truth)] >= 0) > 0.97


def test_short_alternating_holds_of_two_steady_loads_stay_apart():
    """Two loads 300 N apart held alternately for 6 s each (steady, slow drift): not an
    oscillation, two levels."""
    x, dt, _ = held_channel([2000.0, 2300.0] * 4, rate=100.0, hold=6.0, drift=0.01,
                            seed=10)
    levels, index = detect_levels(x, dt, channel="fz")
    np.testing.assert_allclose(levels.values, [2000, 2300], rtol=0.02)
    assert _runs(index) == [0, 1] * 4


def _pressure(shape: str) -> tuple[np.ndarray, float]:
    rng = np.random.default_rng(3)
    rate = 50.0
    t = np.arange(int(600 * rate)) / rate
    bump = 1.2e3 * np.sin(2 * np.pi * t / 6) ** 2               # rises with |Fy|
    rise = {"warming": 8e3 * (1 - np.exp(-t / 150)),
            "cold_start": 6e3 * np.clip((t - 40) / 30, 0, 1)
            + 2e3 * np.clip((t - 70) / 500, 0, 1),
            "linear": 8e3 * t / 600}[shape]
    return 78e3 + rise + bump + rng.normal(0, 300, t.size), 1 / rate


@pytest.mark.parametrize("shape", ["warming", "cold_start", "linear"])
def test_pressure_drifting_78_to_86_kpa_with_one_set_point_is_one_level(shape):
    p, dt = _pressure(shape)
    levels, index = detect_levels(p, dt, channel="p")
    assert len(levels) == 1 and 80e3 < levels.values[0] < 87e3
    assert np.all(index == 0)


def test_two_pressure_set_points_each_drifting_are_two_levels():
    p, dt = _pressure("linear")
    t = np.arange(p.size) * dt
    p = p - 78e3 + np.where(t < 300, 62e3, 76e3) - np.where(t < 300, 0.0, 4e3)
    levels, index = detect_levels(p, dt, channel="p")
    assert len(levels) == 2 and np.diff(levels.values)[0] == pytest.approx(14e3, abs=1.5e3)
    assert _runs(index) == [0, 1]


@pytest.mark.parametrize("ramp_seconds", [12.0, 60.0])     # 130 and 26 N/s
def test_fsae_round_with_a_spring_rate_ramp_and_gaps(ramp_seconds):
    x, dt, truth = held_channel([220.0, 676.0, 893.0, 1118.0, 676.0], slip_dip=0.06,
                                spring_ramp=(120.0, 1700.0, ramp_seconds), gaps=40, seed=4)
    levels, index = detect_levels(x, dt, channel="fz")
    np.testing.assert_allclose(levels.values, [220, 676, 893, 1118], rtol=0.05)
    held = np.isfinite(truth)
    assert np.mean(index[held] >= 0) > 0.95
    assert _runs(index[held]) == [0, 1, 2, 3, 1]


def test_a_set_point_change_is_between_levels_and_an_excursion_is_not():
    dt = 0.01
    hold = np.full(1000, 2000.0)
    hold[400:450] += 150.0                   # a 0.5 s excursion that comes back
    x = np.concatenate([hold, np.linspace(2000, 4000, 100), np.full(1000, 4000.0)])
    levels, index = detect_levels(x, dt, channel="fz")
    np.testing.assert_allclose(levels.values, [2000, 4000], atol=5)
    assert np.all(index[:950] == 0) and np.all(index[-900:] == 1)
    assert np.all(index[1030:1070] == -1)


def test_noise_widens_the_tolerance():
    rng = np.random.default_rng(5)
    gamma = np.repeat([0.0, 2 * DEG, 4 * DEG, 0.0], 3000) + rng.normal(0, 0.6 * DEG, 12000)
    levels, index = detect_levels(gamma, 0.01, channel="gamma")
    assert levels.tolerance > 0.25 * DEG and levels.noise > 0.0
    np.testing.assert_allclose(levels.values, [0, 2 * DEG, 4 * DEG], atol=0.1 * DEG)
    assert _runs(index) == [0, 1, 2, 0]


def test_a_million_rows_in_well_under_a_second():
    rng = np.random.default_rng(6)
    x = np.tile(np.repeat([1000.0, 2000.0, 3000.0], 5000), 67)[:1_000_000]
    x = x + rng.normal(0, 20, x.size)
    detect_levels(x[:1000], 0.01, channel="fz")
    start = time.perf_counter()
    levels, _ = detect_levels(x, 0.01, channel="fz")
    assert time.perf_counter() - start < 1.0
    assert len(levels) == 3


def test_held_level_count_and_level_ids():
    rows = pd.DataFrame({"fz_level": [np.nan, 500.0, 500.0, 1000.0, 1003.0],
                         "gamma_level": np.nan})
    assert held_level_count(rows, "fz") == 2          # 1000 and 1003 N: one set point
    assert held_level_count(rows, "gamma") == 0
    assert held_level_count(rows, "p") == 0           # no column
    assert held_level_count(rows.iloc[0:0], "fz") == 0
    assert same_level_ids(rows["fz_level"].to_numpy(), "fz").tolist() == [-1, 0, 0, 1, 1]
    with pytest.raises(InputError, match="not a level channel"):
        held_level_count(rows, "fx")


@pytest.fixture(scope="module")
def run():
    return synthetic_run(RunSpec(loads=(2000.0, 4000.0), cambers=(0.0, 2.0 * DEG)))


@pytest.mark.parametrize("options", [{}, {"points_per_curve": 20},
                                     {"average_passes": True}])
def test_conditioned_rows_carry_their_segments_levels(run, options):
    c = condition(Measurement(data=run.data), **options)
    assert set(LEVEL_COLUMNS.values()) <= set(c.data.columns)
    table = c.segments.set_index("id")
    for name, column in LEVEL_COLUMNS.items():
        expected = table[name].reindex(c.data["segment"]).to_numpy()
        np.testing.assert_array_equal(c.data[column].to_numpy(), expected)
    assert held_level_count(c.data, "fz") == 2 and held_level_count(c.data, "gamma") == 2
    assert held_level_count(c.data, "p") == 1
    sweeps = c.data.loc[c.data["segment_class"] == "alpha_sweep"]
    assert np.isfinite(sweeps["fz_level"]).all()


def test_level_columns_are_nan_without_the_channel(run):
    c = condition(Measurement(data=run.data.drop(columns=["p"])))
    assert c.data["p_level"].isna().all() and held_level_count(c.data, "p") == 0


def test_a_drifting_fsae_cornering_run_keeps_three_loads_through_condition():
    """676/893/1118 N held with drift and slip dips, slow ramps between them: every
    slip-angle sweep is kept and carries its own load level."""
    fz, dt, truth = held_channel([676.0, 893.0, 1118.0], hold=30.0, slip_dip=0.06, seed=7)
    t = np.arange(fz.size) * dt
    hold_start = np.maximum.accumulate(np.where(np.isnan(truth), t, 0.0))
    local = (t - hold_start) % 15.0                # per 15 s: 3 s rolling, one 12 s sweep
    alpha = np.where(local > 3.0, np.radians(10.0) * np.sin(2 * np.pi * (local - 3) / 12),
                     0.0)
    alpha[np.isnan(truth)] = 0.0
    data = pd.DataFrame({"t": t, "fz": fz, "alpha": alpha, "kappa": 0.0, "gamma": 0.0,
                         "p": 83e3 + 3e3 * t / t[-1], "vx": 11.1,
                         "fy": -fz * np.tanh(8 * alpha)})
    c = condition(Measurement(data=data))
    sweeps = c.data.loc[c.data["segment_class"] == "alpha_sweep"]
    assert held_level_count(sweeps, "fz") == 3 and held_level_count(c.data, "p") == 1
    np.testing.assert_allclose(np.unique(sweeps["fz_level"]), [676, 893, 1118], rtol=0.05)
    kept = c.segments.loc[c.segments["kept"] & (c.segments["class"] == "alpha_sweep")]
    assert len(kept) == 6 and kept["n"].sum() > 0.95 * np.sum(np.isfinite(truth) & (local > 3))


def test_short_holds_of_set_points_far_apart_are_never_joined_as_a_swing():
    """A programme that alternates 2500 and 5000 N every 4 s (a sweep at each load in
    turn) swings between them as an oscillation would, but set points that far apart
    are two levels, whatever the rhythm."""
    x, dt, _ = held_channel([2500.0, 5000.0] * 5, rate=100.0, hold=4.0, drift=0.01,
                            ramp_time=0.5)
    levels, _ = detect_levels(x, dt, channel="fz")
    np.testing.assert_allclose(levels.values, [2500, 5000], rtol=0.02)

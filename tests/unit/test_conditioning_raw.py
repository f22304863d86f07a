"""Conditioning that keeps real data: a raw-like run of a known tyre (helpers.raw_run)."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
from helpers.raw_run import FX_OFFSET, raw_run

from tyrefit.conditioning import condition
from tyrefit.conditioning.filters import (
    outlier_mask,
    remove_ripple,
    ripple_basis,
    spin_phase,
)
from tyrefit.io.measurements import Measurement

MEASUREMENT = ("alpha_sweep", "kappa_sweep", "combined")


@pytest.fixture(scope="module")
def run():
    return raw_run()


@pytest.fixture(scope="module")
def conditioned(run):
    return condition(run.measurement, include_dropped=True)


@pytest.fixture(scope="module")
def labelled(run):
    """Every source row with its segment (no outliers removed, nothing dropped)."""
    return condition(run.measurement, include_dropped=True, outliers="off")


def _classes(conditioned, run):
    """The segment class of every source row (the run has no missing values)."""
    assert len(conditioned.data) == len(run.truth)
    return conditioned.data["segment_class"].astype(str).to_numpy()


def test_measurement_sweeps_are_kept(run):
    c = condition(run.measurement)
    kept = np.zeros(len(run.truth), dtype=bool)
    rows = np.round(c.data["t"].to_numpy() * 100).astype(int)
    kept[rows] = True
    sweep = np.isin(run.truth, MEASUREMENT)
    assert kept[sweep].mean() >= 0.95


def test_warm_up_and_cold_sweep_dropped_with_reasons(run, labelled):
    classes = _classes(labelled, run)
    table = labelled.segments.set_index("id")
    reasons = table["reason"].to_numpy()[labelled.data["segment"].to_numpy()]
    warm = run.truth == "warm_up"
    assert np.mean(classes[warm] == "warm_up") > 0.95
    assert all("fast repeated alpha sweeps" in r for r in reasons[warm & (classes == "warm_up")])
    cold = run.truth == "cold"
    assert np.mean(classes[cold] == "warm_up") > 0.95
    cold_reasons = set(reasons[cold & (classes == "warm_up")])
    assert len(cold_reasons) == 1 and cold_reasons.pop().startswith("dropped: cold tyre: tread")
    assert not table.loc[table["class"] == "warm_up", "kept"].any()
    starts = table.loc[table["class"] == "warm_up", "reason"]
    assert any("at the run's start" in r for r in starts)
    assert any("before the sweeps that follow" in r for r in starts)


def test_kappa_plateau_jitter_is_not_warm_up(run, labelled):
    classes = _classes(labelled, run)
    slip = np.isin(run.truth, ("kappa_sweep", "combined"))
    assert np.mean(np.isin(classes[slip], ("kappa_sweep", "combined"))) > 0.95
    # the plateaus do jitter: many small direction changes within 10 s
    kappa = run.measurement.data["kappa"].to_numpy()[slip][:1000:10]
    turns = np.count_nonzero(np.diff(np.sign(np.diff(kappa))) != 0)
    assert turns >= 6


def test_outliers_ripple_aware_per_channel(run, conditioned):
    rules = conditioned.rules["outliers"]
    assert rules["ripple"] == "omega" and rules["spin_hz"] == pytest.approx(6.85, rel=0.02)
    assert set(rules["channels"]) == {"fz", "fx", "fy", "mx", "mz"}
    assert "my" in rules["not_judged"] and "noise only" in rules["not_judged"]["my"]
    for name in ("mx", "mz"):
        assert rules["shares"][name] <= 0.02
    assert not any(n.startswith("WARNING outliers") for n in conditioned.notes)
    flagged = conditioned.segments["n_outliers"].sum()
    assert 10 <= flagged <= 20                      # the 12 glitches, hardly more
    assert rules["removed_all_rows"] == flagged


def test_outliers_off_and_channel_choice(run):
    off = condition(run.measurement, outliers="off")
    assert off.segments["n_outliers"].sum() == 0
    assert off.rules["outliers"]["removed"] == 0
    fy_only = condition(run.measurement, outlier_channels=["fy"], outliers=5.0)
    assert set(fy_only.rules["outliers"]["channels"]) == {"fy"}


def test_many_outliers_in_a_channel_warn(run):
    data = run.measurement.data.copy()
    rng = np.random.default_rng(1)
    rows = rng.choice(len(data), int(0.05 * len(data)), replace=False)
    data.loc[rows, "mz"] += 300.0
    c = condition(Measurement(data=data))
    warnings = [n for n in c.notes if n.startswith("WARNING outliers: mz")]
    assert warnings and "% of its rows removed" in warnings[0]


def test_ripple_removal_and_the_naive_test():
    rate, spin = 100.0, 6.85
    t = np.arange(0, 60, 1 / rate)
    rng = np.random.default_rng(2)
    phase = 2 * np.pi * spin * t
    signal = 8.0 * np.sin(2 * np.pi * t / 8.0)
    ripple = 6.0 * np.cos(phase + 0.3) + 3.0 * np.sin(2 * phase)
    x = signal + ripple + rng.normal(0, 0.05, t.size)
    cleaned = remove_ripple(x, ripple_basis(phase), spin, rate)
    inner = slice(200, -200)
    assert np.std((cleaned - signal)[inner]) < 0.1 * np.std(ripple)
    frame = pd.DataFrame({"t": t, "mx": x, "omega": np.full(t.size, 2 * np.pi * spin)})
    labels = np.zeros(t.size, dtype=int)
    naive = outlier_mask(frame, ["mx"], labels, window=7, threshold=5.0)
    # even without the ripple removed the test does not take the ripple's peaks for
    # glitches (they do not depart from the line through their neighbours)
    assert naive.mean() < 0.005
    found = spin_phase(frame, t)
    assert found is not None and found[1] == "omega"
    c = condition(Measurement(data=frame.assign(fz=1000.0, alpha=0.0, kappa=0.0)),
                  outlier_channels=["mx"])
    assert c.rules["outliers"]["channels"]["mx"] <= 0.001 * t.size


def test_offsets_reported_always_and_removed_on_request(run, conditioned):
    fx = conditioned.detected_offsets["fx"]
    assert fx.value == pytest.approx(FX_OFFSET, abs=15.0)
    assert conditioned.offsets == {}
    assert any(n.startswith("offsets at zero load") and "not removed" in n
               for n in conditioned.notes)
    removed = condition(run.measurement, remove_offsets=True)
    assert removed.offsets["fx"].value == pytest.approx(FX_OFFSET, abs=15.0)
    free = removed.data.loc[removed.data["segment_class"] == "free_rolling", "fx"]
    assert abs(free.median()) < 40.0


def test_zero_kappa_with_varying_sr_uses_sr(run):
    data = run.measurement.data.assign(sr=run.measurement.data["kappa"], kappa=0.0)
    c = condition(Measurement(data=data))
    assert any("kappa taken from sr" in n for n in c.notes)
    assert (c.segments["class"] == "kappa_sweep").sum() == 2


def test_summary_carries_the_rules_and_is_json(conditioned):
    summary = conditioned.summary()
    text = json.dumps(summary)
    assert "rules" in summary and summary["vertical"]["model"] == "linear"
    assert summary["rules"]["rows"]["in_dropped_segments"]["warm_up"] > 0
    assert summary["detected_offsets"]["fx"]["removed"] is False
    assert "n_deselected" in conditioned.segments.columns and text


def test_binning_conditioned_rows_equals_conditioning_binned(run):
    """What the fit does (condition once, then bin) equals conditioning with binning."""
    once = condition(run.measurement, points_per_curve=40, average_passes=True)
    binned = condition(run.measurement).binned(40, True)
    pd.testing.assert_frame_equal(once.data, binned.data)
    assert once.notes == binned.notes and once.options == binned.options

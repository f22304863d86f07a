"""Temperature and pressure per sweep (conditioning/thermal.py), on hand-made frames."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from tyrefit.conditioning.thermal import (
    pressure_levels,
    segment_labels,
    segment_stats,
    temperature_channels,
    temperature_summary,
    tread_temperature,
)

RATE = 50.0  # Hz


def _table(pieces: list[tuple[str, float, float]]) -> pd.DataFrame:
    """A segment table of consecutive pieces (class, duration [s], held p [Pa])."""
    rows, start = [], 0
    for i, (cls, duration, p) in enumerate(pieces):
        n = int(duration * RATE)
        rows.append({"id": i, "class": cls, "start": start / RATE,
                     "stop": (start + n) / RATE, "row_start": start, "row_stop": start + n,
                     "kept": cls != "transition", "p": p})
        start += n
    return pd.DataFrame(rows)


@pytest.fixture
def run() -> tuple[pd.DataFrame, pd.DataFrame]:
    """Free rolling, a sweep, a transition, a sweep: pressure held at 80 then 100 kPa,
    rising within each sweep (+3 kPa, then +1 kPa), with 0.3 kPa noise; the tread
    warming from 30 to 90 °C over the run, TSTI 4 °C above TSTO."""
    table = _table([("free_rolling", 4.0, 80e3), ("alpha_sweep", 10.0, 80e3),
                    ("transition", 2.0, np.nan), ("kappa_sweep", 10.0, 100e3)])
    n = int(table["row_stop"].iloc[-1])
    t = np.arange(n) / RATE
    rng = np.random.default_rng(1)
    labels = segment_labels(n, table)
    p = np.where(labels <= 1, 80e3, 100e3)
    within = (t - table["start"].to_numpy()[labels]) / 10.0
    p = p + np.where(labels == 1, 3e3 * within, 0.0) + np.where(labels == 3, 1e3 * within,
                                                                 0.0)
    p = p + rng.normal(0.0, 300.0, n)
    centre = 30.0 + 60.0 * t / t[-1]
    frame = pd.DataFrame({"t": t, "p": p, "temp_surface": centre,
                          "ttc_tsti": centre + 2.0, "ttc_tsto": centre - 2.0,
                          "temp_ambient": np.full(n, 21.0)})
    return frame, table


def test_tread_temperature_is_the_mean_of_the_tread_channels():
    frame = pd.DataFrame({"temp_surface": [50.0, np.nan, np.nan],
                          "ttc_tsti": [54.0, 40.0, np.nan], "temp_ambient": [20.0] * 3})
    assert temperature_channels(frame) == ["temp_surface", "ttc_tsti", "temp_ambient"]
    np.testing.assert_allclose(tread_temperature(frame), [52.0, 40.0, np.nan])
    assert tread_temperature(frame[["temp_ambient"]]) is None


def test_segment_labels_and_stats(run):
    frame, table = run
    labels = segment_labels(len(frame), table)
    assert np.bincount(labels).tolist() == table["row_stop"].sub(table["row_start"]).tolist()
    stats = segment_stats(frame["p"].to_numpy(), labels)
    # end − start from the medians of the first and last 10 %: 2.7 kPa of the 3 kPa
    # rise (the medians sit 5 % of the sweep in from each end), noise averaged out
    assert stats.loc[1, "drift"] == pytest.approx(2.7e3, abs=250.0)
    assert stats.loc[0, "drift"] == pytest.approx(0.0, abs=150.0)


def test_pressure_per_held_level(run):
    frame, table = run
    levels = pressure_levels(frame, table, np.array([80e3, 100e3]))
    low, high = levels
    assert low["level"] == 80e3 and low["sweeps"] == 1 and low["drift_sweep"] == 1
    assert low["drift_per_sweep"] == pytest.approx(2.7e3, abs=250.0)
    assert 79e3 < low["min"] < 80e3 < 83e3 < low["max"] < 84.5e3
    assert high["drift_per_sweep"] == pytest.approx(0.9e3, abs=250.0)
    assert high["drift_sweep"] == 3
    unheld = pressure_levels(frame, table)
    assert len(unheld) == 1 and unheld[0]["level"] is None and unheld[0]["sweeps"] == 2
    assert pressure_levels(frame.drop(columns="p"), table) == []


def test_temperature_over_the_run_and_per_sweep(run):
    frame, table = run
    summary = temperature_summary(frame, table)
    assert set(summary["channels"]) == {"temp_surface", "ttc_tsti", "ttc_tsto",
                                        "temp_ambient"}
    assert summary["tread"]["min"] == pytest.approx(30.0)
    assert summary["tread"]["max"] == pytest.approx(90.0)
    assert summary["channels"]["ttc_tsti"]["max"] == pytest.approx(92.0)
    sweeps = {s["id"]: s for s in summary["sweeps"]}
    assert set(sweeps) == {1, 3}      # the free rolling and the transition are no sweeps
    rise = 60.0 * 10.0 / frame["t"].iloc[-1]      # °C over a 10 s sweep
    assert sweeps[1]["max"] - sweeps[1]["min"] == pytest.approx(rise, rel=0.01)
    assert sweeps[3]["drift"] == pytest.approx(0.9 * rise, rel=0.02)
    assert sweeps[1]["median"] < sweeps[3]["median"]
    assert temperature_summary(frame[["t", "p"]], table) == {}

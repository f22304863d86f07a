"""Dynamics detection that drift does not fool (conditioning/dynamics.py).

Rig-simulated single-load cornering runs of the bundled FSAE tyre (flat track, 100 Hz,
40 km/h, ±12° at 4 deg/s): the rig's relaxation dynamics on (transient) or off (steady),
and the steady run made to drift between its passes. A run is transient only when a
slip lag of relaxation size explains its up/down difference and its sample rate
resolves relaxation.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import tyrefit
from tyrefit.conditioning import condition
from tyrefit.conditioning.binning import pass_numbers
from tyrefit.conditioning.dynamics import (
    HYSTERESIS_THRESHOLD,
    detect_dynamics,
    sweep_hysteresis,
)
from tyrefit.io.measurements import Measurement
from tyrefit.resources import tyres_dir
from tyrefit.rig import find_rig, parse_programme, simulate

PROGRAMME = """
[programme]
name = "one_load_cornering"
rig = "flat_track"
mode = "transient"
[conditions]
vs = "{speed} km/h"
p = "1.0 p0"
gamma = "0 deg"
fz = "1.0 Fz0"
[[runs]]
name = "cornering"
steps = ["Free roll for 2 s", "Sweep alpha from 0 deg to -12 deg at {rate} deg/s",
         "Sweep alpha from -12 deg to 12 deg at {rate} deg/s",
         "Sweep alpha from 12 deg to 0 deg at {rate} deg/s"]
"""


def _run(mode: str, speed: float = 40.0, rate: float = 4.0):
    tyre = tyrefit.load(tyres_dir() / "mf61_fsae_defaults.tir")
    programme = parse_programme(PROGRAMME.format(speed=speed, rate=rate))
    return simulate(tyre, find_rig("flat_track"), programme, mode=mode, seed=2)


@pytest.fixture(scope="module")
def transient():
    return _run("transient")


@pytest.fixture(scope="module")
def steady():
    return _run("steady")


def _detect(frame):
    """Dynamics of a frame without a recorded mode."""
    return detect_dynamics(condition(Measurement(data=frame.reset_index(drop=True))))


def _down_passes(frame) -> np.ndarray:
    """Rows of the falling-slip passes of the α sweeps (0 → -12° and 12° → 0)."""
    conditioned = condition(Measurement(data=frame), include_dropped=True, outliers=False)
    rows = conditioned.data
    sweeps = (rows["segment_class"] == "alpha_sweep").to_numpy()
    passes = pass_numbers(rows["alpha"].to_numpy(), rows["segment"].to_numpy(), 0.01)
    return sweeps & (passes % 2 == 0)


def test_a_transient_run_is_transient_with_the_lag_of_its_relaxation_length(transient):
    dynamics = _detect(transient.data)
    c = dynamics.comparison
    assert dynamics.mode == "transient", dynamics.describe()
    assert dynamics.source == "hysteresis" and dynamics.resolvable
    assert "relaxation explains it" in dynamics.reason
    sigma = float(np.median(transient.truth["sigma_y"]))  # the tyre's own, about 0.36 m
    speed = 40.0 / 3.6
    assert c.sigma == pytest.approx(sigma, rel=0.15)
    # lag per pass ≈ σ/V · sweep rate (4 deg/s)
    assert c.lag["alpha"] == pytest.approx(sigma / speed * math.radians(4.0), rel=0.15)
    assert c.explained_lag > 0.9 > c.explained_scale


def test_grip_changing_between_passes_is_drift_not_relaxation(steady):
    """Down passes with 12 % more grip and a tread 12 °C warmer: the old hysteresis
    rule called this transient; a scale factor explains it, so it stays steady."""
    frame = steady.data.copy()
    down = _down_passes(frame)
    frame.loc[down, "fy"] *= 1.12
    frame["temp_surface"] = np.where(down, 52.0, 40.0)
    conditioned = condition(Measurement(data=frame))
    assert sweep_hysteresis(conditioned, 40) > 4 * HYSTERESIS_THRESHOLD
    dynamics = detect_dynamics(conditioned)
    c = dynamics.comparison
    assert dynamics.mode == "steady", dynamics.describe()
    assert "not by relaxation" in dynamics.reason
    assert "tread temperature (±12 °C)" in dynamics.reason
    assert c.scale == pytest.approx(1.12, abs=0.01)
    assert c.explained_scale > 0.95 and c.explained_lag < 0.6


def test_grip_rising_over_the_run_names_the_temperature_rise(steady):
    frame = steady.data.copy()
    t = frame["t"].to_numpy()
    heat = np.clip((t - 2.0) / (t[-1] - 2.0), 0.0, 1.0)
    frame["fy"] *= 1.0 + 0.15 * heat
    frame["temp_surface"] = 35.0 + 40.0 * heat
    frame["p"] += 6.0e3 * heat
    dynamics = _detect(frame)
    assert dynamics.mode == "steady", dynamics.describe()
    assert "the difference follows tread temperature (+" in dynamics.reason
    assert "pressure (+" in dynamics.reason
    assert dynamics.comparison.drift["temperature"] > 10.0


def test_a_5_hz_resample_of_a_transient_run_is_steady(transient):
    frame = transient.data.iloc[::20]
    dynamics = _detect(frame)
    assert dynamics.hysteresis > HYSTERESIS_THRESHOLD   # the lag is still in the data
    assert dynamics.mode == "steady"
    assert dynamics.resolvable is False
    assert "sample rate 5 Hz cannot resolve relaxation" in dynamics.reason


def test_100_hz_cannot_resolve_relaxation_at_100_km_h():
    """τ ≤ 0.6 m / 27.8 m/s = 22 ms, so a step below 7 ms is needed: 100 Hz is not."""
    dynamics = _detect(_run("transient", speed=100.0, rate=10.0).data)
    assert dynamics.resolvable is False and dynamics.mode == "steady"
    assert "sample rate 100 Hz cannot resolve relaxation" in dynamics.reason


def test_a_difference_that_leads_is_no_lag(transient):
    """The transient run played backwards: every pass is ahead of the steady curve."""
    frame = transient.data.iloc[::-1].reset_index(drop=True)
    frame["t"] = frame["t"].iloc[0] - frame["t"]
    dynamics = _detect(frame)
    assert dynamics.comparison.lag["alpha"] < 0
    assert dynamics.mode == "steady", dynamics.describe()
    assert "leads" in dynamics.reason


def test_a_steady_run_and_a_recorded_mode(steady):
    dynamics = _detect(steady.data)
    assert dynamics.mode == "steady"
    assert dynamics.hysteresis < HYSTERESIS_THRESHOLD
    recorded = detect_dynamics(condition(Measurement(data=steady.data,
                                                     metadata={"mode": "transient"})))
    assert (recorded.mode, recorded.source) == ("transient", "recorded")
    assert recorded.describe() == "transient (recorded in the file)"


def test_dynamics_as_plain_json(transient):
    out = json.loads(json.dumps(_detect(transient.data).as_dict()))
    assert out["mode"] == "transient" and out["reason"].startswith("transient: ")
    assert out["comparison"]["pairs"] >= 2

"""``tyrefit inspect``: temperature and pressure per sweep, dynamics, and the --plot
figure's time gaps and temperature panel."""

from __future__ import annotations

import json

import numpy as np
import pytest
from click.testing import CliRunner

import tyrefit
from tyrefit.cli.main import cli
from tyrefit.conditioning import condition
from tyrefit.io.measurements import Measurement, read_measurements, write_measurements
from tyrefit.report.inspect_plot import gap_breaks, inspect_figure
from tyrefit.resources import tyres_dir
from tyrefit.rig import find_rig, parse_programme, simulate

PROGRAMME = """
[programme]
name = "two_load_cornering"
rig = "flat_track"
mode = "steady"
[conditions]
vs = "40 km/h"
p = "1.0 p0"
gamma = "0 deg"
fz = "0.5, 1.0 Fz0"
[[runs]]
name = "cornering"
steps = ["Free roll for 2 s", "Sweep alpha from 0 deg to -12 deg at 4 deg/s",
         "Sweep alpha from -12 deg to 12 deg at 4 deg/s",
         "Sweep alpha from 12 deg to 0 deg at 4 deg/s"]
"""
#: pressure rise [Pa/s] and tread warming [°C/s] over the run
P_RATE, T_RATE = 300.0, 1.5
GAP = (5.0, 5.8)  # s: samples missing


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """A TTC file with tread (TSTI/TSTC/TSTO) and ambient temperatures, a pressure
    rising 0.3 kPa/s and a 0.8 s time gap; and the same run without temperatures."""
    tyre = tyrefit.load(tyres_dir() / "mf61_fsae_defaults.tir")
    run = simulate(tyre, find_rig("flat_track"), parse_programme(PROGRAMME), seed=4)
    data = run.data
    t = data["t"].to_numpy()
    data = data.assign(p=data["p"] + P_RATE * t)
    data = data.loc[(t < GAP[0]) | (t > GAP[1])].reset_index(drop=True)
    warm = 30.0 + T_RATE * data["t"].to_numpy()
    hot = data.assign(temp_surface=warm, ttc_tsti=warm + 3.0, ttc_tsto=warm - 3.0,
                      temp_ambient=21.0)
    folder = tmp_path_factory.mktemp("thermal")
    paths = {}
    for name, frame in (("hot", hot), ("plain", data)):
        paths[name] = folder / f"{name}.dat"
        write_measurements(paths[name], Measurement(data=frame), to="ttc")
    return paths


def _invoke(*args):
    return CliRunner().invoke(cli, [str(a) for a in args])


def test_json_carries_pressure_and_temperature_per_sweep(files):
    result = _invoke("inspect", files["hot"], "--json")
    assert result.exit_code == 0, result.output
    report = json.loads(result.stdout)
    pressure = report["thermal"]["pressure"]
    assert len(pressure) == 1 and pressure[0]["sweeps"] == 2
    # a 12 s sweep, end and start each the median of a tenth of it: 0.9 · 12 s · 0.3 kPa/s
    assert pressure[0]["drift_per_sweep"] == pytest.approx(0.9 * 12.0 * P_RATE, rel=0.15)
    assert pressure[0]["max"] - pressure[0]["min"] > 20.0 * P_RATE
    temperature = report["thermal"]["temperature"]
    t_stop = report["time"]["stop"]
    assert temperature["tread"]["min"] == pytest.approx(30.0, abs=0.1)
    assert temperature["tread"]["max"] == pytest.approx(30.0 + T_RATE * t_stop, abs=0.1)
    assert temperature["channels"]["ttc_tsti"]["max"] == pytest.approx(
        33.0 + T_RATE * t_stop, abs=0.1)
    assert temperature["channels"]["temp_ambient"]["median"] == pytest.approx(21.0)
    sweeps = temperature["sweeps"]
    assert len(sweeps) == 2 and sweeps[0]["median"] < sweeps[1]["median"]
    assert sweeps[1]["drift"] == pytest.approx(0.9 * 12.0 * T_RATE, rel=0.1)
    assert report["dynamics"]["mode"] == "steady"
    assert report["dynamics"]["reason"].startswith("steady: up/down sweeps differ by")


def test_text_shows_pressure_temperature_and_dynamics(files):
    out = _invoke("inspect", files["hot"]).stdout
    assert "dynamics  steady: up/down sweeps differ by" in out
    assert "pressure  [kPa] level " in out and "drift per sweep up to +3." in out
    assert "temperature [°C] min/median/max over the run: tread 30/" in out
    assert "temp_ambient 21/21/21" in out
    assert "per sweep (2): tread medians" in out
    listed = _invoke("inspect", files["hot"], "--segments").stdout
    assert listed.count(" °C, drift +") == 2
    plain = _invoke("inspect", files["plain"]).stdout
    assert "pressure  [kPa] level" in plain and "temperature [°C]" not in plain


def test_plot_breaks_lines_at_time_gaps_and_shows_temperatures(files, tmp_path):
    figure_path = tmp_path / "run.png"
    result = _invoke("inspect", files["hot"], "--plot", figure_path, "-q")
    assert result.exit_code == 0, result.output
    assert figure_path.stat().st_size > 0
    conditioned = condition(read_measurements(files["hot"]))
    _, arrays = inspect_figure(conditioned)
    t = arrays["t"]
    assert arrays["gaps"] == 1 and np.isnan(t).sum() == 1
    cut = int(np.flatnonzero(np.isnan(t))[0])
    assert t[cut - 1] < GAP[0] and t[cut + 1] > GAP[1]
    for name in ("fy", "p"):
        assert np.isnan(arrays[name][cut]) and arrays[name].size == t.size
    assert set(arrays["temperature"]) == {"temp_surface", "ttc_tsti", "ttc_tsto",
                                          "temp_ambient"}
    assert np.isnan(arrays["temperature"]["temp_surface"][cut])
    _, plain = inspect_figure(condition(read_measurements(files["plain"])))
    assert "temperature" not in plain and "p" in plain


def test_gap_breaks_survive_thinning():
    t = np.concatenate([np.arange(0.0, 10.0, 0.01), np.arange(10.5, 20.0, 0.01)])
    full = gap_breaks(t)
    assert full.tolist() == [999]
    thinned = gap_breaks(t, stride=50)     # every 50th sample drawn: 0.5 s apart
    assert thinned.tolist() == [19]
    assert gap_breaks(np.arange(0.0, 1.0, 0.01)).size == 0

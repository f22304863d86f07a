"""Force-moment map figures: the plotted numbers, the panels and the files written."""

from __future__ import annotations

import re
import time

import matplotlib.image as mpimg
import numpy as np
import pytest

from tests.helpers.analytic_tyre import registered
from tyrefit.errors import OutputError
from tyrefit.report.map_plots import (
    carpet,
    figure_paths,
    friction_ellipse,
    fx_kappa,
    fy_alpha,
    map_figures,
    mz_alpha,
    save_figures,
)
from tyrefit.rig import find_programme, find_rig, parse_programme, simulate

PROGRAMME = """
[programme]
name = "plots"
[conditions]
vs = "40 km/h"
gamma = "0, 2 deg"
fz = "2, 4 kN"
[[runs]]
name = "sa"
steps = ["Free roll for 0.5 s", "Sweep alpha from -8 deg to 8 deg at 16 deg/s"]
[[runs]]
name = "sr"
conditions = { gamma = "0 deg", alpha = "0, 4 deg" }
steps = ["Free roll for 0.5 s", "Sweep kappa from -0.2 to 0.2 at 0.4 /s"]
"""


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    import matplotlib.pyplot as plt

    plt.close("all")


@pytest.fixture(scope="module")
def run():
    with registered() as tyre:
        return simulate(tyre, find_rig("flat_track"), parse_programme(PROGRAMME), ideal=True)


def test_fy_alpha_panels_lines_and_numbers(run):
    fig = fy_alpha(run.data, run.metadata["steps"])
    assert set(fig.series) == {"γ = 0°", "γ = 2°"}
    lines = fig.series["γ = 0°"]
    assert set(lines) == {"Fz = 2 kN", "Fz = 4 kN"}
    x, y = lines["Fz = 4 kN"]["x"], lines["Fz = 4 kN"]["y"]
    assert x[0] == pytest.approx(-8.0) and x[-1] == pytest.approx(8.0)  # degrees
    rows = run.data[(run.data["step"] == 3)]  # gamma 0 deg, 4 kN: the second condition
    np.testing.assert_allclose(y, rows["fy"].to_numpy())
    assert y[-1] < 0 < y[0]  # ISO-W
    axes = fig.figure.axes
    assert axes[0].get_xlabel() == "slip angle α [deg]"
    assert axes[0].get_ylabel() == "lateral force Fy [N]"


def test_other_figures(run):
    steps = run.metadata["steps"]
    assert set(mz_alpha(run.data, steps).series["γ = 2°"]) == {"Fz = 2 kN", "Fz = 4 kN"}
    fx = fx_kappa(run.data, steps)
    assert set(fx.series) == {"α = 0°", "α = 4°"}
    assert fx.series["α = 0°"]["Fz = 4 kN"]["x"][[0, -1]] == pytest.approx([-0.2, 0.2])
    ellipse = friction_ellipse(run.data, steps)
    assert set(ellipse.series) == {"Fz = 2 kN", "Fz = 4 kN"}
    fy_at_4 = ellipse.series["Fz = 4 kN"]["α = 4°"]["y"]
    assert np.all(fy_at_4 < 0)
    gough = carpet(run.data, steps)
    assert set(gough.series) == {"γ = 0°", "γ = 2°"}  # one panel per held inclination
    lines = gough.series["γ = 2°"]
    assert {"Fz = 2 kN", "Fz = 4 kN"} <= set(lines)  # constant load
    assert set(lines) >= {"α = -6°", "α = 0°", "α = 6°"}  # constant slip angle
    assert len(lines["α = 2°"]["x"]) == 2  # one point per load
    at_4kn = lines["Fz = 4 kN"]
    assert np.interp(-2.0 * np.pi / 180, *_alpha_sorted(run, 4000.0, 2.0)) == pytest.approx(
        lines["α = -2°"]["x"][1])
    assert np.all(np.diff(at_4kn["x"]) <= 1e-9)  # sorted by α, so Fy falls (ISO-W)
    assert [f.name for f in map_figures(run.data, steps)] == [
        "fy_alpha", "mz_alpha", "fx_kappa", "friction_ellipse", "carpet"]


def _alpha_sorted(run, fz: float, gamma_deg: float):
    """α [rad] and Fy [N] of the slip-angle sweep at one load and inclination."""
    step = next(st["step"] for st in run.metadata["steps"] if st["channel"] == "alpha"
                and st["condition"]["fz"] == fz
                and st["condition"]["gamma"] == pytest.approx(np.radians(gamma_deg)))
    rows = run.data[run.data["step"] == step].sort_values("alpha")
    return rows["alpha"].to_numpy(), rows["fy"].to_numpy()


def test_saving_png_per_figure_and_pdf(tmp_path, run):
    figures = map_figures(run.data, run.metadata["steps"])
    written = save_figures(figures, tmp_path / "map.png")
    assert [p.name for p in written] == [f"map_{f.name}.png" for f in figures]
    assert all(p.read_bytes()[:4] == b"\x89PNG" for p in written)
    pdf = save_figures(map_figures(run.data, run.metadata["steps"]), tmp_path / "map.pdf")
    assert pdf == [tmp_path / "map.pdf"] and pdf[0].read_bytes()[:4] == b"%PDF"
    with pytest.raises(OutputError, match="exists"):
        save_figures(map_figures(run.data, run.metadata["steps"]), tmp_path / "map.pdf")
    with pytest.raises(OutputError, match=re.escape(".png, .svg, .pdf")):
        figure_paths(tmp_path / "map.jpg", ["a"])


SPEEDS = """
[programme]
name = "speeds"
[conditions]
p = "0.9, 1.1 p0"
vs = "20, 60 km/h"
gamma = "0 deg"
fz = "2, 4 kN"
[[runs]]
name = "sa"
steps = ["Free roll for 0.2 s", "Sweep alpha from -6 deg to 6 deg at 24 deg/s"]
[[runs]]
name = "again"
conditions = { p = "0.9 p0", vs = "20 km/h", fz = "2 kN" }
steps = ["Free roll for 0.2 s", "Sweep alpha from -6 deg to 6 deg at 24 deg/s"]
"""


def _drawn(ax) -> set[str]:
    return {line.get_label() for line in ax.get_lines() if not line.get_label().startswith("_")}


def test_every_pressure_and_speed_is_its_own_labelled_series():
    with registered() as tyre:
        run = simulate(tyre, find_rig("flat_track"), parse_programme(SPEEDS), ideal=True,
                       mode="steady")
    fig = fy_alpha(run.data, run.metadata["steps"])
    assert fig.encoding == {"fz": "colour", "p": "linestyle", "vs": "marker", "gamma": "panel"}
    assert fig.held == {}  # the panel names the one inclination
    (lines,) = fig.series.values()
    expected = {f"Fz = {fz} kN, p = {p} kPa, V = {v} km/h"
                for fz in (2, 4) for p in (198, 242) for v in (20, 60)}
    assert set(lines) == expected
    (ax,) = fig.figure.axes
    assert _drawn(ax) == expected
    styles = {line.get_label(): (line.get_linestyle(), line.get_marker(), line.get_color())
              for line in ax.get_lines() if line.get_label() in expected}
    assert len(set(styles.values())) == 8  # no two combinations look alike
    legend = {t.get_text() for t in ax.get_legend().get_texts()}
    assert legend == {"Fz = 2 kN", "Fz = 4 kN", "p = 198 kPa", "p = 242 kPa", "V = 20 km/h",
                      "V = 60 km/h"}
    repeated = lines["Fz = 2 kN, p = 198 kPa, V = 20 km/h"]["y"]
    assert np.isnan(repeated).sum() == 1  # two sweeps of one condition, not joined up
    once = lines["Fz = 4 kN, p = 242 kPa, V = 60 km/h"]["y"]
    assert not np.isnan(once).any() and len(repeated) == 2 * len(once) + 1


@pytest.fixture(scope="module")
def full():
    with registered() as tyre:
        return simulate(tyre, find_rig("flat_track"), find_programme("full_characterisation"),
                        ideal=True, mode="steady")


def test_full_characterisation_labels_every_held_condition(full, tmp_path):
    start = time.perf_counter()
    figures = {f.name: f for f in map_figures(full.with_set_points(), full.metadata["steps"])}
    assert list(figures) == ["fy_alpha", "mz_alpha", "fx_kappa", "friction_ellipse", "carpet"]
    loads, pressures = ("2", "4", "6"), ("187", "220", "253")
    combos = {f"Fz = {fz} kN, p = {p} kPa" for fz in loads for p in pressures}
    fy = figures["fy_alpha"]
    assert fy.held == {"vs": "V = 40 km/h"}
    assert "V = 40 km/h" in fy.figure.texts[0].get_text()  # the suptitle
    assert fy.encoding == {"fz": "colour", "p": "linestyle", "gamma": "panel"}
    assert set(fy.series) == {"γ = 0°", "γ = 2°", "γ = 4°"}
    for ax, (panel, lines) in zip(fy.figure.axes, fy.series.items(), strict=True):
        assert ax.get_title() == panel
        assert set(lines) == combos and _drawn(ax) == combos
    x = fy.series["γ = 2°"]["Fz = 6 kN, p = 253 kPa"]["x"]
    assert x[[0, -1]] == pytest.approx([0.0, 0.0], abs=1e-9)  # 0 → -12 → 12 → 0 deg
    assert x.min() == pytest.approx(-12.0) and not np.isnan(x).any()

    fx = figures["fx_kappa"]
    assert fx.encoding == {"fz": "colour", "gamma": "linestyle", "p": "marker",
                           "alpha": "panel"}
    assert len(fx.series["α = 0°"]) == 27 and len(fx.series["α = 8°"]) == 3
    assert set(fx.series["α = 8°"]) == {f"Fz = {fz} kN, γ = 0°, p = 220 kPa" for fz in loads}

    ellipse = figures["friction_ellipse"]  # only where two or more slip angles are swept
    assert ellipse.held == {"gamma": "γ = 0°", "p": "p = 220 kPa", "vs": "V = 40 km/h"}
    assert set(ellipse.series["Fz = 4 kN"]) == {f"α = {a}°" for a in (0, 2, 4, 6, 8)}

    gough = figures["carpet"]
    assert set(gough.series) == {f"γ = {g}°, p = {p} kPa" for g in (0, 2, 4) for p in pressures}
    panel = gough.series["γ = 4°, p = 187 kPa"]
    assert {f"Fz = {fz} kN" for fz in loads} <= set(panel)
    iso = panel["α = 4°"]
    assert len(iso["x"]) == 3 and np.all(np.diff(iso["x"]) < 0)  # more load, more -Fy (ISO-W)

    written = save_figures(list(figures.values()), tmp_path / "map.png")
    for path in written:
        image = mpimg.imread(path)
        assert image.ndim == 3 and image.shape[0] > 300 and image.shape[1] > 600
    assert time.perf_counter() - start < 10.0


def test_default_cornering_plots_stay_three_and_quick(tmp_path):
    with registered() as tyre:
        run = simulate(tyre, find_rig("flat_track"), find_programme("cornering"), ideal=True)
    start = time.perf_counter()
    figures = map_figures(run.with_set_points(), run.metadata["steps"])
    assert [f.name for f in figures] == ["fy_alpha", "mz_alpha", "carpet"]
    assert all(f.held == {"p": "p = 220 kPa", "vs": "V = 40 km/h"} for f in figures)
    assert len(save_figures(figures, tmp_path / "map.png")) == 3
    assert time.perf_counter() - start < 5.0

"""Report views: clustering of held conditions, panel labels, curve grids."""

from __future__ import annotations

import numpy as np
import pandas as pd

from tyrefit.report.views import (
    VIEWS,
    clusters,
    condition_label,
    curve_grid,
    envelope_panels,
    panels,
    thinned,
)


def _frame() -> pd.DataFrame:
    """Two loads × two cambers of slip-angle sweeps, one segment each, with noise."""
    rng = np.random.default_rng(0)
    parts, segment = [], 0
    for fz in (3000.0, 6000.0):
        for gamma in (0.0, np.radians(2.0)):
            alpha = np.radians(np.linspace(-8, 8, 17))
            parts.append(pd.DataFrame({
                "fz": fz + rng.normal(0, 2, alpha.size), "alpha": alpha,
                "kappa": np.zeros(alpha.size), "gamma": np.full(alpha.size, gamma),
                "vx": np.full(alpha.size, 16.0), "p": np.full(alpha.size, 2.2e5),
                "fy": -fz * np.tanh(8 * alpha), "segment": segment,
                "segment_class": "alpha_sweep"}))
            segment += 1
    return pd.concat(parts, ignore_index=True)


def test_clusters_split_at_gaps_larger_than_the_tolerance():
    ids = clusters(np.array([5.0, 1.0, 1.2, 9.0, 5.1]), 0.5)
    assert ids.tolist() == [1, 0, 0, 2, 1]
    assert clusters(np.array([]), 1.0).size == 0


def test_labels_name_every_held_condition_in_display_units():
    label = condition_label({"fz": 4000.0, "gamma": np.radians(1.5), "p": 2.2e5, "vx": 40 / 3.6})
    assert label == "Fz = 4 kN · γ = 1.5° · p = 2.2 bar · V = 40 km/h"
    assert condition_label({"gamma": 1e-5}) == "γ = 0°"


def test_one_panel_per_load_and_camber_with_a_grid_at_the_median():
    found = panels(_frame(), VIEWS["fy"])
    assert [p.label for p in found] == [
        "Fz = 3 kN · γ = 0° · p = 2.2 bar · V = 57.6 km/h",
        "Fz = 3 kN · γ = 2° · p = 2.2 bar · V = 57.6 km/h",
        "Fz = 6 kN · γ = 0° · p = 2.2 bar · V = 57.6 km/h",
        "Fz = 6 kN · γ = 2° · p = 2.2 bar · V = 57.6 km/h"]
    grid = found[1].lines[0].grid
    rows = found[1].lines[0].rows
    assert len(grid) == 101 and np.isclose(grid["alpha"].iloc[-1], np.radians(8.0))
    assert np.allclose(grid["fz"], rows["fz"].median()) and "omega" not in grid
    assert panels(_frame(), VIEWS["fx"]) == []


def test_curve_grid_keeps_every_input_the_rows_hold():
    rows = pd.DataFrame({"kappa": [-0.1, 0.0, 0.2], "alpha": [0.01, 0.02, 0.03],
                         "omega": [1.0, 2.0, 3.0], "fx": [1.0, 2.0, 3.0]})
    grid = curve_grid(rows, "kappa", points=5)
    assert list(grid.columns) == ["kappa", "alpha"]
    assert np.allclose(grid["kappa"], np.linspace(-0.1, 0.2, 5)) and np.all(grid["alpha"] == 0.02)


def test_thinning_keeps_the_ends_and_says_what_it_left_out():
    kept, left = thinned(list(range(10)), 4)
    assert kept == [0, 3, 6, 9] and left == [1, 2, 4, 5, 7, 8]


def test_envelopes_need_combined_slip():
    assert envelope_panels(_frame().assign(fx=0.0)) == []


def _fsae_sweeps(loads, medians, levels=True) -> pd.DataFrame:
    """Slip-angle sweeps, one segment per load: drifting rows around ``medians`` [N]; with
    ``levels`` the conditioning's held level of each segment (``loads``) as a column."""
    rng = np.random.default_rng(1)
    parts = []
    for segment, (level, median) in enumerate(zip(loads, medians, strict=True)):
        alpha = np.radians(np.linspace(-10, 10, 21))
        fz = median * (1 - 0.05 * (alpha / alpha.max()) ** 2) + rng.normal(0, 3, alpha.size)
        part = pd.DataFrame({"fz": fz, "alpha": alpha, "kappa": 0.0, "gamma": 0.0,
                             "fy": -fz * np.tanh(8 * alpha), "segment": segment,
                             "segment_class": "alpha_sweep"})
        if levels:
            part = part.assign(fz_level=level, gamma_level=0.0, p_level=np.nan,
                               vx_level=np.nan)
        parts.append(part)
    return pd.concat(parts, ignore_index=True)


def test_panels_follow_the_held_levels_676_893_1118_n_are_three():
    loads = (676.0, 893.0, 1118.0, 893.0)
    found = panels(_fsae_sweeps(loads, loads), VIEWS["fy"])
    assert [p.condition["fz"] for p in found] == [676.0, 893.0, 1118.0]
    assert [p.rows["segment"].nunique() for p in found] == [1, 2, 1]
    assert found[1].label == "Fz = 0.893 kN · γ = 0°"


def test_drift_does_not_split_a_held_level_and_frames_without_levels_fall_back():
    loads, medians = (1000.0, 1000.0, 1500.0), (950.0, 1065.0, 1490.0)
    held = panels(_fsae_sweeps(loads, medians), VIEWS["fy"])
    assert [p.condition["fz"] for p in held] == [1000.0, 1500.0]
    loose = panels(_fsae_sweeps(loads, medians, levels=False), VIEWS["fy"])
    assert len(loose) == 3                       # medians 115 N apart: two conditions
    assert len(panels(_fsae_sweeps((676.0, 893.0, 1118.0), (676.0, 893.0, 1118.0),
                                   levels=False), VIEWS["fy"])) == 3

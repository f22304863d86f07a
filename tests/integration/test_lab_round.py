"""The whole chain on a raw-looking lab run of a known tyre (issue 11's acceptance): the
lab-realism rig runs the consortium round, the file is read back as a lab would send it,
conditioned and fitted, and everything is compared with the rig's ground truth."""

from __future__ import annotations

import numpy as np
import pytest

from tyrefit.conditioning import condition
from tyrefit.fit.session import fit_files
from tyrefit.io.measurements import read_measurements, write_measurements
from tyrefit.resources import tyres_dir
from tyrefit.rig import find_programme, find_rig, simulate
from tyrefit.tyre import load
from tyrefit.validation.closed_loop import held_out_errors


@pytest.fixture(scope="module")
def lab_round(tmp_path_factory):
    tyre = load(tyres_dir() / "mf61_fsae_defaults.tir")
    rig = find_rig("flat_track", ["measurement.realism=lab", "measurement.sample_rate=50"])
    run = simulate(tyre, rig, find_programme("consortium_round"), seed=11)
    path = write_measurements(tmp_path_factory.mktemp("lab") / "round.dat",
                              run.to_measurement(), to="ttc")
    return tyre, run, path


def _phases(run, t: np.ndarray) -> np.ndarray:
    """The true phase of each conditioned row (matched by time)."""
    truth_t = run.truth["t"].to_numpy()
    i = np.clip(np.searchsorted(truth_t, t), 1, truth_t.size - 1)
    nearer = np.where(np.abs(truth_t[i - 1] - t) < np.abs(truth_t[i] - t), i - 1, i)
    return run.truth["phase"].to_numpy()[nearer]


def test_conditioning_keeps_the_measurement_and_drops_conditioning_and_the_cold_sweep(
        lab_round):
    _, run, path = lab_round
    conditioned = condition(read_measurements(path), include_dropped=True)
    kept = conditioned.segments.set_index("id")["kept"].reindex(
        conditioned.data["segment"]).to_numpy()
    phase = _phases(run, conditioned.data["t"].to_numpy())
    share = {p: float(kept[phase == p].mean()) for p in np.unique(phase)}
    assert share["measurement"] >= 0.95
    assert share["conditioning"] <= 0.05 and share["cold_sweep"] <= 0.05
    assert share["spring_rate"] >= 0.95
    reasons = " ".join(conditioned.segments["reason"])
    assert "fast repeated alpha sweeps" in reasons and "cold tyre" in reasons
    assert "measured again warm" in reasons
    vertical = conditioned.vertical
    true_stiffness = run.metadata["realism"]["vertical_stiffness"]
    assert vertical is not None
    assert abs(vertical.stiffness / true_stiffness - 1) < 0.03
    assert abs(vertical.free_radius - 0.26) < 1e-3


def test_an_mf61_fit_needs_no_free_radius_and_predicts_held_out_conditions(lab_round):
    tyre, _, path = lab_round
    result = fit_files(path, model="mf61")
    fitted = result.tyre()
    assert abs(fitted.params["UNLOADED_RADIUS"] - 0.26) < 1e-3   # from the ramps
    errors = held_out_errors(tyre, fitted, pressure=fitted.params["NOMPRES"])
    assert max(errors.values()) < 2.0, errors

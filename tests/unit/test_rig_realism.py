"""Lab realism on the virtual rig (``measurement.realism``): each effect on and off, its
size, its ground truth, and the run without realism left as it was."""

from __future__ import annotations

import math

import numpy as np
import pytest

import tyrefit
from tyrefit.errors import ConfigError
from tyrefit.io.measurements import read_measurements, write_measurements
from tyrefit.resources import tyres_dir
from tyrefit.rig import find_programme, find_rig, parse_programme, parse_rig, simulate
from tyrefit.rig.realism import Realism, gap_mask, grip_scale, inflation_pressure

RATE = 50.0
SEED = 5


@pytest.fixture(scope="module")
def tyre():
    return tyrefit.load(tyres_dir() / "mf61_fsae_defaults.tir")


@pytest.fixture(scope="module")
def programme():
    return find_programme("consortium_round")


def _run(tyre, programme, *sets, ideal=False, seed=SEED):
    rig = find_rig("flat_track", [f"measurement.sample_rate={RATE:g}", *sets])
    return simulate(tyre, rig, programme, seed=seed, ideal=ideal)


def _only(*effects: str) -> list[str]:
    """--set items that switch on only ``effects``."""
    return ["measurement.realism.preset=off",
            *(f"measurement.realism.{e}=true" for e in effects)]


@pytest.fixture(scope="module")
def lab(tyre, programme):
    return _run(tyre, programme, "measurement.realism=lab")


@pytest.fixture(scope="module")
def ideal_off(tyre, programme):
    """The run without realism, perfect sensors."""
    return _run(tyre, programme, ideal=True)


@pytest.fixture(scope="module")
def offset_only(tyre, programme):
    return _run(tyre, programme, *_only("offset"), ideal=True)


# --------------------------------------------------------------------------------------
# settings
# --------------------------------------------------------------------------------------
def test_preset_and_overrides_in_any_order():
    plain = find_rig("flat_track", ["measurement.realism=lab"]).measurement.realism
    assert plain == Realism()
    for items in (["measurement.realism=lab", "measurement.realism.ripple=false",
                   "measurement.realism.fx_offset=-420 N"],
                  ["measurement.realism.ripple=false", "measurement.realism.fx_offset=-420 N",
                   "measurement.realism=lab"]):
        realism = find_rig("flat_track", items).measurement.realism
        assert realism.ripple is False and realism.fx_offset == -420.0
        assert realism.lag and realism.gaps
    assert find_rig("flat_track", ["measurement.realism=off"]).measurement.realism is None
    assert find_rig("flat_track").measurement.realism is None
    only = find_rig("flat_track", _only("gaps")).measurement.realism
    assert only.gaps and not (only.ripple or only.temperature or only.lab_columns)


def test_realism_table_in_a_rig_file():
    rig = parse_rig('[rig]\nname = "t"\n[measurement]\nsample_rate = "50 Hz"\n'
                    '[measurement.realism]\nripple = false\nlag_time = "0.3 s"\n'
                    'ambient = "20 degC"\ngap_count = 41\n', source="t.toml")
    realism = rig.measurement.realism
    assert (realism.ripple, realism.lag_time, realism.ambient, realism.gap_count) == (
        False, 0.3, 20.0, 41)
    assert rig.describe()["realism"]["gap_count"] == 41


@pytest.mark.parametrize(("item", "message"), [
    ("measurement.realism=labb", "did you mean 'lab'"),
    ("measurement.realism.ripel=false", "did you mean 'ripple'"),
    ("measurement.realism.ripple=maybe", "expected true or false"),
    ("measurement.realism.lag_time=0.2 N", "cannot read"),
    ("measurement.realism.lag_time=-1", "must be positive"),
    ("measurement.realism.gap_count=2.5", "whole number"),
    ("measurement.realism.ripple.fx=3", "expected a key like"),
])
def test_bad_realism_settings(item, message):
    with pytest.raises(ConfigError, match=message):
        find_rig("flat_track", [item])


def test_bad_realism_in_a_file_names_the_line():
    text = '[rig]\nname = "t"\n[measurement]\nrealism = { ripple = 1 }\n'
    with pytest.raises(ConfigError, match="realism: ripple: expected true") as caught:
        parse_rig(text, source="t.toml")
    assert caught.value.line == 4


def test_gaps_that_cannot_fit_are_an_error(tyre):
    short = parse_programme('steps = ["Free roll for 4 s"]\n[programme]\nname = "s"\n')
    with pytest.raises(ConfigError, match="do not fit"):
        simulate(tyre, find_rig("flat_track", ["measurement.realism=lab"]), short)


# --------------------------------------------------------------------------------------
# off: the run as it was; same seed, same run
# --------------------------------------------------------------------------------------
def test_realism_off_leaves_the_run_unchanged(tyre):
    programme = find_programme("sample_round")
    plain = simulate(tyre, find_rig("flat_track"), programme, seed=3)
    off = simulate(tyre, find_rig("flat_track", ["measurement.realism=off"]), programme,
                   seed=3)
    assert plain.data.equals(off.data) and plain.truth.equals(off.truth)
    assert "realism" not in off.metadata and "realism" not in off.metadata["rig_settings"]


def test_same_seed_same_run_other_seed_other_run(tyre, programme, lab):
    again = _run(tyre, programme, "measurement.realism=lab")
    assert again.data.equals(lab.data)
    other = _run(tyre, programme, "measurement.realism=lab", seed=SEED + 1)
    assert len(other.data) != len(lab.data) or not other.data.equals(lab.data)


# --------------------------------------------------------------------------------------
# the effects
# --------------------------------------------------------------------------------------
def test_ripple_at_the_wheel_spin_frequency(tyre, programme, ideal_off, offset_only):
    on = _run(tyre, programme, *_only("ripple"), ideal=True)
    off = ideal_off
    assert len(on.data) == len(off.data)  # no gaps: rows line up
    block = (on.truth["phase"] == "measurement").to_numpy() & (
        np.abs(on.truth["fz_set"] - 900.0) < 1.0).to_numpy()
    first = np.flatnonzero(block)[:512]  # one cornering sweep, contiguous
    assert np.all(np.diff(first) == 1)
    spin = float(on.truth["omega"].to_numpy()[first].mean()) / (2 * math.pi)
    realism = Realism()
    for ch in ("fz", "mx", "mz"):
        extra = (on.data[ch] - off.data[ch]).to_numpy()[first]
        spectrum = np.abs(np.fft.rfft(extra * np.hanning(extra.size)))
        freq = np.fft.rfftfreq(extra.size, 1.0 / RATE)
        peak = freq[np.argmax(spectrum)]
        assert abs(peak - spin) <= RATE / extra.size, (ch, peak, spin)
        near = np.abs(freq - 2 * spin) <= 2.5 * RATE / extra.size
        second = spectrum[near].max()
        assert second / spectrum.max() == pytest.approx(realism.ripple_harmonic, rel=0.2)
        amplitude = getattr(realism, f"ripple_{ch}")
        rms = amplitude * math.sqrt((1 + realism.ripple_harmonic ** 2) / 2)
        assert np.std(extra) == pytest.approx(rms, rel=0.1), ch
    # no ripple: nothing added
    assert np.array_equal(offset_only.data["mz"], off.data["mz"])


def test_tread_heats_and_the_pressure_follows(tyre, programme, lab):
    truth, data = lab.truth, lab.data
    tread = truth["tread_temperature"].to_numpy()
    assert tread[0] == pytest.approx(30.0, abs=0.5)
    conditioning = (truth["phase"] == "conditioning").to_numpy()
    assert 60.0 <= tread[conditioning].max() <= 85.0  # warm-up: ~30 -> 70-80 degC
    assert 90.0 <= tread.max() <= 110.0               # over the run: up to ~100 degC
    assert np.std(data["temp_surface"] - tread) == pytest.approx(0.3, rel=0.2)
    # the gas law at the held pressure, seen by the tyre (truth p is the model input)
    p = truth["p"].to_numpy()
    assert np.allclose(p, inflation_pressure(Realism(), truth["p_set"].to_numpy(), tread))
    assert p.min() >= 84e3 and 92e3 <= p.max() <= 96e3  # 85 kPa held: +7-10 kPa
    assert np.corrcoef(data["p"], tread)[0, 1] > 0.95
    # switched off: no temperature channels, the set pressure
    cool = _run(tyre, programme, "measurement.realism=lab",
                "measurement.realism.temperature=false")
    assert "temp_surface" not in cool.data and np.all(cool.truth["p"] == 85e3)
    assert np.all(cool.truth["friction_scale"] == 1.0)
    flat = _run(tyre, programme, "measurement.realism=lab",
                "measurement.realism.pressure=false")
    assert np.all(flat.truth["p"] == 85e3) and "temp_surface" in flat.data


def test_cold_first_sweep_has_lower_grip(tyre, programme, lab):
    warm = _run(tyre, programme, "measurement.realism=lab",
                "measurement.realism.cold_sweep=false")
    cold = (lab.truth["phase"] == "cold_sweep").to_numpy()
    assert cold.sum() > 200 and "cold_sweep" not in set(warm.truth["phase"])
    assert lab.truth["tread_temperature"][cold].max() < 45.0
    at = np.argmax(np.abs(lab.truth["fy"].to_numpy()) * cold)
    expected = (lab.truth["friction_scale"].to_numpy()[at]
                / warm.truth["friction_scale"].to_numpy()[at])
    assert 0.93 < expected < 0.98  # a few per cent
    for frame, tolerance in ((lambda r: r.truth, 0.003), (lambda r: r.data, 0.02)):
        peak_cold = np.abs(frame(lab)["fy"].to_numpy()[cold]).max()
        peak_warm = np.abs(frame(warm)["fy"].to_numpy()[cold]).max()
        assert peak_cold / peak_warm == pytest.approx(expected, abs=tolerance)
    # the friction law itself
    assert grip_scale(Realism(), np.array([85.0, 35.0]))[1] == pytest.approx(0.95)


def test_load_lag_on_the_spring_rate_ramps(tyre, programme):
    run = _run(tyre, programme, *_only("lag"), ideal=True)
    truth = run.truth
    ramp = (truth["phase"] == "spring_rate").to_numpy()
    rising = ramp & (np.gradient(truth["fz_set"].to_numpy()) > 0)
    middle = rising & (truth["fz_set"] > 600).to_numpy() & (truth["fz_set"] < 1200).to_numpy()
    behind = (truth["fz_set"] - truth["fz"]).to_numpy()[middle]
    assert np.median(behind) == pytest.approx(400.0 * 0.2, rel=0.05)  # rate x lag time
    held = (truth["phase"] == "measurement").to_numpy()
    assert np.allclose(truth["fz"][held], truth["fz_set"][held], rtol=1e-3)


def test_load_drift_a_few_per_cent_more_at_high_slip(tyre, programme):
    run = _run(tyre, programme, *_only("drift"), ideal=True)
    rel = (run.truth["fz"] / run.truth["fz_set"] - 1.0).to_numpy()
    assert 0.03 < np.abs(rel).max() < 0.05  # a few per cent
    slow = _run(tyre, programme, *_only("drift"), "measurement.realism.drift_slip=0",
                ideal=True)
    wander = (slow.truth["fz"] / slow.truth["fz_set"] - 1.0).to_numpy()
    assert 0.01 < np.abs(wander).max() <= 0.015
    slip = _run(tyre, programme, *_only("drift"), "measurement.realism.drift_size=0",
                ideal=True)
    truth = slip.truth
    extra = (truth["fz"] / truth["fz_set"] - 1.0).to_numpy()
    alpha = np.abs(truth["alpha_set"].to_numpy())
    at_rest = (alpha < 1e-9) & (np.abs(truth["kappa"]) < 1e-3).to_numpy()
    assert np.abs(extra[at_rest]).max() < 1e-4
    assert extra[alpha > math.radians(11.99)].min() == pytest.approx(0.03, rel=0.01)
    # the tyre runs at the load the rig reached
    assert np.allclose(truth["fz"], slip.data["fz"])


def test_gaps_and_repeated_stamps(lab, tyre, programme):
    t = lab.data["t"].to_numpy()
    steps = np.diff(t)
    gaps = steps[steps > 2.5 / RATE]  # (a repeated stamp makes a double step)
    assert len(gaps) == Realism().gap_count == lab.metadata["realism"]["gaps"]
    assert gaps.min() >= 0.1 and gaps.max() <= 2.0 + 2.0 / RATE
    assert np.count_nonzero(steps == 0) == Realism().repeat_count
    assert np.all(steps >= 0)
    clean = _run(tyre, programme, "measurement.realism=lab", "measurement.realism.gaps=false",
                 "measurement.realism.repeats=false")
    assert np.allclose(np.diff(clean.data["t"]), 1.0 / RATE)
    keep = gap_mask(Realism(gap_count=40), 20000, RATE, seed=1)
    assert np.count_nonzero(np.diff(np.flatnonzero(keep)) > 1) == 40


def test_fx_offset(tyre, programme, ideal_off, offset_only):
    large = _run(tyre, programme, *_only("offset"), "measurement.realism.fx_offset=-420 N",
                 ideal=True)
    assert np.allclose(offset_only.data["fx"] - ideal_off.data["fx"], -40.0)
    assert np.allclose(large.data["fx"] - ideal_off.data["fx"], -420.0)
    assert np.array_equal(offset_only.data["fy"], ideal_off.data["fy"])


def test_spring_rate_ramps_give_the_vertical_stiffness(lab, tyre):
    ramp = (lab.truth["phase"] == "spring_rate").to_numpy()
    slope, intercept = np.polyfit(lab.data["rl"][ramp], lab.data["fz"][ramp], 1)
    stiffness, free_radius = -slope, -intercept / slope
    own = lab.metadata["realism"]["vertical_stiffness"]
    assert stiffness == pytest.approx(own, rel=0.03)
    # the tyre's own: the model at the true ramp loads and pressures, zero slip
    rl = tyre.evaluate(fz=lab.truth["fz"][ramp].to_numpy(), p=lab.truth["p"][ramp].to_numpy(),
                       vx=lab.truth["vx"][ramp].to_numpy()).rl
    model = -np.polyfit(rl, lab.truth["fz"][ramp], 1)[0]
    assert stiffness == pytest.approx(model, rel=0.03)
    assert free_radius == pytest.approx(tyre.params["UNLOADED_RADIUS"], abs=1e-3)


def test_phases_are_truth_only(lab, tmp_path):
    truth, data = lab.truth, lab.data
    assert len(truth) == len(data)
    assert np.count_nonzero(truth["t"].to_numpy() != data["t"].to_numpy()) == 5
    counts = lab.metadata["realism"]["phase_samples"]
    assert counts["conditioning"] > 1500 and counts["spring_rate"] > 600
    assert sum(counts.values()) == len(truth)
    for column in ("phase", "step", "fz_set", "alpha_set", "p_set"):
        assert column not in data
    path = write_measurements(tmp_path / "lab.dat", lab.to_measurement(), to="ttc")
    header = path.read_text().splitlines()[1].split("\t")
    assert {"TSTC", "TSTI", "TSTO", "AMBTMP", "RST"} <= set(header)
    assert not {"STEP", "PHASE", "FZ_SET"} & set(header)
    back = read_measurements(path)
    assert back.data["fz"].median() > 0  # SAE file, read back into ISO-W
    assert lab.with_set_points()["step"].equals(truth["step"])


def test_grip_needs_the_temperature(tyre, programme):
    run = _run(tyre, programme, *_only("grip"), ideal=True)
    assert np.all(run.truth["friction_scale"] == 1.0)
    assert "temp_surface" not in run.data

"""Programme parsing: shorthand and typed steps, conditions, runs, errors, bundled files."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tyrefit.errors import ConfigError
from tyrefit.rig import find_programme, programme_names
from tyrefit.rig.programme import (
    FreeRoll,
    Hold,
    Oscillate,
    StepTo,
    Sweep,
    WarmUp,
    parse_programme,
    parse_step,
    parse_values,
)
from tyrefit.rig.quantity import parse_quantity, parse_rate
from tyrefit.rig.schedule import build_schedule

DEG = math.pi / 180.0
NOMINAL = {"fz": 4000.0, "p": 2.2e5, "vs": 16.7}


def test_sweep_shorthand_in_si():
    step = parse_step("Sweep alpha from -12 deg to 12 deg at 2 deg/s")
    assert isinstance(step, Sweep)
    assert step.channel == "alpha"
    assert step.start.si == pytest.approx(-12 * DEG)
    assert step.stop.si == pytest.approx(12 * DEG)
    assert step.rate.si == pytest.approx(2 * DEG)
    assert step.duration(NOMINAL) == pytest.approx(12.0)
    assert not step.back


def test_sweep_and_back_with_held_values():
    step = parse_step("sweep kappa from -0.2 to 0.2 and back at 0.05 /s with alpha 4 deg, "
                      "gamma 2 deg")
    assert step.back
    assert step.duration(NOMINAL) == pytest.approx(16.0)
    held = step.held()
    assert held["alpha"].si == pytest.approx(4 * DEG)
    assert held["gamma"].si == pytest.approx(2 * DEG)


def test_typed_form_equals_shorthand():
    typed = parse_step({"type": "sweep", "channel": "alpha", "from": "-12 deg",
                        "to": "12 deg", "rate": "2 deg/s", "back": True,
                        "with": {"kappa": 0.05}})
    text = parse_step("Sweep alpha from -12 deg to 12 deg and back at 2 deg/s with kappa 0.05")
    assert typed == text


@pytest.mark.parametrize(("text", "cls", "duration"), [
    ("Hold for 5 s with alpha 4 deg", Hold, 5.0),
    ("Warm up for 10 min", WarmUp, 600.0),
    ("Free roll for 5 s", FreeRoll, 5.0),
    ("Free-rolling calibration for 3 s", FreeRoll, 3.0),
    ("Step alpha to 2 deg for 3 s", StepTo, 3.0),
    ("Step fz to 6 kN for 2 s", StepTo, 2.0),
    ("Oscillate alpha by 1 deg at 2 Hz for 5 s", Oscillate, 5.0),
])
def test_step_kinds(text, cls, duration):
    step = parse_step(text)
    assert isinstance(step, cls)
    assert step.duration(NOMINAL) == pytest.approx(duration)


def test_warm_up_at_speed_is_a_held_speed():
    step = parse_step("Warm up for 10 min at 60 km/h")
    assert step.held()["vs"].si == pytest.approx(60 / 3.6)
    assert str(step) == "Warm up for 10 min with vs 60 km/h"


def test_relative_load_resolves_against_the_tyre():
    step = parse_step("Sweep fz from 0.25 Fz0 to 1.5 Fz0 at 1 kN/s")
    assert step.start.relative_to == "fz"
    assert step.start.resolve(NOMINAL) == pytest.approx(1000.0)
    assert step.duration(NOMINAL) == pytest.approx(5.0)


def test_rates_and_quantities():
    assert parse_rate("10 km/h/s", "speed").si == pytest.approx(10 / 3.6)
    assert parse_rate("0.05 /s", "dimensionless").si == pytest.approx(0.05)
    assert parse_rate("1 deg/min", "angle").si == pytest.approx(DEG / 60)
    assert parse_quantity("2.2 bar", "pressure").si == pytest.approx(2.2e5)
    assert parse_quantity(4000, "force").si == 4000.0
    with pytest.raises(ConfigError, match="'4 deg'"):
        parse_quantity("4 kN", "angle")
    with pytest.raises(ConfigError):
        parse_quantity("0.5 Fz0", "angle")


def test_condition_values():
    fz = parse_values("0.25, 0.5, 1.0 Fz0", "fz")
    assert [q.resolve(NOMINAL) for q in fz] == [1000.0, 2000.0, 4000.0]
    alpha = parse_values("-12:12:4 deg", "alpha")
    np.testing.assert_allclose([q.si for q in alpha], np.radians([-12, -8, -4, 0, 4, 8, 12]))
    mixed = parse_values(["4 kN", "0.5 Fz0", 3000], "fz")
    assert [q.resolve(NOMINAL) for q in mixed] == [4000.0, 2000.0, 3000.0]


@pytest.mark.parametrize(("text", "message"), [
    ("Swep alpha from 0 to 1 deg at 1 deg/s", "cannot read step"),
    ("Sweep alpah from -12 deg to 12 deg at 2 deg/s", "did you mean 'alpha'"),
    ("Sweep alpha from -12 deg to 12 deg at 0 deg/s", "must be positive"),
    ("Sweep alpha from 2 deg to 2 deg at 1 deg/s", "to itself"),
    ("Sweep alpha from -12 deg to 12 deg at 2 N/s", "'2 deg/s'"),
    ("Hold for 5 s with kappa 0.1, torque 10 N*m", "both 'kappa' and 'torque'"),
    ("Free roll for 5 s with kappa 0.1", "cannot hold 'kappa'"),
    ("Hold for -1 s", "must be positive"),
])
def test_step_errors_quote_examples(text, message):
    with pytest.raises(ConfigError, match=message):
        parse_step(text)


def test_unreadable_step_lists_valid_examples():
    with pytest.raises(ConfigError) as info:
        parse_step("Spin the wheel")
    assert "Sweep alpha from -12 deg to 12 deg at 2 deg/s" in str(info.value)


def test_typed_step_unknown_key_did_you_mean():
    with pytest.raises(ConfigError, match="did you mean 'channel'"):
        parse_step({"type": "sweep", "chanel": "alpha", "from": 0, "to": 1, "rate": 1})
    with pytest.raises(ConfigError, match="did you mean 'sweep'"):
        parse_step({"type": "swep"})


PROGRAMME = """
[programme]
name = "demo"
rig = "flat_track"

[conditions]
vs = "40 km/h"
gamma = "0, 2 deg"
fz = "2, 4, 6 kN"

[[runs]]
name = "sa"
steps = ["Free roll for 1 s", "Sweep alpha from -4 deg to 4 deg at 4 deg/s"]

[[runs]]
name = "sr"
conditions = { gamma = "0 deg", alpha = "2 deg" }
steps = [{ type = "sweep", channel = "kappa", from = -0.1, to = 0.1, rate = "0.1 /s" }]
"""


def test_programme_matrix_and_runs():
    prog = parse_programme(PROGRAMME, source="demo.toml")
    assert [r.name for r in prog.runs] == ["sa", "sr"]
    sa, sr = prog.runs
    assert sa.n_conditions == 6
    first, last = sa.matrix()[0], sa.matrix()[-1]
    assert first["gamma"].si == 0.0 and first["fz"].si == 2000.0
    assert last["gamma"].si == pytest.approx(2 * DEG) and last["fz"].si == 6000.0
    assert first["p"].unit == "p0"  # default: the tyre's nominal pressure
    assert sr.n_conditions == 3
    assert sr.matrix()[0]["alpha"].si == pytest.approx(2 * DEG)
    assert prog.duration(NOMINAL) == pytest.approx(6 * 3.0 + 3 * 2.0)


def test_schedule_expansion():
    prog = parse_programme(PROGRAMME)
    schedule = build_schedule(prog, 10.0, NOMINAL)
    # sa: 6 x (10 free-roll + 21 sweep samples); sr: 3 x 21
    assert len(schedule) == 6 * 31 + 3 * 21
    np.testing.assert_allclose(np.diff(schedule.t), 0.1)
    alpha = schedule.channels["alpha"]
    seg = schedule.steps[1]
    assert seg.text == "Sweep alpha from -4 deg to 4 deg at 4 deg/s"
    np.testing.assert_allclose(alpha[seg.start:seg.start + seg.length],
                               np.radians(np.linspace(-4, 4, 21)))
    assert np.all(schedule.channels["torque"][:10] == 0.0)  # free rolling: torque 0
    assert np.all(np.isnan(schedule.channels["kappa"][:10]))
    tail = slice(6 * 31, None)
    np.testing.assert_allclose(schedule.channels["kappa"][tail][:21], np.linspace(-0.1, 0.1, 21))
    assert np.all(np.isnan(schedule.channels["torque"][tail]))
    assert schedule.calibrating.sum() == 6 * 10
    assert len(schedule.blocks) == 9


@pytest.mark.parametrize(("edit", "message"), [
    (("[[runs]]", "[[runz]]"), "did you mean 'runs'"),
    (('vs = "40 km/h"', 'vss = "40 km/h"'), "did you mean 'vs'"),
    (('rig = "flat_track"', 'rgi = "flat_track"'), "did you mean 'rig'"),
    (('vs = "40 km/h"', 'vs = "0 km/h"'), "surface speed must be positive"),
])
def test_programme_errors(edit, message):
    text = PROGRAMME.replace(*edit)
    with pytest.raises(ConfigError, match=message) as info:
        build_schedule(parse_programme(text, source="demo.toml"), 10.0, NOMINAL)
    assert "demo.toml" in str(info.value) or "run 'sa'" in str(info.value)


def test_unknown_key_error_names_the_line():
    text = PROGRAMME.replace('gamma = "0, 2 deg"', 'gama = "0, 2 deg"')
    with pytest.raises(ConfigError) as info:
        parse_programme(text, source="demo.toml")
    assert "demo.toml:8" in str(info.value)
    assert "did you mean 'gamma'" in str(info.value)


def test_every_bundled_programme_parses_and_expands():
    names = programme_names()
    for required in ("cornering", "drive_brake", "combined", "camber", "load_sensitivity",
                     "pressure", "rolling_resistance", "consortium_cornering",
                     "consortium_drive_brake", "full_characterisation"):
        assert required in names
    for name in names:
        prog = find_programme(name)
        schedule = build_schedule(prog, 20.0, NOMINAL)
        assert len(schedule) > 0
        for step in (s for r in prog.runs for s in r.steps):
            assert parse_step(str(step)) == step


def test_full_characterisation_feeds_every_stage():
    prog = find_programme("full_characterisation")
    schedule = build_schedule(prog, 10.0, NOMINAL)
    kinds = {(s.kind, s.channel) for s in schedule.steps}
    for needed in (("sweep", "fz"), ("free_roll", None), ("sweep", "kappa"),
                   ("sweep", "alpha"), ("step", "alpha"), ("step", "kappa"),
                   ("oscillate", "alpha")):
        assert needed in kinds
    combined_alphas = {round(s.values["alpha"] / DEG, 6) for s in schedule.steps
                       if s.run == "combined"}
    assert combined_alphas == {2.0, 4.0, 6.0, 8.0}
    speeds = {round(s.values["vs"] * 3.6) for s in schedule.steps if s.run == "free_rolling"}
    assert len(speeds) >= 3
    pressures = {s.values["p"] for s in schedule.steps if s.run == "fy0_mz0"}
    assert len(pressures) == 3
    cambers = {s.values["gamma"] for s in schedule.steps if s.run == "fy0_mz0"}
    assert len(cambers) == 3

"""Rig settings that would make NaN or absurd maps, or allocate gigabytes, are refused
with one line naming the key."""

from __future__ import annotations

import pytest

from tyrefit.errors import ConfigError
from tyrefit.rig import find_programme, find_rig, simulate
from tyrefit.rig.schedule import MAX_SAMPLES, build_schedule
from tyrefit.tyre import load


@pytest.mark.parametrize(("setting", "message"), [
    ("drum.radius=0.1 mm", "not a plausible length"),
    ("surface.friction_scale=1e308", "at most 5"),
    ("surface.friction_scale=0", "must be positive"),
    ("measurement.offset.fx=1e308 N", "not a plausible force"),
    ("measurement.noise.mz=1e9 N*m", "not a plausible moment"),
    ("measurement.crosstalk.fx.fz=1e308", "at most 1"),
    ("measurement.sample_rate=1e9", "not a plausible frequency"),
])
def test_implausible_settings_are_refused(setting, message):
    with pytest.raises(ConfigError, match=message) as err:
        find_rig("drum", [setting])
    assert setting.split("=")[0].split(".")[0] in str(err.value)


def test_a_run_too_long_to_hold_is_refused_before_allocating():
    tyre = load("mf61")
    programme = find_programme("full_characterisation")
    with pytest.raises(ConfigError, match="samples"):
        build_schedule(programme, 1e5, tyre.neutral_inputs())
    assert MAX_SAMPLES == 50_000_000


def test_plausible_settings_still_run():
    rig = find_rig("drum", ["drum.radius=1.7 m", "surface.friction_scale=0.6"])
    run = simulate(load("mf61"), rig, find_programme("cornering"), ideal=True)
    assert len(run.data) > 100

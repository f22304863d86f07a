"""Rig files: bundled rigs, strict keys with "did you mean", --set overrides, library."""

from __future__ import annotations

import math

import pytest

import tyrefit
from tests.helpers.analytic_tyre import registered
from tyrefit.errors import ConfigError
from tyrefit.rig import find_programme, find_rig, list_programmes, list_rigs, parse_rig
from tyrefit.rig.surface import scale_friction


def test_bundled_rigs():
    flat = find_rig("flat_track")
    assert flat.kind == "flat_track" and flat.curvature == 0.0
    assert flat.measurement.sample_rate == 100.0
    assert flat.measurement.noise["fy"] == 12.0
    assert flat.measurement.crosstalk["fx"]["fz"] == 0.0005
    assert flat.limits.max_alpha == pytest.approx(math.radians(30))
    drum = find_rig("drum")
    assert drum.kind == "drum"
    assert drum.geometry.radius == pytest.approx(0.8534)
    assert drum.curvature == pytest.approx(1 / 0.8534)
    assert drum.measurement.moment_reference == "wheel_centre"
    assert {e.name for e in list_rigs()} >= {"flat_track", "drum"}
    assert len(list_programmes()) >= 10


def test_set_overrides():
    drum = find_rig("drum", ["drum.radius=0.854", "drum.side=inside",
                             "measurement.noise.fy=5 N", "measurement.crosstalk.fy.fz=0.01",
                             "surface.friction_scale=0.9", "control.vertical=height"])
    assert drum.geometry.radius == 0.854
    assert drum.curvature == pytest.approx(-1 / 0.854)
    assert drum.measurement.noise["fy"] == 5.0
    assert drum.measurement.crosstalk["fy"]["fz"] == 0.01
    assert drum.friction_scale == 0.9 and drum.vertical_control == "height"
    assert drum.settings["drum"]["radius"] == 0.854


@pytest.mark.parametrize(("item", "message"), [
    ("drum.radus=1", "did you mean 'radius'"),
    ("drun.radius=1", "did you mean 'drum'"),
    ("drum.radius=-1", "must be positive"),
    ("measurement.noise.fyy=3", "did you mean 'fy'"),
    ("measurement.moment_reference=hub", "not one of contact, wheel_centre"),
    ("drum.radius", "write KEY=VALUE"),
])
def test_bad_overrides(item, message):
    with pytest.raises(ConfigError, match=message):
        find_rig("drum", [item])


def test_flat_track_has_no_drum():
    with pytest.raises(ConfigError, match="has no \\[drum\\]"):
        find_rig("flat_track", ["drum.radius=1.0"])


RIG = """
[rig]
name = "mine"
type = "flat_track"

[measurement]
sample_rate = "200 Hz"
filter_cutoff = "20 Hz"
"""


def test_unknown_key_names_file_line_and_suggestion():
    text = RIG.replace('filter_cutoff = "20 Hz"', 'filter_cuttoff = "20 Hz"')
    with pytest.raises(ConfigError) as info:
        parse_rig(text, source="mine.toml")
    message = str(info.value)
    assert "mine.toml:8" in message and "did you mean 'filter_cutoff'" in message


@pytest.mark.parametrize(("edit", "message"), [
    (('type = "flat_track"', 'type = "belt"'), "not one of flat_track, drum"),
    (('filter_cutoff = "20 Hz"', 'filter_cutoff = "150 Hz"'), "below half the sample rate"),
    (('sample_rate = "200 Hz"', 'sample_rate = "200 N"'), "frequency"),
    (('type = "flat_track"', 'type = "drum"'), "needs \\[drum\\] radius"),
])
def test_invalid_rig_values(edit, message):
    with pytest.raises(ConfigError, match=message):
        parse_rig(RIG.replace(*edit), source="mine.toml")


def test_find_by_path_and_unknown_names(tmp_path):
    path = tmp_path / "mine.toml"
    path.write_text(RIG, encoding="utf-8")
    assert find_rig(str(path)).measurement.sample_rate == 200.0
    with pytest.raises(ConfigError, match="did you mean 'drum'"):
        find_rig("drun")
    with pytest.raises(ConfigError, match="did you mean 'cornering'"):
        find_programme("corner")
    with pytest.raises(ConfigError, match="no such rig file"):
        find_rig(str(tmp_path / "missing.toml"))


def test_surface_friction_scale():
    tyre = tyrefit.load("mf61")
    scaled = scale_friction(tyre, 0.8)
    assert scaled.params["LMUX"] == pytest.approx(0.8 * tyre.params["LMUX"])
    assert scaled.params["LMUY"] == pytest.approx(0.8 * tyre.params["LMUY"])
    peak = abs(tyre.evaluate(fz=4000.0, alpha=0.2)["fy"][0])
    assert abs(scaled.evaluate(fz=4000.0, alpha=0.2)["fy"][0]) < 0.85 * peak
    with registered() as test_tyre:
        assert scale_friction(test_tyre, 1.0) is test_tyre
        with pytest.raises(ConfigError, match="friction_scale"):
            scale_friction(test_tyre, 0.9)

"""Selection: time windows, segment ids, channel windows (with units)."""

from __future__ import annotations

import numpy as np
import pytest
from helpers.raw_run import raw_run

from tyrefit.conditioning import condition, parse_selection
from tyrefit.conditioning.selection import parse_time_window, parse_where
from tyrefit.errors import InputError


@pytest.fixture(scope="module")
def run():
    return raw_run(rate=50.0)


def test_text_forms():
    assert parse_time_window("10:250") == (10.0, 250.0)
    assert parse_time_window(":250") == (None, 250.0)
    assert parse_time_window("10:") == (10.0, None)
    sel = parse_selection(keep=["1:2"], drop=["3,7", "9"], where=["fz=100:"])
    assert sel.drop == (3, 7, 9) and sel.where[0].lo == 100.0 and sel.where[0].hi is None
    w = parse_where("alpha=-5:5 deg")
    assert w.lo == pytest.approx(-np.radians(5)) and w.hi == pytest.approx(np.radians(5))
    w = parse_where("temp_surface=122:194 degF")
    assert w.lo == pytest.approx(50.0) and w.hi == pytest.approx(90.0)


@pytest.mark.parametrize("call, match", [
    (lambda: parse_time_window("abc"), "cannot read the time window"),
    (lambda: parse_time_window("5:1"), "empty"),
    (lambda: parse_where("fz"), "cannot read the window"),
    (lambda: parse_where("fz=1:2 deg"), "unit of angle"),
    (lambda: parse_selection(drop=["x"]), "segment id"),
])
def test_bad_text_is_an_input_error(call, match):
    with pytest.raises(InputError, match=match):
        call()


def test_keep_and_where_leave_rows_out_counted(run):
    full = condition(run.measurement)
    sel = parse_selection(keep=["60:"], where=["temp_surface=55:"])
    c = condition(run.measurement, selection=sel)
    assert c.data["t"].min() >= 60.0
    assert c.data["temp_surface"].min() >= 55.0
    left = c.rules["selection"]["rows_left_out"]
    assert left["keep"] == int(np.count_nonzero(run.measurement.data["t"] < 60.0))
    assert c.segments["n_deselected"].sum() == c.rules["rows"]["deselected"]
    assert list(c.segments["id"]) == list(full.segments["id"])   # ids stay stable
    assert any(n.startswith("selection: ") and "outside --keep 60: s" in n for n in c.notes)
    assert any("rows outside the selection" in r for r in c.segments["reason"])


def test_drop_segments_by_id(run):
    full = condition(run.measurement)
    sweep = int(full.segments.loc[full.segments["class"] == "alpha_sweep", "id"].iloc[0])
    c = condition(run.measurement, selection=parse_selection(drop=[str(sweep)]))
    row = c.segments.set_index("id").loc[sweep]
    assert not row["kept"] and row["reason"].startswith("dropped (--drop): slip-angle sweep")
    assert sweep not in set(c.data["segment"])
    with pytest.raises(InputError, match=r"segments 0\.\."):
        condition(run.measurement, selection=parse_selection(drop=["999"]))


def test_where_on_a_missing_channel(run):
    with pytest.raises(InputError, match="does not have"):
        condition(run.measurement, selection=parse_selection(where=["tempsurface=1:2"]))

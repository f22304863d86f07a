"""Atomic writes: no output lost to a concurrent writer, no temp file left behind."""

from __future__ import annotations

import os
import threading

import pytest

from tyrefit.errors import OutputError
from tyrefit.io.atomic import atomic_open, atomic_path, remove_stale_parts


def _parts(folder):
    return sorted(p.name for p in folder.iterdir() if p.name.endswith(".part"))


def test_target_created_meanwhile_is_not_replaced(tmp_path):
    target = tmp_path / "out.csv"
    with pytest.raises(OutputError, match="created by another program"), \
            atomic_open(target) as fh:
        fh.write("mine")
        target.write_text("theirs")
    assert target.read_text() == "theirs"
    assert _parts(tmp_path) == []


def test_overwrite_replaces_a_target_created_meanwhile(tmp_path):
    target = tmp_path / "out.csv"
    with atomic_open(target, overwrite=True) as fh:
        fh.write("mine")
        target.write_text("theirs")
    assert target.read_text() == "mine"


def test_two_racing_writers_one_wins_and_the_other_is_told(tmp_path):
    target = tmp_path / "race.dat"
    barrier = threading.Barrier(2)
    outcomes: dict[str, str] = {}

    def write(name: str) -> None:
        try:
            with atomic_path(target) as tmp:
                tmp.write_text(name)
                barrier.wait(timeout=10)  # both past the early existence check
        except OutputError:
            outcomes[name] = "refused"
        else:
            outcomes[name] = "written"

    threads = [threading.Thread(target=write, args=(n,)) for n in ("a", "b")]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    assert sorted(outcomes.values()) == ["refused", "written"]
    winner = next(k for k, v in outcomes.items() if v == "written")
    assert target.read_text() == winner
    assert _parts(tmp_path) == []


def test_failed_block_leaves_nothing(tmp_path):
    target = tmp_path / "out.tir"
    with pytest.raises(RuntimeError), atomic_open(target) as fh:
        fh.write("half")
        raise RuntimeError("boom")
    assert not target.exists() and _parts(tmp_path) == []


def test_stale_parts_of_dead_writers_are_removed(tmp_path):
    target = tmp_path / "map.csv"
    dead = tmp_path / ".map.csv.999999999.k3j2.part"
    alive = tmp_path / f".map.csv.{os.getppid()}.x1y2.part"
    other = tmp_path / ".other.csv.999999999.k3j2.part"
    for p in (dead, alive, other):
        p.write_text("x")
    assert remove_stale_parts(target) == [dead]
    with atomic_open(target) as fh:
        fh.write("ok")
    assert not dead.exists() and alive.exists() and other.exists()
    assert target.read_text() == "ok"


def test_a_folder_as_target_is_a_clear_error(tmp_path):
    with pytest.raises(OutputError, match="is a folder"), atomic_open(tmp_path):
        pass


def test_a_native_csv_race_leaves_the_winner_with_its_own_sidecar(tmp_path, monkeypatch):
    """The CSV of another writer appears while ours is written: ours is refused and the
    sidecar beside the CSV stays the other writer's."""
    import pandas as pd

    import tyrefit.io.native as native
    from tyrefit.io.measurements import Measurement, write_measurements

    out = tmp_path / "out.csv"
    real = native.write_delimited

    def slow_write(fh, frame, **kwargs):
        real(fh, frame, **kwargs)
        out.write_text("t,fz\n0,1\n")                       # the other writer's CSV
        (tmp_path / "out.csv.meta.json").write_text('{"theirs": true}')

    monkeypatch.setattr(native, "write_delimited", slow_write)
    with pytest.raises(OutputError, match="created by another program"):
        write_measurements(out, Measurement(data=pd.DataFrame({"t": [0.0], "fz": [5.0]})))
    assert out.read_text() == "t,fz\n0,1\n"
    assert "theirs" in (tmp_path / "out.csv.meta.json").read_text()
    assert _parts(tmp_path) == []

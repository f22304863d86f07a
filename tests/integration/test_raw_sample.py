"""The bundled raw-like sample: still what its recorded command makes, and as raw as
``../shared/docs/REAL_RUNS.md`` says real runs are."""

from __future__ import annotations

import shlex

import numpy as np
import pytest
from click.testing import CliRunner

from tyrefit.cli.main import cli
from tyrefit.resources import data_dir

SAMPLE = data_dir() / "measurements" / "sample_raw_fsae.dat"
PROVENANCE = data_dir() / "measurements" / "PROVENANCE.md"
COMMAND = ("tyrefit sweep data/tyres/mf61_fsae_defaults.tir --rig flat_track --programme "
           "consortium_round --set measurement.sample_rate=50 --set measurement.realism=lab "
           "--seed 7 --format ttc --precision 6 -o data/measurements/sample_raw_fsae.dat")


def _table(path):
    """(names, units, values) of a TTC-like file, read without tyrefit's reader."""
    lines = path.read_text().splitlines()
    names, units = lines[1].split("\t"), lines[2].split("\t")
    return names, units, np.loadtxt(path, delimiter="\t", skiprows=3)


@pytest.fixture(scope="module")
def bundled():
    return _table(SAMPLE)


def test_provenance_records_the_command():
    text = PROVENANCE.read_text().replace("\\\n", " ")
    assert COMMAND in " ".join(text.split())


def test_sample_is_what_its_recorded_command_makes(tmp_path, bundled):
    remade = tmp_path / "remade.dat"
    args = shlex.split(COMMAND)[1:]
    args[args.index("-o") + 1] = str(remade)
    args[1] = str(data_dir() / "tyres" / "mf61_fsae_defaults.tir")
    result = CliRunner().invoke(cli, [*args, "-q"])
    assert result.exit_code == 0, result.output
    names, units, values = bundled
    fresh_names, fresh_units, fresh = _table(remade)
    assert (fresh_names, fresh_units) == (names, units)
    assert fresh.shape == values.shape
    scale = np.maximum(np.abs(values).max(axis=0), 1e-9)
    worst = (np.abs(fresh - values) / scale).max(axis=0)
    assert worst.max() <= 1e-5, dict(zip(names, worst, strict=True))


def test_sample_looks_raw(bundled):
    names, units, values = bundled
    col = {name: values[:, i] for i, name in enumerate(names)}
    assert SAMPLE.stat().st_size < 3e6 and len(values) < 20000
    assert {"TSTC", "TSTI", "TSTO", "AMBTMP", "RST", "SR", "SL", "RL"} <= set(names)
    assert not {"STEP", "FZ_SET", "ALPHA_SET", "PHASE"} & set(names)
    assert units[names.index("FZ")] == "N" and np.median(col["FZ"]) < 0  # SAE: FZ < 0
    steps = np.diff(col["ET"])
    assert np.median(steps) == pytest.approx(0.02)  # 50 Hz
    assert np.count_nonzero(steps > 0.05) >= 40     # time gaps
    assert 1 <= np.count_nonzero(steps == 0) <= 10  # a few repeated stamps
    assert col["TSTC"][:50].mean() < 32 and col["TSTC"].max() > 90  # tread ~30 -> ~100 degC
    assert 84 < col["P"].min() < 86 and 92 < col["P"].max() < 96    # kPa, held at 85
    # load ramps at zero slip from about 120 N to 1700 N
    load = -col["FZ"]
    assert load.min() < 200 and 1650 < load.max() < 1800

"""Nominal values a conditioned run suggests, each with how it was found."""

from __future__ import annotations

import pytest
from helpers.synthetic_runs import RunSpec, synthetic_run

from tyrefit.conditioning import condition, suggest_nominals
from tyrefit.io.measurements import Measurement


@pytest.fixture(scope="module")
def full():
    return condition(Measurement(data=synthetic_run(RunSpec(steps=True)).data))


def test_suggested_nominals(full):
    nominal = suggest_nominals(full)
    assert nominal["FNOMIN"]["value"] == pytest.approx(4000, abs=60)
    assert nominal["FNOMIN"]["source"] == "middle held load level"
    assert nominal["NOMPRES"]["value"] == pytest.approx(2.2e5, rel=1e-3)
    assert nominal["UNLOADED_RADIUS"]["value"] == pytest.approx(0.316, abs=2e-3)


def test_file_metadata_comes_first(full):
    measurement = Measurement(data=full.measurement.data,
                              metadata={"nominal": {"FNOMIN": 3500.0, "LONGVL": None}})
    nominal = suggest_nominals(condition(measurement))
    assert nominal["FNOMIN"] == {"value": 3500.0, "source": "file metadata"}
    assert nominal["LONGVL"]["source"] == "most used vx level"

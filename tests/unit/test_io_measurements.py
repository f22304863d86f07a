"""Measurement dispatch, format detection, bad input, native files and metadata."""

from __future__ import annotations

import builtins
import json

import numpy as np
import pandas as pd
import pytest
from helpers.synthetic_runs import RunSpec, synthetic_run

from tyrefit.errors import InputError, OutputError, TyrefitError
from tyrefit.io.measurements import (
    Measurement,
    detect_format,
    read_measurements,
    round_significant,
    write_measurements,
)


@pytest.fixture(scope="module")
def small():
    run = synthetic_run(RunSpec(loads=(3000.0,), cambers=(0.0,), warm_up=False))
    return Measurement(data=run.data.iloc[:400].reset_index(drop=True),
                       metadata={"model": "synthetic", "nominal": {"FNOMIN": 3000.0}})


@pytest.mark.parametrize(("name", "to", "expected"), [
    ("run.csv", "native", "native"), ("run.parquet", "native", "native"),
    ("run.dat", "ttc", "ttc"), ("run.tdx", "tydex", "tydex"), ("run.txt", "tydex", "tydex"),
])
def test_detection_is_recorded_in_the_notes(tmp_path, small, name, to, expected):
    path = write_measurements(tmp_path / name, small, to=to)
    fmt, reason = detect_format(path)
    assert fmt == expected
    m = read_measurements(path)
    assert m.format == expected
    assert m.notes[0] == f"format {expected} detected: {reason}"


def test_native_csv_sidecar_says_frame_and_units(tmp_path, small):
    path = write_measurements(tmp_path / "run.csv", small)
    meta = json.loads((tmp_path / "run.csv.meta.json").read_text())
    assert meta["frame"] == "ISO-W" and meta["units"] == "SI"
    assert meta["channel_units"]["alpha"] == "rad" and meta["model"] == "synthetic"
    back = read_measurements(path)
    assert back.metadata["nominal"] == {"FNOMIN": 3000.0}
    pd.testing.assert_frame_equal(back.data, small.data)


def test_native_csv_without_sidecar_and_unknown_column(tmp_path):
    path = tmp_path / "plain.csv"
    path.write_text("t,fz,alpha,Comment Col\n0,1000,0.01,3\n0.01,1000,0.02,4\n")
    m = read_measurements(path)
    assert list(m.data.columns) == ["t", "fz", "alpha", "x_comment_col"]
    assert any("no plain.csv.meta.json" in n for n in m.notes)
    assert any("kept as x_comment_col" in n for n in m.notes)


def test_parquet_metadata_round_trip(tmp_path, small):
    path = write_measurements(tmp_path / "run.parquet", small)
    back = read_measurements(path)
    assert back.metadata["model"] == "synthetic"
    np.testing.assert_array_equal(back.data.to_numpy(), small.data.to_numpy())


def test_parquet_without_pyarrow_is_a_clear_error(tmp_path, small, monkeypatch):
    path = write_measurements(tmp_path / "run.parquet", small)
    real_import = builtins.__import__

    def no_pyarrow(name, *args, **kwargs):
        if name.startswith("pyarrow"):
            raise ImportError(name)
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_pyarrow)
    with pytest.raises(TyrefitError, match=r"pip install tyrefit\[parquet\]"):
        read_measurements(path)
    with pytest.raises(TyrefitError, match=r"pip install tyrefit\[parquet\]"):
        write_measurements(tmp_path / "other.parquet", small)


def test_existing_output_needs_overwrite(tmp_path, small):
    path = write_measurements(tmp_path / "run.csv", small)
    with pytest.raises(OutputError, match="exists"):
        write_measurements(path, small)
    write_measurements(path, small, overwrite=True)
    with pytest.raises(OutputError, match="always ISO-W"):
        write_measurements(tmp_path / "x.csv", small, convention="SAE")


def test_frame_with_unknown_column_is_refused(tmp_path):
    with pytest.raises(InputError, match="not a glossary channel"):
        write_measurements(tmp_path / "x.csv", pd.DataFrame({"t": [0.0], "Fz": [1.0]}))


@pytest.mark.parametrize(("content", "message"), [
    (b"", "the file is empty"),
    (b"   \n\n", "the file is empty"),
    (b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR", "binary"),
    (b"hello,world\n1,2\n", "cannot tell the layout"),
])
def test_bad_files_name_the_problem(tmp_path, content, message):
    path = tmp_path / "bad.csv"
    path.write_bytes(content)
    with pytest.raises(InputError, match=message) as err:
        read_measurements(path)
    assert err.value.path == path


def test_missing_file_and_unknown_format(tmp_path):
    with pytest.raises(InputError, match="no such file"):
        read_measurements(tmp_path / "nope.dat")
    (tmp_path / "a.csv").write_text("t,fz\n0,1\n")
    with pytest.raises(InputError, match="did you mean 'tydex'"):
        read_measurements(tmp_path / "a.csv", format="tydx")
    with pytest.raises(InputError, match="needs a mapping file"):
        read_measurements(tmp_path / "a.csv", format="mapped")


def test_native_file_in_degrees_is_caught(tmp_path):
    path = tmp_path / "deg.csv"
    path.write_text("t,fz,alpha\n0,1000,5\n0.01,1000,12\n")
    with pytest.raises(InputError, match="reaches 12 rad") as err:
        read_measurements(path)
    assert err.value.column == "alpha"


def test_round_significant():
    x = np.array([123456.789, -0.000123456789, 0.0, np.nan, 0.1 + 0.2])
    out = round_significant(x, 4)
    assert [repr(float(v)) for v in out] == ["123500.0", "-0.0001235", "0.0", "nan", "0.3"]


def test_reduced_precision_ttc(tmp_path, small):
    path = write_measurements(tmp_path / "lab.dat", small, to="ttc", precision=5)
    row = path.read_text().splitlines()[10].split("\t")
    assert max(len(c.lstrip("-").replace(".", "").lstrip("0")) for c in row) <= 5
    back = read_measurements(path)
    assert np.allclose(back.data["fz"], small.data["fz"], rtol=1e-4)


def test_native_metadata_of_the_wrong_kind_is_one_line(tmp_path):
    """Sidecars and Parquet metadata: non-UTF-8, wrong types, units other than SI, a
    folder in place of the sidecar, a 0-row Parquet file."""
    import pandas as pd
    import pyarrow as pa
    import pyarrow.parquet as pq

    from tyrefit.errors import InputError
    from tyrefit.io.measurements import read_measurements

    csv = tmp_path / "m.csv"
    csv.write_text("t,fz\n0,4000\n0.01,4001\n")
    side = tmp_path / "m.csv.meta.json"
    for content, message in ((b'{"frame": "ISO-W", "x": "caf\xe9"}', "not UTF-8"),
                             (b'{"channel_units": ["N"]}', "'channel_units' must be"),
                             (b'{"channel_units": {"fz": 1}}', "unit of 'fz'"),
                             (b'{"units": "imperial"}', "SI units")):
        side.write_bytes(content)
        with pytest.raises(InputError, match=message):
            read_measurements(csv)
    side.unlink()
    side.mkdir()
    with pytest.raises(InputError, match="a folder"):
        read_measurements(csv)
    parquet = tmp_path / "m.parquet"
    table = pa.Table.from_pandas(pd.DataFrame({"t": [0.0], "fz": [1.0]}),
                                 preserve_index=False)
    pq.write_table(table.replace_schema_metadata({b"tyrefit": b'{"units": "imperial"}'}),
                   parquet)
    with pytest.raises(InputError, match="SI units"):
        read_measurements(parquet)
    pq.write_table(table.slice(0, 0), parquet)
    with pytest.raises(InputError, match="no rows"):
        read_measurements(parquet)


def test_an_orphan_sidecar_does_not_block_a_new_csv(tmp_path):
    import pandas as pd

    from tyrefit.errors import OutputError
    from tyrefit.io.measurements import Measurement, read_measurements, write_measurements

    m = Measurement(data=pd.DataFrame({"t": [0.0, 0.01], "fz": [4000.0, 4001.0]}))
    out = tmp_path / "out.csv"
    (tmp_path / "out.csv.meta.json").write_text('{"stale": true}')
    write_measurements(out, m)
    assert "stale" not in (tmp_path / "out.csv.meta.json").read_text()
    assert read_measurements(out).data["fz"].tolist() == [4000.0, 4001.0]
    with pytest.raises(OutputError, match="exists"):
        write_measurements(out, m)

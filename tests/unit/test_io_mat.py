""".mat files: round trips, consortium layouts with and without the channel struct,
other struct layouts, MATLAB v7.3 (HDF5), and the refusals of bad files."""

from __future__ import annotations

import sys

import numpy as np
import pytest
import scipy.io
from click.testing import CliRunner
from helpers.synthetic_runs import DEG, RunSpec, synthetic_run

from tyrefit.cli.main import cli
from tyrefit.errors import InputError
from tyrefit.io.mat import H5PY_MESSAGE, HDF5_MAGIC
from tyrefit.io.measurements import Measurement, read_measurements, write_measurements

IDS = {"tireid": "Hoosier 43075 16x7.5-10 R20, 7 inch rim", "testid": "Cornering 12 psi"}


@pytest.fixture(scope="module")
def run():
    return synthetic_run(RunSpec(loads=(1000.0,), cambers=(0.0,), warm_up=False))


@pytest.fixture(scope="module")
def measurement(run):
    return Measurement(data=run.data, metadata={"frame": "ISO-W", "units": "SI", **IDS})


def _consortium(run) -> dict[str, np.ndarray]:
    """The run as consortium channel arrays: TTC names, lab units, SAE signs, n×1."""
    d = run.data
    cols = {"ET": d["t"], "V": d["vx"] * 3.6, "N": d["omega"] * 60 / (2 * np.pi),
            "SA": -d["alpha"] / DEG, "IA": d["gamma"] / DEG, "RL": d["rl"] * 100,
            "RE": d["re"] * 100, "P": d["p"] / 1e3, "FX": d["fx"], "FY": -d["fy"],
            "FZ": -d["fz"], "MX": d["mx"], "MZ": -d["mz"], "TSTC": d["temp_surface"],
            "AMBTMP": d["temp_ambient"], "SR": d["sr"], "SL": d["kappa"]}
    return {k: np.asarray(v, dtype=float).reshape(-1, 1) for k, v in cols.items()}


def _channel_struct(names, units):
    struct = np.zeros((1, len(names)), dtype=[("name", object), ("units", object)])
    struct["name"][0] = names
    struct["units"][0] = units
    return struct


def _assert_same(read, run, names=None):
    for name in names or run.data.columns:
        expected = run.data[name].to_numpy()
        np.testing.assert_allclose(read.data[name].to_numpy(), expected, rtol=1e-12,
                                   atol=1e-12 * np.max(np.abs(expected)), err_msg=name)


def _error(path, **kwargs) -> str:
    with pytest.raises(InputError) as err:
        read_measurements(path, **kwargs)
    text = str(err.value)
    assert "\n" not in text and str(path) in text
    return text


def _inspect_fails(path, *needles):
    result = CliRunner().invoke(cli, ["inspect", str(path)])
    assert result.exit_code == 1, result.output
    assert "Traceback" not in result.output and result.exception is not None
    assert all(n in result.output for n in needles), result.output


# --- round trips ----------------------------------------------------------------------


def test_round_trip_si_iso_w_and_ids(tmp_path, run, measurement):
    path = write_measurements(tmp_path / "run.mat", measurement, to="mat")
    raw = scipy.io.loadmat(path, simplify_cells=True)
    assert raw["FZ"].mean() < 0 and raw["SA"].max() > 5       # SAE signs, degrees
    names = [c["name"] for c in raw["channel"]]
    units = dict(zip(names, [c["units"] for c in raw["channel"]], strict=True))
    assert units["ET"] == "s" and units["V"] == "kph" and units["SA"] == "deg"
    assert raw["tireid"] == IDS["tireid"] and raw["testid"] == IDS["testid"]
    back = read_measurements(path)
    assert back.format == "mat" and back.notes[0].startswith("format mat detected")
    assert back.metadata["source_convention"] == "SAE"
    assert back.metadata["tireid"] == IDS["tireid"] and back.metadata["testid"] == IDS[
        "testid"]
    assert IDS["tireid"] in back.metadata["title"]
    assert set(run.data.columns) <= set(back.channels)
    _assert_same(back, run)
    assert any(n.startswith("units from the channel struct: ET s, V kph") for n in back.notes)


def test_detected_by_signature_whatever_the_suffix(tmp_path, measurement):
    path = write_measurements(tmp_path / "run.dat", measurement, to="mat")
    back = read_measurements(path)
    assert back.format == "mat" and "'MATLAB 5.0 MAT-file' header" in back.notes[0]


def test_other_convention_and_units_written_and_read_back(tmp_path, run, measurement):
    path = write_measurements(tmp_path / "run.mat", measurement, to="mat",
                              convention="ISO-W", units={"p": "psi", "vx": "m/s"})
    raw = scipy.io.loadmat(path, simplify_cells=True)
    assert raw["FZ"].mean() > 0 and raw["P"].max() < 50        # ISO-W, psi
    back = read_measurements(path)
    assert back.metadata["source_convention"] == "ISO-W"      # declared in tyrefit_header
    _assert_same(back, run)


def test_cli_mat_to_native_to_mat(tmp_path, run, measurement):
    source = write_measurements(tmp_path / "run.mat", measurement, to="mat")
    native, again = tmp_path / "run.csv", tmp_path / "again.mat"
    first = CliRunner().invoke(cli, ["convert", str(source), "-o", str(native)])
    assert first.exit_code == 0, first.output
    second = CliRunner().invoke(cli, ["convert", str(native), "-o", str(again),
                                      "--to", "mat"])
    assert second.exit_code == 0, second.output
    assert "mat, SAE" in second.stdout
    a = scipy.io.loadmat(source, simplify_cells=True)
    b = scipy.io.loadmat(again, simplify_cells=True)
    for name in ("ET", "V", "SA", "FY", "FZ", "MZ", "P", "SL"):
        np.testing.assert_allclose(b[name], a[name], rtol=1e-12, atol=1e-12, err_msg=name)
    assert b["tireid"] == IDS["tireid"]


# --- consortium layouts ---------------------------------------------------------------


def test_consortium_without_channel_struct(tmp_path, run):
    path = tmp_path / "B1965run12.mat"
    scipy.io.savemat(path, {**_consortium(run), **IDS})
    m = read_measurements(path)
    _assert_same(m, run, ["t", "vx", "omega", "alpha", "gamma", "rl", "re", "p", "fx", "fy",
                          "fz", "mx", "mz", "temp_surface", "temp_ambient", "sr", "kappa"])
    notes = " | ".join(m.notes)
    assert "units not stored: TTC layout units: ET s, V kph, N rpm, SA deg" in notes
    assert "sign convention SAE: consortium names" in notes
    assert "SA, FY, FZ, MZ negated (SAE → ISO-W" in notes
    assert m.metadata["testid"] == IDS["testid"] and m.metadata["moment_reference"] == (
        "contact")


@pytest.mark.parametrize("form", ["struct array", "cells"])
def test_consortium_with_channel_struct_units(tmp_path, run, form):
    arrays = _consortium(run)
    arrays["ET"] = arrays["ET"] * 1e3                  # ms
    arrays["V"] = arrays["V"] / 3.6                    # m/s
    arrays["P"] = arrays["P"] * 1e3 / 6894.757293168361   # psi
    units = {name: unit for name, unit in
             [("ET", "ms"), ("V", "m/s"), ("N", "rpm"), ("SA", "deg"), ("IA", "deg"),
              ("RL", "cm"), ("RE", "cm"), ("P", "psi"), ("FX", "N"), ("FY", "N"),
              ("FZ", "N"), ("MX", "N-m"), ("MZ", "N*m"), ("TSTC", "deg C"),
              ("AMBTMP", "degC"), ("SR", "unitless"), ("SL", "none")]}
    if form == "struct array":
        channel = _channel_struct(list(units), list(units.values()))
    else:
        channel = {"name": np.array(list(units), dtype=object),
                   "units": np.array(list(units.values()), dtype=object)}
    path = tmp_path / "run.mat"
    scipy.io.savemat(path, {**arrays, "channel": channel, **IDS})
    m = read_measurements(path)
    _assert_same(m, run, ["t", "vx", "p", "alpha", "fy", "fz", "mz", "kappa"])
    assert any(n.startswith("units from the channel struct: ET ms, V m/s") for n in m.notes)


def test_kappa_from_sr_when_sl_is_missing(tmp_path, run):
    arrays = _consortium(run)
    del arrays["SL"]
    path = tmp_path / "run.mat"
    scipy.io.savemat(path, arrays)
    m = read_measurements(path)
    re_, rl, sr = (run.data[c].to_numpy() for c in ("re", "rl", "sr"))
    np.testing.assert_allclose(m.data["kappa"], (1 + sr) * re_ / rl - 1, atol=1e-14)
    assert any("no SL channel: kappa = (1 + SR)·RE/RL − 1" in n for n in m.notes)


# --- other layouts --------------------------------------------------------------------


def test_struct_of_glossary_arrays_with_unit_suffixes(tmp_path, run):
    d = run.data
    data = {"t": d["t"].to_numpy(), "fz_kN": d["fz"].to_numpy() / 1e3,
            "alpha_deg": d["alpha"].to_numpy() / DEG, "fy": d["fy"].to_numpy(),
            "kappa": d["kappa"].to_numpy(), "PHIT": np.zeros(len(d)), "note": "bench 3"}
    path = tmp_path / "run.mat"
    scipy.io.savemat(path, {"data": data, "operator": "A. N. Other"})
    m = read_measurements(path)
    _assert_same(m, run, ["t", "fz", "alpha", "fy", "kappa"])
    assert m.metadata["source_convention"] == "ISO-W"
    notes = " | ".join(m.notes)
    assert "channel arrays (fields of struct 'data')" in notes
    assert "units from the names: data.fz_kN kN, data.alpha_deg deg" in notes
    assert "data.t s" in notes and "data.note" in notes and "operator" in notes


def test_v73_hdf5_read_with_h5py(tmp_path, run):
    h5py = pytest.importorskip("h5py")
    path = tmp_path / "run73.mat"
    arrays = _consortium(run)
    names, units = list(arrays), ["s", "kph", "rpm", "deg", "deg", "cm", "cm", "kPa", "N",
                                  "N", "N", "N-m", "N-m", "deg C", "deg C", "none", "none"]
    with h5py.File(path, "w", userblock_size=512) as f:
        for name, values in arrays.items():      # MATLAB n×1 is stored as HDF5 (1, n)
            f.create_dataset(name, data=values.T).attrs["MATLAB_class"] = np.bytes_(
                "double")
        for key, text in IDS.items():
            _h5_char(f, key, text)
        refs = f.create_group("#refs#")
        channel = f.create_group("channel")
        channel.attrs["MATLAB_class"] = np.bytes_("struct")
        for field, texts in (("name", names), ("units", units)):
            cells = [_h5_char(refs, f"{field}{i}", t).ref for i, t in enumerate(texts)]
            channel.create_dataset(field, data=np.array(cells, dtype=h5py.ref_dtype
                                                        ).reshape(-1, 1))
    with open(path, "r+b") as fh:
        fh.write(b"MATLAB 7.3 MAT-file, Platform: GLNXA64, HDF5 schema 1.00 .".ljust(128))
    m = read_measurements(path)
    assert "HDF5 signature (MATLAB v7.3)" in m.notes[0] and m.metadata["mat_version"] == "7.3"
    assert m.metadata["tireid"] == IDS["tireid"]
    _assert_same(m, run, ["t", "vx", "alpha", "fy", "fz", "mz", "p", "kappa"])


def _h5_char(group, name, text):
    ds = group.create_dataset(name, data=np.array([ord(c) for c in text],
                                                  dtype=np.uint16).reshape(-1, 1))
    ds.attrs["MATLAB_class"] = np.bytes_("char")
    return ds


# --- refusals -------------------------------------------------------------------------


def test_v73_without_h5py_is_one_clear_error(tmp_path, monkeypatch):
    path = tmp_path / "run.mat"
    path.write_bytes(b"MATLAB 7.3 MAT-file".ljust(512) + HDF5_MAGIC + b"\0" * 64)
    monkeypatch.setitem(sys.modules, "h5py", None)          # import h5py → ImportError
    assert H5PY_MESSAGE in _error(path)
    _inspect_fails(path, H5PY_MESSAGE)


def test_no_channel_arrays(tmp_path):
    path = tmp_path / "empty.mat"
    scipy.io.savemat(path, {"tireid": "x", "notes": np.arange(3.0)})
    text = _error(path)
    assert "no channel arrays (variables: tireid, notes)" in text
    _inspect_fails(path, "no channel arrays")


def test_channels_of_unequal_length(tmp_path, run):
    arrays = _consortium(run)
    arrays["FY"] = arrays["FY"][:-7]
    path = tmp_path / "cut.mat"
    scipy.io.savemat(path, arrays)
    n = len(run.data)
    text = _error(path)
    assert f"column 'FY': channels of unequal length: 'FY' has {n - 7} samples, 'ET' has {n}" \
        in text
    _inspect_fails(path, "unequal length", "'FY'")


def test_unknown_unit_names_the_channel(tmp_path, run):
    arrays = _consortium(run)
    names = list(arrays)
    units = ["sec", "kph", "rpm", "deg", "deg", "cm", "cm", "kPa", "N", "Nwt", "N", "N-m",
             "N-m", "deg C", "deg C", "none", "none"]
    path = tmp_path / "units.mat"
    scipy.io.savemat(path, {**arrays, "channel": _channel_struct(names, units)})
    text = _error(path)
    assert "column 'FY': unknown unit 'Nwt' of channel 'FY' in the channel struct" in text
    _inspect_fails(path, "unknown unit 'Nwt'", "'FY'")


def test_unit_in_doubt_and_two_dimensional_channel(tmp_path, run):
    d = run.data
    path = tmp_path / "shared.mat"
    scipy.io.savemat(path, {"SA": d["alpha"].to_numpy(), "FY": d["fy"].to_numpy()})
    assert "column 'SA': no unit for 'SA'" in _error(path)
    path = tmp_path / "matrix.mat"
    scipy.io.savemat(path, {"ET": d["t"].to_numpy(), "FY": np.ones((len(d), 2))})
    assert f"'FY' is a {len(d)}×2 array" in _error(path)


def test_text_file_with_mat_suffix(tmp_path):
    path = tmp_path / "run.mat"
    path.write_text("ET,FY\n0,1\n")
    assert "cannot read the MATLAB file" in _error(path)

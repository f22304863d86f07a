"""Random bytes and random mutations of valid files, fed to every reader, raise only
tyrefit's own errors (one readable message), never a traceback of numpy, pandas or
pyarrow, and never hang."""

from __future__ import annotations

import tempfile
import warnings
from pathlib import Path

import numpy as np
import pandas as pd
from hypothesis import given
from hypothesis import strategies as st

from tyrefit.errors import TyrefitError
from tyrefit.io.measurements import Measurement, read_measurements, write_measurements
from tyrefit.io.tir.lint import lint_property_file
from tyrefit.resources import sample_path, tyres_dir
from tyrefit.tyre import load

MAPPING = b"""[file]
delimiter = ";"
units_line = 2
decimal = ","

[columns]
"Zeit" = "t"
"Last" = { channel = "fz", unit = "kN" }
"Seitenkraft" = { channel = "fy", unit = "N" }
"""
MAPPED = b"Zeit;Last;Seitenkraft\ns;kN;N\n0,00;4,0;-900,5\n0,01;4,1;-1200,0\n"


def _measurement() -> Measurement:
    n = 40
    t = np.arange(n) * 0.01
    frame = pd.DataFrame({"t": t, "fz": 4000 + 10 * t, "alpha": 0.01 * np.sin(t),
                          "fy": -900 * np.sin(t), "vx": np.full(n, 16.0)})
    return Measurement(data=frame)


def _seeds() -> dict[str, tuple[str, bytes, bytes | None]]:
    """name → (file suffix, bytes, sidecar or mapping bytes)."""
    out = {"tir": (".tir", (tyres_dir() / "mf61_fsae_defaults.tir").read_bytes(), None),
           "toml": (".toml", (tyres_dir() / "guo_xu_passenger.toml").read_bytes(), None),
           "ttc": (".dat", b"".join(sample_path().read_bytes().splitlines(True)[:60]), None),
           "mapped": (".csv", MAPPED, MAPPING)}
    with tempfile.TemporaryDirectory() as tmp:
        for name, to, suffix in (("native", "native", ".csv"), ("tydex", "tydex", ".tdx"),
                                 ("parquet", "native", ".parquet"), ("mat", "mat", ".mat")):
            path = Path(tmp) / f"m{suffix}"
            write_measurements(path, _measurement(), to=to)
            side = path.with_name(path.name + ".meta.json")
            out[name] = (suffix, path.read_bytes(), side.read_bytes() if side.exists()
                         else None)
    return out


SEEDS = _seeds()


@st.composite
def mutated(draw):
    name = draw(st.sampled_from(sorted(SEEDS)))
    suffix, data, extra = SEEDS[name]
    target = draw(st.sampled_from(["main", "extra"] if extra else ["main"]))
    blob = bytearray(data if target == "main" else extra)
    for _ in range(draw(st.integers(1, 4))):
        kind = draw(st.sampled_from(["flip", "cut", "insert", "delete", "junk"]))
        at = draw(st.integers(0, max(len(blob) - 1, 0)))
        if kind == "flip" and blob:
            blob[at] = draw(st.integers(0, 255))
        elif kind == "cut":
            del blob[at:]
        elif kind == "insert":
            blob[at:at] = draw(st.binary(min_size=1, max_size=12))
        elif kind == "delete":
            del blob[at:at + draw(st.integers(1, 64))]
        else:
            blob = bytearray(draw(st.binary(max_size=300)))
    if target == "main":
        return name, suffix, bytes(blob), extra
    return name, suffix, data, bytes(blob)


def _read(name: str, path: Path, extra_path: Path | None) -> None:
    if name in ("tir", "toml"):
        lint_property_file(path)
        load(path)
    elif name == "mapped":
        read_measurements(path, mapping=extra_path)
    else:
        read_measurements(path)


@given(mutated())
def test_mutated_files_raise_only_tyrefit_errors(case):
    name, suffix, data, extra = case
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / f"file{suffix}"
        path.write_bytes(data)
        extra_path = None
        if extra is not None:
            extra_path = (Path(tmp) / "map.toml" if name == "mapped"
                          else path.with_name(path.name + ".meta.json"))
            extra_path.write_bytes(extra)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # readers may warn; they must not crash
            try:
                _read(name, path, extra_path)
            except TyrefitError as exc:
                assert str(exc).strip()

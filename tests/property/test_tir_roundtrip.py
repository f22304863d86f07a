"""Hypothesis: .tir round trips with random values, comments, spacing and number spellings."""

from __future__ import annotations

import math
import tempfile
from pathlib import Path

from hypothesis import given
from hypothesis import strategies as st

from tyrefit.io.tir.document import parse_number, parse_tir_text
from tyrefit.io.tir.tir import load_tir, write_tir
from tyrefit.params import ParameterSet

BUNDLED = Path(__file__).parents[2] / "data" / "tyres"
MF61 = BUNDLED / "mf61_255_55R20.tir"
MODEL, BASE = load_tir(MF61)
NAMES = sorted(n for n in BASE.spec if n != "FITTYP")  # FITTYP selects the model
BASE_TEXT = MF61.read_bytes().decode()


def _value(name: str) -> st.SearchStrategy[float]:
    lo, hi = BASE.spec[name].bounds
    return st.floats(min_value=lo if math.isfinite(lo) else None,
                     max_value=hi if math.isfinite(hi) else None,
                     allow_nan=False, allow_infinity=False)


changes = st.lists(st.sampled_from(NAMES), min_size=1, max_size=12, unique=True).flatmap(
    lambda names: st.fixed_dictionaries({n: _value(n) for n in names}))

comment_text = st.text(st.characters(min_codepoint=32, max_codepoint=126), max_size=30)


def _roundtrip(params: ParameterSet, **kwargs) -> ParameterSet:
    with tempfile.TemporaryDirectory() as folder:
        out = write_tir(Path(folder) / "out.tir", MODEL, params, **kwargs)
        return load_tir(out)[1]


@given(changes)
def test_changed_values_round_trip_exactly(values: dict[str, float]) -> None:
    changed = BASE.with_values(**values)
    again = _roundtrip(changed)
    assert again.to_dict() == changed.to_dict()
    assert again.extras == changed.extras
    for name, value in values.items():
        assert math.copysign(1.0, again[name]) == math.copysign(1.0, value)


@given(changes)
def test_clean_files_round_trip_exactly(values: dict[str, float]) -> None:
    fitted = ParameterSet(BASE.spec, BASE.with_values(**values).to_dict())
    assert _roundtrip(fitted).to_dict() == fitted.to_dict()


LINES = BASE_TEXT.split("\r\n")[:-1]
edits = st.lists(st.tuples(
    st.integers(0, len(LINES) - 1),
    st.sampled_from(["full", "trailing", "blank"]),
    st.sampled_from(["$", "!", "  $", "\t!", " \t$"]),
    comment_text,
), max_size=25)


@given(edits)
def test_comments_and_spacing_change_nothing(changes: list) -> None:
    lines = list(LINES)
    for index, kind, marker, text in sorted(changes, reverse=True):
        if kind == "full":
            lines.insert(index, marker.lstrip() + text)
        elif kind == "blank":
            lines.insert(index, marker.replace("$", "").replace("!", ""))
        elif "=" in lines[index]:
            lines[index] = lines[index].rstrip() + marker + text
    text = "\r\n".join(lines) + "\r\n"
    doc, problems = parse_tir_text(text, source="random.tir")
    assert not problems
    assert doc.render() == text
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "random.tir"
        path.write_bytes(text.encode())
        _, params = load_tir(path)
    assert params.to_dict() == BASE.to_dict()
    assert params.extras == BASE.extras


@given(st.floats(allow_nan=False, allow_infinity=False))
def test_number_spellings(x: float) -> None:
    for text in (repr(x), f"{x:.17e}", f"{x:.17E}".replace("E", "D"), f"{x:+.17g}"):
        assert parse_number(text) == x
    mantissa, exponent = f"{x:.4e}".split("e")
    fortran = f"{mantissa}e{int(exponent):+04d}"  # 1.2345e+001
    assert parse_number(fortran) == float(f"{mantissa}e{exponent}")


@given(st.floats(min_value=0.05, max_value=2.0), st.floats(min_value=0.05, max_value=0.6))
def test_non_si_documents_round_trip_to_rounding(radius: float, width: float) -> None:
    text = BASE_TEXT.replace("'meter'", "'mm'")
    for key, value in (("UNLOADED_RADIUS", 393.581), ("WIDTH", 255.0)):
        start = text.index(key)
        end = text.index("\t", text.index("=", start) + 3)
        text = text[:start] + f"{key} = {value}" + text[end:]
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "mm.tir"
        path.write_bytes(text.encode())
        model, params = load_tir(path)
        changed = params.with_values(UNLOADED_RADIUS=radius, WIDTH=width)
        again = load_tir(write_tir(Path(folder) / "out.tir", model, changed))[1]
    for name, value in (("UNLOADED_RADIUS", radius), ("WIDTH", width)):
        assert math.isclose(again[name], value, rel_tol=4e-16)

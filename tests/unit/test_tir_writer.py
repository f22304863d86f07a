"""The .tir writer: lossless round trips, minimal edits, dialect exports, clean files."""

from __future__ import annotations

import difflib
import math
from pathlib import Path

import pytest

from tyrefit import __version__, models
from tyrefit.errors import OutputError, PropertyFileError
from tyrefit.io.tir.document import parse_tir
from tyrefit.io.tir.tir import load_tir, write_tir
from tyrefit.params import ParameterSet

MF61 = "mf61_255_55R20.tir"


def _changed_lines(before: Path, after: Path) -> list[str]:
    a = before.read_text().splitlines()
    b = after.read_text().splitlines()
    return [d for d in difflib.ndiff(a, b) if d[:2] in ("- ", "+ ")]


def _all_tir(shared_tir_dir: Path, bundled_tyres: Path) -> list[Path]:
    return sorted([*shared_tir_dir.glob("*.tir"), *bundled_tyres.glob("*.tir")])


def test_unchanged_write_is_byte_identical(tmp_path: Path, shared_tir_dir: Path,
                                           bundled_tyres: Path) -> None:
    for path in _all_tir(shared_tir_dir, bundled_tyres):
        model, params = load_tir(path)
        out = write_tir(tmp_path / path.name, model, params)
        assert out.read_bytes() == path.read_bytes(), path.name


def test_read_write_read_gives_identical_parameters(tmp_path: Path, shared_tir_dir: Path,
                                                    bundled_tyres: Path) -> None:
    for path in _all_tir(shared_tir_dir, bundled_tyres):
        model, params = load_tir(path)
        changed = params.with_values(FNOMIN=params["FNOMIN"] * 1.1,
                                     UNLOADED_RADIUS=params["UNLOADED_RADIUS"] + 1e-3)
        out = write_tir(tmp_path / path.name, model, changed)
        model2, again = load_tir(out)
        assert model2 == model
        assert again == changed and again.to_dict() == changed.to_dict(), path.name
        assert again.defaulted == changed.defaulted


@pytest.mark.parametrize(("value", "text"), [(-44.5, "-44.5"), (1 / 3, repr(1 / 3))])
def test_a_changed_value_rewrites_only_its_line(tmp_path: Path, bundled_tyres: Path,
                                                value: float, text: str) -> None:
    source = bundled_tyres / "mf61_fsae_defaults.tir"   # space-aligned columns
    model, params = load_tir(source)
    out = write_tir(tmp_path / "out.tir", model, params.with_values(PKY1=value))
    removed, added = _changed_lines(source, out)
    assert removed.startswith("- PKY1") and added.startswith("+ PKY1")
    assert f"=    {text} " in added
    if len(text) < 14:  # fits in the padding: the comment keeps its column
        assert added.index("$") == removed.index("$")


def test_a_defaulted_value_that_changes_is_added_to_its_section(tmp_path: Path,
                                                                 shared_tir_dir: Path) -> None:
    source = shared_tir_dir / "chrono_335_65R22_5_G275MSA_40psi.tir"
    model, params = load_tir(source)
    assert "PKY4" in params.defaulted
    out = write_tir(tmp_path / "out.tir", model, params.with_values(PKY4=1.9))
    (added,) = _changed_lines(source, out)
    assert added.startswith("+ PKY4") and "= 1.9" in added
    entry = parse_tir(out).find("PKY4")
    assert entry.section == "LATERAL_COEFFICIENTS" and entry.eol == "\r\n"
    assert load_tir(out)[1]["PKY4"] == 1.9


def test_linked_default_is_made_explicit_when_needed(tmp_path: Path) -> None:
    source = tmp_path / "in.tir"
    source.write_text("[MODEL]\nFITTYP = 61\n[DIMENSION]\nUNLOADED_RADIUS = 0.3\n"
                      "[OPERATING_CONDITIONS]\nINFLPRES = 250000\n[VERTICAL]\nFNOMIN = 4000\n")
    model, params = load_tir(source)
    assert params["NOMPRES"] == 250000.0 and "NOMPRES" in params.defaulted
    out = write_tir(tmp_path / "out.tir", model, params.with_values(INFLPRES=300000.0))
    _, again = load_tir(out)
    assert again["INFLPRES"] == 300000.0 and again["NOMPRES"] == 250000.0
    assert parse_tir(out).find("NOMPRES") is not None


def test_extras_edits_are_written(tmp_path: Path, bundled_tyres: Path) -> None:
    model, params = load_tir(bundled_tyres / MF61)
    params.extras["TYRESIDE"] = "LEFT"
    params.extras["MY_NOTE"] = "fitted by tyrefit"
    del params.extras["FILE_VERSION"]
    out = write_tir(tmp_path / "out.tir", model, params)
    doc = parse_tir(out)
    assert doc.find("TYRESIDE").value == "LEFT" and doc.find("TYRESIDE").quoted
    assert doc.find("MY_NOTE").section == "MODEL"
    assert doc.find("FILE_VERSION") is None
    assert load_tir(out)[1].extras == params.extras


def test_tables_kept_by_extras_are_written_into_a_clean_file(tmp_path: Path,
                                                             shared_tir_dir: Path) -> None:
    model, params = load_tir(shared_tir_dir / "chrono_335_65R22_5_G275MSA_60psi.tir")
    fitted = ParameterSet(params.spec, params.to_dict(), extras=params.extras)
    out = write_tir(tmp_path / "out.tir", model, fitted)
    again = load_tir(out)[1]
    for key in ("[SHAPE]", "[BOTTOMING_CURVE]", "[DEFLECTION_LOAD_CURVE]"):
        assert again.extras[key] == params.extras[key]


def test_clean_file_for_a_set_without_document(tmp_path: Path, bundled_tyres: Path) -> None:
    model, params = load_tir(bundled_tyres / MF61)
    fitted = ParameterSet(params.spec, params.to_dict())
    out = write_tir(tmp_path / "fitted.tir", model, fitted)
    raw = out.read_bytes()
    assert raw.count(b"\r\n") == raw.count(b"\n")
    text = raw.decode()
    assert text.startswith("[MDI_HEADER]\r\nFILE_TYPE")
    assert f"written by tyrefit {__version__}" in text and "ISO-W" in text
    doc = parse_tir(out)
    assert doc.section_entries("UNITS")["LENGTH"].value == "meter"
    assert doc.find("PROPERTY_FILE_FORMAT").value == "USER"
    spec = models.get(model).spec
    for name, p in spec.items():
        assert doc.find(name, p.section) is not None, name
    model2, again = load_tir(out)
    assert model2 == model and again.to_dict() == fitted.to_dict()
    assert again.defaulted == frozenset()


@pytest.mark.parametrize(("dialect", "model", "fmt", "fittyp"), [
    ("MF_05", "mf52", "MF_05", 6.0), ("mf52", "mf52", "MF_05", 6.0),
    ("MF5.2", "mf52", "MF_05", 6.0),
    ("PAC2002", "mf52", "PAC2002", 6.0), ("MF_61", "mf61", "USER", 61.0),
    ("MF_62", "mf62", "USER", 62.0),
])
def test_dialect_exports(tmp_path: Path, shared_tir_dir: Path, dialect: str, model: str,
                         fmt: str, fittyp: float) -> None:
    source_model, params = load_tir(shared_tir_dir / "chrono_335_65R22_5_G275MSA_40psi.tir")
    out = write_tir(tmp_path / "out.tir", source_model, params, dialect=dialect)
    raw = out.read_bytes()
    assert raw.count(b"\r\n") == raw.count(b"\n") and raw.endswith(b"\r\n")
    got, again = load_tir(out)
    assert got == model
    assert again.extras["PROPERTY_FILE_FORMAT"] == fmt and again["FITTYP"] == fittyp
    assert again.defaulted == frozenset()  # every parameter of the target is written
    for name in params:
        if name in again.spec and name not in ("FITTYP", "USER_SUB_ID"):
            assert again[name] == params[name], name
    assert again.extras["[SHAPE]"] == params.extras["[SHAPE]"]


def test_pac2002_export_uses_pac2002_names(tmp_path: Path, shared_tir_dir: Path) -> None:
    model, params = load_tir(shared_tir_dir / "externdata_sample.tir")
    out = write_tir(tmp_path / "out.tir", model, params, dialect="PAC2002")
    doc = parse_tir(out)
    assert doc.find("IP").section == "TIRE_CONDITIONS" and doc.find("INFLPRES") is None
    assert doc.find("IP_NOM").value == 200000.0
    for key in ("QV1", "QV2", "QFZ1", "QFZ2", "QFCX", "QFCY", "QFCG", "QPFZ1"):
        assert doc.find(key) is not None, key
    assert doc.find("Q_V1") is None
    _, again = load_tir(out)
    assert again["Q_V1"] == params["Q_V1"] and again["INFLPRES"] == 200000.0


def test_export_back_to_mf61_restores_mf_names(tmp_path: Path, shared_tir_dir: Path) -> None:
    model, params = load_tir(shared_tir_dir / "externdata_sample.tir")
    out = write_tir(tmp_path / "out.tir", model, params, dialect="MF_61")
    doc = parse_tir(out)
    assert doc.find("Q_V1") is not None and doc.find("QV1") is None


def test_drop_unsupported_removes_items_the_target_lacks(tmp_path: Path,
                                                         bundled_tyres: Path) -> None:
    model, params = load_tir(bundled_tyres / "mf62_255_55R20.tir")
    keep = write_tir(tmp_path / "keep.tir", model, params, dialect="MF_61")
    drop = write_tir(tmp_path / "drop.tir", model, params, dialect="MF_61",
                     drop_unsupported=True)
    spec61 = models.get("mf61").spec
    extra = [n for n in params.spec if n not in spec61]
    assert extra
    assert all(parse_tir(keep).find(n) is not None for n in extra)
    assert all(parse_tir(drop).find(n) is None for n in extra)
    assert load_tir(drop)[1].extras.keys().isdisjoint(extra)


def test_non_si_document_keeps_its_units(tmp_path: Path) -> None:
    source = tmp_path / "mm.tir"
    source.write_text("[UNITS]\nLENGTH = 'mm'\nFORCE = 'newton'\n[MODEL]\nFITTYP = 61\n"
                      "[DIMENSION]\nUNLOADED_RADIUS = 313.5\n[VERTICAL]\nFNOMIN = 4000\n")
    model, params = load_tir(source)
    out = write_tir(tmp_path / "out.tir", model, params.with_values(UNLOADED_RADIUS=0.32))
    assert parse_tir(out).find("UNLOADED_RADIUS").value == 320.0
    assert load_tir(out)[1]["UNLOADED_RADIUS"] == pytest.approx(0.32, rel=1e-15)


def test_refuses_to_overwrite_and_writes_atomically(tmp_path: Path,
                                                     bundled_tyres: Path) -> None:
    model, params = load_tir(bundled_tyres / MF61)
    target = tmp_path / "out.tir"
    target.write_text("keep me")
    with pytest.raises(OutputError, match="exists"):
        write_tir(target, model, params)
    assert target.read_text() == "keep me"
    write_tir(target, model, params, overwrite=True)
    assert target.read_bytes() == (bundled_tyres / MF61).read_bytes()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.tir"]


def test_negative_nominal_load_is_never_written(tmp_path: Path, bundled_tyres: Path) -> None:
    model, params = load_tir(bundled_tyres / MF61)
    values = {**params.to_dict(), "FNOMIN": -6752.0}
    bad = ParameterSet(params.spec, values, extras=params.extras, meta=params.meta)
    with pytest.raises(OutputError, match="FNOMIN"):
        write_tir(tmp_path / "out.tir", model, bad)
    assert not any(tmp_path.iterdir())


def test_unknown_dialect(tmp_path: Path, bundled_tyres: Path) -> None:
    model, params = load_tir(bundled_tyres / MF61)
    with pytest.raises(PropertyFileError, match=r"unknown \.tir dialect 'MF_99'"):
        write_tir(tmp_path / "out.tir", model, params, dialect="MF_99")


def test_values_are_written_with_repr_precision(tmp_path: Path, bundled_tyres: Path) -> None:
    model, params = load_tir(bundled_tyres / MF61)
    tricky = {"PKY1": -math.pi * 1e-7, "PDY1": 1.0000000000000002, "QSX1": -0.0,
              "PCY1": 1e300}
    out = write_tir(tmp_path / "out.tir", model, params.with_values(**tricky))
    again = load_tir(out)[1]
    for name, value in tricky.items():
        assert again[name] == value and math.copysign(1, again[name]) == math.copysign(1, value)


@pytest.mark.parametrize(("prefix", "newline", "encoding"), [
    (b"\xef\xbb\xbf", "\r\n", "utf-8"), (b"", "\r", "latin-1"), (b"", "\n", "utf-8")])
def test_bom_encodings_and_line_endings_survive(tmp_path: Path, prefix: bytes, newline: str,
                                                encoding: str) -> None:
    text = ("$ width 205 mm, 2.2 bar, 25 °C\n[MODEL]\nFITTYP = 61\n[DIMENSION]\n"
            "UNLOADED_RADIUS = 0.3135\n[VERTICAL]\nFNOMIN = 4000").replace("\n", newline)
    source = tmp_path / "in.tir"
    source.write_bytes(prefix + text.encode(encoding))
    model, params = load_tir(source)
    assert params["FNOMIN"] == 4000.0
    same = write_tir(tmp_path / "same.tir", model, params)
    assert same.read_bytes() == source.read_bytes()
    changed = write_tir(tmp_path / "changed.tir", model, params.with_values(FNOMIN=4100.0))
    raw = changed.read_bytes()
    assert raw.startswith(prefix + b"$ width") and "°".encode(encoding) in raw
    assert load_tir(changed)[1]["FNOMIN"] == 4100.0

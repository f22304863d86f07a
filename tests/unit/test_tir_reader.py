"""The .tir reader: every shared and bundled file, dialects, units, aliases, defaults and
one test per kind of bad input (each a PropertyFileError naming file, line and key)."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from tyrefit import models
from tyrefit.core import ModelTraits
from tyrefit.errors import PropertyFileError
from tyrefit.io.tir.document import parse_tir, parse_tir_text
from tyrefit.io.tir.tir import load_tir, read_tir
from tyrefit.params import ParameterSpec, ParamTable

#: file → (model, dialect, FNOMIN, UNLOADED_RADIUS), from shared/data/tir/LICENSES.md
SHARED = {
    "FSAE_Defaults.tir": ("mf61", "MF_61", 1000.0, 0.26),
    "MagicFormula52_Paramerters.tir": ("mf52", "MF_05", 9416.6, None),
    "MagicFormula61_Paramerters.tir": ("mf61", "MF_61", 6752.0, 0.393581),
    "MagicFormula62_Paramerters.tir": ("mf62", "MF_62", 6752.0, 0.393581),
    "Model_Unstable.tir": ("mf61", "MF_61", 5260.0, 0.33903),
    "PacejkaBook_Defaults.tir": ("mf61", "MF_61", 4000.0, 0.3135),
    "chrono_335_65R22_5_G275MSA_40psi.tir": ("mf52", "MF_05", 16929.0, 0.4987),
    "chrono_335_65R22_5_G275MSA_60psi.tir": ("mf52", "PAC2002", 21674.0, 0.4987),
    "chrono_335_65R22_5_G275MSA_70psi.tir": ("mf52", "MF_05", 24046.0, 0.4987),
    "chrono_335_65R22_5_G275MSA_95psi.tir": ("mf52", "MF_05", 29912.0, 0.4990),
    "chrono_CityBus_Pac02Tire.tir": ("mf52", "PAC2002", 35000.0, 0.548),
    "chrono_mf_185_80R14.tir": ("mf52", "PAC2002", 3800.0, 0.376),
    "externdata_sample.tir": ("mf61", "MF_61", 4000.0, 0.3135),
}
#: bundled files are named after their model: mf61_255_55R20.tir, gim_truck_....tir
BUNDLED = sorted(p.name for p in (Path(__file__).parents[2] / "data" / "tyres").glob("*.tir"))

MINIMAL = """[MDI_HEADER]
FILE_TYPE = 'tir'
[UNITS]
LENGTH = 'meter'
FORCE = 'newton'
ANGLE = 'radians'
MASS = 'kg'
TIME = 'second'
[MODEL]
FITTYP = 61
TYRESIDE = 'LEFT'
LONGVL = 16.7
[DIMENSION]
UNLOADED_RADIUS = 0.3135
WIDTH = 0.205
[OPERATING_CONDITIONS]
INFLPRES = 220000
NOMPRES = 220000
[VERTICAL]
FNOMIN = 4000
VERTICAL_STIFFNESS = 209651
[LATERAL_COEFFICIENTS]
PKY1 = -15.324
"""


def _write(tmp_path: Path, text: str, name: str = "tyre.tir", newline: str = "\n") -> Path:
    path = tmp_path / name
    path.write_bytes(text.replace("\n", newline).encode("utf-8"))
    return path


def _error(path: Path) -> PropertyFileError:
    with pytest.raises(PropertyFileError) as info:
        load_tir(path)
    assert info.value.path == path
    return info.value


# ------------------------------------------------------------ every real file


@pytest.mark.parametrize("name", sorted(SHARED))
def test_every_shared_file_reads(shared_tir_dir: Path, name: str) -> None:
    model, dialect, fnomin, radius = SHARED[name]
    path = shared_tir_dir / name
    got, params = load_tir(path)
    assert got == model
    assert params.meta["dialect"] == dialect
    assert params.meta["format"] == "tir"
    assert params.meta["source"] == str(path)
    assert "→" in params.meta["equation_set"] and model in params.meta["equation_set"]
    assert params["FNOMIN"] == fnomin
    if radius is not None:
        assert params["UNLOADED_RADIUS"] == radius
    assert "FNOMIN" not in params.defaulted and "UNLOADED_RADIUS" not in params.defaulted
    assert params.meta["document"].to_bytes() == path.read_bytes()


def test_bundled_files_include_every_magic_formula_version() -> None:
    assert {"mf52", "mf61", "mf62"} <= {name.split("_")[0] for name in BUNDLED}


@pytest.mark.parametrize("name", BUNDLED)
def test_every_bundled_file_reads(bundled_tyres: Path, name: str) -> None:
    model, params = load_tir(bundled_tyres / name)
    assert model == name.split("_")[0]
    assert params["FNOMIN"] > 0 and params["UNLOADED_RADIUS"] > 0


def test_documents_render_byte_identical(shared_tir_dir: Path, bundled_tyres: Path) -> None:
    for path in [*shared_tir_dir.glob("*.tir"), *bundled_tyres.glob("*.tir")]:
        assert parse_tir(path).to_bytes() == path.read_bytes(), path.name


# ------------------------------------------------------------ real-file quirks


def test_chrono_fittyp_5_reads_as_mf52_and_says_why(shared_tir_dir: Path) -> None:
    _, params = load_tir(shared_tir_dir / "chrono_335_65R22_5_G275MSA_40psi.tir")
    assert params.meta["equation_set"] == ("FITTYP = 5 / PROPERTY_FILE_FORMAT 'MF_05' → "
                                           "MF 5.2 equations (model mf52)")
    assert any("MFeval accepts only FITTYP" in n for n in params.meta["notes"])
    assert params["PDY1"] == -0.70977
    assert params["PKY1"] == -14.584
    assert params["VERTICAL_STIFFNESS"] == 4.0652e5
    assert params["FITTYP"] == 5.0
    assert math.copysign(1.0, params["PVX1"]) == -1.0  # -0.0000e+000 keeps its sign


def test_chrono_vendor_section_and_empty_strings_are_kept(shared_tir_dir: Path) -> None:
    _, params = load_tir(shared_tir_dir / "chrono_335_65R22_5_G275MSA_60psi.tir")
    assert params.extras["INFLATION_PRESSURE"] == 4.14
    assert params.extras["CONSTRUCTION"] == "0L5001"
    assert params.extras["TEST_NUMBER"] == ""
    assert params.extras["TIRE_DOT"] == ""
    assert params.extras["PROPERTY_FILE_FORMAT"] == "PAC2002"
    assert params.extras["MFSAFE1"] == -7128.0
    assert params.extras["TYRESIDE"] == "UNKNOWN"
    assert {"INFLPRES", "NOMPRES"} <= params.defaulted


def test_chrono_tables_and_duplicated_table_section(shared_tir_dir: Path) -> None:
    _, params = load_tir(shared_tir_dir / "chrono_335_65R22_5_G275MSA_60psi.tir")
    (shape,) = params.extras["[SHAPE]"]
    assert shape.header == () and len(shape.rows) == 10 and shape.rows[-1] == (0.9, 1.0)
    (bottoming,) = params.extras["[BOTTOMING_CURVE]"]
    assert bottoming.header == ("pen", "fz")
    assert bottoming.rows[-1] == (0.30546, 563080.0)
    first, last = params.extras["[DEFLECTION_LOAD_CURVE]"]
    assert len(first.rows) == 21 and first.rows[1] == (0.005, 2004.057)
    assert len(last.rows) == 3 and last.rows[2] == (0.051331381, 30150.51178)  # tabs


def test_space_and_tab_separated_tables(shared_tir_dir: Path) -> None:
    _, spaces = load_tir(shared_tir_dir / "chrono_335_65R22_5_G275MSA_40psi.tir")
    _, tabs = load_tir(shared_tir_dir / "chrono_335_65R22_5_G275MSA_70psi.tir")
    assert spaces.extras["[DEFLECTION_LOAD_CURVE]"][0].header == ("pen", "fz")
    assert len(tabs.extras["[DEFLECTION_LOAD_CURVE]"][0].rows) == 3


def test_pac2002_without_fittyp_and_pressure_aliases(shared_tir_dir: Path) -> None:
    model, params = load_tir(shared_tir_dir / "chrono_CityBus_Pac02Tire.tir")
    assert model == "mf52"
    assert params.meta["equation_set"].startswith("no FITTYP; PROPERTY_FILE_FORMAT 'PAC2002'")
    assert params["INFLPRES"] == 800000.0 and params["NOMPRES"] == 800000.0
    assert params.meta["spellings"]["INFLPRES"] == "IP"
    assert params.meta["spellings"]["NOMPRES"] == "IP_NOM"
    assert params.meta["units"]["PRESSURE"] == "pascal"
    assert "FITTYP" in params.defaulted
    assert params["QEZ5"] == -645.04


def test_pac2002_file_without_pressure_takes_spec_defaults(shared_tir_dir: Path) -> None:
    _, params = load_tir(shared_tir_dir / "chrono_mf_185_80R14.tir")
    assert params["INFLPRES"] == params["NOMPRES"] == 220000.0
    assert {"INFLPRES", "NOMPRES"} <= params.defaulted
    assert params["VERTICAL_STIFFNESS"] == 1.75e5
    assert "CONTACT_MODEL" not in params.extras  # commented out with '!'
    assert params.extras["[SHAPE]"][0].header == ("radial", "width")


def test_externdata_pac2002_style_aliases(shared_tir_dir: Path) -> None:
    _, params = load_tir(shared_tir_dir / "externdata_sample.tir")
    assert params["Q_V1"] == 7.742e-4 and params["Q_V2"] == 0.04667
    assert params["Q_CAM"] == 7.742e-4  # QFCG
    assert params["Q_FZ2"] == 15.4 and params["Q_FZ1"] == 0.0
    assert params.meta["spellings"]["Q_CAM"] == "QFCG"
    assert params.meta["units"]["FORCE"] == "Newton"
    assert params["PEX3"] == 0.0 and params["RVY4"] == 94.63
    assert params.extras["PTX1"] == 1.98  # MF 5.2 relaxation item kept for an MF 6.1 file


def test_mf52_file_takes_mfeval_reader_defaults(shared_tir_dir: Path) -> None:
    _, params = load_tir(shared_tir_dir / "MagicFormula52_Paramerters.tir")
    spec = models.get("mf52").spec
    for name in ("NOMPRES", "INFLPRES", "QSX4", "Q_FZ2", "LONGITUDINAL_STIFFNESS", "Q_RA1"):
        assert name in params.defaulted
        assert params[name] == spec[name].default
    assert params["NOMPRES"] == params["INFLPRES"] == 220000.0
    assert params["QSX4"] == 5.0 and params["Q_FZ2"] == 1e-4
    assert params["LONGITUDINAL_STIFFNESS"] == 300000.0 and params["Q_RA1"] == 0.5


def test_inertia_mass_is_not_the_units_mass(shared_tir_dir: Path) -> None:
    _, params = load_tir(shared_tir_dir / "MagicFormula61_Paramerters.tir")
    assert params["MASS"] == 10.0
    assert params.meta["units"]["MASS"] == "kg"


# ------------------------------------------------------------ syntax


def test_comments_quotes_and_number_spellings(tmp_path: Path) -> None:
    text = MINIMAL.replace("LONGVL = 16.7", "LONGVL = 1.67e+001 ! trailing bang")
    text = text.replace("WIDTH = 0.205", "WIDTH=.205$no spaces")
    text = text.replace("TYRESIDE = 'LEFT'", "TYRESIDE = 'LE$FT' $ dollar inside quotes")
    text = text.replace("PKY1 = -15.324", "PKY1 = -1.5324D+01\n! full-line bang\n"
                        "   $ indented dollar comment\nPKY2 = +1.7")
    _, params = load_tir(_write(tmp_path, text, newline="\r\n"))
    assert params["LONGVL"] == 16.7 and params["WIDTH"] == 0.205
    assert params["PKY1"] == -15.324 and params["PKY2"] == 1.7
    assert params.extras["TYRESIDE"] == "LE$FT"


def test_sections_in_any_order_give_the_same_parameters(tmp_path: Path) -> None:
    blocks = MINIMAL.split("[")
    shuffled = "[" + "[".join(reversed(blocks[1:]))
    _, a = load_tir(_write(tmp_path, MINIMAL, "a.tir"))
    _, b = load_tir(_write(tmp_path, shuffled, "b.tir"))
    assert a.to_dict() == b.to_dict()


def test_keys_are_case_insensitive_and_unknown_keys_kept(tmp_path: Path) -> None:
    text = MINIMAL.replace("PKY1 = -15.324", "pky1 = -15.324\nMY_OWN_KEY = 12.5\n"
                           "MY_NOTE = 'hello'")
    _, params = load_tir(_write(tmp_path, text))
    assert params["PKY1"] == -15.324
    assert params.meta["spellings"]["PKY1"] == "pky1"
    assert params.extras["MY_OWN_KEY"] == 12.5 and params.extras["MY_NOTE"] == "hello"


def test_duplicated_key_last_value_wins_with_a_note(tmp_path: Path) -> None:
    text = MINIMAL.replace("PKY1 = -15.324", "PKY1 = -15.324\nPKY1 = -16")
    reading = read_tir(_write(tmp_path, text))
    assert reading.params["PKY1"] == -16.0
    assert reading.duplicates["PKY1"] == [23, 24]
    assert any("PKY1 is given 2 times" in n for n in reading.params.meta["notes"])


def test_tolerant_parse_lists_every_bad_line() -> None:
    doc, problems = parse_tir_text("[MODEL]\nFITTYP = 61\nthis is not a line\n"
                                   "[BROKEN\nKEY = 'open\n", source="x.tir")
    assert [p.line for p in problems] == [3, 4, 5]
    assert doc.render() == "[MODEL]\nFITTYP = 61\nthis is not a line\n[BROKEN\nKEY = 'open\n"


# ------------------------------------------------------------ units


def test_non_si_units_are_converted_once_to_si(tmp_path: Path) -> None:
    text = (MINIMAL.replace("'meter'", "'mm'").replace("'radians'", "'deg'")
            .replace("'newton'", "'kN'")
            .replace("TIME = 'second'", "TIME = 'second'\nPRESSURE = 'bar'")
            .replace("UNLOADED_RADIUS = 0.3135", "UNLOADED_RADIUS = 313.5")
            .replace("WIDTH = 0.205", "WIDTH = 205\n[SLIP_ANGLE_RANGE]\nALPMIN = -30")
            .replace("LONGVL = 16.7", "LONGVL = 16700")
            .replace("INFLPRES = 220000", "INFLPRES = 2.2")
            .replace("NOMPRES = 220000", "NOMPRES = 2.4")
            .replace("FNOMIN = 4000", "FNOMIN = 4")
            .replace("VERTICAL_STIFFNESS = 209651", "VERTICAL_STIFFNESS = 0.209651"))
    _, params = load_tir(_write(tmp_path, text))
    assert params["UNLOADED_RADIUS"] == pytest.approx(0.3135, rel=1e-15)
    assert params["WIDTH"] == pytest.approx(0.205, rel=1e-15)
    assert params["LONGVL"] == pytest.approx(16.7, rel=1e-15)       # mm/s
    assert params["ALPMIN"] == pytest.approx(-math.pi / 6, rel=1e-15)
    assert params["INFLPRES"] == pytest.approx(2.2e5) and params["NOMPRES"] == 2.4e5
    assert params["FNOMIN"] == 4000.0
    assert params["VERTICAL_STIFFNESS"] == pytest.approx(209651.0, rel=1e-15)  # kN/mm
    assert params["PKY1"] == -15.324  # coefficients are dimensionless
    assert params.meta["units"]["LENGTH"] == "mm"


def test_pressure_defaults_to_force_over_length_squared(tmp_path: Path) -> None:
    text = MINIMAL.replace("'meter'", "'inch'").replace("UNLOADED_RADIUS = 0.3135",
                                                        "UNLOADED_RADIUS = 12.5")
    text = text.replace("INFLPRES = 220000", "INFLPRES = 32").replace(
        "NOMPRES = 220000", "NOMPRES = 32")
    _, params = load_tir(_write(tmp_path, text))
    assert params["UNLOADED_RADIUS"] == pytest.approx(0.3175)
    assert params["INFLPRES"] == pytest.approx(32 / 0.0254**2)  # N/in²


def test_unknown_unit_spelling_is_an_error(tmp_path: Path) -> None:
    err = _error(_write(tmp_path, MINIMAL.replace("'meter'", "'furlong'")))
    assert err.line == 4 and err.column == "LENGTH" and "furlong" in err.message


# ------------------------------------------------------------ model selection


def test_linked_pressure_defaults(tmp_path: Path) -> None:
    only_infl = MINIMAL.replace("NOMPRES = 220000\n", "").replace("INFLPRES = 220000",
                                                                  "INFLPRES = 250000")
    _, params = load_tir(_write(tmp_path, only_infl, "a.tir"))
    assert params["NOMPRES"] == 250000.0 and "NOMPRES" in params.defaulted
    only_nom = MINIMAL.replace("INFLPRES = 220000\n", "").replace("NOMPRES = 220000",
                                                                  "NOMPRES = 180000")
    _, params = load_tir(_write(tmp_path, only_nom, "b.tir"))
    assert params["INFLPRES"] == 180000.0 and "INFLPRES" in params.defaulted


@pytest.mark.parametrize(("fittyp", "fmt", "model"), [
    ("6", None, "mf52"), ("21", None, "mf52"), ("52", None, "mf52"), ("5", None, "mf52"),
    ("61", "'USER'", "mf61"), ("62", None, "mf62"), (None, "'MF_05'", "mf52"),
    (None, "'pac2002'", "mf52"), (None, "'MF_61'", "mf61"), (None, "'MF62'", "mf62"),
    ("61", "'PAC2002'", "mf61"), (None, "'MF5.2'", "mf52"), (None, "'MF-Tyre 6.1'", "mf61"),
    (None, "MF_05", "mf52"),
])
def test_model_selection(tmp_path: Path, fittyp: str | None, fmt: str | None,
                         model: str) -> None:
    text = MINIMAL.replace("FITTYP = 61\n", f"FITTYP = {fittyp}\n" if fittyp else "")
    if fmt:
        text = text.replace("[MODEL]\n", f"[MODEL]\nPROPERTY_FILE_FORMAT = {fmt}\n")
    got, params = load_tir(_write(tmp_path, text))
    assert got == model
    if fittyp == "61" and fmt == "'PAC2002'":
        assert any("FITTYP = 61 decides" in n for n in params.meta["notes"])


def test_generic_model_selected_by_its_tir_format(tmp_path: Path) -> None:
    spec = ParameterSpec(ParamTable("size", "DIMENSION", (
        ("UNLOADED_RADIUS", None, "m", (0.01, 5.0), "free radius"),
        ("CALPHA", 60000.0, "N/rad", None, "cornering stiffness"))).params())

    class Tiny:
        name, title = "tiny_tir", "tiny test model"
        references, options = (), {}
        traits = ModelTraits(name="tiny_tir", title="tiny test model", family="tiny",
                             spec=spec, file_format="tir",
                             tir_formats=("TINY_TIRE", "TINY", "Tiny-v2"))

    Tiny.spec = spec
    models.register(Tiny())
    try:
        for spelling in ("'TINY_TIRE'", "'tiny'", "'TINY-V2'"):
            text = (f"[MODEL]\nPROPERTY_FILE_FORMAT = {spelling}\n[UNITS]\nANGLE = 'deg'\n"
                    "[DIMENSION]\nUNLOADED_RADIUS = 0.3\nCALPHA = 1000\n")
            name, params = load_tir(_write(tmp_path, text))
            assert name == "tiny_tir"
            assert params["CALPHA"] == pytest.approx(1000 * 180 / math.pi)  # N/deg → N/rad
            assert params.meta["dialect"] == spelling.strip("'").upper()
    finally:
        models.unregister("tiny_tir")


# ------------------------------------------------------------ bad input


def test_line_without_equals_outside_a_table(tmp_path: Path) -> None:
    err = _error(_write(tmp_path, MINIMAL.replace("WIDTH = 0.205", "WIDTH 0.205")))
    assert err.line == 15 and "without '='" in err.message and "[DIMENSION]" in err.message
    assert "table sections" in err.hint


def test_non_numeric_value_for_a_numeric_parameter(tmp_path: Path) -> None:
    err = _error(_write(tmp_path, MINIMAL.replace("FNOMIN = 4000", "FNOMIN = 4000 N")))
    assert err.line == 20 and err.column == "FNOMIN" and "not a number" in err.message
    assert "[N]" in err.hint


def test_missing_value(tmp_path: Path) -> None:
    err = _error(_write(tmp_path, MINIMAL.replace("PKY1 = -15.324", "PKY1 =")))
    assert err.line == 23 and err.column == "PKY1" and "has no value" in err.message


def test_unknown_fittyp(tmp_path: Path) -> None:
    err = _error(_write(tmp_path, MINIMAL.replace("FITTYP = 61", "FITTYP = 7")))
    assert err.line == 10 and err.column == "FITTYP" and "unknown FITTYP = 7" in err.message
    assert "61: MF 6.1" in err.hint


def test_unknown_property_file_format(tmp_path: Path) -> None:
    text = MINIMAL.replace("FITTYP = 61", "PROPERTY_FILE_FORMAT = 'PAC2020'")
    err = _error(_write(tmp_path, text))
    assert err.line == 10 and "PAC2020" in err.message and "PAC2002" in err.hint


def test_user_format_needs_fittyp(tmp_path: Path) -> None:
    err = _error(_write(tmp_path, MINIMAL.replace("FITTYP = 61",
                                                  "PROPERTY_FILE_FORMAT = 'USER'")))
    assert "without FITTYP" in err.message and "FITTYP = 6" in err.hint


def test_no_fittyp_and_no_format(tmp_path: Path) -> None:
    err = _error(_write(tmp_path, MINIMAL.replace("FITTYP = 61\n", "")))
    assert "no FITTYP and no PROPERTY_FILE_FORMAT" in err.message


@pytest.mark.parametrize("name", ["FNOMIN", "UNLOADED_RADIUS"])
def test_required_values_are_never_defaulted(tmp_path: Path, name: str) -> None:
    lines = [line for line in MINIMAL.splitlines() if not line.startswith(name)]
    err = _error(_write(tmp_path, "\n".join(lines) + "\n"))
    assert err.column == name and f"required parameter {name} is missing" in err.message


def test_value_out_of_bounds_names_the_line(tmp_path: Path) -> None:
    err = _error(_write(tmp_path, MINIMAL.replace("FNOMIN = 4000", "FNOMIN = -4000")))
    assert err.line == 20 and err.column == "FNOMIN" and "bounds" in err.message


def test_empty_and_whitespace_files(tmp_path: Path) -> None:
    for text in ("", "  \r\n\t\n"):
        assert "empty file" in _error(_write(tmp_path, text)).message


def test_comment_only_file(tmp_path: Path) -> None:
    err = _error(_write(tmp_path, "$ nothing\n! here\n"))
    assert "no KEY = value lines" in err.message


def test_binary_file(tmp_path: Path) -> None:
    path = tmp_path / "tyre.tir"
    path.write_bytes(b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR")
    assert "binary file" in _error(path).message


def test_missing_file(tmp_path: Path) -> None:
    assert "no such file" in _error(tmp_path / "absent.tir").message


@pytest.mark.parametrize(("cut_after", "message"), [
    ("TYRESIDE = 'LE", "unterminated quoted string"),
    ("[DIMEN", "without closing ']'"),
    ("PKY1 = -15.3e+", "not a number"),
    ("VERTICAL_STIF", "without '='"),
])
def test_truncated_file(tmp_path: Path, cut_after: str, message: str) -> None:
    text = MINIMAL.replace("VERTICAL_STIFFNESS = 209651", "PKY1 = -15.3e+01\n"
                           "VERTICAL_STIFFNESS = 209651")
    cut = text.index(cut_after) + len(cut_after)
    err = _error(_write(tmp_path, text[:cut]))
    assert message in err.message and err.line == text[:cut].count("\n") + 1


def test_a_duplicated_key_means_its_last_value_in_reader_checker_and_writer(
        tmp_path: Path, bundled_tyres: Path) -> None:
    """FITTYP 61 then 62, PKY1 −45 then −30: every part of the chain takes the last."""
    from tyrefit.io.tir.lint import lint_tir
    from tyrefit.tyre import load

    text = (bundled_tyres / "mf61_fsae_defaults.tir").read_text()
    text = text.replace("FITTYP                   =    61",
                        "FITTYP                   =    61\nFITTYP = 62", 1)
    text = text.replace("PKY1                     =    -45",
                        "PKY1 = -45\nPKY1 = -30", 1)
    path = _write(tmp_path, text)
    name, params = load_tir(path)
    assert name == "mf62" and params["PKY1"] == -30
    notes = " ".join(f.message for f in lint_tir(path).findings)
    assert "given 2 times" in notes
    out = tmp_path / "out.tir"
    load(path).save(out)
    written = out.read_text()
    assert written.count("FITTYP") == 1 and written.count("PKY1 ") <= 1
    assert load_tir(out)[0] == "mf62" and load_tir(out)[1]["PKY1"] == -30

"""``.tir`` files written by other tools: one small hand-written fixture per dialect feature
seen in public files (ADAMS PAC2002 and MF-Tyre exports, TNO MF-Tyre / MF-Swift, Chrono,
FM_EXPORT_TIR truck files, FTire-style headers), read by ``load_tir``/``lint_tir`` and the
``check``/``eval`` commands."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

import tyrefit
from tyrefit.cli.main import cli
from tyrefit.errors import PropertyFileError
from tyrefit.io.tir.document import parse_tir
from tyrefit.io.tir.lint import lint_tir
from tyrefit.io.tir.tir import load_tir, write_tir

#: an ADAMS PAC2002-style file (no FITTYP), trimmed to what a plausible tyre needs
PAC2002 = """[MDI_HEADER]
FILE_TYPE                ='tir'
FILE_VERSION             =3.0
FILE_FORMAT              ='ASCII'
! : TIRE_VERSION :      PAC2002
! : COMMENT :           Tyre 205/60R15, hand-written test file
$----------------------------------------------------------------units
[UNITS]
LENGTH                   ='meter'
FORCE                    ='newton'
ANGLE                    ='radians'
MASS                     ='kg'
TIME                     ='second'
$----------------------------------------------------------------model
[MODEL]
PROPERTY_FILE_FORMAT     ='PAC2002'
USE_MODE                 = 14                   $Tyre use switch (IUSED)
LONGVL                   = 16.6                 $Measurement speed
TYRESIDE                 = 'LEFT'               $Mounted side of tyre
[DIMENSION]
UNLOADED_RADIUS          = 0.3135               $Free tyre radius
WIDTH                    = 0.205
[SHAPE]
{radial width}
 1.0    0.0
 0.9    1.0
[VERTICAL]
VERTICAL_STIFFNESS       = 2.0e+005
FNOMIN                   = 4000                 $Nominal wheel load
[SLIP_ANGLE_RANGE]
ALPMIN                   = -0.5
ALPMAX                   = 0.5
[LONGITUDINAL_COEFFICIENTS]
PCX1                     = 1.6
PDX1                     = 1.2
PKX1                     = 22.0
[LATERAL_COEFFICIENTS]
PCY1                     = 1.35
PDY1                     = 1.05
PDY2                     = -0.18
PEY1                     = -0.5
PKY1                     = -20.0
PKY2                     = 2.0
[ALIGNING_COEFFICIENTS]
QBZ1                     = 10.0
QCZ1                     = 1.2
QDZ1                     = 0.09
QEZ1                     = -1.5
"""


def _write(tmp_path: Path, text: str, name: str = "tyre.tir", newline: str = "\n",
           encoding: str = "utf-8") -> Path:
    path = tmp_path / name
    path.write_bytes(text.replace("\n", newline).encode(encoding))
    return path


def _lateral(path: Path, alpha_deg: float = 5.0) -> tuple[float, float]:
    """(Fy [N], Mz [N*m]) at Fz = 4 kN and ``alpha_deg``, through the public API."""
    out = tyrefit.load(path).evaluate(fz=np.array([4000.0]),
                                      alpha=np.radians([alpha_deg]))
    return float(out.fy[0]), float(out.mz[0])


def _messages(path: Path, severity: str) -> list[str]:
    return [f.message for f in lint_tir(path).findings if f.severity == severity]


def test_fixture_is_a_plausible_iso_w_tyre(tmp_path: Path) -> None:
    fy, mz = _lateral(_write(tmp_path, PAC2002))
    assert -1.5 * 1.05 * 4000 < fy < -1000.0  # ISO-W: alpha > 0 gives Fy < 0
    assert mz > 0.0  # pneumatic trail behind the contact centre
    assert lint_tir(_write(tmp_path, PAC2002)).sound


# ------------------------------------------------------------------ syntax


def test_crlf_tabs_lowercase_keys_and_indentation(tmp_path: Path) -> None:
    text = "".join(
        " " + line.split("=", 1)[0].strip().lower() + "\t=\t" + line.split("=", 1)[1]
        + "\n" if "=" in line and not line.startswith(("$", "!")) else line + "\n"
        for line in PAC2002.splitlines())
    path = _write(tmp_path, text, newline="\r\n")
    assert parse_tir(path).render() == text.replace("\n", "\r\n")
    _, params = load_tir(path)
    assert params["FNOMIN"] == 4000.0 and params["PKY1"] == -20.0
    assert _lateral(path) == _lateral(_write(tmp_path, PAC2002, "plain.tir"))


def test_number_spellings_and_comments_without_spaces(tmp_path: Path) -> None:
    text = (PAC2002.replace("PCY1                     = 1.35", "PCY1=1.35D+00")
            .replace("PDY1                     = 1.05", "PDY1 = +1.05e+00!peak")
            .replace("QCZ1                     = 1.2", "QCZ1 = 12.E-1$shape")
            .replace("PEY1                     = -0.5", "PEY1 = -.5"))
    _, params = load_tir(_write(tmp_path, text))
    assert (params["PCY1"], params["PDY1"], params["QCZ1"], params["PEY1"]) == \
        (1.35, 1.05, 1.2, -0.5)


def test_cr_only_line_endings_and_latin1_bom_file(tmp_path: Path) -> None:
    text = PAC2002.replace("hand-written test file", "road 25 \xb0C")
    cr = _write(tmp_path, text, "cr.tir", newline="\r", encoding="latin-1")
    bom = tmp_path / "bom.tir"
    bom.write_bytes(b"\xef\xbb\xbf" + text.encode("utf-8"))
    assert load_tir(cr)[1]["FNOMIN"] == load_tir(bom)[1]["FNOMIN"] == 4000.0


def test_quoted_numbers_are_read_with_a_warning(tmp_path: Path) -> None:
    text = PAC2002.replace("= 4000 ", "= '4000'").replace(
        "PROPERTY_FILE_FORMAT     ='PAC2002'", "PROPERTY_FILE_FORMAT ='PAC2002'\nFITTYP = '6'")
    path = _write(tmp_path, text)
    model, params = load_tir(path)
    assert model == "mf52" and params["FNOMIN"] == 4000.0 and params["FITTYP"] == 6.0
    warned = [f for f in lint_tir(path).findings if "in quotes" in f.message]
    assert {f.parameter for f in warned} == {"FNOMIN", "FITTYP"}
    assert all(f.severity == "warning" for f in warned)


def test_unreadable_required_value_is_one_error(tmp_path: Path) -> None:
    report = lint_tir(_write(tmp_path, PAC2002.replace("= 4000 ", "= 4000,5")))
    errors = [f for f in report.findings if f.severity == "error"]
    assert len(errors) == 1 and errors[0].parameter == "FNOMIN" and errors[0].line == 29


def test_duplicate_key_last_value_wins_with_a_warning(tmp_path: Path) -> None:
    path = _write(tmp_path, PAC2002.replace("PKY2 ", "PKY1 = -18.0\nPKY2 "))
    assert load_tir(path)[1]["PKY1"] == -18.0
    assert any("given 2 times" in m for m in _messages(path, "warning"))


def test_empty_value_of_an_unknown_key_is_kept(tmp_path: Path) -> None:
    text = PAC2002.replace("USE_MODE ", "MFSAFE3 =\nTYPE ='CAR'\nUSE_MODE ")
    _, params = load_tir(_write(tmp_path, text))
    assert params.extras["MFSAFE3"] == "" and params.extras["TYPE"] == "CAR"


def test_ftire_style_comment_block_in_the_header(tmp_path: Path) -> None:
    text = PAC2002.replace("FILE_FORMAT              ='ASCII'\n",
                           "FILE_FORMAT              ='ASCII'\n(COMMENTS)\n{comment_string}\n"
                           " 'Tire Dimension - 205/60 R 15'\n 'Pressure - 2.00 bar'\n")
    _, params = load_tir(_write(tmp_path, text))
    (table,) = params.extras["[MDI_HEADER]"]
    assert table.block == "COMMENTS" and table.header == ("comment_string",)
    assert table.rows == (("Tire Dimension - 205/60 R 15",), ("Pressure - 2.00 bar",))


# ------------------------------------------------------------------ sections


def test_vendor_section_with_free_text_is_kept_and_not_fatal(tmp_path: Path) -> None:
    vendor = ("[GOODYEAR]\nCONSTRUCTION          =          '0L5001'\n"
              "INFLATION_PRESSURE    =               6.5\n"
              "measured on the flat track, see report 12\n")
    text = PAC2002.replace("$-----------------------------------------------------------"
                           "-----units\n", vendor, 1)
    path = _write(tmp_path, text)
    model, params = load_tir(path)
    assert params.extras["INFLATION_PRESSURE"] == 6.5  # vendor units: kept as written
    report = lint_tir(path)
    assert report.sound
    assert any("[GOODYEAR]: a line without '='" in f.message and f.line == 10
               for f in report.findings)
    out = write_tir(tmp_path / "out.tir", model, params)
    assert out.read_bytes() == path.read_bytes()


def test_line_without_equals_in_a_standard_section_is_an_error(tmp_path: Path) -> None:
    text = PAC2002.replace("FNOMIN ", "4000\nFNOMIN ")
    with pytest.raises(PropertyFileError) as info:
        load_tir(_write(tmp_path, text))
    assert info.value.line == 29 and "[VERTICAL]" in info.value.message


def test_missing_sections_take_documented_defaults_with_notes(tmp_path: Path) -> None:
    path = _write(tmp_path, PAC2002)  # no [SCALING_COEFFICIENTS], no turn slip
    _, params = load_tir(path)
    assert params["LMUY"] == params["LKY"] == params["LFZO"] == 1.0
    assert {"LMUY", "PDYP1", "FZMIN"} <= params.defaulted
    notes = {f.parameter: f.message for f in lint_tir(path).findings
             if f.severity == "info"}
    assert notes["LMUY"] == "not in the file: default 1"


def test_no_header_and_no_units_section(tmp_path: Path) -> None:
    start = PAC2002.index("[MODEL]")
    path = _write(tmp_path, PAC2002[start:])
    assert load_tir(path)[1]["UNLOADED_RADIUS"] == 0.3135
    assert any(m.startswith("no [UNITS] section: SI units assumed")
               for m in _messages(path, "info"))


# ------------------------------------------------------------------ units


def _in_units(text: str, units: dict[str, str], values: dict[str, str]) -> str:
    lines = [f"{key:<25}='{spelling}'" for key, spelling in units.items()]
    start, end = text.index("[UNITS]\n") + 8, text.index("$------", text.index("[UNITS]"))
    text = text[:start] + "\n".join(lines) + "\n" + text[end:]
    for key, value in values.items():
        head = text.index(f"\n{key} ") + 1
        eq = text.index("=", head)
        stop = text.index("\n", eq)
        text = text[:eq] + f"= {value}" + text[stop:]
    return text


@pytest.mark.parametrize(("units", "values"), [
    ({"LENGTH": "mm", "FORCE": "kN", "ANGLE": "deg", "MASS": "kg", "TIME": "second",
      "PRESSURE": "bar"},
     {"UNLOADED_RADIUS": "313.5", "WIDTH": "205", "FNOMIN": "4",
      "VERTICAL_STIFFNESS": "0.2", "ALPMIN": "-28.64788975654116",
      "ALPMAX": "28.64788975654116", "LONGVL": "16600"}),
    ({"LENGTH": "Millimeters", "FORCE": "Newtons", "ANGLE": "degrees", "MASS": "kilograms",
      "TIME": "secs"},
     {"UNLOADED_RADIUS": "313.5", "WIDTH": "205", "FNOMIN": "4000",
      "VERTICAL_STIFFNESS": "200", "ALPMIN": "-28.64788975654116",
      "ALPMAX": "28.64788975654116", "LONGVL": "16600"}),
])
def test_units_sections_are_honoured(tmp_path: Path, units: dict, values: dict) -> None:
    path = _write(tmp_path, _in_units(PAC2002, units, values))
    _, params = load_tir(path)
    assert params["UNLOADED_RADIUS"] == pytest.approx(0.3135, rel=1e-12)
    assert params["FNOMIN"] == pytest.approx(4000.0, rel=1e-12)
    assert params["VERTICAL_STIFFNESS"] == pytest.approx(2.0e5, rel=1e-12)
    assert params["ALPMIN"] == pytest.approx(-0.5, rel=1e-12)
    assert params["LONGVL"] == pytest.approx(16.6, rel=1e-12)
    assert params["PKY1"] == -20.0  # coefficients are dimensionless: never scaled
    si = load_tir(_write(tmp_path, PAC2002, "si.tir"))[1]
    assert all(params[n] == pytest.approx(si[n], rel=1e-12) for n in params.spec)
    assert _lateral(path) == pytest.approx(_lateral(tmp_path / "si.tir"), rel=1e-9)


@pytest.mark.parametrize(("spelling", "pascal"), [
    ("psi", 12.1 * 6894.757293168361), ("kPa", 12100.0), ("N/mm^2", 12.1e6)])
def test_pressure_unit(tmp_path: Path, spelling: str, pascal: float) -> None:
    units = {"LENGTH": "meter", "FORCE": "newton", "ANGLE": "radians", "MASS": "kg",
             "TIME": "second", "PRESSURE": spelling}
    text = _in_units(PAC2002, units, {}).replace("[VERTICAL]\n",
                                                 "[OPERATING_CONDITIONS]\nINFLPRES = 12.1\n"
                                                 "NOMPRES = 12.1\n[VERTICAL]\n")
    _, params = load_tir(_write(tmp_path, text))
    assert params["NOMPRES"] == pytest.approx(pascal, rel=1e-12)


def test_implausible_dimension_warns_about_units(tmp_path: Path) -> None:
    path = _write(tmp_path, PAC2002.replace("= 0.3135 ", "= 313.5  "))
    (warning,) = [f for f in lint_tir(path).findings
                  if f.parameter == "UNLOADED_RADIUS" and f.severity == "warning"]
    assert "plausible range" in warning.message and "LENGTH = 'meter'" in warning.message


# ------------------------------------------------------------------ dialect choice


@pytest.mark.parametrize(("model_lines", "model"), [
    ("PROPERTY_FILE_FORMAT ='MF-TYRE'\nTYPE ='CAR'\nFITTYP = 5", "mf52"),
    ("PROPERTY_FILE_FORMAT = 'MF_05'\nFITTYP = 52", "mf52"),
    ("PROPERTY_FILE_FORMAT = 'USER'\nFITTYP = 6.0", "mf52"),
    ("PROPERTY_FILE_FORMAT = 'MF-Swift 6.1.2'", "mf61"),
    ("PROPERTY_FILE_FORMAT = 'MF-TYRE'\nFITTYP = 61", "mf61"),
    ("PROPERTY_FILE_FORMAT = 'MF-Tyre/MF-Swift 6.2'", "mf62"),
    ("PROPERTY_FILE_FORMAT = 'PAC02'", "mf52"),
])
def test_format_and_fittyp_spellings(tmp_path: Path, model_lines: str, model: str) -> None:
    text = PAC2002.replace("PROPERTY_FILE_FORMAT     ='PAC2002'", model_lines)
    assert load_tir(_write(tmp_path, text))[0] == model


@pytest.mark.parametrize(("fmt", "message"), [
    ("MF-TYRE", "without FITTYP"), ("TNO", "without FITTYP"), ("FTIRE", "COSIN FTire"),
    ("CDTire", "CDTire")])
def test_formats_that_cannot_be_read_give_one_error(tmp_path: Path, fmt: str,
                                                    message: str) -> None:
    text = PAC2002.replace("PROPERTY_FILE_FORMAT     ='PAC2002'",
                           f"PROPERTY_FILE_FORMAT = '{fmt}'")
    path = _write(tmp_path, text)
    with pytest.raises(PropertyFileError) as info:
        load_tir(path)
    assert message in info.value.message and info.value.line == 16
    assert info.value.path == path
    assert [f.severity for f in lint_tir(path).findings] == ["error"]


@pytest.mark.parametrize(("text", "what"), [
    ('<!DOCTYPE html>\n<html lang="en">\n<body>[MODEL] FITTYP = 61</body>\n', "HTML"),
    ('{"FNOMIN": 4000,\n "UNLOADED_RADIUS": 0.3}\n', "JSON"),
])
def test_other_file_formats_give_one_clear_error(tmp_path: Path, text: str,
                                                 what: str) -> None:
    path = _write(tmp_path, text)
    with pytest.raises(PropertyFileError) as info:
        load_tir(path)
    assert what in info.value.message and info.value.line == 1
    report = lint_tir(path)
    assert [f.severity for f in report.findings] == ["error"] and report.model is None


def test_truncated_file_hint(tmp_path: Path) -> None:
    cut = PAC2002.index("VERTICAL_STIFFNESS") + len("VERTICAL_STIF")
    with pytest.raises(PropertyFileError) as info:
        load_tir(_write(tmp_path, PAC2002[:cut]))
    assert info.value.line == 28 and "truncated" in info.value.hint


# ------------------------------------------------------------------ tyre side, USE_MODE


def test_right_side_tyre_is_evaluated_as_written(tmp_path: Path) -> None:
    left = _write(tmp_path, PAC2002, "left.tir")
    right = _write(tmp_path, PAC2002.replace("'LEFT'", "'RIGHT'"), "right.tir")
    assert _lateral(right) == _lateral(left)  # no mirroring: MFeval's convention
    assert _lateral(right)[0] < 0.0
    (note,) = [f for f in lint_tir(right).findings if f.parameter == "TYRESIDE"]
    assert note.severity == "info" and "as written, in ISO-W" in note.message


def test_unknown_tyre_side_warns(tmp_path: Path) -> None:
    path = _write(tmp_path, PAC2002.replace("'LEFT'", "'OUTBOARD'"))
    assert any("TYRESIDE = 'OUTBOARD'" in m for m in _messages(path, "warning"))


def test_use_mode_2_file_without_longitudinal_data_is_sound(tmp_path: Path) -> None:
    text = (PAC2002.replace("= 14 ", "= 2  ").replace("PCX1                     = 1.6",
                                                     "PCX1 = 0")
            .replace("PDX1                     = 1.2", "PDX1 = 0")
            .replace("PKX1                     = 22.0", "PKX1 = 0"))
    path = _write(tmp_path, text)
    report = lint_tir(path)
    assert report.sound
    warned = {f.parameter: f.message for f in report.findings if f.severity == "warning"}
    assert "USE_MODE = 2: ADAMS does not compute this channel" in warned["PCX1"]
    assert any("ADAMS computes Fy, Mx and Mz only" in m for m in _messages(path, "info"))
    out = tyrefit.load(path).evaluate(fz=np.full(3, 4000.0), kappa=np.array([-0.1, 0, 0.1]))
    assert np.array_equal(out.fx, np.zeros(3))


def test_same_zero_coefficients_with_combined_use_mode_are_errors(tmp_path: Path) -> None:
    path = _write(tmp_path, PAC2002.replace("PCX1                     = 1.6", "PCX1 = 0"))
    report = lint_tir(path)
    assert not report.sound
    assert [f.parameter for f in report.findings if f.severity == "error"] == ["PCX1"]


def test_negative_use_mode_warns_that_adams_mirrors(tmp_path: Path) -> None:
    path = _write(tmp_path, PAC2002.replace("= 14 ", "= -14"))
    assert any("USE_MODE = -14 < 0: ADAMS mirrors" in m for m in _messages(path, "warning"))


# ------------------------------------------------------------------ command line


def test_check_and_eval_commands_on_a_dialect_file(tmp_path: Path) -> None:
    text = PAC2002.replace("'LEFT'", "RIGHT").replace("= 4000 ", "= '4000'")
    path = _write(tmp_path, text, newline="\r\n")
    runner = CliRunner()
    check = runner.invoke(cli, ["check", str(path)])
    assert check.exit_code == 0, check.output
    assert "sound (model mf52)" in check.output.splitlines()[-1]
    result = runner.invoke(cli, ["eval", str(path), "--grid", "alpha=-12:12:1 deg",
                                 "--fz", "4kN"])
    assert result.exit_code == 0, result.output
    rows = [line.split() for line in result.output.splitlines()
            if line.strip() and line.split()[0].lstrip("-").isdigit()]
    alpha = np.array([float(r[0]) for r in rows])
    header = next(line.split() for line in result.output.splitlines() if "fy" in line)
    names = [word for word in header if not word.startswith("[")]
    fy = np.array([float(r[names.index("fy")]) for r in rows])
    assert alpha.tolist() == list(range(-12, 13))
    assert np.all(fy[alpha > 0] < 0) and np.all(fy[alpha < 0] > 0)
    assert np.max(np.abs(fy)) < 1.5 * 1.05 * 4000


def test_yaw_stiffness_follows_the_angle_unit(tmp_path):
    """YAW_STIFFNESS is a moment per angle: with ANGLE = 'deg' the file's value is per
    degree and becomes N*m/rad inside."""
    from tyrefit.resources import tyres_dir

    text = (tyres_dir() / "mf61_255_55R20.tir").read_text()
    path = tmp_path / "deg.tir"
    path.write_text(text.replace("'radians'", "'deg'", 1))
    si = tyrefit.load(tyres_dir() / "mf61_255_55R20.tir").params["YAW_STIFFNESS"]
    per_degree = tyrefit.load(path).params["YAW_STIFFNESS"]
    assert per_degree == pytest.approx(si * 180.0 / math.pi)

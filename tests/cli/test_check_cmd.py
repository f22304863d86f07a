"""``tyrefit check``: exit codes, one line per finding, summary, --json, each defect."""

from __future__ import annotations

import json
import re
import sys
import types
from pathlib import Path

import pytest
from click.testing import CliRunner

from tyrefit.cli.main import cli
from tyrefit.core import Finding

BASE = Path(__file__).parents[2] / "data" / "tyres" / "mf61_255_55R20.tir"
LINE = re.compile(r"^(ERROR|WARNING|INFO) +(\S+) +(.+?)( \(line \d+\))?$")
SUMMARY = re.compile(r"^.+: (sound|has errors) \(model \w+\): (\d+) errors, (\d+) warnings, "
                     r"(\d+) notes$")


def _run(*args: str):
    return CliRunner().invoke(cli, ["check", *map(str, args)])


def _variant(tmp_path: Path, **values: str) -> Path:
    """The bundled MF 6.1 file with some values replaced (KEY=text)."""
    text = BASE.read_bytes().decode()
    for key, value in values.items():
        text, n = re.subn(rf"(?m)^({key}\s*=\s*)\S+", lambda m, v=value: m.group(1) + v, text)
        assert n == 1, key
    path = tmp_path / "variant.tir"
    path.write_bytes(text.encode())
    return path


def _findings(output: str) -> list[tuple[str, str, str]]:
    out = []
    for line in output.splitlines()[:-1]:
        m = LINE.match(line)
        assert m, line
        out.append((m.group(1), m.group(2), m.group(3)))
    return out


@pytest.mark.parametrize("name", sorted(p.name for p in (
    Path(__file__).parents[3] / "shared" / "data" / "tir").glob("*.tir")))
def test_shared_files(shared_tir_dir: Path, name: str) -> None:
    result = _run(shared_tir_dir / name)
    expected = 3 if name == "Model_Unstable.tir" else 0
    assert result.exit_code == expected, result.output
    summary = SUMMARY.match(result.output.splitlines()[-1])
    assert summary and summary.group(1) == ("has errors" if expected else "sound")
    _findings(result.output)


def test_model_unstable_reports_its_broken_items(shared_tir_dir: Path) -> None:
    result = _run(shared_tir_dir / "Model_Unstable.tir", "--json")
    assert result.exit_code == 3
    report = json.loads(result.output)
    errors = {f["parameter"] for f in report["findings"] if f["severity"] == "error"}
    warnings = {f["parameter"] for f in report["findings"] if f["severity"] == "warning"}
    assert "VERTICAL_STIFFNESS" in errors
    assert {"WIDTH", "PDY1"} <= warnings


def test_sound_file_output_and_defaults_listed(shared_tir_dir: Path) -> None:
    result = _run(shared_tir_dir / "chrono_335_65R22_5_G275MSA_40psi.tir")
    assert result.exit_code == 0
    found = _findings(result.output)
    assert ("WARNING", "PDY1") in [(s, p) for s, p, _ in found]
    assert ("WARNING", "KPUMAX") in [(s, p) for s, p, _ in found]
    summary = next(m for s, p, m in found if "take their defaults" in m)
    assert re.match(r"\d+ parameters are not in the file", summary) and "NOMPRES" in summary
    verbose = _findings(_run(shared_tir_dir / "chrono_335_65R22_5_G275MSA_40psi.tir",
                             "-v").output)
    assert ("INFO", "NOMPRES", "not in the file: default 220000 Pa") in verbose
    assert any("equation set: FITTYP = 5 / PROPERTY_FILE_FORMAT 'MF_05' → MF 5.2" in m
               for _, _, m in found)
    assert re.search(r"PDY1 .* \(line 164\)$", result.output, re.MULTILINE)


def test_quiet_hides_info_lines(shared_tir_dir: Path) -> None:
    result = _run(shared_tir_dir / "chrono_335_65R22_5_G275MSA_40psi.tir", "-q")
    assert result.exit_code == 0
    assert {s for s, _, _ in _findings(result.output)} == {"WARNING"}


def test_json_schema(shared_tir_dir: Path) -> None:
    result = _run(shared_tir_dir / "chrono_CityBus_Pac02Tire.tir", "--json")
    assert result.exit_code == 0
    report = json.loads(result.output)
    assert set(report) == {"file", "model", "dialect", "equation_set", "defaulted",
                           "findings", "summary", "status"}
    assert report["model"] == "mf52" and report["dialect"] == "PAC2002"
    assert report["status"] == "ok" and report["summary"]["errors"] == 0
    assert "FITTYP" in report["defaulted"]
    for finding in report["findings"]:
        assert set(finding) == {"severity", "parameter", "message", "line", "details"}
        assert finding["severity"] in ("error", "warning", "info")


@pytest.mark.parametrize(("values", "severity", "parameter", "text"), [
    ({"FNOMIN": "-6752"}, "ERROR", "FNOMIN", "outside its bounds"),
    ({"UNLOADED_RADIUS": "-0.39"}, "ERROR", "UNLOADED_RADIUS", "outside its bounds"),
    ({"NOMPRES": "0"}, "ERROR", "NOMPRES", "outside its bounds"),
    ({"FZMIN": "20000"}, "ERROR", "FZMIN", "inverted range"),
    ({"ALPMIN": "0.5", "ALPMAX": "-0.5"}, "ERROR", "ALPMIN", "inverted range"),
    ({"VERTICAL_STIFFNESS": "-1"}, "ERROR", "VERTICAL_STIFFNESS", "negative"),
    ({"LATERAL_STIFFNESS": "-5"}, "ERROR", "LATERAL_STIFFNESS", "negative"),
    ({"WIDTH": "0"}, "WARNING", "WIDTH", "contact-patch width is zero"),
    ({"PKY1": "-27.42"}, "WARNING", "PKY1", "positive cornering stiffness"),
    ({"PDY1": "-1.1"}, "WARNING", "PDY1", "MFeval's limit mode forces muy positive"),
    ({"FNOMIN": "20000"}, "WARNING", "FNOMIN", "outside [FZMIN, FZMAX]"),
    ({"PKY1": "oops"}, "ERROR", "PKY1", "is not a number"),
    ({"FITTYP": "7"}, "ERROR", "FITTYP", "unknown FITTYP = 7"),
])
def test_each_defect_is_reported(tmp_path: Path, values: dict[str, str], severity: str,
                                 parameter: str, text: str) -> None:
    result = _run(_variant(tmp_path, **values))
    assert result.exit_code == (3 if severity == "ERROR" else 0), result.output
    matching = [f for f in _findings(result.output) if f[:2] == (severity, parameter)]
    assert matching and text in matching[0][2], result.output


def test_unused_dialect_items_that_are_not_neutral(tmp_path: Path) -> None:
    text = BASE.read_bytes().decode().replace("[SCALING_COEFFICIENTS]\r\n",
                                              "[SCALING_COEFFICIENTS]\r\nLGAY = 0.8\r\n"
                                              "LGAZ = 1\r\n", 1)
    path = tmp_path / "lgay.tir"
    path.write_bytes(text.encode())
    result = _run(path)
    assert result.exit_code == 0
    warned = [p for s, p, _ in _findings(result.output) if s == "WARNING"]
    assert "LGAY" in warned and "LGAZ" not in warned


def test_parse_errors_are_all_listed_with_lines(tmp_path: Path) -> None:
    text = BASE.read_bytes().decode().replace("WIDTH", "WIDTH 0.3 $", 1)
    text = text.replace("[VERTICAL]", "[VERTICAL", 1)
    path = tmp_path / "broken.tir"
    path.write_bytes(text.encode())
    result = _run(path)
    assert result.exit_code == 3
    errors = [line for line in result.output.splitlines() if line.startswith("ERROR")]
    assert any("without '='" in e and e.endswith("(line 29)") for e in errors)
    assert any("without closing ']'" in e and e.endswith("(line 47)") for e in errors)


def test_missing_required_value_is_an_error(tmp_path: Path) -> None:
    text = re.sub(r"(?m)^FNOMIN.*\r\n", "", BASE.read_bytes().decode())
    path = tmp_path / "no_fnomin.tir"
    path.write_bytes(text.encode())
    result = _run(path)
    assert result.exit_code == 3
    assert ("ERROR", "FNOMIN", "required parameter FNOMIN is missing") in \
        _findings(result.output)


@pytest.mark.parametrize("content", [None, b"", b"\x00\x01binary", b" \n\t\n"])
def test_unreadable_file_exits_1(tmp_path: Path, content: bytes | None) -> None:
    path = tmp_path / "tyre.tir"
    if content is not None:
        path.write_bytes(content)
    result = _run(path)
    assert result.exit_code == 1
    assert "Traceback" not in result.output


def test_coefficient_checks_are_wired(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    calls = []

    def check_coefficients(params, version):
        calls.append((params["FNOMIN"], version))
        return [Finding("error", "Dx <= 0 over the load range", "PDX1")]

    fake = types.ModuleType("tyrefit.models.mf.checks")
    fake.check_coefficients = check_coefficients
    monkeypatch.setitem(sys.modules, "tyrefit.models.mf.checks", fake)
    result = _run(BASE)
    assert calls == [(6752.0, "61")]
    assert result.exit_code == 3
    assert re.search(r"^ERROR +PDX1 +Dx <= 0 over the load range \(line \d+\)$",
                     result.output, re.MULTILINE)


def test_the_bundled_toml_tyre_is_sound():
    from tyrefit.resources import tyres_dir

    result = CliRunner().invoke(cli, ["check", str(tyres_dir() / "guo_xu_passenger.toml")])
    assert result.exit_code == 0, result.output
    assert "sound" in result.output and "ERROR" not in result.output


def test_a_file_that_is_no_property_file_is_one_line(tmp_path):
    path = tmp_path / "README.md"
    path.write_text("# a readme\n\nsome text\n")
    result = CliRunner().invoke(cli, ["check", str(path)])
    assert result.exit_code == 1
    assert "not a recognised tyre property file" in result.output
    assert result.output.count("\n") <= 1


@pytest.mark.parametrize("kind", ["folder", "fifo", "loop"])
def test_odd_paths_as_tyre_give_the_same_message_in_eval_and_check(tmp_path, kind):
    import os

    path = tmp_path / "odd.tir"
    if kind == "folder":
        path.mkdir()
    elif kind == "fifo":
        os.mkfifo(path)
    else:
        other = tmp_path / "other.tir"
        path.symlink_to(other)
        other.symlink_to(path)
    expected = {"folder": "a folder", "fifo": "not a regular file",
                "loop": "a loop of symbolic links"}[kind]
    for args in (["eval", str(path), "--fz", "4000"], ["check", str(path)]):
        result = CliRunner().invoke(cli, args)
        assert result.exit_code == 1, (args, result.output)
        assert expected in result.output and "Traceback" not in result.output


def test_a_large_junk_file_stops_early_and_repeated_findings_are_capped(tmp_path):
    path = tmp_path / "junk.tir"
    path.write_text("".join(f"junk line {i} without structure\n" for i in range(200_000)))
    result = CliRunner().invoke(cli, ["check", str(path)])
    assert result.exit_code == 3
    lines = result.output.strip().splitlines()
    assert "not a .tir property file" in lines[0] and "reading stopped" in lines[0]
    assert len(lines) < 30 and "more lines that do not parse" in result.output
    result = CliRunner().invoke(cli, ["eval", str(path), "--fz", "1000"])
    assert result.exit_code == 1 and "not a .tir property file" in result.output


def test_a_folder_as_measurement_is_the_same_one_line_in_every_command(tmp_path):
    folder = tmp_path / "run.dat"
    folder.mkdir()
    for args in (["inspect", str(folder)], ["fit", str(folder), "--model", "mf61"],
                 ["convert", str(folder), "-o", str(tmp_path / "x.csv")]):
        result = CliRunner().invoke(cli, args)
        assert result.exit_code == 1, (args, result.output)
        assert "a folder, not a measurement file" in result.output

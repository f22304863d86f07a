"""The file system refusing (full disk, size limit, long names, unwritable places) is one
line and exit 1, never a traceback, and leaves no partial output."""

from __future__ import annotations

import resource
import subprocess
import sys

import pytest
from click.testing import CliRunner

from tyrefit.cli.main import cli


def _limit_file_size() -> None:
    resource.setrlimit(resource.RLIMIT_FSIZE, (20_000, 20_000))


@pytest.mark.parametrize("command", [
    ["sweep", "-q", "-o", "map.csv"],
    ["eval", "--grid", "alpha=-12:12:0.01 deg", "--fz", "4000", "-o", "points.csv"],
])
def test_a_file_size_limit_is_one_line_and_nothing_is_left(tmp_path, command):
    result = subprocess.run([sys.executable, "-m", "tyrefit", *command], cwd=tmp_path,
                            capture_output=True, text=True, preexec_fn=_limit_file_size,
                            timeout=120)
    assert result.returncode == 1, result.stderr
    assert result.stderr.startswith("tyrefit: error:") and "Traceback" not in result.stderr
    assert "size limit" in result.stderr
    assert list(tmp_path.iterdir()) == []


def test_an_over_long_name_is_one_line(tmp_path):
    out = tmp_path / ("a" * 300 + ".csv")
    result = CliRunner().invoke(cli, ["eval", "--fz", "4000", "-o", str(out)])
    assert result.exit_code == 1
    assert "name too long" in result.output.lower() and "Traceback" not in result.output

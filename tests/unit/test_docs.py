"""The examples users copy work: the package docstring and the README's Python block
(run from a folder that is not the source tree)."""

from __future__ import annotations

import doctest
import re
from pathlib import Path

import pytest

import tyrefit

README = Path(__file__).resolve().parents[2] / "README.md"


def test_package_docstring_examples_run():
    failures, tried = doctest.testmod(tyrefit, verbose=False)
    assert tried > 0 and failures == 0


def test_readme_python_example_runs_from_any_folder(tmp_path, monkeypatch, capsys):
    if not README.is_file():
        pytest.skip("README.md is not beside the tests (installed package)")
    block = re.search(r"## From Python\n\n```python\n(.*?)```", README.read_text(), re.S)
    assert block is not None, "README has no 'From Python' example"
    monkeypatch.chdir(tmp_path)
    exec(compile(block.group(1), str(README), "exec"), {})
    assert (tmp_path / "stiffer.tir").is_file() and (tmp_path / "sample_gim.tir").is_file()
    assert "fit gim" in capsys.readouterr().out

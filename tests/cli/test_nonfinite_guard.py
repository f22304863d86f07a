"""Files that ``tyrefit check`` calls erroneous never give NaN with exit 0 (eval, sweep,
check itself): one line naming the channels and the check's finding, nothing written."""

from __future__ import annotations

import re

import pytest
from click.testing import CliRunner

from tyrefit.cli.main import cli
from tyrefit.resources import tyres_dir


def _broken(tmp_path, key: str, value: str):
    text = (tyres_dir() / "mf61_fsae_defaults.tir").read_text()
    text, n = re.subn(rf"^{key}\s*=.*$", f"{key} = {value}", text, count=1, flags=re.M)
    assert n == 1
    path = tmp_path / f"{key.lower()}.tir"
    path.write_text(text)
    return path


@pytest.mark.parametrize(("key", "value", "finding"), [
    ("VERTICAL_STIFFNESS", "0", "VERTICAL_STIFFNESS = 0"),
    ("VERTICAL_STIFFNESS", "-2e5", "VERTICAL_STIFFNESS"),
    ("FNOMIN", "1e308", "slip stiffness"),
    ("PKY1", "-1e308", "Kya"),
])
def test_eval_refuses_non_finite_results(tmp_path, key, value, finding):
    tyre = _broken(tmp_path, key, value)
    out = tmp_path / "out.csv"
    result = CliRunner().invoke(cli, ["eval", str(tyre), "--fz", "1000", "--alpha", "0.05",
                                      "-o", str(out)])
    assert result.exit_code == 1, result.output
    assert "non-finite values" in result.output and finding in result.output
    assert "Traceback" not in result.output and "RuntimeWarning" not in result.output
    assert not out.exists()


def test_sweep_refuses_non_finite_maps(tmp_path):
    tyre = _broken(tmp_path, "VERTICAL_STIFFNESS", "0")
    out = tmp_path / "map.csv"
    result = CliRunner().invoke(cli, ["sweep", str(tyre), "-o", str(out), "-q"])
    assert result.exit_code == 1, result.output
    assert "non-finite values" in result.output and "rl at" in result.output
    assert not out.exists() and not list(tmp_path.glob("*.part"))


def test_check_of_a_zero_nominal_load_is_a_finding_not_a_traceback(tmp_path):
    tyre = _broken(tmp_path, "FNOMIN", "0")
    result = CliRunner().invoke(cli, ["check", str(tyre)])
    assert result.exit_code == 3, result.output
    assert "FNOMIN" in result.output
    assert result.exception is None or isinstance(result.exception, SystemExit)


@pytest.mark.parametrize(("args", "message"), [
    (["eval", "--grid", "alpha=-1e308:1e308:1e307", "--fz", "4000"], "not finite"),
    (["eval", "--vx", "1e308", "--fz", "4000"], "beyond any tyre"),
    (["eval", "--fz", "inf"], "cannot read"),
])
def test_absurd_numbers_in_options_are_one_line(args, message):
    result = CliRunner().invoke(cli, args)
    assert result.exit_code == 1, result.output
    assert message in result.output and "Traceback" not in result.output


def test_absurd_conditioning_numbers_are_one_line(tmp_path):
    import numpy as np
    import pandas as pd

    from tyrefit.resources import sample_path

    result = CliRunner().invoke(cli, ["inspect", str(sample_path()), "--min-hold", "nan"])
    assert result.exit_code == 1 and "shortest hold" in result.output
    n = 50
    path = tmp_path / "tiny.csv"
    pd.DataFrame({"t": np.arange(n) * 1e-300, "fz": np.full(n, 4000.0),
                  "alpha": np.linspace(0, 0.1, n), "fy": np.linspace(0, -1000, n)}
                 ).to_csv(path, index=False)
    result = CliRunner().invoke(cli, ["inspect", str(path)])
    assert result.exit_code == 1 and "faster than any rig" in result.output


def test_a_pressure_of_zero_is_refused_even_without_limits():
    result = CliRunner().invoke(cli, ["eval", "--p", "0", "--fz", "4000", "--no-limits"])
    assert result.exit_code == 1 and "must be positive" in result.output

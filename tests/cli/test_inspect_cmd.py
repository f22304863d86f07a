"""``tyrefit inspect``: text summary, --json schema, --plot, tolerances, --model/--plan."""

from __future__ import annotations

import json

import pytest
from click.testing import CliRunner
from helpers.synthetic_runs import RunSpec, synthetic_run

from tyrefit.cli.main import cli
from tyrefit.conditioning import SEGMENT_CLASSES
from tyrefit.fit.plan import default_plan
from tyrefit.io.measurements import Measurement, write_measurements


@pytest.fixture(scope="module")
def ttc_file(tmp_path_factory):
    run = synthetic_run(RunSpec(loads=(2000.0, 4000.0), warm_up=True))
    data = run.data.drop(columns=["my"])
    path = tmp_path_factory.mktemp("inspect") / "run.dat"
    write_measurements(path, Measurement(data=data), to="ttc", precision=7)
    return path


def _invoke(*args):
    return CliRunner().invoke(cli, [str(a) for a in args])


def test_json_schema(ttc_file):
    result = _invoke("inspect", ttc_file, "--json")
    assert result.exit_code == 0, result.output
    report = json.loads(result.stdout)
    assert set(report["levels"]) == {"fz", "gamma", "p", "vx"}
    assert report["levels"]["fz"] == pytest.approx([2000, 4000], abs=60)
    assert len(report["levels"]["gamma"]) == 2 and len(report["levels"]["p"]) == 1
    assert report["model"] == "mf61"
    assert set(default_plan("mf61").names()) <= set(report["stages"])
    for stage in report["stages"].values():
        assert set(stage) == {"name", "title", "status", "reason", "n_points", "frozen"}
        assert stage["status"] in ("fits", "skipped")
    my = report["stages"]["my"]
    assert my["status"] == "skipped" and "'my'" in my["reason"] and my["n_points"] == 0
    fy0 = report["stages"]["fy0"]
    assert fy0["status"] == "fits" and fy0["n_points"] > 0 and fy0["reason"] == ""
    # one held pressure (however it drifts): the pressure terms stay at their start values
    assert {"PPY1", "PPY2"} <= set(fy0["frozen"]) and "p" in fy0["frozen"]["PPY1"]
    assert not any(name.startswith("PDY") for name in fy0["frozen"])    # two loads held
    for seg in report["segments"]:
        assert {"class", "start", "stop", "kept", "reason"} <= set(seg)
        assert seg["class"] in SEGMENT_CLASSES
    assert report["convention"]["source"] == "SAE"
    assert report["format"] == "ttc"
    assert report["segment_counts"]["warm_up"] == {"total": 1, "kept": 0}


def test_text_summary(ttc_file):
    result = _invoke("inspect", ttc_file, "--segments")
    assert result.exit_code == 0, result.output
    out = result.stdout
    assert "frame     SAE in the file → ISO-W" in out
    assert "fz     [N] 1" in out and "tolerance" in out and " rows in " in out
    assert "alpha_sweep 4" in out
    assert "fit stages of mf61 (dry run: nothing fitted)" in out
    assert "  my              skipped" in out
    assert "stays at start: PPY1, PPY2" in out
    assert "warm_up" in out and "dropped" in out
    assert "FNOMIN" in out


def test_plot(tmp_path, ttc_file):
    png = tmp_path / "run.png"
    result = _invoke("inspect", ttc_file, "--plot", png, "-q")
    assert result.exit_code == 0, result.output
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    again = _invoke("inspect", ttc_file, "--plot", png)
    assert again.exit_code == 1 and "exists" in again.stderr
    bad = _invoke("inspect", ttc_file, "--plot", tmp_path / "run.jpg")
    assert bad.exit_code == 1 and ".png, .svg or .pdf" in bad.stderr


def test_tolerance_option(ttc_file):
    wide = json.loads(_invoke("inspect", ttc_file, "--json", "--tolerance",
                              "fz=300 N").stdout)
    assert wide["level_details"]["fz"]["tolerance"] == pytest.approx(300.0)
    bad = _invoke("inspect", ttc_file, "--tolerance", "fx=3 N")
    assert bad.exit_code == 1 and "--tolerance" in bad.stderr
    unit = _invoke("inspect", ttc_file, "--tolerance", "fz=3 deg")
    assert unit.exit_code == 1 and "force unit" in unit.stderr


def test_inspect_figure_returns_arrays(ttc_file):
    from tyrefit.conditioning import condition
    from tyrefit.io.measurements import read_measurements
    from tyrefit.report.inspect_plot import inspect_figure

    c = condition(read_measurements(ttc_file))
    figure, arrays = inspect_figure(c, channels=["fz", "alpha"])
    assert len(figure.axes) == 2
    assert arrays["alpha"].max() == pytest.approx(10.0, abs=0.2)     # degrees
    assert len(arrays["segments"]) == len(c.segments)
    figure.clf()


def test_model_and_plan_options(tmp_path, ttc_file):
    gim = json.loads(_invoke("inspect", ttc_file, "--json", "--model", "gim").stdout)
    assert gim["model"] == "gim"
    assert list(gim["stages"])[:len(default_plan("gim").names())] == default_plan("gim").names()
    plan = tmp_path / "plan.toml"
    plan.write_text('[plan]\nmodel = "gim"\n\n[[stage]]\nname = "only_fy"\nchannels = ["fy"]\n'
                    'vary = ["CALPHA"]\nselect = { classes = ["alpha_sweep"] }\n',
                    encoding="utf-8")
    mine = json.loads(_invoke("inspect", ttc_file, "--json", "--model", "gim", "--plan",
                              plan).stdout)
    assert next(iter(mine["stages"])) == "only_fy"
    assert mine["stages"]["only_fy"]["status"] == "fits"
    unknown = _invoke("inspect", ttc_file, "--model", "mf16")
    assert unknown.exit_code == 1 and "did you mean" in unknown.stderr
    planless = _invoke("inspect", ttc_file, "--model", "brush")
    assert planless.exit_code == 1 and "no built-in fit plan" in planless.stderr


def test_help_teaches_with_examples():
    result = _invoke("inspect", "--help")
    assert result.exit_code == 0
    assert "tyrefit inspect run12.dat --model gim" in result.output
    assert "--plan FILE" in result.output and "Nothing is fitted" in result.output

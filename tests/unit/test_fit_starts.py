"""Start values of a fit: validity ranges, nominal values for every model, geometry from
options, tyre sizes and metadata, and the template geometry flagged."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

import tyrefit
from tyrefit.fit.data import FitData
from tyrefit.fit.starts import (
    INCH,
    MIN_SLIP_RANGE,
    geometry_from_metadata,
    geometry_from_size,
    prepare_start,
    recipe_for,
    template_params,
)

MF = tyrefit.load("mf61")
ALPHA_MAX = math.radians(10.0)
NOMINAL = {"UNLOADED_RADIUS": 0.26, "FNOMIN": 1100.0, "NOMPRES": 0.9e5, "LONGVL": 11.0}


def _data(kappa_max=0.15, alpha_max=ALPHA_MAX, loads=(600.0, 1100.0, 1600.0),
          gammas=(0.0,), pressure=0.9e5, metadata=None) -> FitData:
    """Slip-angle and slip-ratio sweeps of the bundled MF tyre scaled to small loads."""
    parts, seg = [], 0
    for fz in loads:
        for gamma in gammas:
            for cls, name, top in (("alpha_sweep", "alpha", alpha_max),
                                   ("kappa_sweep", "kappa", kappa_max)):
                sweep = np.linspace(-top, top, 31)
                other = "kappa" if name == "alpha" else "alpha"
                parts.append(pd.DataFrame({"fz": fz, "gamma": gamma, name: sweep, other: 0.0,
                                           "p": pressure, "segment": seg,
                                           "segment_class": cls}))
                seg += 1
    frame = pd.concat(parts, ignore_index=True)
    out = MF.evaluate(fz=frame["fz"] * 4.0, kappa=frame["kappa"], alpha=frame["alpha"],
                      gamma=frame["gamma"])
    frame["fx"], frame["fy"] = out["fx"] / 4.0, out["fy"] / 4.0
    return FitData(frame, metadata=metadata or {})


def _covers(params, lo, hi, low, high):
    return params[lo] <= low and params[hi] >= high


def test_validity_ranges_of_the_written_parameters_contain_the_start_files():
    start = MF.params.with_values(KPUMIN=-1.5, KPUMAX=1.5, ALPMIN=-1.2, ALPMAX=1.2,
                                  CAMMIN=-0.2, CAMMAX=0.2, FZMIN=100.0, FZMAX=12000.0,
                                  PRESMIN=1.0e5, PRESMAX=4.0e5)
    params, notes = prepare_start(MF.model, _data(kappa_max=0.01,
                                                  alpha_max=math.radians(0.5)), start)
    for lo, hi in (("KPUMIN", "KPUMAX"), ("ALPMIN", "ALPMAX"), ("CAMMIN", "CAMMAX"),
                   ("FZMIN", "FZMAX")):
        assert _covers(params, lo, hi, start[lo], start[hi]), lo
    # the data's pressure (90 kPa) lies below the start file's range: widened, not moved
    assert params["PRESMIN"] < 0.9e5 and params["PRESMAX"] == 4.0e5
    assert any(n.kind == "ranges" and "KPUMIN" in n.parameters for n in notes)


def test_ranges_cover_the_data_with_a_margin_and_keep_minimum_slip_spans():
    narrow = MF.params.with_values(KPUMIN=-0.01, KPUMAX=0.01, ALPMIN=-0.02, ALPMAX=0.02,
                                   CAMMIN=-0.001, CAMMAX=0.001)
    data = _data(kappa_max=0.005, alpha_max=math.radians(0.5),
                 gammas=(0.0, math.radians(4.0)))
    params, _ = prepare_start(MF.model, data, narrow)
    assert _covers(params, "KPUMIN", "KPUMAX", -MIN_SLIP_RANGE["kappa"],
                   MIN_SLIP_RANGE["kappa"])
    assert _covers(params, "ALPMIN", "ALPMAX", -MIN_SLIP_RANGE["alpha"],
                   MIN_SLIP_RANGE["alpha"])
    assert params["CAMMAX"] > math.radians(4.0) * 1.05 and params["CAMMIN"] < -0.001
    wide = _data(kappa_max=1.4, alpha_max=0.9)
    params, _ = prepare_start(MF.model, wide, narrow)
    assert params["KPUMAX"] >= 1.4 * 1.1 and params["ALPMIN"] <= -0.9 * 1.1


def test_template_ranges_keep_the_templates_slips_and_take_loads_from_the_data():
    template = template_params(MF.model)
    params, _ = prepare_start(MF.model, _data(kappa_max=0.01), None, nominal=NOMINAL)
    for lo, hi in (("KPUMIN", "KPUMAX"), ("ALPMIN", "ALPMAX"), ("CAMMIN", "CAMMAX")):
        assert _covers(params, lo, hi, template[lo], template[hi]), lo
    assert params["FZMIN"] == pytest.approx(0.5 * 600.0)
    assert params["FZMAX"] == pytest.approx(1.3 * 1600.0)   # not the template's 10 kN
    assert params["PRESMIN"] < 0.9e5 < params["PRESMAX"] < 1.0e5
    assert params["FZMIN"] <= params["FNOMIN"] <= params["FZMAX"]


@pytest.mark.parametrize("name", ["mf61", "gim", "fiala", "guo_xu"])
def test_nominal_options_reach_every_models_own_parameters(name):
    model = tyrefit.load(name).model
    recipe = recipe_for(model)
    params, notes = prepare_start(model, _data(), None, nominal=NOMINAL)
    assert params[recipe.radius] == 0.26
    assert params["FNOMIN"] == 1100.0
    assert f"{recipe.radius} = 0.26 (given)" in [str(n) for n in notes]
    # the model's own name works as well
    own, _ = prepare_start(model, _data(), None, nominal={recipe.radius: 0.27,
                                                          "FNOMIN": 1000.0})
    assert own[recipe.radius] == 0.27


def test_nominal_values_a_model_has_no_place_for_are_reported():
    gim = tyrefit.load("gim").model
    _, notes = prepare_start(gim, _data(), None, nominal=NOMINAL)
    ignored = {p for n in notes if n.kind == "ignored" for p in n.parameters}
    assert ignored == {"NOMPRES", "LONGVL"}
    assert all(n.severity == "warning" for n in notes if n.kind == "ignored")


@pytest.mark.parametrize(("name", "length"), [("gim", "CARCASS_RADIUS"), ("guo_xu", "RE")])
def test_template_lengths_follow_the_free_radius(name, length):
    model = tyrefit.load(name).model
    template = template_params(model)
    radius = recipe_for(model).radius
    params, notes = prepare_start(model, _data(), None, nominal=NOMINAL)
    assert params[length] == pytest.approx(template[length] * 0.26 / template[radius])
    assert params[length] < params[radius]
    assert any(n.kind == "radius" and length in n.parameters for n in notes)


def test_template_geometry_is_flagged_and_given_geometry_replaces_it():
    params, notes = prepare_start(MF.model, _data(), None, nominal=NOMINAL)
    (flag,) = [n for n in notes if n.kind == "template_geometry"]
    assert flag.severity == "warning"
    assert set(flag.parameters) == {"WIDTH", "ASPECT_RATIO", "RIM_RADIUS", "RIM_WIDTH",
                                    "MASS", "IXX", "IYY", "BELT_MASS", "BELT_IXX",
                                    "BELT_IYY"}
    params, notes = prepare_start(MF.model, _data(), None, nominal=NOMINAL,
                                  geometry={"WIDTH": 0.19, "RIM_RADIUS": 0.127})
    assert params["WIDTH"] == 0.19 and params["RIM_RADIUS"] == 0.127
    (flag,) = [n for n in notes if n.kind == "template_geometry"]
    assert "WIDTH" not in flag.parameters and "RIM_RADIUS" not in flag.parameters
    # from a start file nothing is the template's
    _, notes = prepare_start(MF.model, _data(), MF.params)
    assert not [n for n in notes if n.kind == "template_geometry"]


def test_geometry_from_the_title_of_the_data():
    data = _data(metadata={"title": "Hoosier 43075 18.0x6.0-10 R25B, run 8"})
    nominal = {k: v for k, v in NOMINAL.items() if k != "UNLOADED_RADIUS"}
    params, notes = prepare_start(MF.model, data, None, nominal=nominal)
    assert params["WIDTH"] == pytest.approx(6.0 * INCH)
    assert params["RIM_RADIUS"] == pytest.approx(5.0 * INCH)
    assert params["ASPECT_RATIO"] == pytest.approx(4.0 / 6.0)
    assert params["UNLOADED_RADIUS"] == pytest.approx(9.0 * INCH)   # from the size
    assert "UNLOADED_RADIUS = 0.2286 (tyre size)" in [str(n) for n in notes]
    given, _ = prepare_start(MF.model, data, None, nominal=NOMINAL,
                             geometry={"WIDTH": 0.16})
    assert given["WIDTH"] == 0.16 and given["UNLOADED_RADIUS"] == 0.26
    # a start file's geometry stands: the size of a title replaces only the template's
    from_file, _ = prepare_start(MF.model, data, MF.params)
    assert from_file["WIDTH"] == MF.params["WIDTH"] != pytest.approx(6.0 * INCH)


@pytest.mark.parametrize(("text", "width", "aspect", "rim", "radius"), [
    ("205/60 R15", 0.205, 0.60, 7.5 * INCH, 7.5 * INCH + 0.123),
    ("255/55R20", 0.255, 0.55, 10.0 * INCH, 10.0 * INCH + 0.14025),
    ("315/80 R22.5", 0.315, 0.80, 11.25 * INCH, 11.25 * INCH + 0.252),
    ("P205/55ZR16 91V", 0.205, 0.55, 8.0 * INCH, 8.0 * INCH + 0.11275),
    ("18.0x6.0-10", 6.0 * INCH, 4.0 / 6.0, 5.0 * INCH, 9.0 * INCH),
    ("20.5x7.0-13", 7.0 * INCH, 3.75 / 7.0, 6.5 * INCH, 10.25 * INCH),
    ("18x7.5-10", 7.5 * INCH, 4.0 / 7.5, 5.0 * INCH, 9.0 * INCH),
    ("270/650 R18", 0.27, (0.325 - 9.0 * INCH) / 0.27, 9.0 * INCH, 0.325),
])
def test_geometry_from_size(text, width, aspect, rim, radius):
    g = geometry_from_size(text)
    assert g == pytest.approx({"WIDTH": width, "ASPECT_RATIO": aspect, "RIM_RADIUS": rim,
                               "UNLOADED_RADIUS": radius})


def test_texts_without_a_size_and_metadata_nominal_values():
    assert geometry_from_size("Run 12, 2020-06-01, 40 kph") == {}
    assert geometry_from_size("") == {}
    read = geometry_from_metadata({"title": "205/60 R15",
                                   "nominal": {"RIM_RADIUS": 0.2, "FNOMIN": 4000.0}})
    assert read["RIM_RADIUS"] == 0.2 and read["WIDTH"] == 0.205 and "FNOMIN" not in read


def test_a_written_fit_keeps_the_start_files_ranges(tmp_path):
    """Through the fit and the file: the written ranges contain the start file's."""
    from tyrefit.fit import default_plan
    from tyrefit.fit.session import PreparedData, run_fit
    from tyrefit.io.property_files import read_property_file

    start = MF.params.with_values(KPUMIN=-1.5, KPUMAX=1.5, ALPMIN=-1.2, ALPMAX=1.2,
                                  CAMMIN=-0.2, CAMMAX=0.2)
    data = _data(kappa_max=0.01, alpha_max=math.radians(6.0))
    result, _ = run_fit(MF.model, PreparedData(data, {}, []),
                        default_plan("mf61").only(["fy0"]), start, dynamics="steady")
    _, written = read_property_file(result.tyre().save(tmp_path / "fitted.tir"))
    for lo, hi in (("KPUMIN", "KPUMAX"), ("ALPMIN", "ALPMAX"), ("CAMMIN", "CAMMAX")):
        assert _covers(written, lo, hi, start[lo], start[hi]), lo
    assert written["FZMIN"] <= 600.0 and written["FZMAX"] >= 1600.0

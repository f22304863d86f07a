"""CSV/TSV files whose header cells carry their units: every form, the sign convention the
names imply, the notes, and the refusals of anything in doubt."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from click.testing import CliRunner
from helpers.synthetic_runs import DEG, RunSpec, synthetic_run

from tyrefit.cli.main import cli
from tyrefit.errors import InputError
from tyrefit.io.headers import parse_cell
from tyrefit.io.measurements import Measurement, read_measurements, write_measurements

PSI = 6894.757293168361


@pytest.fixture(scope="module")
def native(tmp_path_factory):
    """The reference: a run written and read back as a native file."""
    run = synthetic_run(RunSpec(loads=(1000.0,), cambers=(0.0,), warm_up=False))
    path = tmp_path_factory.mktemp("native") / "run.csv"
    write_measurements(path, Measurement(data=run.data))
    return read_measurements(path).data


# cell → (glossary channel, factor from SI to the file's unit, sign in the file)
FORMS = {
    "brackets": {"t[s]": ("t", 1, 1), "fz[N]": ("fz", 1, 1), "alpha[rad]": ("alpha", 1, 1),
                 "fy[N]": ("fy", 1, 1), "mz[N*m]": ("mz", 1, 1), "kappa[-]": ("kappa", 1, 1)},
    "parentheses, kN kph deg": {"t (s)": ("t", 1, 1), "Fz (kN)": ("fz", 1e-3, 1),
                                "alpha (deg)": ("alpha", 1 / DEG, 1),
                                "vx (kph)": ("vx", 3.6, 1), "Fy (N)": ("fy", 1, 1),
                                "p (psi)": ("p", 1 / PSI, 1)},
    "underscore": {"t_s": ("t", 1, 1), "fz_kN": ("fz", 1e-3, 1),
                   "alpha_deg": ("alpha", 1 / DEG, 1), "vx_kph": ("vx", 3.6, 1),
                   "temp_surface_degC": ("temp_surface", 1, 1), "gamma_deg": ("gamma",
                                                                               1 / DEG, 1)},
    "mixed case and spacing": {"T [S]": ("t", 1, 1), "FZ[kn]": ("fz", 1e-3, 1),
                               "Alpha [Deg]": ("alpha", 1 / DEG, 1),
                               "Fy[n]": ("fy", 1, 1), "MZ_Nm": ("mz", 1, 1)},
    "consortium names (SAE)": {"ET[s]": ("t", 1, 1), "V[km/h]": ("vx", 3.6, 1),
                               "SA[deg]": ("alpha", 1 / DEG, -1), "FY[N]": ("fy", 1, -1),
                               "FZ (kN)": ("fz", 1e-3, -1), "MZ[N-m]": ("mz", 1, -1),
                               "IA[deg]": ("gamma", 1 / DEG, 1), "SL[none]": ("kappa", 1, 1),
                               "P[kPa]": ("p", 1e-3, 1), "RL[cm]": ("rl", 100, 1)},
    "MFeval names (ISO-W)": {"FZ[N]": ("fz", 1, 1), "SA[rad]": ("alpha", 1, 1),
                             "SL[-]": ("kappa", 1, 1), "FY[N]": ("fy", 1, 1),
                             "PHIT[1/m]": ("phit", 1, 1), "VX[m/s]": ("vx", 1, 1)},
    "TYDEX names": {"RUNTIME[s]": ("t", 1, 1), "FZW[N]": ("fz", 1, 1),
                    "SLIPANGL[deg]": ("alpha", 1 / DEG, 1), "FYW[N]": ("fy", 1, 1)},
}


def _write(path, native, form, sep=","):
    columns = {}
    for cell, (name, factor, sign) in FORMS[form].items():
        values = np.zeros(len(native)) if name == "phit" else native[name].to_numpy()
        columns[cell] = sign * factor * values
    pd.DataFrame(columns).to_csv(path, sep=sep, index=False)
    return path


@pytest.mark.parametrize("form", list(FORMS))
def test_every_form_reads_the_native_values(tmp_path, native, form):
    m = read_measurements(_write(tmp_path / "run.csv", native, form))
    assert m.format == "header" and "header cells name their units" in m.notes[0]
    expected_convention = "SAE" if form.startswith("consortium") else "ISO-W"
    assert m.metadata["source_convention"] == expected_convention
    for cell, (name, _, _) in FORMS[form].items():
        if name == "phit":
            continue
        reference = native[name].to_numpy()
        np.testing.assert_allclose(m.data[name].to_numpy(), reference, rtol=1e-12,
                                   atol=1e-12 * np.max(np.abs(reference)), err_msg=cell)
    first = next(iter(FORMS[form]))
    assert any(n.startswith(f"header units read: {first} -> ") for n in m.notes)
    assert any(n.startswith(f"sign convention {expected_convention}") for n in m.notes)


def test_tsv_and_blank_separated_with_spaced_units(tmp_path, native):
    tsv = read_measurements(_write(tmp_path / "run.tsv", native, "parentheses, kN kph deg",
                                   sep="\t"))
    np.testing.assert_allclose(tsv.data["fz"], native["fz"], rtol=1e-12)
    path = tmp_path / "run.txt"
    body = "\n".join(f"{t!r} {fz / 1e3!r} {a / DEG!r}" for t, fz, a in
                     native[["t", "fz", "alpha"]].itertuples(index=False))
    path.write_text("t (s)   FZ (kN)   alpha [deg]\n" + body + "\n")
    m = read_measurements(path)
    assert m.notes[1] == "header units read: t (s) -> t s, FZ (kN) -> fz kN, alpha [deg] " \
        "-> alpha deg"
    np.testing.assert_allclose(m.data["alpha"], native["alpha"], rtol=1e-12)


def test_name_unit_only_with_a_known_unit():
    assert parse_cell("alpha_deg").name == "alpha" and parse_cell("alpha_deg").unit == "deg"
    kept = parse_cell("temp_surface")
    assert kept.name == "temp_surface" and kept.unit is None
    assert parse_cell("temp_C") is None                     # 'temp' is no channel name
    fz_set = parse_cell("fz_set")
    assert fz_set.name == "fz_set" and fz_set.unit is None


def test_convention_option_overrides_the_names(tmp_path, native):
    path = tmp_path / "run.csv"
    pd.DataFrame({"ET[s]": native["t"], "FZ[N]": native["fz"],
                  "SA[deg]": native["alpha"] / DEG}).to_csv(path, index=False)
    m = read_measurements(path, convention="ISO-W")
    np.testing.assert_allclose(m.data["fz"], native["fz"])
    assert not any(n.startswith("sign convention") for n in m.notes)


def _refused(tmp_path, header: str) -> str:
    path = tmp_path / "bad.csv"
    path.write_text(header + "\n" + ",".join(["1.0"] * len(header.split(","))) + "\n"
                    + ",".join(["2.0"] * len(header.split(","))) + "\n")
    with pytest.raises(InputError) as err:
        read_measurements(path)
    text = str(err.value)
    assert "\n" not in text and str(path) in text
    return text


def test_unknown_unit_names_the_column(tmp_path):
    text = _refused(tmp_path, "t[s],Fy[N],Fz (kNN),alpha[deg]")
    assert "bad.csv:1: column 'Fz (kNN)': unknown unit 'kNN'" in text
    assert "mapping file" in text


def test_same_channel_twice_names_the_column(tmp_path):
    text = _refused(tmp_path, "t[s],Fy[N],FY (kN),alpha[deg]")
    assert "column 'FY (kN)'" in text and "both map to 'fy'" in text
    assert "mapping file" in text


def test_unknown_name_and_missing_unit(tmp_path):
    text = _refused(tmp_path, "t[s],Fq[N],fz[N],alpha[deg]")
    assert "column 'Fq[N]': 'Fq' is not a glossary name" in text and "mapping file" in text
    text = _refused(tmp_path, "t[s],fy,fz[N],alpha[deg]")
    assert "column 'fy': the header cell names no unit for 'fy'" in text
    assert "fy[N]" in text


def test_consortium_and_glossary_signs_together_is_an_error(tmp_path):
    text = _refused(tmp_path, "ET[s],V[kph],fy[N],fz[N]")
    assert "mix the consortium layout (ET, V: SAE)" in text and "--convention" in text


def test_wrong_unit_dimension(tmp_path):
    text = _refused(tmp_path, "t[s],fy[deg],fz[N],alpha[deg]")
    assert "column 'fy[deg]'" in text and "needs a force unit" in text


def test_inspect_prints_what_it_assumed(tmp_path):
    run = synthetic_run(RunSpec(loads=(1000.0, 1500.0), cambers=(0.0,), warm_up=False))
    d = run.data
    path = tmp_path / "sweep.csv"
    pd.DataFrame({"ET[s]": d["t"], "V (kph)": d["vx"] * 3.6, "SA_deg": -d["alpha"] / DEG,
                  "IA_deg": d["gamma"] / DEG, "FX[N]": d["fx"], "FY[N]": -d["fy"],
                  "FZ (kN)": -d["fz"] / 1e3, "MZ[N-m]": -d["mz"], "P[psi]": d["p"] / PSI,
                  "SL[-]": d["kappa"]}).to_csv(path, index=False)
    result = CliRunner().invoke(cli, ["inspect", str(path)])
    assert result.exit_code == 0, result.output
    out = result.output
    assert "format header detected: header cells name their units (ET[s], V (kph)" in out
    assert "header units read: ET[s] -> t s, V (kph) -> vx kph, SA_deg -> alpha deg" in out
    assert "sign convention SAE: consortium names (ET, V)" in out
    assert "FZ (kN) converted kN → N" in out
    bad = tmp_path / "bad.csv"
    bad.write_text("t[s],fy[N],fz[Nn],alpha[deg]\n0,1,2,3\n0.1,1,2,3\n")
    result = CliRunner().invoke(cli, ["inspect", str(bad)])
    assert result.exit_code == 1 and "Traceback" not in result.output
    assert "column 'fz[Nn]': unknown unit 'Nn'" in result.output

"""TTC-like files: layout, SAE → ISO-W, units, SL/SR, and the defects real files have."""

from __future__ import annotations

import math

import numpy as np
import pytest
from helpers.synthetic_runs import DEG, RunSpec, synthetic_run, ttc_text

from tyrefit.errors import InputError
from tyrefit.io.measurements import read_measurements

HEADER = "ET\tV\tN\tSA\tIA\tRL\tRE\tP\tFX\tFY\tFZ\tMX\tMZ\tSR\tSL"
UNITS = "s\tkph\trpm\tdeg\tdeg\tcm\tcm\tkPa\tN\tN\tN\tN-m\tN-m\tnone\tnone"
ROW1 = "0.00\t40.0\t336.0\t2.0\t1.0\t30.0\t31.0\t220.0\t-50.0\t-800.0\t-4000.0\t20.0\t-30.0" \
       "\t-0.01\t0.02"
ROW2 = "0.01\t40.0\t336.0\t-2.0\t1.0\t30.0\t31.0\t220.0\t-50.0\t800.0\t-4000.0\t-20.0\t30.0" \
       "\t-0.01\t0.02"


def _write(tmp_path, text, name="run.dat", newline="\n"):
    path = tmp_path / name
    path.write_bytes(text.replace("\n", newline).encode("latin-1"))
    return path


def _file(*rows, title="Run 7 cornering", header=HEADER, units=UNITS):
    return "\n".join([title, header, units, *rows]) + "\n"


def test_sae_signs_and_units_to_iso_w(tmp_path):
    m = read_measurements(_write(tmp_path, _file(ROW1, ROW2)))
    d = m.data
    assert m.format == "ttc"
    assert d["fz"].tolist() == [4000.0, 4000.0]                 # FZ negated: loaded > 0
    assert d["alpha"].iloc[0] == pytest.approx(-2.0 * DEG)      # SA negated, deg → rad
    assert d["fy"].iloc[0] == 800.0 and d["mz"].iloc[0] == 30.0
    assert d["mx"].iloc[0] == 20.0                               # MX keeps its sign
    assert d["gamma"].iloc[0] == pytest.approx(1.0 * DEG)       # IA keeps its sign
    assert d["vx"].iloc[0] == pytest.approx(40.0 / 3.6)
    assert d["omega"].iloc[0] == pytest.approx(336.0 * 2 * math.pi / 60)
    assert d["rl"].iloc[0] == pytest.approx(0.30) and d["p"].iloc[0] == 220e3
    assert d["kappa"].iloc[0] == 0.02 and d["sr"].iloc[0] == -0.01   # kappa from SL
    notes = " | ".join(m.notes)
    assert "SA, FY, FZ, MZ negated (SAE → ISO-W; convention TTC layout default)" in notes
    assert "V converted kph → m/s" in notes and "kappa from SL" in notes
    assert m.metadata["source_convention"] == "SAE"
    assert m.metadata["moment_reference"] == "contact"


def test_fy_opposes_lateral_slip_after_import(tmp_path):
    """ISO-W: a positive slip angle gives a negative Fy (the .tir convention)."""
    run = synthetic_run(RunSpec(loads=(4000.0,), cambers=(0.0,), warm_up=False))
    path = _write(tmp_path, ttc_text(run))
    d = read_measurements(path).data
    big = d["alpha"] > 3 * DEG
    assert (d.loc[big, "fy"] < 0).all()
    small = (d["alpha"] > 0.5 * DEG) & (d["alpha"] < 2 * DEG)
    assert (d.loc[small, "mz"] > 0).mean() > 0.95


def test_crlf_trailing_separators_and_missing_units_cell(tmp_path):
    units = UNITS.rsplit("\t", 1)[0] + "\t"          # SL units cell empty
    text = _file(ROW1 + "\t", ROW2 + "\t", header=HEADER + "\t", units=units)
    m = read_measurements(_write(tmp_path, text, newline="\r\n"))
    assert len(m) == 2 and "kappa" in m.data
    assert m.data["kappa"].iloc[1] == 0.02
    assert any("units cell of SL is empty: took 'none'" in n for n in m.notes)


def test_units_typo_names_line_and_column(tmp_path):
    with pytest.raises(InputError) as err:
        read_measurements(_write(tmp_path, _file(ROW1, units=UNITS.replace("kPa", "kPaa"))))
    text = str(err.value)
    assert "column 'P'" in text and "unknown unit 'kPaa'" in text and "did you mean" in text


def test_unit_of_wrong_dimension(tmp_path):
    with pytest.raises(InputError, match=r"'SA' maps to 'alpha'.*needs a angle unit"):
        read_measurements(_write(tmp_path, _file(ROW1, units=UNITS.replace("deg", "N", 1))))


def test_non_numeric_cell_names_line_and_column(tmp_path):
    bad = ROW2.replace("\t800.0\t", "\t4.2 kN\t")
    with pytest.raises(InputError) as err:
        read_measurements(_write(tmp_path, _file(ROW1, ROW1, bad)))
    assert err.value.line == 6 and err.value.column == "FY"


def test_extra_field_names_the_line(tmp_path):
    with pytest.raises(InputError) as err:
        read_measurements(_write(tmp_path, _file(ROW1, ROW2 + "\t7\t8", ROW1)))
    assert err.value.line == 5


def test_truncated_last_line_is_dropped_with_a_note(tmp_path):
    text = _file(ROW1, ROW2) + ROW1[:20]
    m = read_measurements(_write(tmp_path, text))
    assert len(m) == 2
    assert any("last line 6 has" in n and "dropped" in n for n in m.notes)


def test_missing_units_line(tmp_path):
    text = "\n".join(["title", HEADER, ROW1, ROW2]) + "\n"
    with pytest.raises(InputError, match="no units line"):
        read_measurements(_write(tmp_path, text))


def test_dimensionless_channel_with_empty_units_cell_and_unknown_channel(tmp_path):
    header, units, row = HEADER + "\tXYZ", UNITS + "\t", ROW1 + "\t1.0"
    with pytest.raises(InputError, match="units cell of 'XYZ' is empty"):
        read_measurements(_write(tmp_path, _file(row, header=header, units=units)))
    m = read_measurements(_write(tmp_path, _file(row, header=header, units=UNITS + "\tN"),
                                 name="b.dat"))
    assert m.data["ttc_xyz"].iloc[0] == 1.0
    assert any("XYZ → ttc_xyz" in n for n in m.notes)


def test_kappa_from_sr_when_sl_missing(tmp_path):
    header = HEADER.rsplit("\t", 1)[0]
    units = UNITS.rsplit("\t", 1)[0]
    rows = [r.rsplit("\t", 1)[0] for r in (ROW1, ROW2)]
    m = read_measurements(_write(tmp_path, _file(*rows, header=header, units=units)))
    # rigs.md §4: kappa = (1 + SR) RE/RL − 1
    assert m.data["kappa"].iloc[0] == pytest.approx((1 - 0.01) * 31.0 / 30.0 - 1)
    assert any("no SL channel" in n for n in m.notes)


def test_fz_positive_in_file_declared_sae_is_refused(tmp_path):
    rows = [r.replace("-4000.0", "4000.0") for r in (ROW1, ROW2)]
    with pytest.raises(InputError) as err:
        read_measurements(_write(tmp_path, _file(*rows)))
    assert "'FZ' is positive in 100% of the loaded rows" in str(err.value)
    assert "--convention ISO-W" in str(err.value)
    m = read_measurements(tmp_path / "run.dat", convention="adapted-SAE")
    assert (m.data["fz"] > 0).all()
    assert m.data["alpha"].iloc[0] == pytest.approx(2.0 * DEG)   # adapted SAE: alpha kept


def test_slip_angle_declared_rad_but_in_degrees(tmp_path):
    with pytest.raises(InputError, match="probably in degrees"):
        read_measurements(_write(tmp_path, _file(ROW1.replace("\t2.0\t", "\t12.0\t", 1),
                                                 units=UNITS.replace("deg", "rad", 1))))


def test_pressure_in_psi_declared_kpa(tmp_path):
    rows = [r.replace("\t220.0\t", "\t12.0\t") for r in (ROW1, ROW2)]
    with pytest.raises(InputError, match="look like psi"):
        read_measurements(_write(tmp_path, _file(*rows)))


def test_duplicate_and_backwards_time(tmp_path):
    m = read_measurements(_write(tmp_path, _file(ROW1, ROW1, ROW2)))
    assert len(m) == 2
    assert any("1 rows repeat the row before exactly" in n and "line 5" in n
               for n in m.notes)
    with pytest.raises(InputError) as err:
        read_measurements(_write(tmp_path, _file(ROW2, ROW1), name="b.dat"))
    assert err.value.line == 5 and "time goes backwards" in str(err.value)


def test_nan_rows_are_reported(tmp_path):
    m = read_measurements(_write(tmp_path, _file(ROW1, ROW2.replace("800.0", "NaN"))))
    assert np.isnan(m.data["fy"].iloc[1])
    assert any("1 rows have missing values (first at line 5, column FY)" in n
               for n in m.notes)


def test_right_side_tyre_is_mirrored(tmp_path):
    m = read_measurements(_write(tmp_path, _file(ROW1)), side="right")
    assert m.data["alpha"].iloc[0] == pytest.approx(2.0 * DEG)
    assert m.data["fy"].iloc[0] == -800.0 and m.data["gamma"].iloc[0] == pytest.approx(-DEG)
    assert any("right-side tyre mirrored" in n for n in m.notes)


def test_time_stamps_printed_coarsely_keep_every_row(tmp_path):
    """ET printed with one decimal at 100 Hz: ten rows share each stamp. Every row is
    kept and time is rebuilt from the sample period (the rows were dropped before)."""
    import pandas as pd

    from tyrefit.io.measurements import Measurement, write_measurements

    n = 400
    t = np.arange(n) * 0.01
    frame = pd.DataFrame({"t": t, "fz": 1000 + 50 * np.sin(t), "alpha": 0.01 * np.sin(3 * t),
                          "fy": -800 * np.sin(3 * t)})
    path = write_measurements(tmp_path / "fine.dat", Measurement(data=frame), to="ttc")
    lines = path.read_text().splitlines()
    head = next(i for i, line in enumerate(lines) if line.startswith("ET"))
    coarse = lines[:head + 2] + [f"{float(r.split(chr(9))[0]):.1f}" + r[r.index(chr(9)):]
                                 for r in lines[head + 2:]]
    (tmp_path / "coarse.dat").write_text("\n".join(coarse) + "\n")
    m = read_measurements(tmp_path / "coarse.dat")
    assert len(m) == n
    rebuilt = m.data["t"].to_numpy()
    assert np.allclose(np.diff(rebuilt), 0.01)          # the sample period, every row
    assert np.max(np.abs(rebuilt - t)) < 0.005          # within half a stamp step
    assert any("time is rebuilt from the sample period (0.01 s" in note for note in m.notes)


def test_a_load_in_newtons_declared_as_kilonewtons_is_caught(tmp_path):
    """FZ in N under a 'kN' units cell: loads of 4 MN and Fy/Fz = 0.0002."""
    units = UNITS.split("\t")
    units[10] = "kN"
    with pytest.raises(InputError, match="probably in N") as err:
        read_measurements(_write(tmp_path, _file(ROW1, ROW2, units="\t".join(units))))
    assert err.value.column == "FZ"


def test_horizontal_forces_far_above_the_load_are_caught(tmp_path):
    units = UNITS.split("\t")
    units[9] = "kN"   # FY in N declared kN: 800 kN against a 4 kN load
    with pytest.raises(InputError, match="no tyre does that") as err:
        read_measurements(_write(tmp_path, _file(ROW1, ROW2, units="\t".join(units))))
    assert err.value.column == "FY"

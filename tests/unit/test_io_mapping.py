"""Any other CSV through a TOML mapping file."""

from __future__ import annotations

import pytest
from helpers.synthetic_runs import DEG

from tyrefit.errors import InputError
from tyrefit.io.measurements import read_measurements

DATA = """\
Zeit;Last;Schraeglauf;Seitenkraft;Bemerkung
s;kN;deg;N;-
0,00;4,0;1,5;-900,5;a
0,01;4,1;2,0;-1200,0;b
"""

MAPPING = """\
[file]
delimiter = ";"
header_line = 1
units_line = 2
decimal = ","
convention = "SAE"

[constants]
nominal_pressure = "2.2 bar"
FNOMIN = "4 kN"
vx = "60 km/h"

[columns]
"Zeit" = "t"
"Last" = { channel = "fz", unit = "kN", invert = true }
"Schraeglauf" = { channel = "alpha" }
"Seitenkraft" = { channel = "fy", unit = "N" }
"""


def _files(tmp_path, data=DATA, mapping=MAPPING):
    (tmp_path / "lab.csv").write_text(data)
    (tmp_path / "lab.toml").write_text(mapping)
    return tmp_path / "lab.csv", tmp_path / "lab.toml"


def test_mapping_reads_units_signs_and_constants(tmp_path):
    data, mapping = _files(tmp_path)
    m = read_measurements(data, mapping=mapping)
    d = m.data
    assert m.format == "mapped"
    # fz: kN → N, inverted by the mapping, then SAE → ISO-W flips it back to positive
    assert d["fz"].tolist() == [4000.0, 4100.0]
    assert d["alpha"].tolist() == pytest.approx([-1.5 * DEG, -2.0 * DEG])   # SAE flip
    assert d["fy"].tolist() == [900.5, 1200.0]
    assert d["vx"].tolist() == pytest.approx([60 / 3.6] * 2)
    assert m.metadata["nominal"] == pytest.approx({"NOMPRES": 2.2e5, "FNOMIN": 4000.0})
    notes = " | ".join(m.notes)
    assert "columns not in the mapping ignored: Bemerkung" in notes
    assert "Last negated (mapping: invert = true)" in notes
    assert "vx = 60 km/h for every row" in notes


@pytest.mark.parametrize(("old", "new", "message"), [
    ('"Schraeglauf" = { channel = "alpha" }', '"Schraeglauf" = { channel = "alfa" }',
     "did you mean 'alpha'"),
    ('"Zeit" = "t"', '"Time" = "t"', "the mapping names column 'Time'"),
    ('units_line = 2\n', 'units_line = 2\nunit_line = 2\n', "unknown key 'unit_line'"),
    ('"Seitenkraft" = { channel = "fy", unit = "N" }',
     '"Seitenkraft" = { channel = "fy", unit = "kN" }', "the mapping says 'kN'"),
    ('FNOMIN = "4 kN"', 'FNOMIN = 4000', "needs a unit"),
    ('FNOMIN = "4 kN"', 'FNOMINAL = "4 kN"', "unknown constant 'FNOMINAL'"),
])
def test_mapping_errors(tmp_path, old, new, message):
    data, mapping = _files(tmp_path, mapping=MAPPING.replace(old, new))
    with pytest.raises(InputError, match=message) as err:
        read_measurements(data, mapping=mapping)
    assert err.value.path is not None


def test_unit_is_never_guessed(tmp_path):
    data = DATA.replace("s;kN;deg;N;-", "s;kN;;N;-")
    data_path, mapping = _files(tmp_path, data=data)
    with pytest.raises(InputError, match=r"'Schraeglauf' \(alpha\) has no unit"):
        read_measurements(data_path, mapping=mapping)


def test_sample_rate_makes_time(tmp_path):
    mapping = MAPPING.replace('"Zeit" = "t"\n', "").replace(
        'convention = "SAE"', 'convention = "SAE"\nsample_rate = "50 Hz"')
    data, mapping_path = _files(tmp_path, mapping=mapping)
    m = read_measurements(data, mapping=mapping_path)
    assert m.data["t"].tolist() == [0.0, 0.02]


@pytest.mark.parametrize(("old", "new", "message"), [
    ("header_line = 1", 'header_line = "one"', "header_line = 'one': must be a whole number"),
    ("header_line = 1", "header_line = -3", "must lie between 1 and"),
    ("header_line = 1", "header_line = 99999", "must lie between 1 and"),
    ('delimiter = ";"', "delimiter = 5", "must be text"),
    ('delimiter = ";"', 'delimiter = ";;"', "must be 1 character"),
    ('decimal = ","', 'decimal = ",,"', "must be one of"),
    ('convention = "SAE"', 'convention = "SAE"\nside = 1', "side = 1: must be text"),
])
def test_mapping_values_of_the_wrong_type_are_one_line(tmp_path, old, new, message):
    data, mapping = _files(tmp_path, mapping=MAPPING.replace(old, new))
    with pytest.raises(InputError, match=message) as err:
        read_measurements(data, mapping=mapping)
    assert err.value.path is not None and err.value.line is not None


def test_a_mapping_file_that_is_not_utf8_is_named(tmp_path):
    data, mapping = _files(tmp_path)
    mapping.write_bytes(MAPPING.encode() + b"# caf\xe9\n")
    with pytest.raises(InputError, match="not UTF-8") as err:
        read_measurements(data, mapping=mapping)
    assert err.value.line == MAPPING.count("\n") + 1


def test_a_section_given_as_a_value_is_one_line(tmp_path):
    data, mapping = _files(tmp_path, mapping='columns = "x"\n' + MAPPING.split("[columns]")[0])
    with pytest.raises(InputError, match="'columns' must be a section"):
        read_measurements(data, mapping=mapping)

"""The registered Magic Formula models ``MF52``, ``MF61``, ``MF62`` and their traits."""

from __future__ import annotations

from functools import partial

from tyrefit.core import ModelTraits, range_parameters
from tyrefit.models.mf.checks import check_coefficients
from tyrefit.models.mf.model import REFERENCES, MagicFormula, asymmetry_parameters
from tyrefit.models.mf.parameters import SPECS

#: start recipe (:class:`tyrefit.fit.starts.StartRecipe` values) shared by the versions
START = {
    "pressure": ("NOMPRES", "INFLPRES"), "speed": "LONGVL", "cornering": ("PKY1",),
    "longitudinal": ("PKX1",), "lateral_friction": ("PDY1",),
    "longitudinal_friction": ("PDX1",), "vertical_stiffness": "VERTICAL_STIFFNESS",
    "template": "mf61_pacejka_book_205_60R15.tir", "limit_ranges": True,
    "geometry": ("WIDTH", "ASPECT_RATIO", "RIM_RADIUS", "RIM_WIDTH", "MASS", "IXX", "IYY",
                 "BELT_MASS", "BELT_IXX", "BELT_IYY"),
}


def _model(name: str, title: str, version: str, default_file: str,
           tir_formats: tuple[str, ...]) -> MagicFormula:
    spec = SPECS[version]
    return MagicFormula(ModelTraits(
        name=name, title=title, family="mf", spec=spec, references=REFERENCES,
        file_format="tir", tir_formats=tir_formats, default_file=default_file,
        friction=("LMUX", "LMUY"), start=START, plan="mf.toml",
        valid_ranges=range_parameters(spec),
        checks=partial(check_coefficients, version=version),
        asymmetry=asymmetry_parameters(version),
    ), version)


MF52 = _model("mf52", "Magic Formula 5.2 (MF-Tyre 5.2 / PAC2002 files)", "52",
              "mf52_235_85R16.tir", ("MF_05", "PAC2002"))
MF61 = _model("mf61", "Magic Formula 6.1 (with inflation pressure)", "61",
              "mf61_255_55R20.tir", ("MF_61",))
MF62 = _model("mf62", "Magic Formula 6.2 (MF-Tyre/MF-Swift 6.2)", "62",
              "mf62_255_55R20.tir", ("MF_62",))

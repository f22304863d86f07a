"""How a family of ``.tir`` files is spelled, and which models read ``.tir`` files.

A :class:`TirDialect` ties a family of ``.tir`` files to a registered model: the
settings it writes in ``[MODEL]`` (``PROPERTY_FILE_FORMAT``, ``FITTYP``, ...), the
alternative key spellings it reads and writes, keys that may not take defaults, and
defaults that follow another value. The Magic Formula dialects are in
:mod:`tyrefit.io.tir.mf` (which builds on this module); any other registered model with
``file_format == "tir"`` gets :func:`generic_dialect`, its spec names as the keys. The
choice for a file is :func:`tyrefit.io.tir.tir.select_dialect`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

from tyrefit import models
from tyrefit.core import TyreModel
from tyrefit.io.tir.document import TirDocument, TirLine

#: PROPERTY_FILE_FORMAT keys (``format_key`` of :mod:`tyrefit.io.tir.mf`) of other tyre models
#: ``.tir`` files, named in the error instead of a misleading "did you mean"
OTHER_FORMATS = {
    "FTIRE": "COSIN FTire", "CDTIRE": "CDTire", "CDTIRE20": "CDTire", "CDTIRE30": "CDTire",
    "PAC89": "Pacejka 1989 (PAC89)", "PAC94": "Pacejka 1994 (PAC94)",
    "PACMC": "PAC-MC motorcycle", "MFMCTYRE": "MF-MCTyre motorcycle", "TMEASY": "TMeasy",
    "RMOD": "RMOD-K", "RMODK": "RMOD-K",
}


@dataclass(frozen=True)
class TirDialect:
    """One family of ``.tir`` files and the model that evaluates it.

    ``settings``: ``[MODEL]`` items this dialect writes (``PROPERTY_FILE_FORMAT``,
    ``FITTYP``, ...); ``read_aliases``: file spelling (upper case) → spec name;
    ``write_names``: spec name → key written by this dialect; ``write_sections``: spec
    name → section, where the dialect puts an item elsewhere than the spec;
    ``required``: names that never take a default; ``linked_defaults``: name → name
    whose value it takes when only that one is given; ``positive``: names that must be
    > 0 in a written file.
    """

    name: str
    model: str
    title: str = ""
    settings: Mapping[str, float | str] = field(default_factory=dict)
    read_aliases: Mapping[str, str] = field(default_factory=dict)
    write_names: Mapping[str, str] = field(default_factory=dict)
    write_sections: Mapping[str, str] = field(default_factory=dict)
    required: tuple[str, ...] = ()
    linked_defaults: Mapping[str, str] = field(default_factory=dict)
    positive: tuple[str, ...] = ()

    def key_for(self, name: str) -> str:
        """The key this dialect writes for spec name ``name``."""
        return self.write_names.get(name, name)


@dataclass(frozen=True)
class Selection:
    """The dialect chosen for a file and why (``reason`` is shown to the user)."""

    dialect: TirDialect
    reason: str
    notes: tuple[str, ...] = ()


def setting(doc: TirDocument, key: str) -> TirLine | None:
    """The entry ``key`` (of a key given more than once, the last: the reader's rule)."""
    return doc.find(key)


def tir_models() -> tuple[dict[str, TyreModel], list[str]]:
    """Registered models that read and write ``.tir`` files by name, and the names of
    models that failed to load (they cannot claim a file; the error hint lists them)."""
    out: dict[str, TyreModel] = {}
    broken: list[str] = []
    for name in models.available():
        try:
            model = models.get(name)
        except (ImportError, AttributeError):
            broken.append(name)
            continue
        if model.traits.file_format == "tir":
            out[name] = model
    return out, broken


def model_formats(model: TyreModel) -> tuple[str, ...]:
    """The ``PROPERTY_FILE_FORMAT`` strings a model accepts (first: the one it writes)."""
    return tuple(dict.fromkeys(f for f in model.traits.tir_formats if f))


def generic_dialect(model: TyreModel, spelling: str | None = None) -> TirDialect:
    """The dialect of a non-Magic-Formula ``.tir`` model: its spec names are the keys."""
    formats = model_formats(model)
    return TirDialect(
        name=(spelling or formats[0]).upper(), model=model.name,
        title=model.traits.title or model.name,
        settings={"PROPERTY_FILE_FORMAT": formats[0]},
        required=tuple(n for n, p in model.spec.items() if p.required),
    )

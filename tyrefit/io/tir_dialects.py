"""Which model a ``.tir`` file is for, and how that family of files is spelled.

A :class:`TirDialect` ties a family of ``.tir`` files to a registered model: the
settings it writes in ``[MODEL]`` (``PROPERTY_FILE_FORMAT``, ``FITTYP``, ...), the
alternative key spellings it reads and writes, keys that may not take defaults, and
defaults that follow another value. :func:`select_dialect` chooses one for a parsed
document:

1. the Magic Formula table (:mod:`tyrefit.io.tir_mf`) decides from ``FITTYP`` and
   ``PROPERTY_FILE_FORMAT``;
2. otherwise any registered model with ``file_format == "tir"`` whose ``tir_format``
   (or one of its ``tir_formats``) equals the file's ``PROPERTY_FILE_FORMAT``
   (case-insensitive) is chosen, with its spec names as the ``.tir`` keys;
3. otherwise the file is refused with the list of known formats.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

from tyrefit import models
from tyrefit.core import TyreModel
from tyrefit.errors import PropertyFileError, did_you_mean
from tyrefit.io.tir_document import TirDocument, TirLine

#: PROPERTY_FILE_FORMAT keys (:func:`tyrefit.io.tir_mf.format_key`) of other tyre models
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
        if getattr(model, "file_format", None) == "tir":
            out[name] = model
    return out, broken


def model_formats(model: TyreModel) -> tuple[str, ...]:
    """The ``PROPERTY_FILE_FORMAT`` strings a model accepts (first: the one it writes)."""
    formats = list(getattr(model, "tir_formats", ()) or ())
    primary = getattr(model, "tir_format", None)
    if primary:
        formats.insert(0, primary)
    return tuple(dict.fromkeys(f for f in formats if f))


def generic_dialect(model: TyreModel, spelling: str | None = None) -> TirDialect:
    """The dialect of a non-Magic-Formula ``.tir`` model: its spec names are the keys."""
    formats = model_formats(model)
    return TirDialect(
        name=(spelling or formats[0]).upper(), model=model.name,
        title=getattr(model, "title", model.name),
        settings={"PROPERTY_FILE_FORMAT": formats[0]},
        required=tuple(n for n, p in model.spec.items() if p.required),
    )


def select_dialect(doc: TirDocument) -> Selection:
    """Choose the dialect (and so the model) of a parsed ``.tir`` document."""
    from tyrefit.io import tir_mf

    chosen = tir_mf.select(doc)
    if chosen is not None:
        return chosen
    fmt_line = setting(doc, "PROPERTY_FILE_FORMAT")
    fmt = str(fmt_line.value).strip() if fmt_line is not None else None
    known: dict[str, TyreModel] = {}
    loaded, broken = tir_models()
    for model in loaded.values():
        for spelling in model_formats(model):
            known.setdefault(spelling.upper(), model)
    if fmt is not None and fmt.upper() in known:
        model = known[fmt.upper()]
        dialect = generic_dialect(model, fmt)
        return Selection(dialect, f"PROPERTY_FILE_FORMAT '{fmt}' → {dialect.title} "
                                  f"(model {model.name})")
    names = sorted(set(tir_mf.FORMAT_NAMES) | set(known))
    unloadable = f" (models that failed to load: {', '.join(broken)})" if broken else ""
    other = OTHER_FORMATS.get(tir_mf.format_key(fmt)) if fmt is not None else None
    if other is not None:
        raise PropertyFileError(
            f"PROPERTY_FILE_FORMAT '{fmt}': a {other} property file; tyrefit has no model "
            "for it", path=doc.source, line=fmt_line.number, column="PROPERTY_FILE_FORMAT",
            hint="tyrefit's .tir formats: " + ", ".join(names)
            + "; a Magic Formula file gives FITTYP" + unloadable,
        )
    if fmt is None:
        raise PropertyFileError(
            "no FITTYP and no PROPERTY_FILE_FORMAT: cannot tell which tyre model the file "
            "is for", path=doc.source,
            hint="add FITTYP (5, 6, 21, 52: MF 5.2; 61: MF 6.1; 62: MF 6.2) or "
            "PROPERTY_FILE_FORMAT (" + ", ".join(f"'{n}'" for n in names) + ") to [MODEL]"
            + unloadable,
        )
    raise PropertyFileError(
        f"unknown PROPERTY_FILE_FORMAT '{fmt}'", path=doc.source, line=fmt_line.number,
        column="PROPERTY_FILE_FORMAT",
        hint=(did_you_mean(fmt, names) or "known formats: " + ", ".join(names)
              + "; a Magic Formula file can instead give FITTYP") + unloadable,
    )


def target_dialect(model: TyreModel, name: str | None) -> TirDialect:
    """The dialect called ``name`` for writing ``model`` (None: the model's default)."""
    from tyrefit.io import tir_mf

    if tir_mf.is_mf_model(model.name):
        return tir_mf.write_dialect(model.name, name)
    formats = model_formats(model)
    if not formats:
        raise PropertyFileError(
            f"model {model.name} has no .tir format",
            hint="models without a tir_format are written as TOML property files",
        )
    if name is not None and name.upper() not in {f.upper() for f in formats}:
        raise PropertyFileError(
            f"model {model.name} cannot be written as dialect '{name}'",
            hint="its .tir formats: " + ", ".join(formats),
        )
    return generic_dialect(model, name)

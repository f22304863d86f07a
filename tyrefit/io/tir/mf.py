"""The Magic Formula dialect table of the ``.tir`` reader and writer.

Everything tyrefit knows about how Magic Formula files are spelled lives here; the
parser (:mod:`tyrefit.io.tir.document`) and the reader/writer (:mod:`tyrefit.io.tir`)
stay model-agnostic.

**Version selection.** ``FITTYP`` decides when present: 5 (MF-Tyre 5.0, e.g. the Chrono
FED-Alpha files), 6 and 21 (MF 5.2, as in MFeval) and 52 → ``mf52``; 61 → ``mf61``;
62 → ``mf62``; any other value is an error. Without ``FITTYP``, ``PROPERTY_FILE_FORMAT``
decides: ``'PAC2002'``, ``'MF_05'``, ``'MF5.2'``, ``'MF_52'``, ``'MF-Tyre 5.2'`` →
``mf52``; ``'MF_61'``, ``'MF6.1'``, ``'MF-Swift 6.1.2'`` → ``mf61``; ``'MF_62'``,
``'MF6.2'`` → ``mf62`` (case and every character but letters and digits ignored).
``'USER'`` (ADAMS user-subroutine files), ``'MF-TYRE'``, ``'MF-SWIFT'`` and ``'TNO'``
name no version and need ``FITTYP``. A quoted ``FITTYP = '61'`` is read as the number.

**Aliases** (read side, every MF dialect; the original spelling is kept so a plain save
reproduces it): PAC2002 / MF-Tyre 5.x names of the vertical and loaded-radius items,
found in the ExternData sample (``[LOADED_RADIUS_COEFFICIENTS]``) and read by Chrono's
ChPac02Tire (``QFZ1``, ``QFZ2``, ``QPFZ1``, ``QV2``, ``IP``, ``IP_NOM``):
``QFZ1→Q_FZ1, QFZ2→Q_FZ2, QV1→Q_V1, QV2→Q_V2, QFCX→Q_FCX, QFCY→Q_FCY, QFCG→Q_CAM,
QPFZ1→PFZ1, IP→INFLPRES, IP_NOM→NOMPRES``. PAC2002 items with a different equation
(``QPZ1`` enters the trail as ``1 - QPZ1·dpi``, ``QPX1``, ``LGAX/LGAY/LGAZ``) are not
aliased: they are kept as extra keys.

**Defaults.** ``FNOMIN`` and ``UNLOADED_RADIUS`` are never defaulted. ``NOMPRES`` and
``INFLPRES`` are linked: when a file gives only one of them the other takes its value
(a file saying "inflation pressure 800 kPa" means the same nominal pressure); with
neither, both take the spec default (MFeval's 220000 Pa). MFeval itself would use
220000 Pa for the missing one; no reference file gives just one.

**Write profiles** (``write_tir(..., dialect=...)``), checked against the readers:
Chrono's ChPac02Tire/ChMFTire accept only ``PROPERTY_FILE_FORMAT`` ``'PAC2002'`` or
``'MF_05'``; CarMaker needs ``'MF_05'`` for MF 5.2 (IPG forum, "Tire model - missing
value"); MFeval decides by ``FITTYP`` only (6/21 → 5.2, 61, 62) and reads CRLF files;
TNO MF-Tyre 6.x files use ``PROPERTY_FILE_FORMAT = 'USER'`` with ``USER_SUB_ID = 815``
and ``FITTYP``.

========  =====  ================================================================
dialect   model  written settings
========  =====  ================================================================
MF_05     mf52   PROPERTY_FILE_FORMAT 'MF_05', FITTYP 6
PAC2002   mf52   PROPERTY_FILE_FORMAT 'PAC2002', FITTYP 6; PAC2002 names (QFZ1, QV1,
                 QFCG, QPFZ1, ..., IP / IP_NOM in [TIRE_CONDITIONS])
MF_61     mf61   PROPERTY_FILE_FORMAT 'USER', USER_SUB_ID 815, FITTYP 61
MF_62     mf62   PROPERTY_FILE_FORMAT 'USER', USER_SUB_ID 815, FITTYP 62
========  =====  ================================================================
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

from tyrefit.errors import PropertyFileError, did_you_mean
from tyrefit.io.tir.dialects import Selection, TirDialect, setting
from tyrefit.io.tir.document import TirDocument

FITTYP_MODELS = {5: "mf52", 6: "mf52", 21: "mf52", 52: "mf52", 61: "mf61", 62: "mf62"}
#: PROPERTY_FILE_FORMAT → model, keyed by :func:`format_key` (case and punctuation
#: ignored: ``'MF_05'``, ``'mf5.2'``, ``'MF-Tyre 6.1'`` ...)
FORMAT_MODELS = {
    "PAC2002": "mf52", "PAC02": "mf52", "PACEJKA2002": "mf52", "MF05": "mf52",
    "MF5": "mf52", "MF50": "mf52", "MF52": "mf52", "MF521": "mf52",
    "MFTYRE5": "mf52", "MFTYRE50": "mf52", "MFTYRE52": "mf52",
    "MF61": "mf61", "MF612": "mf61", "MFTYRE61": "mf61", "MFTYRE612": "mf61",
    "MFSWIFT61": "mf61", "MFSWIFT612": "mf61",
    "MF62": "mf62", "MF621": "mf62", "MFTYRE62": "mf62", "MFTYRE621": "mf62",
    "MFSWIFT62": "mf62", "MFSWIFT621": "mf62",
    "MFTYREMFSWIFT61": "mf61", "MFTYREMFSWIFT612": "mf61",
    "MFTYREMFSWIFT62": "mf62", "MFTYREMFSWIFT621": "mf62",
}
#: the spellings named in messages
FORMAT_NAMES = ("PAC2002", "MF_05", "MF_52", "MF_61", "MF_62")
#: format strings that name no Magic Formula version (FITTYP must decide): ADAMS
#: user-subroutine files and TNO MF-Tyre / MF-Swift files ('MF-TYRE', 'MF-SWIFT')
NEUTRAL_FORMATS = frozenset({"USER", "MFTYRE", "MFSWIFT", "MFTYREMFSWIFT", "TNO"})
EQUATIONS = {"mf52": "MF 5.2", "mf61": "MF 6.1", "mf62": "MF 6.2"}
#: FITTYP values MFeval accepts
MFEVAL_FITTYPS = frozenset({6, 21, 61, 62})

READ_ALIASES = {
    "QFZ1": "Q_FZ1", "QFZ2": "Q_FZ2", "QV1": "Q_V1", "QV2": "Q_V2", "QFCX": "Q_FCX",
    "QFCY": "Q_FCY", "QFCG": "Q_CAM", "QPFZ1": "PFZ1", "IP": "INFLPRES",
    "IP_NOM": "NOMPRES",
}
PAC2002_NAMES = {
    "Q_FZ1": "QFZ1", "Q_FZ2": "QFZ2", "Q_V1": "QV1", "Q_V2": "QV2", "Q_FCX": "QFCX",
    "Q_FCY": "QFCY", "Q_CAM": "QFCG", "PFZ1": "QPFZ1", "INFLPRES": "IP",
    "NOMPRES": "IP_NOM",
}
REQUIRED = ("FNOMIN", "UNLOADED_RADIUS")
LINKED_DEFAULTS = {"NOMPRES": "INFLPRES", "INFLPRES": "NOMPRES"}


@dataclass(frozen=True)
class _Profile:
    model: str
    settings: dict[str, float | str]
    names: dict[str, str] = field(default_factory=dict)
    sections: dict[str, str] = field(default_factory=dict)


PROFILES = {
    "MF_05": _Profile("mf52", {"PROPERTY_FILE_FORMAT": "MF_05", "FITTYP": 6.0}),
    "PAC2002": _Profile("mf52", {"PROPERTY_FILE_FORMAT": "PAC2002", "FITTYP": 6.0},
                        PAC2002_NAMES, {"INFLPRES": "TIRE_CONDITIONS",
                                        "NOMPRES": "TIRE_CONDITIONS"}),
    "MF_61": _Profile("mf61", {"PROPERTY_FILE_FORMAT": "USER", "USER_SUB_ID": 815.0,
                               "FITTYP": 61.0}),
    "MF_62": _Profile("mf62", {"PROPERTY_FILE_FORMAT": "USER", "USER_SUB_ID": 815.0,
                               "FITTYP": 62.0}),
}
#: write_tir(dialect=...) spellings, keyed by :func:`format_key` (model names work too)
_PROFILE_SPELLINGS = {
    "MF05": "MF_05", "MF5": "MF_05", "MF50": "MF_05", "MF52": "MF_05",
    "PAC2002": "PAC2002", "PAC02": "PAC2002", "MF61": "MF_61", "MF62": "MF_62",
}
DEFAULT_PROFILE = {"mf52": "MF_05", "mf61": "MF_61", "mf62": "MF_62"}


def format_key(fmt: str) -> str:
    """``'MF_05'`` → ``'MF05'``: the lookup key of a PROPERTY_FILE_FORMAT string (upper
    case, letters and digits only: ``'MF-Tyre/MF-Swift 6.2'`` → ``'MFTYREMFSWIFT62'``)."""
    return re.sub(r"[^A-Z0-9]", "", fmt.upper())


def is_mf_model(name: str) -> bool:
    """True for the Magic Formula model names."""
    return name.lower() in DEFAULT_PROFILE


def profile(name: str) -> str | None:
    """The canonical dialect name for ``name`` (``"mf52"``, ``"MF5.2"`` → ``"MF_05"``)."""
    return _PROFILE_SPELLINGS.get(format_key(name))


def write_dialect(model_name: str, name: str | None = None) -> TirDialect:
    """The Magic Formula dialect ``name`` (None: the default one of ``model_name``)."""
    key = profile(name) if name is not None else DEFAULT_PROFILE.get(model_name.lower())
    if key is None:
        raise PropertyFileError(
            f"unknown .tir dialect '{name}'",
            hint=did_you_mean(str(name), _PROFILE_SPELLINGS)
            or "Magic Formula dialects: MF_05 (MF 5.2), PAC2002 (MF 5.2 with ADAMS "
            "PAC2002 names), MF_61, MF_62",
        )
    p = PROFILES[key]
    return TirDialect(
        name=key, model=p.model, title=f"{EQUATIONS[p.model]} equations",
        settings=dict(p.settings), read_aliases=READ_ALIASES, write_names=dict(p.names),
        write_sections=dict(p.sections), required=REQUIRED,
        linked_defaults=LINKED_DEFAULTS, positive=REQUIRED,
    )


def select(doc: TirDocument) -> Selection | None:
    """The Magic Formula dialect of ``doc``, None if it is not a Magic Formula file."""
    fit_line = setting(doc, "FITTYP")
    fmt_line = setting(doc, "PROPERTY_FILE_FORMAT")
    fmt = str(fmt_line.value).strip() if fmt_line is not None else None
    key = format_key(fmt) if fmt is not None else None
    notes: list[str] = []
    if fit_line is not None:
        fittyp = fit_line.number_value
        if fittyp is None or not fittyp.is_integer() or int(fittyp) not in FITTYP_MODELS:
            raise PropertyFileError(
                f"unknown FITTYP = {fit_line.value_text}", path=doc.source,
                line=fit_line.number, column="FITTYP",
                hint="FITTYP 5, 6, 21 or 52: MF 5.2; 61: MF 6.1; 62: MF 6.2",
            )
        code = int(fittyp)
        model = FITTYP_MODELS[code]
        source = f"FITTYP = {code}" + (f" / PROPERTY_FILE_FORMAT '{fmt}'" if fmt else "")
        if key in FORMAT_MODELS and FORMAT_MODELS[key] != model:
            notes.append(f"PROPERTY_FILE_FORMAT '{fmt}' names {EQUATIONS[FORMAT_MODELS[key]]}"
                         f" but FITTYP = {code} decides")
        if code not in MFEVAL_FITTYPS:
            notes.append(f"FITTYP = {code} is read with the {EQUATIONS[model]} equations; "
                         "MFeval accepts only FITTYP 6, 21, 61 or 62 (write with dialect "
                         f"{DEFAULT_PROFILE[model]} for it)")
    elif key is None:
        return None
    elif key in FORMAT_MODELS:
        model = FORMAT_MODELS[key]
        source = f"no FITTYP; PROPERTY_FILE_FORMAT '{fmt}'"
        notes.append("no FITTYP: MFeval refuses files without it (write with dialect "
                     f"{DEFAULT_PROFILE[model]} to add FITTYP)")
    elif key in NEUTRAL_FORMATS:
        raise PropertyFileError(
            f"PROPERTY_FILE_FORMAT '{fmt}' without FITTYP: the Magic Formula version is "
            "unknown", path=doc.source, line=fmt_line.number, column="PROPERTY_FILE_FORMAT",
            hint="add FITTYP = 6 (MF 5.2), 61 (MF 6.1) or 62 (MF 6.2) to [MODEL]",
        )
    else:
        return None
    name = ("PAC2002" if key == "PAC2002" else "MF_05") if model == "mf52" \
        else DEFAULT_PROFILE[model]
    reason = f"{source} → {EQUATIONS[model]} equations (model {model})"
    return Selection(write_dialect(model, name), reason, tuple(notes))

"""Read and write tyre property files, whatever the model: ``.tir`` or TOML.

The model is chosen from the file: ``.tir`` files by their FITTYP / PROPERTY_FILE_FORMAT
(see :mod:`tyrefit.io.tir`), TOML files by their ``[model] name``. Each model says which
format it writes through its ``file_format`` attribute (``"tir"`` or ``"toml"``).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from tyrefit import models
from tyrefit.core import TyreModel
from tyrefit.errors import PropertyFileError
from tyrefit.io.input_files import require_file
from tyrefit.params import ParameterSet


def read_property_file(path: str | Path) -> tuple[TyreModel, ParameterSet]:
    """Read any supported tyre property file → (model, parameters)."""
    path = Path(path)
    kind = property_kind(path)
    if kind == "tir":
        from tyrefit.io.tir.tir import load_tir

        name, params = load_tir(path)
    else:
        from tyrefit.io.tir.toml_props import load_toml

        name, params = load_toml(path)
    return models.get(name), params


def write_property_file(
    path: str | Path, model: TyreModel, params: ParameterSet, *, overwrite: bool = False,
    **kwargs: Any,
) -> Path:
    """Write ``params`` of ``model`` in the model's own file format (atomic)."""
    fmt = model.traits.file_format
    if fmt == "tir":
        from tyrefit.io.tir.tir import write_tir

        return write_tir(path, model.name, params, overwrite=overwrite, **kwargs)
    from tyrefit.io.tir.toml_props import write_toml

    return write_toml(path, model.name, params, overwrite=overwrite)


def property_kind(path: Path) -> str:
    """``"tir"`` or ``"toml"`` by suffix, else by the first 4 kB; raise for anything else."""
    require_file(path, "a tyre property file", PropertyFileError)
    suffix = path.suffix.lower()
    if suffix == ".tir":
        return "tir"
    if suffix == ".toml":
        return "toml"
    head = path.read_bytes()[:4096]
    text = head.decode("latin-1").upper()
    if "[MDI_HEADER]" in text or "FITTYP" in text or "PROPERTY_FILE_FORMAT" in text:
        return "tir"
    if "[MODEL]" in text and "NAME" in text:
        return "toml"
    raise PropertyFileError(
        "not a recognised tyre property file",
        path=path,
        hint="tyrefit reads .tir files (Magic Formula, UA-Tire/Gim, Fiala) and TOML "
        "files with a [model] name",
    )

"""Where the bundled rigs, programmes and tyre files are.

In a source checkout they are the top-level ``rigs/`` and ``data/`` folders; in an
installed wheel they are shipped as ``tyrefit/_bundled/rigs`` and ``tyrefit/_bundled/data``.
"""

from __future__ import annotations

from pathlib import Path

_PACKAGE = Path(__file__).resolve().parent


def _bundled(name: str) -> Path:
    installed = _PACKAGE / "_bundled" / name
    if installed.is_dir():
        return installed
    return _PACKAGE.parent / name


def rigs_dir() -> Path:
    """Folder of bundled rig definitions (``*.toml``)."""
    return _bundled("rigs")


def programmes_dir() -> Path:
    """Folder of bundled test programmes (``*.toml``)."""
    return rigs_dir() / "programmes"


def data_dir() -> Path:
    """Folder of bundled data (tyre files, sample measurements)."""
    return _bundled("data")


def tyres_dir() -> Path:
    """Folder of bundled tyre property files."""
    return data_dir() / "tyres"


DEFAULT_TYRE_FILE = "mf61_255_55R20.tir"


def default_tyre_path() -> Path:
    """The bundled default tyre (an MF 6.1 passenger-car tyre)."""
    return tyres_dir() / DEFAULT_TYRE_FILE


def measurements_dir() -> Path:
    """Folder of bundled sample measurements."""
    return data_dir() / "measurements"


def sample_path(name: str = "sample_round_fsae.dat") -> Path:
    """A bundled sample measurement by file name, from any working folder."""
    from tyrefit.errors import InputError

    path = measurements_dir() / name
    if not path.is_file():
        available = sorted(p.name for p in measurements_dir().iterdir()
                           if p.suffix.lower() not in (".md", ".json"))
        raise InputError(f"no bundled sample measurement '{name}'",
                         hint="bundled: " + ", ".join(available))
    return path

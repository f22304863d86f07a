"""The one check every reader makes before opening an input: a regular, readable file.

Folders, FIFOs, devices, sockets, symbolic-link loops and dangling links get the same
one-line message in every command (``eval``, ``check``, ``inspect``, ``fit``, ...) instead
of hanging on a FIFO or failing deep inside a reader.
"""

from __future__ import annotations

import errno
import os
import stat
from pathlib import Path

from tyrefit.errors import InputError, TyrefitError


def require_file(path: str | Path, what: str,
                 error: type[TyrefitError] = InputError) -> Path:
    """``path`` as a :class:`Path` if it is a regular file; else raise ``error`` naming
    the file and what it is instead. ``what``: the kind of input, e.g. "a tyre property
    file"."""
    path = Path(path)
    try:
        info = os.stat(path)
    except OSError as exc:
        if exc.errno == errno.ELOOP:
            raise error(f"a loop of symbolic links, not {what}", path=path) from None
        if exc.errno in (errno.ENOENT, errno.ENOTDIR):
            dangling = " (a symbolic link to a missing file)" if path.is_symlink() else ""
            raise error("no such file" + dangling, path=path) from None
        raise error(f"cannot read the file: {exc.strerror or exc}", path=path) from None
    if stat.S_ISDIR(info.st_mode):
        raise error(f"a folder, not {what}", path=path)
    if not stat.S_ISREG(info.st_mode):
        raise error(f"not a regular file (a FIFO, device or socket), not {what}", path=path)
    return path


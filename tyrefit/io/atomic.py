"""Write files atomically: to a temporary file in the same folder, then move it into place.

Without ``overwrite`` the final step refuses a target that appeared while the file was
being written (another run writing the same name): the temporary file is hard-linked to
the target name, which fails if the name exists, then unlinked. On a file system without
hard links the target is checked once more just before the rename.

Temporary files are named ``.<target>.<pid>.<random>.part``; one left behind by a run that
was killed (its process no longer alive) is removed by the next run writing that target.
"""

from __future__ import annotations

import contextlib
import errno
import os
import re
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import IO

from tyrefit.errors import OutputError

#: errors of ``os.link`` that mean "this file system has no hard links here"
_NO_LINKS = {errno.EPERM, errno.EOPNOTSUPP, errno.ENOTSUP, errno.EXDEV, errno.EMLINK,
             errno.ENOSYS}


def check_output(path: str | Path, *, overwrite: bool = False) -> Path:
    """Refuse an existing output without ``overwrite`` and an unwritable folder."""
    path = Path(path)
    if path.is_dir():
        raise OutputError(f"cannot write {path}: it is a folder")
    if path.exists() and not overwrite:
        raise OutputError(f"{path} exists", hint="pass --overwrite to replace it")
    folder = path.parent if str(path.parent) else Path(".")
    if folder.exists() and not folder.is_dir():
        raise OutputError(f"cannot write {path}: {folder} is a file, not a folder")
    if not folder.exists():
        try:
            folder.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise OutputError(f"cannot create folder {folder}: {exc.strerror}") from None
    if not os.access(folder, os.W_OK):
        raise OutputError(f"folder {folder} is not writable")
    return path


@contextlib.contextmanager
def atomic_path(path: str | Path, *, overwrite: bool = False) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; move it onto ``path`` on success.

    On any exception the temporary file is removed and ``path`` is untouched. Without
    ``overwrite``, a ``path`` created by someone else meanwhile is not replaced: the
    block's result is discarded with an :class:`OutputError`.
    """
    target = check_output(path, overwrite=overwrite)
    folder = target.parent if str(target.parent) else Path(".")
    remove_stale_parts(target)
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.{os.getpid()}.", suffix=".part",
                                   dir=folder)
    except OSError as exc:
        raise OutputError(f"cannot write {target}: {exc.strerror or exc}") from None
    os.close(fd)
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600; give the file normal permissions
    tmp_path = Path(tmp)
    try:
        yield tmp_path
        _move_into_place(tmp_path, target, overwrite)
    except BaseException:
        with contextlib.suppress(OSError):
            tmp_path.unlink()
        raise


@contextlib.contextmanager
def atomic_open(
    path: str | Path, mode: str = "w", *, overwrite: bool = False, **kwargs
) -> Iterator[IO]:
    """Open a temporary file for writing; it becomes ``path`` when the block succeeds."""
    with atomic_path(path, overwrite=overwrite) as tmp, open(tmp, mode, **kwargs) as fh:
        yield fh


def remove_stale_parts(target: Path) -> list[Path]:
    """Remove temporary files of ``target`` whose writing process is no longer alive."""
    folder = target.parent if str(target.parent) else Path(".")
    pattern = re.compile(re.escape(f".{target.name}.") + r"(\d+)\..*\.part\Z")
    removed = []
    with contextlib.suppress(OSError):
        for entry in os.scandir(folder):
            match = pattern.match(entry.name)
            if match and not _alive(int(match.group(1))):
                with contextlib.suppress(OSError):
                    os.unlink(entry.path)
                    removed.append(Path(entry.path))
    return removed


def _alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OverflowError, OSError):
        return True  # a process we may not signal is alive; do not touch its file
    return True


def _move_into_place(tmp: Path, target: Path, overwrite: bool) -> None:
    if overwrite:
        os.replace(tmp, target)
        return
    try:
        os.link(tmp, target)
    except FileExistsError:
        raise OutputError(f"{target} was created by another program while this one wrote "
                          "it; it is left as it is and this output is discarded",
                          hint="write to another name, or pass --overwrite to replace "
                          "it") from None
    except OSError as exc:
        if exc.errno not in _NO_LINKS:
            raise OutputError(f"cannot write {target}: {exc.strerror or exc}") from None
        if target.exists():
            raise OutputError(f"{target} exists", hint="pass --overwrite to replace it"
                              ) from None
        os.replace(tmp, target)
        return
    tmp.unlink()

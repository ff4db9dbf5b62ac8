"""Atomic file writes, for everything a user would hate to lose half-written.

A file is written to a temporary file in the same folder (``.NAME.XXXXXXXX.tmp``), flushed and
fsync'ed, renamed over the target with ``os.replace``, then the folder is fsync'ed: a crash
leaves either the old file or the new one, never a torn one.  The file gets the permissions a
plain ``open(path, "w")`` would give under the process's umask, not ``tempfile``'s private
0600.  A process killed while writing leaves its temporary file behind; nothing reads one, and
:func:`remove_stale_temporaries` deletes them when the next run starts.
"""

from __future__ import annotations

import glob
import os
import tempfile
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import IO

from .errors import FolderBusyError


def write_atomic(path: str | Path, write: Callable[[IO[bytes]], object]) -> None:
    """Call ``write`` on a binary handle whose content replaces ``path`` atomically; an OSError
    that names no file (a full disk) is raised naming ``path``."""
    path = Path(path)
    temporary: Path | None = None
    try:
        with tempfile.NamedTemporaryFile(dir=path.parent, prefix=f".{path.name}.",
                                         suffix=".tmp", delete=False) as handle:
            temporary = Path(handle.name)
            write(handle)
            handle.flush()
            os.fsync(handle.fileno())
        os.chmod(temporary, 0o666 & ~_umask())
        os.replace(temporary, path)
    except BaseException as exc:
        if temporary is not None:
            temporary.unlink(missing_ok=True)
        if isinstance(exc, OSError) and exc.filename is None and exc.errno is not None:
            raise OSError(exc.errno, exc.strerror, str(path)) from None  # disk full: say where
        raise
    folder = os.open(path.parent, os.O_RDONLY)
    try:
        os.fsync(folder)
    finally:
        os.close(folder)


def write_text_atomic(path: str | Path, text: str) -> None:
    """Write ``text`` (UTF-8) to ``path`` atomically."""
    write_atomic(path, lambda handle: handle.write(text.encode("utf-8")))


LOCK_NAME = ".fuzzyengine.lock"
"""The file a writer of a folder locks (:func:`folder_lock`)."""


@contextmanager
def folder_lock(folder: Path) -> Iterator[None]:
    """Hold ``folder``'s lock (an exclusive ``flock`` on its :data:`LOCK_NAME`) while the
    block runs: a second process writing the same folder gets FolderBusyError instead of
    interleaving its files with the first's.  The lock dies with its process, so a killed run
    leaves nothing to clean up; where there is no ``flock`` (Windows) folders are not locked."""
    try:
        import fcntl
    except ImportError:  # pragma: no cover - not POSIX
        yield
        return
    path = folder / LOCK_NAME
    with open(path, "a+b") as handle:
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise FolderBusyError(f"{folder} is being written by another fuzzyengine process "
                                  f"(it holds {path}); wait for it to end or choose another "
                                  "folder") from None
        yield


def remove_stale_temporaries(folder: Path, names: Iterable[str]) -> None:
    """Delete the temporary files that writers of ``names`` in ``folder`` killed mid-write
    left behind (one process trains into a folder at a time)."""
    for name in names:
        for stale in folder.glob(f".{glob.escape(name)}.*.tmp"):
            stale.unlink(missing_ok=True)


def _umask() -> int:
    """The process's umask (read by setting it, then restoring it at once)."""
    mask = os.umask(0o022)
    os.umask(mask)
    return mask

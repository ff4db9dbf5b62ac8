"""What a load read: :class:`FileRead`, and the list :func:`~.source.read_text` appends one to
while :func:`~.source.recorded_reads` is open.  Apart from :mod:`.source` so that checking a
read again (the compiled-tables cache, on every hit) loads no YAML parser."""

from __future__ import annotations

import hashlib
import os
import stat
from contextvars import ContextVar
from pathlib import Path
from typing import NamedTuple

from ..limits import MAX_FILE_BYTES


class FileRead(NamedTuple):
    """A file :func:`~.source.read_text` read: its absolute path as reached (symlinks kept), the file
    that path resolved to, and the SHA-256 of its bytes."""

    path: str
    target: str
    digest: str

    @classmethod
    def of(cls, path: Path, data: bytes) -> FileRead:
        """The read of ``data`` from ``path``."""
        return cls(os.path.abspath(path), os.path.realpath(path), hashlib.sha256(data).hexdigest())

    def unchanged(self) -> bool:
        """Whether reading the path again would read the same bytes from the same file; not
        when it is no longer a plain file of at most MAX_FILE_BYTES (a pipe put in its place
        is not opened, a huge file not read: the load then reports them)."""
        try:
            status = os.stat(self.path)
            if not stat.S_ISREG(status.st_mode) or status.st_size > MAX_FILE_BYTES:
                return False
            data = Path(self.path).read_bytes()
        except OSError:
            return False
        return FileRead.of(Path(self.path), data) == self


READS: ContextVar[list[FileRead] | None] = ContextVar("fuzzyengine_reads", default=None)

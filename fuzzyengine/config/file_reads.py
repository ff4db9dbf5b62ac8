"""What a load read: :class:`FileRead`, and the list :func:`~.source.read_text` appends one to
while :func:`~.source.recorded_reads` is open.  Apart from :mod:`.source` so that checking a
read again (the compiled-tables cache, on every hit) loads no YAML parser."""

from __future__ import annotations

import hashlib
import os
from contextvars import ContextVar
from pathlib import Path
from typing import NamedTuple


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
        """Whether reading the path again would read the same bytes from the same file."""
        try:
            data = Path(self.path).read_bytes()
        except OSError:
            return False
        return FileRead.of(Path(self.path), data) == self


READS: ContextVar[list[FileRead] | None] = ContextVar("fuzzyengine_reads", default=None)

"""Compiled tables kept across processes: ``infer`` and ``explain`` of an unchanged ruleset
skip loading, validating and compiling it (most of a command's start: its imports too).

An entry lives in the user's cache folder (:func:`~fuzzyengine.config.resources.cache_dir`; an
empty ``FUZZYENGINE_CACHE_DIR`` turns it off), named by the ruleset's absolute path and a digest
of the package's own files (code, schemas, grammars: by size and modification time) and of
Python's and numpy's versions.  It
holds the tables and every file the load read (:class:`~fuzzyengine.config.file_reads.FileRead`),
and is used only when each of those still reads the same bytes from the same file: an edit, a
re-pointed symlink or another version compiles afresh, so the tables are always those that
compiling would give now, bit for bit.  A torn, foreign or unreadable entry is not used, and
one that cannot be written (a read-only folder, a full disk) leaves the command as it was;
an entry others may write is not read.
At most :data:`MAX_ENTRIES` entries are kept, the least recently written removed first.
"""

from __future__ import annotations

import hashlib
import os
import sys
import tempfile
from collections.abc import Mapping
from functools import cache
from pathlib import Path
from types import MappingProxyType

import numpy as np

from ..compiler.table_codec import UnreadableTablesError, from_bytes, to_bytes
from ..compiler.tables import BehaviourTables
from ..config.file_reads import FileRead
from ..config.resources import cache_dir, owned_privately, schema_dir
from .engine import Engine, compile_ruleset

__all__ = ["MAX_ENTRIES", "load_engine"]

FORMAT = b"fuzzyengine compiled tables 1\n"
"""The first bytes of an entry; then the SHA-256 of the rest, the tables as
:mod:`~fuzzyengine.compiler.table_codec` writes them (no pickle: nothing read runs code)."""

MAX_ENTRIES = 32
"""Entries kept in the cache folder (the shipped rulesets' take 10 kB to 1 MB each)."""

MAX_ENTRY_BYTES = 8 << 20
"""Tables larger than this, written, are not kept: the folder stays under 256 MB."""

SUFFIX = ".tables"


def load_engine(path: str | Path, backend: str = "numpy") -> Engine:
    """``compile_ruleset(load(path), backend)``, its tables read from the cache when the files
    it was made of are unchanged, else compiled and kept there."""
    entry = _entry(path)
    tables = None if entry is None else _read(entry, path)
    if tables is not None:
        return Engine(MappingProxyType(tables), backend)
    from ..config.source import recorded_reads  # yaml, jsonschema, lark: only to compile
    from ..config.validation import load

    with recorded_reads() as reads:
        engine = compile_ruleset(load(path), backend)
    if entry is not None:
        _write(entry, reads, engine.tables)
    return engine


def _entry(path: str | Path) -> Path | None:
    """The cache file of the ruleset at ``path``; None without a cache folder."""
    folder = cache_dir()
    if folder is None:
        return None
    try:
        package = _package_digest()
    except OSError:  # a file of the package unreadable: no cache rather than a wrong key
        return None
    key = hashlib.sha256(os.path.abspath(path).encode("utf-8", "surrogateescape") + package)
    return folder / f"{key.hexdigest()[:32]}{SUFFIX}"


@cache
def _package_digest() -> bytes:
    """A digest of what compiling depends on besides the ruleset's files: Python's and
    numpy's versions and the package's source, schemas and grammars, each file by its path,
    size and modification time (as Python checks its bytecode: a stat each, 3 ms in all,
    where reading them took 10 to 30)."""
    digest = hashlib.sha256(f"{sys.version}\0{np.__version__}".encode())
    folders = {Path(__file__).resolve().parents[1], schema_dir()}  # (the grammars: in the first)
    files = sorted(os.path.join(folder, name) for top in folders
                   for folder, _, names in os.walk(top)
                   for name in names if name.endswith((".py", ".lark", ".json")))
    for file in files:
        status = os.stat(file)
        digest.update(f"\0{file}\0{status.st_size}\0{status.st_mtime_ns}".encode(
            "utf-8", "surrogateescape"))
    return digest.digest()


def _read(entry: Path, path: str | Path) -> dict[str, BehaviourTables] | None:
    """The tables in ``entry`` when it is whole, made of the ruleset at ``path`` first, and
    every file it was made of unchanged; else None."""
    start = len(FORMAT) + hashlib.sha256().digest_size
    try:
        if not owned_privately(entry):  # its tables would be used as they are: the user's only
            return None
        with entry.open("rb") as handle:  # no more than an entry may hold (a stray huge file)
            data = handle.read(start + MAX_ENTRY_BYTES + 1)
    except OSError:  # none yet, or unreadable
        return None
    if len(data) > start + MAX_ENTRY_BYTES:
        return None
    payload = memoryview(data)[start:]
    if data[:len(FORMAT)] != FORMAT or hashlib.sha256(payload).digest() != data[len(FORMAT):start]:
        return None  # torn or foreign
    try:
        tables, reads = from_bytes(payload)
    except UnreadableTablesError:  # written by another version of the format
        return None
    if not (reads and all(type(read) is list and len(read) == 3 for read in reads)
            and reads[0][0] == os.path.abspath(path)):
        return None
    if not all(FileRead(*read).unchanged() for read in reads):
        return None
    return tables


def _write(entry: Path, reads: list[FileRead], tables: Mapping[str, BehaviourTables]) -> None:
    """Keep ``tables`` in ``entry`` (written whole, then renamed into place), or nothing."""
    try:
        payload = to_bytes(tables, [list(read) for read in reads])
    except UnreadableTablesError:  # a value the format does not hold
        return
    if len(payload) > MAX_ENTRY_BYTES:
        return
    temporary = None
    try:
        with tempfile.NamedTemporaryFile(dir=entry.parent, prefix=f".{entry.name}.",
                                         suffix=".tmp", delete=False) as handle:  # mode 0600
            temporary = handle.name
            handle.write(FORMAT + hashlib.sha256(payload).digest() + payload)
        os.replace(temporary, entry)
    except OSError:
        if temporary is not None:
            Path(temporary).unlink(missing_ok=True)
        return
    _prune(entry.parent)


def _prune(folder: Path) -> None:
    """Remove all but the :data:`MAX_ENTRIES` most recently written entries."""
    try:
        entries = [(entry.stat().st_mtime_ns, entry) for entry in folder.glob(f"*{SUFFIX}")]
    except OSError:  # one removed by another process meanwhile: next time
        return
    for _, entry in sorted(entries, reverse=True)[MAX_ENTRIES:]:
        try:
            entry.unlink(missing_ok=True)
        except OSError:
            return

"""Locate files shipped with the package (schemas, grammars), from a wheel or a source tree;
build the grammars' LALR parsers, their tables cached in the user's cache folder."""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import stat
import sys
from functools import cache
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from lark import Lark

_SOURCE_SCHEMAS = Path(__file__).resolve().parents[2] / "schemas"


def schema_dir() -> Path:
    """The folder of JSON Schemas: inside the installed package, else the source tree's."""
    packaged = Path(str(resources.files("fuzzyengine") / "schemas"))
    return packaged if packaged.is_dir() else _SOURCE_SCHEMAS


@cache
def load_schema(kind: str) -> dict[str, Any]:
    """The JSON Schema for documents of ``kind`` (``ruleset``, ``world``...)."""
    path = schema_dir() / f"{kind}.schema.json"
    with path.open(encoding="utf-8") as handle:
        schema: dict[str, Any] = json.load(handle)
    return schema


def grammar_path(name: str) -> Path:
    """Path of the lark grammar ``name`` (``rules``, ``expressions``...)."""
    return Path(str(resources.files("fuzzyengine") / "grammars" / f"{name}.lark"))


CACHE_ENV = "FUZZYENGINE_CACHE_DIR"
"""Where lark's parser tables and compiled rulesets (:mod:`fuzzyengine.inference.table_cache`)
are cached, if set (else ``$XDG_CACHE_HOME/fuzzyengine`` or ``~/.cache/fuzzyengine``); an empty
value turns the cache off."""


def cache_dir() -> Path | None:
    """The user's cache folder for fuzzyengine, created if needed; None when there is none
    to use: it cannot be made, or (POSIX) it is not the user's own or others may write to it
    (its files are unpickled by lark, so only the user may have put them there)."""
    given = os.environ.get(CACHE_ENV)
    try:
        if given is not None:
            folder = Path(given) if given else None
        else:
            xdg = os.environ.get("XDG_CACHE_HOME", "")
            folder = (Path(xdg) if os.path.isabs(xdg) else Path.home() / ".cache") / "fuzzyengine"
        if folder is None:
            return None
        folder.mkdir(mode=0o700, parents=True, exist_ok=True)
        return folder if owned_privately(folder) else None
    except (OSError, RuntimeError, KeyError):  # no home, a file in the way, no permission
        return None


def owned_privately(path: Path) -> bool:
    """Whether only the current user can have written ``path`` (always true off POSIX)."""
    if not hasattr(os, "getuid"):
        return True
    status = path.stat()
    return status.st_uid == os.getuid() and not status.st_mode & (stat.S_IWGRP | stat.S_IWOTH)


@cache
def lalr_parser(name: str, lexer: str = "contextual", **options: bool) -> Lark:
    """The LALR parser of grammar ``name``, positions kept, built once per option set per
    process, its tables cached across processes by lark in :func:`cache_dir`."""
    return build_lalr_parser(name, lexer, cache_dir(), **options)


def build_lalr_parser(name: str, lexer: str, folder: Path | None, **options: bool) -> Lark:
    """The LALR parser of grammar ``name``, loaded from lark's cache file in ``folder`` (None:
    no cache) or built and saved there.

    The file's name holds a digest of the grammar, the options and the lark and Python
    versions, so a changed grammar never reads an old file (and lark checks its own key, which
    includes the file's path, and the imported grammars inside).  lark writes the file in place
    (its key names the file, so it cannot be renamed): a process that reads it half written,
    like one that finds garbage or no permission, builds the tables itself and rewrites the
    file if the folder allows.  A file that is not the user's own is not read at all.
    """
    from lark import Lark

    path = grammar_path(name)
    settings: dict[str, Any] = {"parser": "lalr", "lexer": lexer, "propagate_positions": True,
                                **options}
    target = None if folder is None else _cache_file(folder, name, path, settings)
    if folder is None or target is None:
        return Lark.open(str(path), **settings)
    try:
        usable = owned_privately(target) if target.exists() else os.access(folder, os.W_OK)
    except OSError:  # the file vanished or cannot be examined
        usable = False
    if not usable:
        return Lark.open(str(path), **settings)
    parser = Lark.open(str(path), cache=str(target), **settings)
    with contextlib.suppress(OSError):  # lark writes it with the umask's mode (0o664 often)
        if target.stat().st_mode & (stat.S_IWGRP | stat.S_IWOTH):
            target.chmod(stat.S_IRUSR | stat.S_IWUSR)
    return parser


def _cache_file(folder: Path, name: str, path: Path, settings: dict[str, Any]) -> Path | None:
    from lark import __version__ as lark_version

    try:
        grammar = path.read_bytes()
    except OSError:
        return None
    key = hashlib.sha256(grammar)
    key.update(repr(sorted(settings.items())).encode())
    key.update(f"{lark_version} {sys.version_info[:2]}".encode())
    return folder / f"{name}-{key.hexdigest()[:20]}.lark-cache"

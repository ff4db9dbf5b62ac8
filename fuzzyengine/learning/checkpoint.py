"""Checkpoints: learned state saved atomically as one ``.npz`` with JSON metadata inside.

The file holds plain numeric arrays (read back with ``allow_pickle=False``) plus one array
``metadata``: UTF-8 JSON (ruleset name, fingerprint of the compiled tables, counters, every
generator's ``bit_generator.state``).  One file, so arrays and metadata can never disagree.

Writing is atomic (:mod:`fuzzyengine.atomic`): a crash leaves either the old checkpoint or the
new one, never a torn file.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import os
import stat
import zipfile
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..atomic import write_atomic
from ..errors import CheckpointError

FORMAT = "fuzzyengine-checkpoint/1"
_METADATA = "metadata"


def save_checkpoint(path: str | Path, arrays: Mapping[str, NDArray[Any]],
                    metadata: Mapping[str, Any]) -> None:
    """Write ``arrays`` and ``metadata`` to ``path`` atomically (see the module docstring)."""
    path = Path(path)
    bad = [name for name, value in arrays.items() if value.dtype.hasobject or name == _METADATA]
    if bad:
        raise ValueError(f"checkpoint arrays must be numeric and not named {_METADATA!r}: {bad}")
    text = json.dumps({"format": FORMAT, **metadata}, sort_keys=True)
    payload: dict[str, Any] = {**arrays, _METADATA: np.frombuffer(text.encode("utf-8"), dtype=np.uint8)}
    write_atomic(path, lambda handle: np.savez(handle, **payload))


def load_checkpoint(path: str | Path) -> tuple[dict[str, NDArray[Any]], dict[str, Any]]:
    """The arrays and metadata saved by :func:`save_checkpoint`; CheckpointError otherwise,
    before anything large is allocated (:func:`_check_members`)."""
    path = Path(path)
    try:
        if not stat.S_ISREG(os.stat(path).st_mode):  # a FIFO or a device would never end
            raise CheckpointError(f"cannot read checkpoint {path}: not a regular file")
        _check_members(path)
        with np.load(path, allow_pickle=False) as archive:
            arrays = {name: archive[name] for name in archive.files}
    except (OSError, ValueError, EOFError, zipfile.BadZipFile) as exc:
        raise CheckpointError(f"cannot read checkpoint {path}: {exc}") from None
    raw = arrays.pop(_METADATA, None)
    try:
        metadata = json.loads(raw.tobytes().decode("utf-8")) if raw is not None else None
    except (UnicodeDecodeError, json.JSONDecodeError, RecursionError):
        metadata = None
    if not isinstance(metadata, dict) or metadata.get("format") != FORMAT:
        raise CheckpointError(f"{path} is not a fuzzyengine checkpoint (no {FORMAT} metadata)")
    return arrays, metadata


def _check_members(path: Path) -> None:
    """Every member a stored (uncompressed) ``.npy`` of a numeric dtype whose header declares
    no more bytes than the member holds: so reading it allocates at most the file's size
    (a hand-made header may declare 10^11 elements)."""
    with zipfile.ZipFile(path) as archive:
        for info in archive.infolist():
            name = info.filename.removesuffix(".npy")
            if info.compress_type != zipfile.ZIP_STORED:
                raise CheckpointError(f"cannot read checkpoint {path}: array '{name}' is "
                                      "compressed (checkpoints are written uncompressed)")
            with archive.open(info) as member:
                version = np.lib.format.read_magic(member)
                if version not in ((1, 0), (2, 0)):
                    raise ValueError(f"array '{name}' has .npy format {version}")
                read = np.lib.format.read_array_header_1_0 if version == (1, 0) else \
                    np.lib.format.read_array_header_2_0
                shape, _, dtype = read(member)
            if dtype.hasobject or dtype.kind not in "biuf":
                raise CheckpointError(f"cannot read checkpoint {path}: array '{name}' holds "
                                      f"{dtype}, not numbers")
            declared = math.prod(shape) * dtype.itemsize
            if declared > info.file_size:
                raise CheckpointError(f"cannot read checkpoint {path}: array '{name}' declares "
                                      f"shape {shape} ({declared:,} bytes) in a member of "
                                      f"{info.file_size:,} bytes")


def check_match(path: str | Path, metadata: Mapping[str, Any], expected: Mapping[str, Any]
                ) -> None:
    """Raise CheckpointError naming every metadata entry that differs from ``expected``."""
    wrong = [f"{key} is {metadata.get(key)!r} in the checkpoint but {value!r} here"
             for key, value in expected.items() if metadata.get(key) != value]
    if wrong:
        raise CheckpointError(f"checkpoint {path} does not match this run: " + "; ".join(wrong))


def fingerprint(*objects: object) -> str:
    """A SHA-256 of compiled tables (dataclasses of arrays, names and numbers), stable across
    processes: arrays by dtype, shape and bytes; callables by qualified name; dataclass
    fields excluded from equality (source locations) are left out."""
    digest = hashlib.sha256()
    for obj in objects:
        _feed(digest, obj)
    return digest.hexdigest()


def _feed(digest: Any, obj: object) -> None:
    if isinstance(obj, np.ndarray):
        digest.update(f"array:{obj.dtype.str}:{obj.shape}:".encode())
        digest.update(np.ascontiguousarray(obj).tobytes())
    elif dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        fields = [(f.name, getattr(obj, f.name)) for f in dataclasses.fields(obj)
                  if f.compare]  # source locations and the like are not what was compiled
        _feed_items(digest, type(obj).__qualname__, fields)
    elif isinstance(obj, Mapping):
        _feed_items(digest, "map", sorted(obj.items(), key=lambda item: repr(item[0])))
    elif isinstance(obj, (set, frozenset)):  # ordered, since string hashes vary by process
        _feed_items(digest, "set", [("", item) for item in sorted(obj, key=repr)])
    elif isinstance(obj, (list, tuple)):
        _feed_items(digest, "seq", [("", item) for item in obj])
    elif callable(obj):
        digest.update(f"fn:{getattr(obj, '__module__', '')}.{getattr(obj, '__qualname__', '')}"
                      .encode())
    else:
        digest.update(f"{type(obj).__name__}:{obj!r};".encode())


def _feed_items(digest: Any, kind: str, items: list[tuple[Any, Any]]) -> None:
    digest.update(f"{kind}{len(items)}(".encode())
    for key, value in items:
        _feed(digest, key)
        _feed(digest, value)
    digest.update(b")")

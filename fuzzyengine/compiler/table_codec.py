"""Compiled tables as bytes and back, bit for bit, without pickle: nothing read constructs
anything but the tables' own dataclasses, tuples, numbers, strings and read-only arrays.

The bytes are a JSON document's length (8 bytes, little-endian), the document, and the
arrays' raw bytes, each at an offset that is a multiple of 8.  In the document a JSON array is
a tuple, and a one-key object is one of: ``{"a": [dtype, shape, offset]}`` an array (float64,
int64 or bool), ``{"d": [class, [fields...]]}`` a dataclass of :mod:`.tables`, ``{"s": name}``
the scalar twin of the shape ``name``, ``{"g": [indices]}`` an ``operator.itemgetter``,
``{"n": bits}`` a NaN (its sign and payload kept).  Other floats are written as ``repr`` writes
them (exact; the infinities as JSON's extension).
Used by :mod:`fuzzyengine.inference.table_cache`.
"""

from __future__ import annotations

import dataclasses
import json
import math
import operator
import struct
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from ..fuzzy.shapes import SHAPES
from . import tables as _tables
from .tables import BehaviourTables

__all__ = ["UnreadableTablesError", "from_bytes", "to_bytes"]

_CLASSES = {name: cls for name, cls in vars(_tables).items()
            if isinstance(cls, type) and dataclasses.is_dataclass(cls)
            and cls.__module__ == _tables.__name__}
_NAMES = {cls: name for name, cls in _CLASSES.items()}
_DTYPES = {np.dtype(t).str: np.dtype(t) for t in (np.float64, np.int64, np.bool_)}
_SCALARS = {id(shape.scalar): name for name, shape in SHAPES.items() if shape.scalar is not None}
_HEAD = 8
_ALIGN = 8


class UnreadableTablesError(ValueError):
    """Bytes that are not tables this module wrote, or a value it cannot write."""


def to_bytes(tables: Mapping[str, BehaviourTables], extra: Any = None) -> bytes:
    """``tables`` (by behaviour name) and ``extra`` (plain JSON data) as bytes; raises
    UnreadableTablesError for a value it cannot write (a list, a function of no shape)."""
    arrays: list[bytes] = []
    offset = 0

    def encoded(value: Any) -> Any:
        nonlocal offset
        if type(value) is float and value != value:  # NaN: JSON's NaN would lose its sign bit
            return {"n": struct.unpack("<Q", struct.pack("<d", value))[0]}
        if value is None or type(value) in (bool, int, float, str):
            return value
        if type(value) is tuple:
            return [encoded(item) for item in value]
        if isinstance(value, np.ndarray) and value.dtype.str in _DTYPES:
            data = value.tobytes()
            arrays.append(data + bytes(-len(data) % _ALIGN))
            start, offset = offset, offset + len(arrays[-1])
            return {"a": [value.dtype.str, list(value.shape), start]}
        if type(value) in _NAMES:
            return {"d": [_NAMES[type(value)], [encoded(getattr(value, f.name))
                                                for f in dataclasses.fields(value)]]}
        if id(value) in _SCALARS:
            return {"s": _SCALARS[id(value)]}
        if type(value) is operator.itemgetter:
            indices = value.__reduce__()[1]
            if all(type(k) is int for k in indices):
                return {"g": list(indices)}
        raise UnreadableTablesError(f"cannot write a {type(value).__name__} in compiled tables")

    document = {"tables": [[name, encoded(t)] for name, t in tables.items()], "extra": extra}
    text = json.dumps(document, separators=(",", ":")).encode()
    text += b" " * (-(len(text) + _HEAD) % _ALIGN)
    return len(text).to_bytes(_HEAD, "little") + text + b"".join(arrays)


def from_bytes(data: bytes | memoryview) -> tuple[dict[str, BehaviourTables], Any]:
    """The tables and ``extra`` that :func:`to_bytes` wrote in ``data`` (its arrays read-only
    views of it); raises UnreadableTablesError for anything else."""
    try:
        size = int.from_bytes(data[:_HEAD], "little")
        document = json.loads(bytes(data[_HEAD:_HEAD + size]))

        def decoded(node: Any) -> Any:
            if type(node) is list:
                return tuple(map(decoded, node))
            if type(node) is not dict:
                return node
            ((tag, value),) = node.items()
            if tag == "a":
                dtype, shape, start = _DTYPES[value[0]], tuple(value[1]), value[2]
                return np.frombuffer(data, dtype, math.prod(shape), _HEAD + size + start
                                     ).reshape(shape)
            if tag == "d":
                return _CLASSES[value[0]](*map(decoded, value[1]))
            return _LEAVES[tag](value)

        tables = {name: decoded(tree) for name, tree in document["tables"]}
        if not all(type(t) is BehaviourTables for t in tables.values()):
            raise TypeError("not behaviour tables")
        return tables, document["extra"]
    except (ValueError, KeyError, TypeError, IndexError, AttributeError, RecursionError) as exc:
        raise UnreadableTablesError(f"not compiled tables ({exc})") from None


_LEAVES: dict[str, Callable[[Any], Any]] = {
    "s": lambda name: SHAPES[name].scalar,
    "g": lambda indices: operator.itemgetter(*indices),
    "n": lambda bits: struct.unpack("<d", struct.pack("<Q", bits))[0]}
"""The tagged leaves' readers, by tag (arrays and dataclasses hold more: read above)."""

"""A CSV batch's numbers read and written by pyarrow's C++ where it is installed (the ``parquet``
extra): the same floats as Python's ``float`` and the same text as ``repr``, several times faster.

Python parses and prints a 17-digit float in about 0.3 and 0.7 us (David Gay's correctly rounded
algorithms); for a batch of five inputs and two outputs that is most of the time.  pyarrow parses
with fast_float (correctly rounded too) on its thread pool, prints the shortest digits that
round-trip, as ``repr`` does, and joins a chunk's lines and outputs into its text without a
Python object per value.  Where the two could differ, Python decides:

* reading: a chunk pyarrow refuses, or in which it reads a NaN (it takes ``nan(1)``, which
  ``float`` refuses), is left to the caller's own parser;
* writing: pyarrow lays out the digits as ``repr`` does for non-integers with
  1e-4 <= |x| < 1e10, and in exponent form for 0 < |x| < 1e-9 and finite |x| >= 1e16; a whole
  number under 1e10 gets the ``.0`` it leaves out (``1`` for ``1.0``, ``-0`` for ``-0.0``); any
  other value (pyarrow writes ``0.00001`` for ``1e-05``, ``1.5e-7`` for ``1.5e-07``, ``1.5e+10``
  for ``15000000000.5``) is printed by ``repr``.

Both are checked against Python's own on probe values on first use, so a pyarrow that parses or
prints differently is not used; without pyarrow, or for a chunk under :data:`MIN_ROWS` rows
(pyarrow's import costs some 0.1 s), Python does all of it.
"""

from __future__ import annotations

import functools
from typing import Any

import numpy as np

from ..arrays import Array

__all__ = ["MIN_ROWS", "parsed", "rows_text"]

MIN_ROWS = 4096
"""Fewer rows than this are read and written by Python: pyarrow would not pay for its import."""

_PROBE_TEXT = ("0.1", "-2.5e-300", "1e-320", "4.9e-324", "2.4703282292062328e-324",
               "1.7976931348623157e308", "9007199254740993", "0.30000000000000004",
               "123456789012345678901234567890e-20", "7.", ".5", "+1.5E+3", "-0")
_PROBE_VALUES = (0.1, 1 / 3, -2 / 3 * 1e9, 1e-4, 1.0000000000000002e-4, 9999999999.5,
                 -1.5084248213e-18, 9.99e-10, 1.2345678901234567e16, 123.456, 5e-324, 1e300,
                 -0.0, 1.0, 100.0, 1e15, 1e16, 1e-5, 1.5e-7, float("inf"), float("nan"),
                 0.30000000000000004)


@functools.cache
def _arrow() -> Any | None:
    """pyarrow, if installed and in agreement with ``float`` and ``repr`` on the probes."""
    # The kernels are called through pyarrow._compute, which pyarrow.compute wraps: its import
    # costs 5 ms to pyarrow.compute's 30-40 (a Python wrapper built per function).
    try:
        import pyarrow  # type: ignore[import-untyped,import-not-found,unused-ignore]
        import pyarrow._compute  # type: ignore[import-untyped,import-not-found,unused-ignore]
        import pyarrow.csv  # type: ignore[import-untyped,import-not-found,unused-ignore]
    except ImportError:
        return None
    expected = np.array([float(t) for t in _PROBE_TEXT])
    values = np.array([_PROBE_VALUES, [-v for v in _PROBE_VALUES]]).T
    printed = "".join(f"{k},{a!r},{b!r}\n" for k, (a, b) in enumerate(values.tolist()))
    try:
        read = _read(pyarrow, "\n".join(_PROBE_TEXT), 1, [0], len(_PROBE_TEXT))
        agrees = read is not None and read[:, 0].tobytes() == expected.tobytes() and \
            _rows_text(pyarrow, [str(k) for k in range(len(values))], values) == printed
    except (pyarrow.ArrowException, AttributeError):  # a kernel or name it lacks
        return None
    return pyarrow if agrees else None


def _read(pa: Any, text: str, fields: int, columns: list[int], rows: int) -> Array | None:
    """The ``columns`` of ``text`` (``rows`` lines of ``fields`` comma-separated fields, no
    quotes) as an (rows, len(columns)) array, or None where pyarrow refuses them or reads a NaN."""
    names = [str(k) for k in range(fields)]
    try:
        table = pa.csv.read_csv(
            pa.py_buffer(text.encode()),
            read_options=pa.csv.ReadOptions(column_names=names),
            parse_options=pa.csv.ParseOptions(quote_char=False, ignore_empty_lines=False),
            convert_options=pa.csv.ConvertOptions(
                include_columns=[names[c] for c in columns],
                column_types={names[c]: pa.float64() for c in columns}, null_values=[],
                strings_can_be_null=False, quoted_strings_can_be_null=False))
    except pa.ArrowException:  # a field it does not take, a row of another width...
        return None
    if table.num_rows != rows:
        return None
    values = np.column_stack([table.column(names[c]).to_numpy() for c in columns]) \
        if columns else np.empty((rows, 0))
    return None if np.isnan(values).any() else values


def _repr_texts(pa: Any, values: Array) -> Any:
    """``repr`` of each float of the 1-D ``values`` as a pyarrow string array: pyarrow's text
    where its layout is ``repr``'s, ``repr`` elsewhere."""
    call, text = pa._compute.call_function, pa.large_string()
    texts = call("cast", [pa.array(values, type=pa.float64())], pa._compute.CastOptions(text))
    with np.errstate(invalid="ignore"):
        size = np.abs(values)
        whole = (values == np.trunc(values)) & (size < 1e10)  # "1" and "-0" for 1.0 and -0.0
        laid_out_alike = ((size >= 1e-4) & (size < 1e10) & ~whole
                          | (size > 0.0) & (size < 1e-9) | (size >= 1e16) & (size < np.inf))
    if whole.any():
        dotted = call("binary_join_element_wise",
                      [texts, pa.scalar(".0", type=text), pa.scalar("", type=text)])
        texts = call("if_else", [pa.array(whole), dotted, texts])
    odd = ~(laid_out_alike | whole)
    if not odd.any():
        return texts
    return call("replace_with_mask", [texts, pa.array(odd), pa.array(
        [repr(v) for v in values[odd].tolist()], type=text)])


def _rows_text(pa: Any, lines: list[str], outputs: Array) -> str:
    """Each of ``lines`` followed by the ``repr`` of each value of its row of ``outputs``
    (N, O), comma separated, and a newline: joined by pyarrow, whose data buffer is then the
    text (large strings: a chunk's text may pass 2 GiB)."""
    if not lines:
        return ""
    call, text = pa._compute.call_function, pa.large_string()
    rows = call("binary_join_element_wise", [pa.array(lines, type=text),
                                             *(_repr_texts(pa, v) for v in outputs.T),
                                             pa.scalar(",", type=text)])
    rows = call("binary_join_element_wise",
                [rows, pa.scalar("", type=text), pa.scalar("\n", type=text)])
    offsets = np.frombuffer(rows.buffers()[1], dtype=np.int64)[rows.offset:][:len(rows) + 1]
    return str(memoryview(rows.buffers()[2])[offsets[0]:offsets[-1]], "utf-8")


def parsed(text: str, fields: int, columns: list[int], rows: int) -> Array | None:
    """The ``columns`` of ``rows`` plain lines ``text`` (joined by newlines, ``fields`` fields
    each) as float's numbers, read by pyarrow; None where it is not used or cannot tell."""
    pa = _arrow() if rows >= MIN_ROWS else None
    return None if pa is None else _read(pa, text, fields, columns, rows)


def rows_text(lines: list[str], outputs: Array) -> str | None:
    """Each of ``lines`` with its row of ``outputs`` (N, O) appended, as ``repr``, comma
    separated, each row ending in a newline, by pyarrow; None where it is not used."""
    pa = _arrow() if len(lines) >= MIN_ROWS else None
    if pa is None:
        return None
    try:
        return _rows_text(pa, lines, outputs)
    except pa.ArrowException:  # (none seen: the probes passed) Python prints them instead
        return None

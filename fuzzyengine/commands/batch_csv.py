"""CSV batches for ``fuzzyengine infer --batch``, streamed in chunks of rows.

A batch is read a chunk of :data:`CHUNK_ROWS` lines at a time, evaluated, and written before
the next is read, so memory stays bounded whatever the file's size (lines are bounded by
:data:`~fuzzyengine.limits.MAX_BATCH_LINE_CHARS`).  A chunk of plain lines (no quotes, no
carriage return inside a line) is parsed by pyarrow where it is installed
(:mod:`.csv_numbers`) or ``np.loadtxt``'s C reader, and written back as its own text; any other
chunk, or one both refuse, goes through the ``csv`` module row by row, which names the line of a
bad row.  All give the same numbers (``float``'s, correctly rounded) and the same output text
(the ``csv`` module writes a plain row back as it was; outputs are written as their ``repr``).
"""

from __future__ import annotations

import csv
import itertools
import re
from collections.abc import Iterator
from dataclasses import dataclass
from typing import TextIO

import numpy as np

from ..arrays import Array
from ..errors import InputError
from ..limits import MAX_BATCH_LINE_CHARS
from . import csv_numbers

__all__ = ["CHUNK_ROWS", "Chunk", "read_chunks", "read_header", "write_chunk"]

_LONE_CR = re.compile(r"(?<=\r)(?!\n)")
"""After a carriage return that ends a line by itself (the csv module reads it as a line end)."""

CHUNK_ROWS = 65_536
"""Rows read, evaluated and written at a time (about 6 MB of text for five inputs)."""


@dataclass
class Chunk:
    """Rows of a batch: their text, ``lines`` (plain lines, without their ending) or ``rows``
    (fields, as the ``csv`` module read them); ``numbers`` the line each ends on; ``inputs``
    (N, I) the input columns."""

    lines: list[str] | None
    rows: list[list[str]] | None
    numbers: list[int]
    inputs: Array


BLOCK_CHARS = 1 << 22
"""Characters read from the file at a time."""


class _Lines:
    """The file's lines without their newlines, read in blocks, each at most
    MAX_BATCH_LINE_CHARS long; ``number`` counts the lines handed out, and ``unended`` holds
    the numbers of those no newline ended (the file's last, or the pieces of a line split at
    lone carriage returns), which the ``csv`` path reads as they were."""

    def __init__(self, source: TextIO, file: str) -> None:
        self.source, self.file, self.number = source, file, 0
        self.unended: set[int] = set()
        self._buffer: list[str] = []
        self._at = 0
        self._carry = ""
        self._ended = False

    def _fill(self) -> bool:
        """Whether a line is buffered, reading blocks as needed (False at the end)."""
        while self._at >= len(self._buffer):
            if self._ended:
                return False
            block = self.source.read(BLOCK_CHARS)
            if not block:
                self._ended = True
                if self._carry:  # the file's last line, handed out next
                    self.unended.add(self.number + 1)
                self._buffer, self._at, self._carry = [self._carry] if self._carry else [], 0, ""
                continue
            pieces = (self._carry + block).split("\n")
            self._carry = pieces.pop()
            longest = max(map(len, pieces), default=0)
            if longest > MAX_BATCH_LINE_CHARS or len(self._carry) > MAX_BATCH_LINE_CHARS:
                first = next((k for k, p in enumerate(pieces) if len(p) > MAX_BATCH_LINE_CHARS),
                             len(pieces))
                raise InputError(f"{self.file}:{self.number + first + 1}: line longer than "
                                 f"{MAX_BATCH_LINE_CHARS:,} characters")
            self._buffer, self._at = pieces, 0
        return True

    def put_back(self, lines: list[str], unended: list[bool]) -> None:
        """Hand ``lines`` out next, as new lines (what was one line split at carriage
        returns), ``unended`` saying which no newline ended."""
        self._fill()
        self.unended = {n + len(lines) if n > self.number else n for n in self.unended}
        self.unended.update(self.number + 1 + k for k, alone in enumerate(unended) if alone)
        self._buffer[self._at:self._at] = lines

    def take(self, n: int) -> list[str]:
        """Up to ``n`` next lines."""
        out: list[str] = []
        while len(out) < n and self._fill():
            taken = self._buffer[self._at:self._at + n - len(out)]
            self._at += len(taken)
            self.number += len(taken)
            out += taken
        return out

    def __iter__(self) -> Iterator[str]:
        return self

    def __next__(self) -> str:
        if not self._fill():
            raise StopIteration
        line = self._buffer[self._at]
        self._at += 1
        self.number += 1
        return line


def read_header(source: TextIO, input_names: tuple[str, ...], file: str
                ) -> tuple[list[str], list[int], _Lines]:
    """The header's fields, the input columns' indices, and the lines after it."""
    lines = _Lines(source, file)
    first = next(lines, None)
    if first is None:
        raise InputError(f"{file} is empty (expected a header row)")
    if lines.number not in lines.unended:
        first += "\n"
    if "\r" in first[:-1]:  # lines ended by carriage returns alone
        first, *rest = _LONE_CR.split(first)
        if rest:  # pieces ending in a carriage return, the last as the line ended
            last_ended = rest[-1].endswith("\n")
            rest[-1] = rest[-1].removesuffix("\n")
            lines.put_back(rest, [True] * (len(rest) - 1) + [not last_ended])
    try:
        header = [h.strip() for h in next(csv.reader([first]), [])]
    except csv.Error as exc:
        raise InputError(f"{file}:1: not valid CSV ({exc})") from None
    missing = [n for n in input_names if n not in header]
    if missing:
        raise InputError(f"{file}: header lacks input column(s) {', '.join(missing)}; "
                         f"found {', '.join(header)}")
    return header, [header.index(n) for n in input_names], lines


def _lone_return(text: list[str], joined: str, start: int, unended: set[int]) -> bool:
    """Whether a carriage return in the lines ``text`` (after line ``start``; ``joined``: them
    joined by newlines) ends a line by itself, as the ``csv`` module reads it: one inside a
    line, or at the end of a line no newline ended."""
    if "\r" not in joined:
        return False
    if joined.count("\r") - joined.count("\r\n") - joined.endswith("\r"):
        return True
    return any(text[n - start - 1].endswith("\r") for n in unended
               if start < n <= start + len(text))


def read_chunks(lines: _Lines, header: list[str], columns: list[int], file: str
                ) -> Iterator[Chunk]:
    """The batch's rows after the header, :data:`CHUNK_ROWS` at a time (blank lines skipped)."""
    while True:
        start = lines.number
        text = lines.take(CHUNK_ROWS)
        if not text:
            return
        joined = "\n".join(text)
        if '"' in joined or _lone_return(text, joined, start, lines.unended):
            yield from _csv_chunks(itertools.chain(text, lines), start, lines.unended, header,
                                   columns, file)
            return
        chunk = _plain_chunk(text, joined, start, len(header), columns)
        if chunk is None:
            yield from _csv_chunks(iter(text), start, lines.unended, header, columns, file)
        else:
            yield chunk


def _plain_chunk(text: list[str], joined: str, start: int, fields: int, columns: list[int]
                 ) -> Chunk | None:
    """Plain lines (``joined``: ``text`` joined by newlines; a carriage return only before a
    newline; ``fields``: the header's) parsed by pyarrow (:mod:`.csv_numbers`) or else
    ``np.loadtxt``, or None where both refuse them or would read them differently from the
    ``csv`` module (a line of only blanks)."""
    if text.count("") + text.count("\r") == 0:  # no blank line (the usual case)
        numbers = list(range(start + 1, start + 1 + len(text)))
        lines = [line.removesuffix("\r") for line in text] if "\r" in joined else text
    else:
        kept = [(n, line.removesuffix("\r")) for n, line in enumerate(text, start + 1)
                if line not in ("", "\r")]
        numbers, lines = [n for n, _ in kept], [line for _, line in kept]
    if not lines:
        return Chunk([], None, [], np.empty((0, len(columns))))
    if not all(map(str.strip, lines)) or max(map(len, lines)) > csv.field_size_limit():
        return None  # blanks, or a field the csv module refuses as too long (a 200,000-digit number)
    inputs = csv_numbers.parsed(joined if lines is text else "\n".join(lines), fields, columns,
                                len(lines))
    if inputs is None:
        try:
            inputs = np.loadtxt(lines, delimiter=",", usecols=columns, comments=None, ndmin=2,
                                dtype=float)
        except ValueError:
            return None
    if inputs.shape != (len(lines), len(columns)):
        return None
    return Chunk(lines, None, numbers, inputs)


def _csv_chunks(text: Iterator[str], start: int, unended: set[int], header: list[str],
                columns: list[int], file: str) -> Iterator[Chunk]:
    """The lines of ``text`` (after line ``start``; newlines ended all but ``unended``) through
    the ``csv`` module, which splits lines at lone carriage returns too and lets quoted fields
    span lines."""
    def source() -> Iterator[str]:
        for number, line in enumerate(text, start + 1):
            if number not in unended:
                line += "\n"
            yield from _LONE_CR.split(line) if "\r" in line[:-1] else (line,)
    reader = csv.reader(source())
    rows: list[list[str]] = []
    numbers: list[int] = []
    try:
        for row in reader:
            if row:
                rows.append(row)
                numbers.append(start + reader.line_num)
            if len(rows) == CHUNK_ROWS:
                yield _parsed(rows, numbers, header, columns, file)
                rows, numbers = [], []
    except csv.Error as exc:
        raise InputError(f"{file}:{start + reader.line_num}: not valid CSV ({exc})") from None
    if rows:
        yield _parsed(rows, numbers, header, columns, file)


def _parsed(rows: list[list[str]], numbers: list[int], header: list[str], columns: list[int],
            file: str) -> Chunk:
    """A chunk of ``csv`` rows (blank ones dropped), each input field read by ``float``."""
    kept = [(row, n) for row, n in zip(rows, numbers, strict=True) if row]
    inputs = np.empty((len(kept), len(columns)))
    for k, (row, number) in enumerate(kept):
        try:
            inputs[k] = [float(row[c]) for c in columns]
        except (ValueError, IndexError):
            raise InputError(f"{file}:{number}: expected {len(header)} numeric columns, "
                             f"found {row}") from None
    return Chunk(None, [row for row, _ in kept], [n for _, n in kept], inputs)


def write_chunk(sink: TextIO, chunk: Chunk, outputs: Array) -> None:
    """The chunk's rows with the outputs appended (``repr`` of each float: exact).  Plain lines
    are written as one text, joined by pyarrow (:func:`.csv_numbers.rows_text`) or else as one
    join of the lines, commas, reprs and newlines laid out by slice assignments; the reprs are
    then most of the cost (a ``str.format`` per line cost a third more in all)."""
    if chunk.lines is not None:
        rows, width = outputs.shape
        if rows != len(chunk.lines):
            raise ValueError(f"{rows} rows of outputs for {len(chunk.lines)} lines")
        text = csv_numbers.rows_text(chunk.lines, outputs)
        if text is None:
            step = 2 * width + 2  # per row: its line, then a comma and a value per output, "\n"
            parts = [","] * (rows * step)
            parts[0::step] = chunk.lines
            for k, column in enumerate(outputs.T.tolist()):
                parts[2 + 2 * k::step] = map(repr, column)
            parts[step - 1::step] = ["\n"] * rows
            text = "".join(parts)
        sink.write(text)
        return
    assert chunk.rows is not None
    writer = csv.writer(sink, lineterminator="\n")
    for row, v in zip(chunk.rows, outputs.tolist(), strict=True):
        writer.writerow([*row, *map(repr, v)])

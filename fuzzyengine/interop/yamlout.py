"""Write a ruleset document as YAML that people read: comments kept, small mappings inline.

PyYAML's dumper drops comments and quotes unpredictably, so this writes the small subset our
documents use: block mappings, inline (flow) mappings and lists of at most two levels that fit
on a line, ``|`` block scalars for multi-line text (the rules), and scalars that read back as
themselves: ``.nan``/``.inf``, floats always with a dot (YAML 1.1 reads ``1e-06`` as a
string), and strings plain only when YAML would not turn them into something else.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from typing import Any

import yaml

from ..errors import printable
from .records import Notes

Path = tuple[Any, ...]
WIDTH = 100
"""Longest line an inline mapping may make."""

_PLAIN = re.compile(r"[A-Za-z_](?:[A-Za-z0-9_ .-]*[A-Za-z0-9_.])?\Z")


def dump(data: Mapping[str, Any], notes: Mapping[Path, Notes] | None = None) -> str:
    """``data`` (a mapping) as YAML text; ``notes[path]`` are comments for the key at ``path``
    (``()`` for the top of the file)."""
    notes = notes or {}
    top = notes.get(())
    lines = [comment(c) for c in top.leading] if top else []
    _block(data, (), 0, lines, notes)
    return "\n".join(lines) + "\n"


def _block(mapping: Mapping[str, Any], path: Path, indent: int, lines: list[str],
           notes: Mapping[Path, Notes]) -> None:
    pad = " " * indent
    for key, value in mapping.items():
        where = (*path, key)
        note = notes.get(where)
        if note:
            lines.extend(pad + comment(c) for c in note.leading)
        trailing = f"  {comment(note.trailing)}" if note and note.trailing else ""
        head = f"{pad}{scalar(key)}:"
        if isinstance(value, Mapping) and value and not _inline(value, where, len(head), notes):
            lines.append(head + trailing)
            _block(value, where, indent + 2, lines, notes)
        elif isinstance(value, str) and _literal(value):
            chomp = "" if value.endswith("\n") else "-"
            lines.append(f"{head} |{chomp}{trailing}")
            body = value.rstrip("\n").split("\n")
            lines.extend(f"{pad}  {line}" if line else "" for line in body)
        else:
            lines.append(f"{head} {flow(value)}{trailing}")


def _literal(text: str) -> bool:
    """Whether ``text`` reads back exactly as a ``|`` (or ``|-``) block: several lines, or one
    ending in a newline, of plain printable characters, not starting with a space."""
    body = text.removesuffix("\n")
    return ("\n" in text and not body.endswith("\n") and not text.startswith((" ", "\n"))
            and all(ch == "\n" or _printable(ch) for ch in body))


def _printable(ch: str) -> bool:
    """YAML's printable characters (as they may stand unescaped), less tab, CR and the line
    and paragraph separators U+2028/U+2029 (PyYAML breaks lines there)."""
    code = ord(ch)
    return (0x20 <= code <= 0x7E or 0xA0 <= code <= 0xD7FF or 0xE000 <= code <= 0xFFFD
            or 0x10000 <= code <= 0x10FFFF) and code not in (0xFEFF, 0x2028, 0x2029)


def _quoted(text: str) -> str:
    """A YAML double-quoted scalar: printable characters as they are, the rest escaped."""
    escapes = {'"': '\\"', "\\": "\\\\", "\n": "\\n", "\t": "\\t"}
    out = []
    for ch in text:
        code = ord(ch)
        if ch in escapes:
            out.append(escapes[ch])
        elif _printable(ch):
            out.append(ch)
        else:
            out.append(f"\\x{code:02x}" if code <= 0xFF else
                       f"\\u{code:04x}" if code <= 0xFFFF else f"\\U{code:08x}")
    return '"' + "".join(out) + '"'


def _inline(value: Mapping[str, Any], path: Path, used: int, notes: Mapping[Path, Notes]) -> bool:
    """Whether a mapping goes on its key's line: shallow, short, with no comments inside."""
    if _depth(value) > 2 or any(p[:len(path)] == path and len(p) > len(path) for p in notes):
        return False
    return used + 1 + len(flow(value)) <= WIDTH


def _depth(value: Any) -> int:
    if isinstance(value, Mapping):
        return 1 + max((_depth(v) for v in value.values()), default=0)
    if isinstance(value, list):
        return max((_depth(v) for v in value), default=0)
    return 0


def flow(value: Any) -> str:
    """``value`` in YAML's inline style."""
    if isinstance(value, Mapping):
        return "{" + ", ".join(f"{scalar(k)}: {flow(v)}" for k, v in value.items()) + "}"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(flow(v) for v in value) + "]"
    return scalar(value)


def scalar(value: Any) -> str:
    """A scalar that YAML reads back as ``value`` (same type, same value)."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return number(value)
    text = str(value)
    if _PLAIN.match(text) and yaml.safe_load(text) == text:
        return text
    return _quoted(text)


def number(value: float) -> str:
    """A float as YAML: ``.nan``, ``.inf``, integral values without a dot, else ``repr`` with
    the dot YAML 1.1 needs before an exponent."""
    if math.isnan(value):
        return ".nan"
    if math.isinf(value):
        return ".inf" if value > 0 else "-.inf"
    if value.is_integer() and abs(value) < 1e15:
        return str(int(value))
    text = repr(value)
    mantissa, e, exponent = text.partition("e")
    if e and "." not in mantissa:
        text = f"{mantissa}.0e{exponent}"
    return text


def comment(text: str) -> str:
    r"""A YAML (and rule DSL) comment of ``text``, every line break and control character in
    it escaped (``\u2028``): YAML also breaks lines at U+2028, U+2029 and NEL, so a source
    comment holding one became live YAML after it."""
    return f"# {printable(text)}" if text else "#"

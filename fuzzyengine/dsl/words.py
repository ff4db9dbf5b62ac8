"""The rule DSL's vocabulary: its reserved words, and which strings it reads as names."""

from __future__ import annotations

import re

__all__ = ["IDENTIFIER", "KEYWORDS", "STATEMENT_STARTS", "is_name"]

KEYWORDS = ("if", "then", "and", "or", "not", "is", "with", "grid", "in",
            "very", "somewhat", "extremely", "seldom")
"""Reserved words: the DSL's keywords and hedges; never a variable or term name."""

STATEMENT_STARTS = {"IF", "GRID"}
"""The terminals that start a statement, and only ever do (a text is split before them)."""

IDENTIFIER = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
"""A whole identifier, reserved or not: the grammars' NAME and the schema's name pattern."""


def is_name(name: str) -> bool:
    """Whether the DSL reads ``name`` as a name: ``[A-Za-z_][A-Za-z0-9_]*``, not reserved."""
    return bool(IDENTIFIER.match(name)) and name not in KEYWORDS

"""Locate files shipped with the package (schemas, grammars), from a wheel or a source tree."""

from __future__ import annotations

import json
from functools import cache
from importlib import resources
from pathlib import Path
from typing import Any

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


@cache
def lalr_parser(name: str, lexer: str = "contextual", **options: bool) -> Lark:
    """The LALR parser of grammar ``name``, positions kept, built once per option set."""
    settings: dict[str, Any] = {"parser": "lalr", "lexer": lexer, "propagate_positions": True,
                                **options}
    return Lark.open(str(grammar_path(name)), **settings)

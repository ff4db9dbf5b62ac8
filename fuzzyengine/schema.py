"""The schema pass: check a document against its JSON Schema, errors placed at YAML positions.

jsonschema reports paths inside the data; :class:`~fuzzyengine.source.Document` maps them back
to file, line and column.  Messages follow one shape: what was expected at which path, and what
was found instead.
"""

from __future__ import annotations

from typing import Any

import jsonschema
from jsonschema.exceptions import ValidationError

from .errors import Diagnostic
from .resources import load_schema
from .source import Document


def check_schema(document: Document, kind: str) -> list[Diagnostic]:
    """Every schema violation of ``document`` against the ``kind`` schema, in file order."""
    validator = jsonschema.Draft202012Validator(load_schema(kind))
    diagnostics = [_diagnostic(document, error) for error in validator.iter_errors(document.data)]
    return sorted(set(diagnostics), key=lambda d: (d.location.file, d.location.line,
                                                   d.location.column, d.message))


def _where(path: tuple[Any, ...]) -> str:
    if not path:
        return "the document"
    text = "".join(f"[{p}]" if isinstance(p, int) else f".{p}" for p in path)
    return f"'{text.lstrip('.')}'"


def _found(value: Any) -> str:
    if value is None:
        return "null"
    if isinstance(value, bool):
        return f"boolean {str(value).lower()}"
    if isinstance(value, (int, float)):
        return f"number {value!r}"
    if isinstance(value, str):
        return f"string {value!r}"
    if isinstance(value, list):
        return f"a list of {len(value)} item{'s' if len(value) != 1 else ''}"
    return "a mapping"


_TYPE_WORDS = {"object": "a mapping", "array": "a list", "string": "a string",
               "number": "a number", "integer": "an integer", "boolean": "true or false",
               "null": "null"}


def _expected(error: ValidationError) -> str:
    kind, value = error.validator, error.validator_value
    if kind == "type":
        types = value if isinstance(value, list) else [value]
        return " or ".join(_TYPE_WORDS.get(t, t) for t in types)
    if kind == "enum":
        return "one of " + ", ".join(repr(v) for v in value)
    if kind == "const":
        return repr(value)
    if kind in ("minimum", "maximum", "exclusiveMinimum", "exclusiveMaximum"):
        words = {"minimum": ">=", "maximum": "<=", "exclusiveMinimum": ">",
                 "exclusiveMaximum": "<"}
        return f"a number {words[kind]} {value}"
    if kind == "minItems":
        return f"at least {value} item{'s' if value != 1 else ''}"
    if kind == "maxItems":
        return f"at most {value} item{'s' if value != 1 else ''}"
    if kind == "minLength":
        return "a non-empty string" if value == 1 else f"a string of at least {value} characters"
    if kind == "pattern":
        return f"a string matching {value}"
    if kind == "minProperties":
        return f"at least {value} entr{'ies' if value != 1 else 'y'}"
    return error.message


def _diagnostic(document: Document, error: ValidationError) -> Diagnostic:
    """Translate one jsonschema error into our message shape, at the right position."""
    path = tuple(error.absolute_path)
    kind = error.validator
    if kind == "required":
        missing = [name for name in error.validator_value if name not in error.instance]
        return document.diagnostic(path, "E010",
                                   f"{_where(path)} is missing the required key '{missing[0]}'")
    if kind == "additionalProperties" and isinstance(error.instance, dict):
        allowed = set(error.schema.get("properties", {}))
        extra = sorted(k for k in error.instance if k not in allowed)
        name = extra[0] if extra else "?"
        hint = f"; expected one of {', '.join(sorted(allowed))}" if allowed else ""
        return document.diagnostic((*path, name), "E011",
                                   f"unknown key '{name}' in {_where(path)}{hint}", key=True)
    if kind in ("oneOf", "anyOf") and error.context:
        best = jsonschema.exceptions.best_match(error.context)
        best_path = (*path, *best.relative_path)
        return document.diagnostic(best_path, "E012",
                                   f"{_where(best_path)} must be {_expected(best)}; "
                                   f"found {_found(best.instance)}")
    if kind == "propertyNames":
        return document.diagnostic(path, "E013", f"invalid name in {_where(path)}: {error.message}")
    if kind == "uniqueItems":
        return document.diagnostic(path, "E014", f"{_where(path)} must not repeat items")
    return document.diagnostic(path, "E012",
                               f"{_where(path)} must be {_expected(error)}; "
                               f"found {_found(error.instance)}")

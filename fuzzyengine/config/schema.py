"""The schema pass: check a document against its JSON Schema, errors placed at YAML positions.

jsonschema reports paths inside the data; :class:`~fuzzyengine.config.source.Document` maps them back
to file, line and column.  Messages follow one shape: what was expected at which path, and what
was found instead.
"""

from __future__ import annotations

import math
from functools import cache
from typing import Any

import jsonschema
from jsonschema.exceptions import ValidationError
from referencing import Registry
from referencing.jsonschema import DRAFT202012

from ..errors import Diagnostic, did_you_mean, found_value
from .resources import load_schema, schema_dir
from .source import Document, Same, memoized


@cache
def schema_registry() -> Registry:
    """Every shipped schema by its ``$id``, so one schema can ``$ref`` another by file name
    (``{"$ref": "learning.schema.json"}`` next to ``ruleset.schema.json``), offline."""
    names = sorted(p.name.removesuffix(".schema.json") for p in schema_dir().glob("*.schema.json"))
    schemas = [load_schema(name) for name in names]
    return Registry().with_resources((s["$id"], DRAFT202012.create_resource(s))
                                     for s in schemas if "$id" in s)


def _finite_number(checker: Any, instance: Any) -> bool:
    """JSON's numbers: YAML's .nan and .inf are not among them (JSON has neither). NaN compares
    false with every bound, so a .nan radius would pass every check of a number > 0.  (An
    integer beyond the largest float never gets here: the loader refuses it, E006.)"""
    base = jsonschema.Draft202012Validator.TYPE_CHECKER
    return bool(base.is_type(instance, "number")) and (
        not isinstance(instance, float) or math.isfinite(instance))


_FiniteValidator = jsonschema.validators.extend(  # type: ignore[no-untyped-call]
    jsonschema.Draft202012Validator,
    type_checker=jsonschema.Draft202012Validator.TYPE_CHECKER.redefine("number", _finite_number))
"""The validator of every kind but rulesets, whose semantic pass says where .nan and .inf may
stand (a trapezoid's open end, a no_rule_fired value) and why not elsewhere (E302, E308)."""


@cache
def _validator(kind: str) -> Any:
    """The validator of the ``kind`` schema, made once per process."""
    validator = jsonschema.Draft202012Validator if kind == "ruleset" else _FiniteValidator
    return validator(load_schema(kind), registry=schema_registry())


def check_schema(document: Document, kind: str) -> list[Diagnostic]:
    """Every schema violation of ``document`` against the ``kind`` schema, in file order (once
    per document in a :func:`~fuzzyengine.config.source.session`: ``validate`` checks a
    reproduction's variants, which it has checked as files already)."""
    return list(memoized(("schema", Same(document), kind), lambda: tuple(_check(document, kind))))


def check_kind_and_schema(document: Document, kind: str) -> list[Diagnostic]:
    """E012 if ``document`` is not a ``kind`` document (for a command that reads one kind
    only, such as ``reproduce`` or ``sweep``), else its schema problems."""
    data = document.data
    found = data.get("kind") if isinstance(data, dict) else None
    if found != kind:
        return [document.diagnostic(("kind",) if isinstance(data, dict) else (), "E012",
                                    f"'kind' must be '{kind}'; found {found!r}")]
    return check_schema(document, kind)


def _check(document: Document, kind: str) -> list[Diagnostic]:
    diagnostics = [d for error in _validator(kind).iter_errors(document.data)
                   for d in _diagnostics(document, error)]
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
        return f"string {found_value(value)}"
    if isinstance(value, list):
        return f"a list of {len(value)} item{'s' if len(value) != 1 else ''}"
    return "a mapping" if value else "an empty mapping"


_TYPE_WORDS = {"object": "a mapping", "array": "a list", "string": "a string",
               "number": "a number", "integer": "an integer", "boolean": "true or false",
               "null": "null"}


def _expected(error: ValidationError) -> str:
    kind, value = error.validator, _value(error)
    if kind == "type":
        return _type_expected(error.instance, value)
    if kind == "enum":
        return "one of " + ", ".join(repr(v) for v in value)
    if kind == "const":
        return repr(value)
    if kind in ("minimum", "maximum", "exclusiveMinimum", "exclusiveMaximum"):
        words = {"minimum": ">=", "maximum": "<=", "exclusiveMinimum": ">",
                 "exclusiveMaximum": "<"}
        return f"a number {words[kind]} {value}"
    if kind == "minItems":
        return f"a list of at least {value} item{'s' if value != 1 else ''}"
    if kind == "maxItems":
        return f"a list of at most {value} item{'s' if value != 1 else ''}"
    if kind == "minLength":
        return "a non-empty string" if value == 1 else f"a string of at least {value} characters"
    if kind == "pattern":
        return f"a string matching {value}"
    if kind == "minProperties":
        return f"a mapping with at least {value} entr{'ies' if value != 1 else 'y'}"
    return str(error.message)


def _type_expected(instance: Any, value: Any) -> str:
    if isinstance(instance, float) and not math.isfinite(instance):
        return "a finite number"   # (_finite_number)
    types = value if isinstance(value, list) else [value]
    return " or ".join(_TYPE_WORDS.get(t, str(t)) for t in types)


def _value(error: ValidationError) -> Any:
    """The schema value of the failed check (``3`` for ``maxItems: 3``); jsonschema types it
    as possibly unset, but every error it reports from a check carries one."""
    return error.validator_value


_NO_FOUND = ("required", "anyOf", "oneOf", "not")
"""Checks whose failure is not about the value's type or size: "found ..." would not help."""


def _discriminator(alternatives: list[Any]) -> str | None:
    """A property every alternative fixes with ``const`` (``mapping: centres`` | ``mapping:
    threshold``), which says which alternative a value means; None if there is none."""
    first = alternatives[0].get("properties", {}) if isinstance(alternatives[0], dict) else {}
    for key in first:
        if all(isinstance(a, dict) and "const" in a.get("properties", {}).get(key, {})
               for a in alternatives):
            return str(key)
    return None


def _alternatives(document: Document, error: ValidationError) -> list[Diagnostic]:
    """A value that matches none of a ``oneOf``/``anyOf``'s alternatives.  If they are told
    apart by a constant property: that property's choices when it names none, else the
    problems of the alternative it names; otherwise the closest alternative's problem."""
    path = tuple(error.absolute_path)
    key = _discriminator(_value(error))
    candidates = list(error.context)
    if key is not None and isinstance(error.instance, dict):
        choices = [a["properties"][key]["const"] for a in _value(error)]
        if key not in error.instance:
            return [document.diagnostic(path, "E010", f"{_where(path)} is missing the "
                                        f"required key '{key}'")]
        value = error.instance[key]
        if value not in choices:
            listed = ", ".join(repr(c) for c in choices)
            hint = did_you_mean(value, choices) if isinstance(value, str) else ""
            return [document.diagnostic((*path, key), "E012", f"{_where((*path, key))} must "
                                        f"be one of {listed}; found {_found(value)}{hint}")]
        chosen = choices.index(value)
        candidates = [e for e in candidates if e.relative_schema_path[0] == chosen] or candidates
    return _diagnostics(document, jsonschema.exceptions.best_match(candidates))


def _diagnostics(document: Document, error: ValidationError) -> list[Diagnostic]:
    """Translate one jsonschema error into our message shape, at the right position.

    A schema may word its own expectation with the ``errorMessage`` keyword (the extension
    VS Code and yaml-language-server display too): ``{"maxItems": 3, "errorMessage": "must
    have 3 numbers [a, b, c] for a triangle"}`` renders as ``'…params' must have 3 numbers
    [a, b, c] for a triangle; found a list of 4 items``.
    """
    path = tuple(error.absolute_path)
    kind = error.validator
    schema: Any = error.schema  # typed as possibly unset; set on every error a check reports
    instance: Any = error.instance
    custom = schema.get("errorMessage") if isinstance(schema, dict) else None
    if "propertyNames" in error.schema_path:  # a bad key: jsonschema reports the key itself
        reason = f"a name {custom}" if custom else error.message
        return [document.diagnostic((*path, instance), "E013",
                                    f"invalid name '{instance}' in {_where(path)}: "
                                    f"{reason}", key=True)]
    if custom:
        found = "" if kind in _NO_FOUND and not isinstance(instance, str) \
            else f"; found {_found(instance)}"
        forbidden_key = kind == "not" and not isinstance(instance, dict)
        return [document.diagnostic(path, "E010" if kind == "required" else "E012",
                                    f"{_where(path)} {custom}{found}", key=forbidden_key)]
    if kind == "required":
        missing = [name for name in _value(error) if name not in instance]
        keys = " and ".join(f"'{name}'" for name in missing)
        return [document.diagnostic(path, "E010", f"{_where(path)} is missing the required "
                                    f"key{'s' * (len(missing) > 1)} {keys}")]
    if kind == "additionalProperties" and isinstance(instance, dict):
        allowed = sorted(schema.get("properties", {}))
        extra = [k for k in instance if k not in allowed]
        return [document.diagnostic(
            (*path, name), "E011", f"unknown key '{name}' in {_where(path)}"
            + (did_you_mean(name, allowed) or f"; expected one of {', '.join(allowed)}"),
            key=True) for name in extra]
    if kind in ("oneOf", "anyOf") and error.context:
        return _alternatives(document, error)
    if kind == "uniqueItems":
        return [document.diagnostic(path, "E014", f"{_where(path)} must not repeat items")]
    hint = did_you_mean(instance, _value(error)) \
        if kind == "enum" and isinstance(instance, str) else ""
    return [document.diagnostic(path, "E012", f"{_where(path)} must be {_expected(error)}; "
                                f"found {_found(instance)}{hint}")]

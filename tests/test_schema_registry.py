"""The ruleset JSON Schema agrees with the code: enums = registries, hover help everywhere."""

from __future__ import annotations

import importlib
import re
from collections.abc import Iterator
from typing import Any

import jsonschema
import pytest

from fuzzyengine.config.resources import grammar_path, load_schema
from fuzzyengine.dsl.statements import HEDGES
from fuzzyengine.model import declarations as model

SCHEMA = load_schema("ruleset")
DEFS = SCHEMA["$defs"]


def registry(module: str, name: str) -> Any:
    """``fuzzyengine.MODULE.NAME``, imported only now so a missing module fails one test
    with a clear message instead of breaking collection."""
    try:
        return getattr(importlib.import_module(f"fuzzyengine.{module}"), name)
    except (ModuleNotFoundError, AttributeError) as exc:
        pytest.fail(f"cannot check the schema against fuzzyengine.{module}.{name}: {exc}")


def enum_at(*path: str) -> list[str]:
    node: Any = DEFS
    for key in path:
        node = node[key]
    return list(node["enum"])


def test_schema_is_a_valid_draft_2020_12_schema_with_our_id() -> None:
    jsonschema.Draft202012Validator.check_schema(SCHEMA)
    assert SCHEMA["$id"] == "https://fuzzyengine.dev/schemas/ruleset.schema.json"
    assert SCHEMA["additionalProperties"] is False
    assert set(SCHEMA["properties"]) == {"kind", "name", "description", "include", "constants",
                                         "behaviours", "learning", "controllers", "selector",
                                         "training"}


def _properties(node: Any, where: str = "") -> Iterator[tuple[str, dict[str, Any]]]:
    """Every (path, schema) under a ``properties`` keyword, anywhere in the schema."""
    if isinstance(node, dict):
        for name, sub in node.get("properties", {}).items():
            yield f"{where}.{name}", sub
        for key, sub in node.items():
            yield from _properties(sub, f"{where}/{key}")
    elif isinstance(node, list):
        for index, sub in enumerate(node):
            yield from _properties(sub, f"{where}[{index}]")


def _resolved(sub: dict[str, Any]) -> dict[str, Any]:
    """A property's own schema: local ``#/$defs/`` references followed (titles of references
    to other schema files sit beside the ``$ref``)."""
    ref = sub.get("$ref")
    return DEFS[ref.rsplit("/", 1)[1]] if ref and ref.startswith("#/$defs/") else sub


def test_every_declared_property_has_hover_help() -> None:
    declared = [(path, _resolved(sub)) for path, sub in _properties(SCHEMA)
                if not re.search(r"/allOf|/then|inputTerms/additionalProperties", path)]
    # (those are refinements of properties declared elsewhere)
    assert len(declared) > 40
    missing = [path for path, sub in declared if not (sub.get("title") and sub.get("description"))]
    assert missing == []


def test_objects_are_closed_everywhere() -> None:
    objects = [DEFS[name] for name in ("term", "input", "output", "ruleSets", "defuzzifier",
                                       "noRuleFired", "operators", "outOfRange", "rulesItem",
                                       "behaviour")]
    assert all(node["additionalProperties"] is False for node in objects)


def test_shape_enums_equal_the_shape_registry() -> None:
    shapes = registry("fuzzy.shapes", "SHAPES")
    assert enum_at("term", "properties", "shape") == list(shapes) == list(model.SHAPES)
    value_shapes = {name for name, shape in shapes.items() if shape.value}
    refused_on_inputs = DEFS["inputTerms"]["additionalProperties"]["properties"]["shape"]
    assert set(refused_on_inputs["not"]["enum"]) == value_shapes == {"constant", "linear"}
    assert enum_at("ruleSets", "properties", "shape") == list(
        registry("fuzzy.shapes", "RULE_SET_SHAPES"))


def test_parameter_counts_and_names_follow_the_shapes() -> None:
    shapes = registry("fuzzy.shapes", "SHAPES")
    rules = {rule["if"]["properties"]["shape"]["const"]: rule["then"]
             for rule in DEFS["term"]["allOf"]}
    assert set(rules) == set(shapes)
    for name, shape in shapes.items():
        if name == "linear":  # its constant is a key of its own, not a parameter
            assert rules[name]["required"] == ["coefficients", "constant"]
            continue
        params = rules[name]["properties"]["params"]
        assert params["minItems"] == len(shape.params)
        assert params.get("maxItems") == (None if shape.variadic else len(shape.params))
        assert f"[{', '.join(shape.params)}]" in params["errorMessage"]


def test_norm_enums_equal_the_norm_registries() -> None:
    tnorms, snorms = list(registry("fuzzy.norms", "TNORMS")), list(registry("fuzzy.norms", "SNORMS"))
    for key in ("conjunction", "implication"):
        assert enum_at("operators", "properties", key) == tnorms
    for key in ("disjunction", "aggregation"):
        assert enum_at("operators", "properties", key) == snorms


def test_defuzzifier_enum_equals_the_defuzzifier_registry() -> None:
    assert enum_at("defuzzifier", "properties", "method") == list(
        registry("fuzzy.defuzzifiers", "DEFUZZIFIERS"))


def test_hedges_agree_between_model_norms_grammar_and_reserved_names() -> None:
    grammar = grammar_path("rules").read_text(encoding="utf-8")
    hedge_rule = re.search(r"^[?!]?hedge:(.*)$", grammar, re.MULTILINE)
    assert hedge_rule is not None, "rules.lark has no 'hedge' rule"
    words = {(quoted or terminal).lower()
             for quoted, terminal in re.findall(r'"(\w+)"|\b([A-Z]+)\b', hedge_rule.group(1))}
    assert set(HEDGES) == set(registry("fuzzy.norms", "HEDGES")) == set(words)
    reserved = DEFS["dslNames"]["not"]["enum"]
    assert reserved == list(registry("dsl.parser", "KEYWORDS"))
    assert set(HEDGES) <= set(reserved)

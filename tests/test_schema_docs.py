"""docs/reference/ is generated from schemas/: the committed pages must equal a fresh generation,
and the generator renders types, bounds, defaults, rules and cross-file references in words."""

from __future__ import annotations

import importlib.util
import json
import sys
from pathlib import Path
from types import ModuleType

import pytest

ROOT = Path(__file__).resolve().parent.parent
REGENERATE = "python tools/gen_schema_docs.py"


def _tool() -> ModuleType:
    spec = importlib.util.spec_from_file_location("gen_schema_docs",
                                                  ROOT / "tools" / "gen_schema_docs.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up while the class is made
    spec.loader.exec_module(module)
    return module


tool = _tool()


def test_committed_reference_docs_match_the_schemas() -> None:
    pages = tool.generate(ROOT / "schemas")
    stale = tool.stale_pages(pages, ROOT / "docs" / "reference")
    assert not stale, (f"docs/reference/ is out of date with schemas/ ({', '.join(stale)}); "
                       f"regenerate with: {REGENERATE}")


def test_every_schema_has_a_page_listed_in_the_index() -> None:
    pages = tool.generate(ROOT / "schemas")
    schemas = sorted(p.name.removesuffix(".schema.json") for p in (ROOT / "schemas").glob("*.schema.json"))
    assert "ruleset" in schemas and sorted(pages) == sorted(["README.md", *(f"{s}.md" for s in schemas)])
    assert all(f"]({s}.md)" in pages["README.md"] for s in schemas)
    assert "- **`learning`**: [fuzzyengine ruleset: learning](learning.md)." in pages["ruleset.md"]


A_SCHEMA = {
    "title": "Thing document", "description": "A test document.", "type": "object",
    "additionalProperties": False, "required": ["kind", "size"],
    "properties": {
        "kind": {"title": "Kind", "description": "Always 'a'.", "const": "a"},
        "size": {"description": "How big, m.", "type": "number", "exclusiveMinimum": 0, "maximum": 10},
        "mode": {"enum": ["fast", "slow"], "default": "fast"},
        "part": {"$ref": "b.schema.json#/$defs/part"},
        "box": {"title": "Box", "type": "object",
                "properties": {"side": {"type": "integer", "minimum": 1},
                               "label": {"$ref": "#/$defs/label"}},
                "if": {"properties": {"side": {"const": 1}}, "required": ["side"]},
                "then": {"required": ["label"]}},
        "tags": {"type": "array", "items": {"$ref": "#/$defs/label"}, "minItems": 1,
                 "uniqueItems": True},
        "odd": {"type": "string", "format": "email"},
    },
    "$defs": {"label": {"title": "Label", "description": "A short name.", "type": "string",
                        "maxLength": 8}},
}
B_SCHEMA = {"title": "Parts", "type": "object", "$defs": {"part": {
    "title": "Part", "description": "One part.", "type": ["string", "object"],
    "properties": {"id": {"type": "string"}}}}}

A_PAGE = """\
# Thing document

<!-- Generated from schemas/a.schema.json by python tools/gen_schema_docs.py; do not edit by hand. -->

Schema: [`schemas/a.schema.json`](../../schemas/a.schema.json).

Sections: [Document (top level)](#top-level), [box](#box), [label](#defs-label).

<a id="top-level"></a>

## Document (top level)

A test document.

Keys (no others allowed):

- **`kind`** (required): exactly `a`. *Kind.* Always 'a'.
- **`size`** (required): number; > 0 and <= 10. How big, m.
- **`mode`**: one of `fast`, `slow`; default `fast`.
- **`part`**: [`part`](b.md#defs-part). *Part.* One part.
- **`box`**: [`box`](#box). *Box.*
- **`tags`**: list of ([`label`](#defs-label)); at least 1 item; no repeated items.
- **`odd`**: string; `format`: "email".

<a id="box"></a>

## `box`: Box

Keys:

- **`side`**: integer; >= 1.
- **`label`**: [`label`](#defs-label). *Label.* A short name.

Rules:

- when `side` is `1`: `label` is required.

<a id="defs-label"></a>

## `label`: Label

Used in: [Document (top level)](#top-level), [`box`](#box).

A short name.

Value: string; at most 8 characters.
"""


@pytest.fixture()
def schemas(tmp_path: Path) -> Path:
    for name, schema in (("a", A_SCHEMA), ("b", B_SCHEMA)):
        (tmp_path / f"{name}.schema.json").write_text(json.dumps(schema), encoding="utf-8")
    return tmp_path


def test_a_page_spells_out_types_bounds_defaults_rules_and_references(schemas: Path) -> None:
    pages = tool.generate(schemas)
    assert pages["a.md"] == A_PAGE
    assert "Value: string or a mapping with the keys below." in pages["b.md"]
    assert pages["README.md"].endswith("- [Thing document](a.md): A test document.\n"
                                       "- [Parts](b.md)\n")


def test_a_broken_reference_is_an_error_naming_it(schemas: Path) -> None:
    broken = dict(A_SCHEMA, properties={"part": {"$ref": "#/$defs/nothing"}})
    (schemas / "a.schema.json").write_text(json.dumps(broken), encoding="utf-8")
    with pytest.raises(KeyError, match=r"a\.schema\.json: \$ref '#/\$defs/nothing' points at nothing"):
        tool.generate(schemas)


def test_stale_pages_lists_changed_missing_and_stray_files(schemas: Path, tmp_path: Path) -> None:
    pages = tool.generate(schemas)
    out = tmp_path / "reference"
    out.mkdir()
    for name, text in pages.items():
        (out / name).write_text(text, encoding="utf-8")
    assert tool.stale_pages(pages, out) == []
    (out / "a.md").write_text(pages["a.md"] + "edited\n", encoding="utf-8")
    (out / "b.md").unlink()
    (out / "old.md").write_text("gone\n", encoding="utf-8")
    assert tool.stale_pages(pages, out) == ["a.md", "b.md", "old.md"]

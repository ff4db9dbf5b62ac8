"""Write docs/reference/KIND.md from schemas/KIND.schema.json: the file formats' reference.

Each schema becomes one Markdown page: a section for the document's top level, for every nested
object it spells out in place, and for every ``$defs`` entry, listing each key with its type
(``$ref``s followed, also into the other schema files, and linked), whether it is required, its
allowed values, bounds, default, title and description, then the conditional rules (``if`` /
``then``) in words.  A keyword this tool does not know is printed as JSON, never dropped.
``tests/test_schema_docs.py`` regenerates the pages in memory and fails when the committed ones
differ, so the docs cannot drift from the schemas.

Usage: python tools/gen_schema_docs.py [--check]   (--check: exit 1 if a page is out of date)
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
SCHEMAS = ROOT / "schemas"
REFERENCE = ROOT / "docs" / "reference"
SUFFIX = ".schema.json"
COMMAND = "python tools/gen_schema_docs.py"

Node = dict[str, Any]
ANNOTATIONS = {"title", "description", "$comment", "errorMessage", "$schema", "$id", "default"}
HANDLED = ANNOTATIONS | {
    "$ref", "$defs", "type", "const", "enum", "properties", "required", "additionalProperties",
    "propertyNames", "items", "oneOf", "anyOf", "allOf", "if", "then", "not", "minimum",
    "maximum", "exclusiveMinimum", "exclusiveMaximum", "minLength", "maxLength", "pattern",
    "minItems", "maxItems", "minProperties", "uniqueItems"}


def _code(value: object) -> str:
    return f"`{value}`" if isinstance(value, str) else f"`{json.dumps(value)}`"


def _plural(n: int, word: str) -> str:
    return f"{n} {word}{'' if n == 1 else 's'}"


def _slug(text: str) -> str:
    return re.sub(r"[^a-z0-9]+", "-", text.lower()).strip("-")


def _tag(option: Node, number: int) -> str:
    """What tells a ``oneOf`` option apart: its first fixed key (``mapping: centres``), else its
    number."""
    fixed = [f"{k}: {v['const']}" for k, v in option.get("properties", {}).items() if "const" in v]
    return fixed[0] if fixed else f"option {number}"


def page_name(schema_file: str) -> str:
    """``ruleset.schema.json`` -> ``ruleset.md``."""
    return schema_file.removesuffix(SUFFIX) + ".md"


@dataclass
class Section:
    """One section of a page: the top level, a definition, or an object spelled out in place
    (``path`` is where it sits: ``robot.noise``, or ``behaviour.parameters`` inside a definition)."""

    anchor: str
    heading: str
    node: Node
    path: str = ""
    lines: list[str] = field(default_factory=list)


class Page:
    """One schema's page: sections rendered in order, nested objects right after their parent."""

    def __init__(self, file: str, schema: Node, schemas: dict[str, Node]) -> None:
        self.file, self.schema, self.schemas = file, schema, schemas
        self.sections = [Section("top-level", "Document (top level)", schema)]
        self.sections += [Section(f"defs-{_slug(n)}", f"`{n}`", d, n)
                          for n, d in schema.get("$defs", {}).items()]
        self.used_by: dict[str, list[Section]] = {}
        self.current = self.sections[0]
        self.insert_at = 1

    # -- references ---------------------------------------------------------------------------
    def resolve(self, ref: str) -> tuple[str, Node, str]:
        """(link target, schema node, label) of a ``$ref``; KeyError naming a broken one."""
        file, _, pointer = ref.partition("#")
        if file and file not in self.schemas:
            raise KeyError(f"{self.file}: $ref {ref!r} names no schema in schemas/")
        owner = self.schemas[file] if file else self.schema
        node: Any = owner
        try:
            for part in [p for p in pointer.split("/") if p]:
                node = node[part]
        except (KeyError, TypeError):
            raise KeyError(f"{self.file}: $ref {ref!r} points at nothing") from None
        name = pointer.rsplit("/", 1)[-1] if pointer else ""
        target = (page_name(file) if file else "") + (f"#defs-{_slug(name)}" if name else "")
        return target, node, f"`{name}`" if name else owner.get("title", file)

    def link(self, ref: str) -> str:
        """A Markdown link to what ``ref`` names (noting, for local definitions, who uses it)."""
        target, _, label = self.resolve(ref)
        if ref.startswith("#/$defs/"):
            users = self.used_by.setdefault(target[1:], [])
            if self.current not in users:
                users.append(self.current)
        return f"[{label}]({target})"

    def nested(self, path: str, node: Node) -> str:
        """Queue a section for an object spelled out in place; a link to it."""
        anchor = _slug(path) if not self.current.anchor.startswith("defs-") else f"defs-{_slug(path)}"
        if all(s.anchor != anchor for s in self.sections):
            self.sections.insert(self.insert_at, Section(anchor, f"`{path}`", node, path))
            self.insert_at += 1
        return f"[`{path}`](#{anchor})"

    # -- one-line summaries -------------------------------------------------------------------
    def kind(self, node: Node, path: str) -> str:
        """What a value is: its type, allowed values, or the definition it refers to."""
        if "$ref" in node:
            return self.link(node["$ref"])
        if "const" in node:
            return f"exactly {_code(node['const'])}"
        if "enum" in node:
            return "one of " + ", ".join(_code(v) for v in node["enum"])
        for word in ("oneOf", "anyOf"):
            if word in node:
                options = [self.kind(o, f"{path} ({_tag(o, k)})") for k, o in enumerate(node[word], 1)]
                return ("exactly one of: " if word == "oneOf" else "any of: ") + "; ".join(options)
        types = node.get("type", [])
        names = [types] if isinstance(types, str) else list(types)
        if "properties" in node and (not names or "object" in names):
            return self.nested(path, node)
        parts = [self._typed(t, node, path) for t in names]
        return " or ".join(parts) if parts else "any value"

    def _typed(self, name: str, node: Node, path: str) -> str:
        if name == "array" and isinstance(node.get("items"), dict):
            return f"list of ({self.kind(node['items'], path + '[]')})"
        if name == "object" and isinstance(node.get("additionalProperties"), dict):
            keys = self.kind(node["propertyNames"], path) if "propertyNames" in node else "name"
            value = self.kind(node["additionalProperties"], path + ".*")
            return f"mapping of {keys} to ({value})"
        return {"number": "number", "integer": "integer", "string": "string",
                "boolean": "boolean", "object": "mapping", "array": "list"}.get(name, name)

    def _alternatives(self, node: Node, path: str) -> str:
        """For an object that may also be something else (a string...): what else it may be."""
        types = node.get("type", [])
        others = [t for t in ([types] if isinstance(types, str) else types) if t != "object"]
        if not others:
            return ""
        return " or ".join(self._typed(t, node, path) for t in others) + \
            " or a mapping with the keys below"

    def constraints(self, node: Node) -> list[str]:
        """Bounds and other restrictions, in words (unknown keywords as JSON)."""
        out = [self._bound(node)] if any(k in node for k in ("minimum", "maximum", "exclusiveMinimum",
                                                              "exclusiveMaximum")) else []
        if "minLength" in node or "maxLength" in node:
            out.append(self._count(node.get("minLength"), node.get("maxLength"), "character"))
        if "minItems" in node or "maxItems" in node:
            out.append(self._count(node.get("minItems"), node.get("maxItems"), "item"))
        if "minProperties" in node:
            count = node["minProperties"]
            out.append(f"at least {count} {'entry' if count == 1 else 'entries'}")
        if node.get("uniqueItems"):
            out.append("no repeated items")
        if "pattern" in node:
            out.append(f"matches {_code(node['pattern'])}")
        if "not" in node:
            out.append(self._negation(node["not"]))
        extra = node.get("additionalProperties")
        if isinstance(extra, dict) and ("$ref" in node or "type" not in node):
            out.append(f"each entry: {self._demand(extra)}")
        items = node.get("items")
        if isinstance(items, dict) and "$ref" not in items and self.constraints(items):
            out.append("each item " + ", ".join(self.constraints(items)))
        if "default" in node:
            out.append(f"default {_code(node['default'])}")
        out += [f"{_code(k)}: {json.dumps(v)}" for k, v in node.items() if k not in HANDLED]
        return out

    @staticmethod
    def _bound(node: Node) -> str:
        words = [f"> {node['exclusiveMinimum']:g}" if "exclusiveMinimum" in node else "",
                 f">= {node['minimum']:g}" if "minimum" in node else "",
                 f"< {node['exclusiveMaximum']:g}" if "exclusiveMaximum" in node else "",
                 f"<= {node['maximum']:g}" if "maximum" in node else ""]
        return " and ".join(w for w in words if w)

    @staticmethod
    def _count(low: int | None, high: int | None, word: str) -> str:
        if low is not None and low == high:
            return f"exactly {_plural(low, word)}"
        parts = [f"at least {_plural(low, word)}" if low is not None else "",
                 f"at most {_plural(high, word)}" if high is not None else ""]
        return ", ".join(p for p in parts if p)

    def _negation(self, node: Node) -> str:
        if not node:
            return "not allowed"
        if set(node) == {"enum"}:
            return "not one of " + ", ".join(_code(v) for v in node["enum"])
        if set(node) == {"required"}:
            return "not " + " and ".join(_code(k) for k in node["required"]) + " together"
        return f"not {json.dumps(node)}"

    # -- conditional rules --------------------------------------------------------------------
    def rules(self, node: Node) -> list[str]:
        """The node's ``if``/``then`` and combined rules, in words."""
        found = [node] if "if" in node else []
        found += node.get("allOf", [])
        return [self._rule(item) for item in found]

    def _rule(self, item: Node) -> str:
        if "if" not in item:
            return self._demand(item)
        return f"when {self._condition(item['if'])}: {self._demand(item.get('then', {}))}"

    def _condition(self, node: Node) -> str:
        parts = []
        for key, sub in node.get("properties", {}).items():
            value = f"is {_code(sub['const'])}" if "const" in sub else \
                "is one of " + ", ".join(_code(v) for v in sub.get("enum", []))
            parts.append(f"{_code(key)} {value}")
        if node.get("type") == "object":
            parts.append("it is a mapping")
        if set(node.get("not", {})) == {"required"}:
            parts.append(" and ".join(_code(k) for k in node["not"]["required"]) + " is absent")
        return " and ".join(parts) or json.dumps(node)

    def _demand(self, node: Node) -> str:
        if "errorMessage" in node:
            return f"it {node['errorMessage']}"
        parts = [f"{_code(k)} is required" for k in node.get("required", [])]
        for key, sub in node.get("properties", {}).items():
            said = sub.get("errorMessage") or ", ".join(self.constraints(sub))
            parts.append(f"{_code(key)} {said}")
        if "$ref" in node:
            parts.append(f"it must also be a valid {self.link(node['$ref'])}")
        parts += [self._demand(sub) for sub in node.get("allOf", [])]
        return "; ".join(parts) or json.dumps(node)

    # -- sections -----------------------------------------------------------------------------
    def entry(self, key: str, node: Node, required: bool, path: str) -> str:
        """One key of an object: type, required, constraints, title and description."""
        shown = dict(node)
        if "$ref" in node:
            target = self.resolve(node["$ref"])[1]
            for word in ("title", "description"):
                shown.setdefault(word, target.get(word, ""))
        text = f"- **`{key}`**{' (required)' if required else ''}: {self.kind(node, path)}"
        limits = self.constraints(node)
        if limits:
            text += f"; {'; '.join(limits)}"
        words = " ".join(w for w in (f"*{shown['title']}.*" if shown.get("title") else "",
                                     shown.get("description", "")) if w)
        return text + (f". {words}" if words else ".")

    def section(self, section: Section) -> list[str]:
        """The Markdown of one section (queueing the nested objects it spells out)."""
        node, path = section.node, section.path
        title = f": {node['title']}" if node.get("title") and section.anchor != "top-level" else ""
        lines = [f"## {section.heading}{title}", ""]
        if node.get("description"):
            lines += [node["description"], ""]
        summary = [self._alternatives(node, path) if "properties" in node else self.kind(node, path)]
        summary = [*filter(None, summary), *self.constraints(node)]
        if summary:
            lines += ["Value: " + "; ".join(summary) + ".", ""]
        required = set(node.get("required", []))
        properties = node.get("properties", {})
        if properties:
            closed = node.get("additionalProperties") is False
            lines += [f"Keys{' (no others allowed)' if closed else ''}:", ""]
            lines += [self.entry(k, v, k in required, f"{path}.{k}".lstrip("."))
                      for k, v in properties.items()]
            lines.append("")
        rules = self.rules(node)
        if rules:
            lines += ["Rules:", "", *[f"- {r}." for r in rules], ""]
        return lines

    def render(self) -> str:
        """The whole page."""
        k = 0
        while k < len(self.sections):
            self.current, self.insert_at = self.sections[k], k + 1
            self.current.lines = self.section(self.current)
            k += 1
        contents = ", ".join(f"[{s.heading.strip('`')}](#{s.anchor})" for s in self.sections)
        lines = [f"# {self.schema.get('title', self.file)}", "",
                 f"<!-- Generated from schemas/{self.file} by {COMMAND}; do not edit by hand. -->",
                 "", f"Schema: [`schemas/{self.file}`](../../schemas/{self.file}).", "",
                 f"Sections: {contents}.", ""]
        for section in self.sections:
            users = self.used_by.get(section.anchor, [])
            used = [f"Used in: {', '.join(f'[{u.heading}](#{u.anchor})' for u in users)}.", ""]
            lines += [f'<a id="{section.anchor}"></a>', "", *section.lines[:2],
                      *(used if users else []), *section.lines[2:]]
        return "\n".join(lines).rstrip() + "\n"


def generate(folder: Path = SCHEMAS) -> dict[str, str]:
    """Every page (file name -> Markdown) for the schemas in ``folder``, plus the index."""
    schemas = {p.name: json.loads(p.read_text(encoding="utf-8"))
               for p in sorted(folder.glob(f"*{SUFFIX}"))}
    pages = {page_name(f): Page(f, s, schemas).render() for f, s in schemas.items()}
    index = ["# File format reference", "",
             f"<!-- Generated by {COMMAND}; do not edit by hand. -->", "",
             "One page per JSON Schema in `schemas/`, generated from the schema itself:", ""]
    index += [f"- [{s.get('title', f)}]({page_name(f)})" + (f": {s['description']}" if
              s.get("description") else "") for f, s in schemas.items()]
    return {"README.md": "\n".join(index) + "\n", **pages}


def stale_pages(pages: dict[str, str], folder: Path = REFERENCE) -> list[str]:
    """Pages in ``folder`` that differ from ``pages`` or are missing, and stray ``.md`` files."""
    def current(name: str) -> bool:
        path = folder / name
        return path.is_file() and path.read_text(encoding="utf-8") == pages[name]

    stray = [p.name for p in folder.glob("*.md") if p.name not in pages]
    return sorted([n for n in pages if not current(n)] + stray)


def main(argv: list[str] | None = None) -> int:
    """Write the pages that changed and remove stray ones (or, with --check, list them)."""
    parser = argparse.ArgumentParser(description="Write docs/reference/ from schemas/.")
    parser.add_argument("--check", action="store_true", help="only check; exit 1 if out of date")
    args = parser.parse_args(argv)
    pages = generate()
    stale = stale_pages(pages)
    if args.check:
        for name in stale:
            print(f"docs/reference/{name} is out of date; regenerate with: {COMMAND}")
        return 1 if stale else 0
    REFERENCE.mkdir(parents=True, exist_ok=True)
    for name in stale:
        if name in pages:
            (REFERENCE / name).write_text(pages[name], encoding="utf-8")
        else:
            (REFERENCE / name).unlink()
    print(f"docs/reference: {len(pages)} pages, {len(stale)} written or removed")
    return 0


if __name__ == "__main__":
    sys.exit(main())

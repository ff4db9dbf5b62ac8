"""The YAML loader: positions, safe tags only, duplicate keys, includes and their merge."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from fuzzyengine.config.source import load_document, parse_yaml
from fuzzyengine.errors import ConfigError, Location


def test_every_value_and_key_keeps_its_line_and_column() -> None:
    doc = parse_yaml("a: 1\nb:\n  - x\n  - {c: 2}\n", "f.yaml")
    assert doc.data == {"a": 1, "b": ["x", {"c": 2}]}
    assert doc.locate(("a",)) == Location("f.yaml", 1, 4)
    assert doc.locate(("b", 1, "c")) == Location("f.yaml", 4, 9)
    assert doc.locate(("b", 1, "c"), key=True) == Location("f.yaml", 4, 6)
    assert doc.locate(("b", 7, "nowhere")) == Location("f.yaml", 3, 3)  # nearest ancestor: b


def test_positions_inside_block_scalars_map_to_the_file() -> None:
    doc = parse_yaml("rules: |\n  first line\n    indented\nplain: 'ab cd'\n", "f.yaml")
    assert doc.text_location(("rules",), 1, 1) == Location("f.yaml", 2, 3)
    assert doc.text_location(("rules",), 2, 3) == Location("f.yaml", 3, 5)
    assert doc.text_location(("plain",), 1, 4) == Location("f.yaml", 4, 12)  # after the quote


@pytest.mark.parametrize("text", [
    "a: !!python/object/apply:os.system [echo hi]\n",
    "a: !!python/name:os.system\n",
    "a: !custom 3\n",
])
def test_non_core_tags_are_refused_before_anything_is_constructed(text: str) -> None:
    with pytest.raises(ConfigError) as caught:
        parse_yaml(text, "evil.yaml")
    (problem,) = caught.value.diagnostics
    assert problem.code == "E002"
    assert problem.location == Location("evil.yaml", 1, 4)
    assert "is not allowed" in problem.message


def test_duplicate_keys_are_reported_not_overwritten() -> None:
    with pytest.raises(ConfigError) as caught:
        parse_yaml("a: 1\nb: 2\na: 3\n", "d.yaml")
    assert caught.value.diagnostics[0].render() == \
        "d.yaml:3:1: error[E004]: duplicate key 'a' (first given at line 1)"


def test_keys_and_yaml_1_1_boolean_words_stay_text_as_yaml_1_2_reads_them() -> None:
    # YAML 1.1 reads yes/no/on/off (and y/n) as booleans, so a term `off` became False and a
    # key `on` the text 'True'; YAML 1.2's core schema keeps them text, true/false booleans.
    doc = parse_yaml("terms: {off: 1, on: 2, yes: 3, 0x10: 4, null: 5, 1.0: 6}\n"
                     "values: [off, on, yes, no, y, n, true, False, TRUE]\n", "b.yaml")
    assert list(doc.data["terms"]) == ["off", "on", "yes", "0x10", "null", "1.0"]
    assert doc.data["values"] == ["off", "on", "yes", "no", "y", "n", True, False, True]


def test_numbers_are_yaml_1_2_core_numbers() -> None:
    """YAML 1.1 read 1:30 as the sexagesimal 90, 010 as the octal 8 and 1_000 as 1000: as
    YAML 1.2's core schema (and a JSON Schema editor) reads them, the first and last are text,
    010 is ten; 0o and 0x prefixes, exponents without a dot and .inf/.nan are numbers."""
    values = ["1:30", "010", "0o17", "0x1F", "1_000", "12:30:00", "0b101", "1e-9", "2.5E3",
              ".5", "1.", "+3", "-.inf", ".nan"]
    doc = parse_yaml("values: [" + ", ".join(values) + "]\n", "n.yaml")
    got = doc.data["values"]
    assert got[:13] == ["1:30", 10, 15, 31, "1_000", "12:30:00", "0b101", 1e-9, 2500.0, 0.5,
                        1.0, 3, -math.inf]
    assert math.isnan(got[13])


@pytest.mark.parametrize(("value", "message"), [
    ("!!int abc", "the value 'abc' is not a YAML int: write an integer, or drop the tag"),
    ("!!float abc", "the value 'abc' is not a YAML float: write a number, or drop the tag"),
    ("!!bool maybe", "the value 'maybe' is not a YAML bool: write true or false, or drop the tag"),
    ("1" + "0" * 5000, "the integer '10000000000000000000...0000000000 (5,001 characters)' is "
                       "too long to read: write a number of at most 4,300 digits"),
    # 10^400: Python reads it, but no float holds it (a world's radius: OverflowError before)
    ("-1" + "0" * 400, "the integer '-1000000000000000000...0000000000 (402 characters)' is "
                       "beyond the largest number a config can hold (1.8e+308)"),
])
def test_a_value_that_cannot_be_constructed_is_a_located_error(value: str, message: str) -> None:
    with pytest.raises(ConfigError) as caught:
        parse_yaml(f"a: 1\nb: [0, {value}]\n", "v.yaml")
    (problem,) = caught.value.diagnostics
    assert (problem.code, problem.location, problem.message) == (
        "E006", Location("v.yaml", 2, 8), message)


def test_yaml_syntax_errors_have_position_and_context() -> None:
    with pytest.raises(ConfigError) as caught:
        parse_yaml("a: [1, 2\nb: 3\n", "s.yaml")
    (problem,) = caught.value.diagnostics
    assert problem.code == "E001"
    assert problem.location.file == "s.yaml" and problem.location.line == 2
    assert problem.message.startswith("invalid YAML: ")


def test_merge_keys_are_refused_with_a_pointer_to_include() -> None:
    with pytest.raises(ConfigError, match="merge keys"):
        parse_yaml("a: &x {p: 1}\nb: {<<: *x}\n", "m.yaml")


def _write(folder: Path, name: str, text: str) -> Path:
    path = folder / name
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text, encoding="utf-8")
    return path


def test_include_deep_merges_and_the_includer_wins(tmp_path: Path) -> None:
    _write(tmp_path, "base.yaml", "kind: ruleset\nname: base\nx: {a: 1, b: 2}\nlist: [1, 2]\n")
    top = _write(tmp_path, "top.yaml", "include: [base.yaml]\nname: top\nx: {b: 3}\nlist: [9]\n")
    doc = load_document(top)
    assert doc.data == {"kind": "ruleset", "name": "top", "x": {"a": 1, "b": 3}, "list": [9]}
    assert doc.locate(("x", "a")).file.endswith("base.yaml")
    assert doc.locate(("x", "b")) == Location(str(top), 3, 8)
    assert doc.locate(("list", 0)).file == str(top)


def test_include_may_not_leave_the_directory_or_cycle(tmp_path: Path) -> None:
    _write(tmp_path, "outside.yaml", "a: 1\n")
    inner = tmp_path / "inner"
    escape = _write(inner, "escape.yaml", "include: [../outside.yaml]\n")
    with pytest.raises(ConfigError, match="leaves the directory"):
        load_document(escape)
    assert load_document(escape, allow_outside=True).data == {"a": 1}
    _write(inner, "a.yaml", "include: [b.yaml]\n")
    _write(inner, "b.yaml", "include: [a.yaml]\n")
    with pytest.raises(ConfigError, match="include cycle"):
        load_document(inner / "a.yaml")
    missing = _write(inner, "missing.yaml", "include: [nope.yaml]\n")
    with pytest.raises(ConfigError, match=r"'nope\.yaml' not found"):
        load_document(missing)


def test_oversized_and_non_utf8_files_are_refused(tmp_path: Path, monkeypatch) -> None:
    import fuzzyengine.config.source as source

    big = _write(tmp_path, "big.yaml", "a: " + "x" * 100 + "\n")
    monkeypatch.setattr(source, "MAX_FILE_BYTES", 50)
    with pytest.raises(ConfigError, match="limited to 50 bytes"):
        load_document(big)
    binary = tmp_path / "bin.yaml"
    binary.write_bytes(b"a: \xff\xfe\n")
    with pytest.raises(ConfigError, match="not UTF-8"):
        load_document(binary)


def test_a_long_source_line_is_cut_around_the_caret() -> None:
    """A diagnostic shows at most CONTEXT_CHARS of its line, around the column, the caret
    still under the character at fault (here the X at column 2,001 of a 3,000-character
    line), and control characters escaped without moving it."""
    from fuzzyengine.errors import CONTEXT_CHARS, Diagnostic

    line = "a" * 1999 + "\x01X" + "b" * 999
    shown = Diagnostic(Location("f.yaml", 1, 2001), "E001", "bad", context=line).render()
    _, context, caret = shown.split("\n")
    assert len(context) <= 4 + 3 + CONTEXT_CHARS + 4 + 3  # indent, ..., the cut, \x01, ...
    assert context.startswith("    ...") and context.endswith("...")
    assert context[caret.index("^"):].startswith("X")
    assert "\\x01X" in context

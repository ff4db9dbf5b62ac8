"""The YAML writer of the importers: every scalar reads back as itself; comments are placed."""

from __future__ import annotations

import math

import yaml
from hypothesis import given
from hypothesis import strategies as st

from fuzzyengine.interop.records import Notes
from fuzzyengine.interop.yamlout import dump, number, scalar


@given(st.floats(allow_nan=False))
def test_every_float_reads_back_exactly(value: float) -> None:
    assert yaml.safe_load(f"x: {scalar(value)}")["x"] == value


@given(st.text())
def test_every_string_reads_back_as_the_same_string(text: str) -> None:
    assert yaml.safe_load(f"x: {scalar(text)}")["x"] == text


def test_numbers_yaml_1_1_would_misread() -> None:
    assert [number(v) for v in (1e-06, 1e20, 2.0, -0.5, math.inf, -math.inf)] == [
        "1.0e-06", "1.0e+20", "2", "-0.5", ".inf", "-.inf"]
    assert number(math.nan) == ".nan"
    assert [scalar(v) for v in ("on", "yes", "null", "1.5", "a: b", "poor")] == [
        '"on"', '"yes"', '"null"', '"1.5"', '"a: b"', "poor"]


def test_layout_comments_and_block_text() -> None:
    data = {"kind": "ruleset", "behaviours": {"b": {"terms": {"t": {"shape": "triangle",
                                                                     "params": [0, 0.5, 1.0]}},
                                                    "rules": "if x is t then y is t\n"}}}
    notes = {(): Notes(["top"]), ("behaviours", "b", "terms", "t"): Notes(["before"], "after")}
    assert dump(data, notes) == (
        "# top\n"
        "kind: ruleset\n"
        "behaviours:\n"
        "  b:\n"
        "    terms:\n"
        "      # before\n"
        "      t: {shape: triangle, params: [0, 0.5, 1]}  # after\n"
        "    rules: |\n"
        "      if x is t then y is t\n")
    assert yaml.safe_load(dump(data, notes)) == data


BREAKS = ("\u2028", "\u2029", "\x85", "\r", "\x0b", "\x0c")
"""What YAML (PyYAML) or a terminal takes as a line break, beside the newline."""


def test_a_comment_holding_a_line_break_stays_a_comment() -> None:
    """An FLL comment holding U+2028 ended the YAML comment there, and what followed became a
    `constants:` key of the imported ruleset."""
    data = {"kind": "ruleset", "rules": "if x is t then y is t\n"}
    for brk in BREAKS:
        forged = f"note{brk}constants: {{evil: 1}}"
        text = dump(data, {(): Notes([forged]), ("kind",): Notes([forged], forged),
                           ("rules",): Notes([], forged)})
        assert yaml.safe_load(text) == data, repr(brk)
        assert text.count("constants: {evil: 1}") == 4 and brk not in text


def test_text_holding_a_line_break_reads_back_as_it_was() -> None:
    for brk in BREAKS:
        for text in (f"a{brk}b", f"if x is t then y is t  # a{brk}b\nif x is u then y is u\n"):
            assert yaml.safe_load(dump({"x": text}))["x"] == text, repr(brk)

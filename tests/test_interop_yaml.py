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

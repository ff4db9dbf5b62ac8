"""Helpers shared by sub-commands: locating rulesets, parsing ``NAME=VALUE`` inputs and counts."""

from __future__ import annotations

import argparse
from collections.abc import Callable
from pathlib import Path

RULESET_ENTRY = "ruleset.yaml"
"""The file a ruleset folder is loaded from (``fuzzyengine infer rulesets/navigator``)."""


def ruleset_file(path: str) -> Path:
    """``path`` itself, or the folder's ``ruleset.yaml``; OSError if neither exists."""
    candidate = Path(path)
    if candidate.is_dir():
        candidate = candidate / RULESET_ENTRY
    if not candidate.is_file():
        raise FileNotFoundError(f"no ruleset at '{path}' (expected a YAML file or a folder "
                                f"with {RULESET_ENTRY})")
    return candidate


def parse_assignments(items: list[str] | None, option: str) -> dict[str, float]:
    """``["x=1.5", "y=2"]`` → ``{"x": 1.5, "y": 2.0}``; argparse-style errors otherwise."""
    values: dict[str, float] = {}
    for item in items or []:
        name, sep, text = item.partition("=")
        if not sep or not name:
            raise argparse.ArgumentTypeError(
                f"{option} must look like NAME=VALUE; found '{item}'")
        try:
            values[name.strip()] = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"{option} {name}: expected a number, found '{text}'") from None
    return values


def whole_at_least(low: int) -> Callable[[str], int]:
    """An argparse type: a whole number >= ``low``."""
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            value = low - 1
        if value < low:
            raise argparse.ArgumentTypeError(f"must be a whole number >= {low}; found '{text}'")
        return value

    return parse


positive_int = whole_at_least(1)
"""An argparse type: a whole number >= 1 (step budgets, counts, jobs)."""

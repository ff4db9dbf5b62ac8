"""The hostile inputs of issue 17, item 6, at full size: CPU seconds of the command each slowed.

    python benchmarks/bench_bounded_cost.py [--quick]

Not part of the test suite: tests/test_bounded_cost.py runs each case sized down and asserts
what comes out, never a time.  Measured before the fixes (CPU seconds, one run each): the grid
52.9, the polygon 73.5, the FCL term 20.5, the long file 36.8 (68 in the issue, on the
tester's machine).

- ``validate`` of a grid of 2 inputs x 300 terms (90,000 rules): the search for regions where
  no rule fires, bounded by ``limits.MAX_NO_FIRE_WORK``;
- ``validate`` of a world whose polygon has 8,000 vertices (a circle): its self-intersection
  check, bounded by ``limits.MAX_POLYGON_PAIRS``;
- ``import`` of an FCL term of 100,000 points (a triangle with long flat ends);
- ``validate`` of a 15.8 MB ruleset of 7.9 million comment lines and a YAML error at the end,
  which libyaml refuses, so PyYAML's own parser reads it (once) for its message.

Figures are medians of CPU time (``time.process_time``) over the repeats, after one warm-up.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import math
import sys
import tempfile
import time
import warnings
from collections.abc import Callable
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import systems
from bench_validation import _grid_yaml

from fuzzyengine.cli import main

REPO = Path(__file__).resolve().parents[1]


def _world(n: int) -> str:
    vertices = ", ".join(f"[{5 + 2 * math.cos(2 * math.pi * k / n)!r}, "
                         f"{5 + 2 * math.sin(2 * math.pi * k / n)!r}]" for k in range(n))
    return ("kind: world\nname: round\nbounds: {x: [0, 10], y: [0, 10]}\n"
            "robot: {radius: 0.2, top_speed: 0.35, time_step: 0.25, kinematics: turn_then_move, "
            "max_turn_degrees: 90}\n"
            "sensors: {count: 18, spacing_degrees: 11.25, beam_width_degrees: 11.25, "
            "min_range: 0.01, max_range: 1.6}\n"
            f"obstacles:\n  - {{shape: polygon, name: p, vertices: [{vertices}]}}\n"
            "starts:\n  S: {x: 0.5, y: 0.5, heading_degrees: 0}\n"
            "goals:\n  G: {x: 9.5, y: 9.5, tolerance: 0.1}\n")


def _fcl(points: int) -> str:
    half = points // 2
    left = " ".join(f"({k * 1e-5:.5f}, 0)" for k in range(half))
    right = " ".join(f"({10 - (half - 1 - k) * 1e-5:.5f}, 0)" for k in range(half))
    return (REPO / "tests/fixtures/interop/tipper.fcl").read_text().replace(
        "TERM good := (1, 0) (4, 1) (6, 1) (9, 0);", f"TERM good := {left} (5, 1) {right};")


def _commented(lines: int) -> str:
    return (REPO / "rulesets/examples/tipper.yaml").read_text() + "#\n" * lines + "x: [\n"


def _quiet(args: list[str]) -> Callable[[], object]:
    def run() -> object:
        with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
            return main(args)
    return run


def main_bench() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="one repeat instead of three")
    repeats = 1 if parser.parse_args().quick else 3
    warnings.simplefilter("ignore")
    print(f"python {sys.version.split()[0]}; CPU seconds, median of {repeats}")
    print(f"  {'case':<44}{'size':>28}{'CPU s':>9}")
    with tempfile.TemporaryDirectory() as name:
        folder = Path(name)
        (folder / "grid.yaml").write_text(_grid_yaml(300, 2))
        (folder / "world.yaml").write_text(_world(8000))
        (folder / "term.fcl").write_text(_fcl(100_000))
        (folder / "long.yaml").write_text(_commented(7_900_000))
        cases = [
            ("validate: no-fire search of a grid", "2 x 300 terms, 90,000 rules",
             ["validate", str(folder / "grid.yaml")]),
            ("validate: self-intersection of a polygon", "8,000 vertices",
             ["validate", str(folder / "world.yaml")]),
            ("import: an FCL term of many points", "100,000 points",
             ["import", str(folder / "term.fcl"), "-o", str(folder / "term.yaml")]),
            ("validate: a long file PyYAML parses", "7.9 M comment lines",
             ["validate", str(folder / "long.yaml")]),
        ]
        for what, size, args in cases:
            seconds = systems.median_time(_quiet(args), repeats, clock=time.process_time)
            print(f"  {what:<44}{size:>28}{seconds:>9.2f}")


if __name__ == "__main__":
    main_bench()

"""Render docs/performance.md's tables from the benchmarks' committed measurements.

The figures come from the benchmarks' ``--json`` output, kept in ``docs/performance/``:

    python benchmarks/bench_small_systems.py --json docs/performance/small_systems.json
    python benchmarks/bench_learning_loop.py --json docs/performance/learning_loop.json
    python tools/performance_page.py render            # rewrite the page's tables
    python tools/performance_page.py render --check    # 1 if the page is out of date

Each table sits between ``<!-- perf:NAME -->`` and ``<!-- /perf:NAME -->`` in the page, with a
line saying what it was measured on and by which command; the prose around them quotes no
figure, so a new measurement never leaves it stale.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))
from page_blocks import render_blocks  # the tools folder, as a script sees it

ROOT = Path(__file__).resolve().parent.parent
PAGE = ROOT / "docs" / "performance.md"
DATA = ROOT / "docs" / "performance"
SINGLE, BATCHES = ("dict", "row"), ("10k", "100k")


def ratio(entry: dict[str, float], key: str) -> float:
    """Pyfuzzylite's cost over ours (> 1: we are faster): times for single calls, rates for
    batches."""
    ours, theirs = entry["ours"], entry["pyfuzzylite"]
    return theirs / ours if key in SINGLE else ours / theirs


def measured_on(data: dict[str, Any]) -> str:
    """The line under a table: machine, versions, date and command."""
    env = data["environment"]
    versions = ", ".join(f"{name} {env[name]}" for name in ("numpy", "pyfuzzylite") if name in env)
    return (f"Measured {env['date']} at commit {env['commit']} on {env['cpu']} ({env['cores']} "
            f"cores), Python {env['python']}, {versions}, by `{data['command']}`.\n")


def small_systems(data: dict[str, Any]) -> str:
    """One row per system (times in µs, rates in rows/s, ratios), then the medians."""
    lines = ["| system | dict µs | pyfuzzylite µs | × | row µs | × | 10k rows/s | pyfuzzylite | × "
             "| 100k rows/s | pyfuzzylite | × |", "|---" * 12 + "|"]
    for s in data["systems"]:
        cells = [s["system"]]
        for key in ("dict", "row", "10k", "100k"):
            ours, theirs = s[key]["ours"], s[key]["pyfuzzylite"]
            if key in SINGLE:
                cells += [f"{ours * 1e6:,.1f}"] + ([f"{theirs * 1e6:,.1f}"] if key == "dict" else [])
            else:
                cells += [f"{ours:,.0f}", f"{theirs:,.0f}"]
            cells.append(f"{ratio(s[key], key):,.1f}")
        lines.append("| " + " | ".join(cells) + " |")
    lines += ["", "| call | median × | slowest × | systems slower than pyfuzzylite |",
              "|---|---|---|---|"]
    for key in ("dict", "row", "10k", "100k"):
        ratios = [ratio(s[key], key) for s in data["systems"]]
        slower = sum(r < 1 for r in ratios)
        lines.append(f"| {key} | {statistics.median(ratios):.1f} | {min(ratios):.2f} | "
                     f"{slower} of {len(ratios)} |")
    return "\n".join(lines) + "\n\n" + measured_on(data)


def learning_loop(data: dict[str, Any]) -> str:
    """One row per case, CPU µs per agent-step and its target, then the batched ratio."""
    lines = ["| case | µs per agent-step | target |", "|---|---|---|"]
    figures = {c["case"]: c["us"] for c in data["cases"]}
    for c in data["cases"]:
        target = f"≤ {c['target']:.0f}" if c["target"] is not None else ""
        lines.append(f"| {c['case']} | {c['us']:,.1f} | {target} |")
    batched = figures["cart-pole, 10 agents batched"] / figures["hand-written cart-pole, 10 agents"]
    lines.append(f"\nTen batched cart-poles cost {batched:.2f}× the hand-written loop "
                 "(target ≤ 1.5×).")
    return "\n".join(lines) + "\n\n" + measured_on(data)


TABLES = {"small_systems": small_systems, "learning_loop": learning_loop}


def render(check: bool) -> int:
    """Rewrite (or, ``check``, compare) the page's tables; 1 if a check fails."""
    tables = {name: table(json.loads((DATA / f"{name}.json").read_text(encoding="utf-8")))
              for name, table in TABLES.items()}
    return render_blocks(PAGE, tables, "perf", "python tools/performance_page.py render", check)


def main() -> int:
    """Parse the command line and do it."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    commands = parser.add_subparsers(dest="command", required=True)
    page = commands.add_parser("render", help="write docs/performance.md's tables")
    page.add_argument("--check", action="store_true")
    return render(parser.parse_args().check)


if __name__ == "__main__":
    sys.exit(main())

"""Measure the shipped navigator where it was never trained, and write docs/navigator.md's tables.

``run`` trains the navigator (``fuzzyengine train RULESET --seed S``, resumable) for each seed,
then runs it, and the force-field baseline, over the generalisation suite (``fuzzyengine suite
FAMILY``: every generated world x start) and in the two hand-made worlds
(worlds/local_minimum.yaml, worlds/new_environment.yaml; ``fuzzyengine run --json``), and keeps
every summary in docs/navigator/results.json, with the machine's time for each seed.  Each is
a command a user can run; this script only strings them together and keeps their outputs.

``render`` rewrites the tables of docs/navigator.md (between ``<!-- suite:NAME -->`` and
``<!-- /suite:NAME -->``) from results.json; ``--check`` exits 1 instead when they differ
(tests/test_navigator_doc.py does the same), so the page cannot drift from the measurement.

Usage:
    python tools/navigator_suite.py run [--seeds 0 1 2 3 4] [--jobs 2] [--scratch DIR]
    python tools/navigator_suite.py render [--check]
"""

from __future__ import annotations

import argparse
import json
import platform
import re
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
RULESET = ROOT / "rulesets" / "navigator" / "navigator.yaml"
BASELINE = ROOT / "rulesets" / "navigator" / "selector.yaml"   # declares the force field
FAMILY = ROOT / "worlds" / "families" / "generalisation.yaml"
WORLDS = ("local_minimum", "new_environment")
RESULTS = ROOT / "docs" / "navigator" / "results.json"
PAGE = ROOT / "docs" / "navigator.md"
OUTCOMES = ("reached", "collided", "stalled", "timed_out")


def fuzzyengine(*argv: str) -> str:
    """Run one fuzzyengine command (this interpreter's); its stdout, or exit with its stderr."""
    done = subprocess.run([sys.executable, "-m", "fuzzyengine.cli", *argv], cwd=ROOT,
                          capture_output=True, text=True, check=False)
    if done.returncode != 0:
        sys.exit(f"fuzzyengine {' '.join(argv)}: exit {done.returncode}\n{done.stderr}")
    return done.stdout


def suite(ruleset: Path, out: Path, *extra: str) -> dict[str, Any]:
    """The per-kind summary of ``fuzzyengine suite`` over the family."""
    fuzzyengine("suite", str(FAMILY), "--ruleset", str(ruleset), "--out", str(out), *extra)
    summary: dict[str, Any] = json.loads((out / "results.json").read_text())["summary"]
    return summary


def worlds(ruleset: Path, *extra: str) -> dict[str, Any]:
    """The result of ``fuzzyengine run --json`` in each hand-made world."""
    results = {}
    for name in WORLDS:
        episode = json.loads(fuzzyengine("run", str(ruleset), "--world",
                                         str(ROOT / "worlds" / f"{name}.yaml"), "--json", *extra))
        results[name] = {k: episode[k] for k in ("reached_goal", "collisions", "steps", "end")}
    return results


def measure_seed(seed: int, scratch: Path) -> dict[str, Any]:
    """Train the navigator for ``seed`` and measure it; its entry of results.json."""
    started = time.perf_counter()
    folder = scratch / f"seed-{seed}"
    fuzzyengine("train", str(RULESET), "--seed", str(seed), "--out", str(folder / "train"),
                "--quiet")
    learned = folder / "train" / "learned.yaml"
    entry = {"suite": suite(learned, folder / "suite"), "worlds": worlds(learned)}
    print(f"seed {seed}: {time.perf_counter() - started:.0f} s", file=sys.stderr)
    return entry


def run(seeds: list[int], scratch: Path, jobs: int) -> None:
    """Measure (module docstring), ``jobs`` seeds at a time, and write results.json."""
    results: dict[str, Any] = {
        "ruleset": str(RULESET.relative_to(ROOT)), "family": str(FAMILY.relative_to(ROOT)),
        "machine": f"{platform.machine()}, Python {platform.python_version()}",
        "force_field": {"suite": suite(BASELINE, scratch / "force-field", "--controller",
                                       "force-field"),
                        "worlds": worlds(BASELINE, "--controller", "force-field")}}
    with ThreadPoolExecutor(jobs) as pool:   # each seed's work runs in its own processes
        entries = list(pool.map(lambda seed: measure_seed(seed, scratch), seeds))
    results["seeds"] = {str(seed): entry for seed, entry in zip(seeds, entries, strict=True)}
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    RESULTS.write_text(json.dumps(results, indent=2) + "\n", encoding="utf-8")


def tables(results: dict[str, Any]) -> dict[str, str]:
    """docs/navigator.md's tables from results.json, by marker name."""
    kinds = list(results["force_field"]["suite"])
    head = "| controller | " + " | ".join(kinds) + " |\n|---|" + "---|" * len(kinds) + "\n"
    rows = [("force field", results["force_field"]["suite"])] + [
        (f"navigator, seed {seed}", entry["suite"]) for seed, entry in results["seeds"].items()]
    reached = head + "".join(
        f"| {name} | " + " | ".join(f"{s[k]['reached']}/{s[k]['episodes']}" for k in kinds) + " |\n"
        for name, s in rows)
    outcomes = "| controller | " + " | ".join(OUTCOMES) + " | path / shortest, median [max] |\n" \
        + "|---|" + "---|" * (len(OUTCOMES) + 1) + "\n" + "".join(
            f"| {name} | " + " | ".join(str(s["all"][o]) for o in OUTCOMES)
            + f" | {_ratio(s['all'])} |\n" for name, s in rows)
    hand = "| controller | " + " | ".join(WORLDS) + " |\n|---|" + "---|" * len(WORLDS) + "\n" + \
        "".join(f"| {name} | " + " | ".join(_episode(w[n]) for n in WORLDS) + " |\n"
                for name, w in [("force field", results["force_field"]["worlds"])] + [
                    (f"navigator, seed {seed}", e["worlds"]) for seed, e in results["seeds"].items()])
    return {"reached": reached, "outcomes": outcomes, "worlds": hand}


def _ratio(summary: dict[str, Any]) -> str:
    median, top = summary["path_ratio_median"], summary["path_ratio_max"]
    return "-" if median is None else f"{median:.2f} [{top:.2f}]"


def _episode(result: dict[str, Any]) -> str:
    what = "reached" if result["reached_goal"] else result["end"].replace("_", " ")
    return f"{what}, {result['steps']} steps, {result['collisions']} collisions"


def render(check: bool) -> int:
    """Rewrite (or, ``check``, compare) the page's tables; 1 if a check fails."""
    text = PAGE.read_text(encoding="utf-8")
    new = text
    for name, table in tables(json.loads(RESULTS.read_text(encoding="utf-8"))).items():
        pattern = re.compile(rf"(<!-- suite:{name} -->\n).*?(<!-- /suite:{name} -->)", re.S)
        if not pattern.search(new):
            sys.exit(f"{PAGE}: no <!-- suite:{name} --> ... <!-- /suite:{name} --> block")
        new = pattern.sub(lambda m, t=table: m.group(1) + t + m.group(2), new)
    if check:
        if new != text:
            print(f"{PAGE} is out of date: run python tools/navigator_suite.py render",
                  file=sys.stderr)
            return 1
        return 0
    PAGE.write_text(new, encoding="utf-8")
    return 0


def main() -> int:
    """Parse the command line and do it."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    commands = parser.add_subparsers(dest="command", required=True)
    measure = commands.add_parser("run", help="train and measure; write results.json")
    measure.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2, 3, 4])
    measure.add_argument("--scratch", type=Path, default=ROOT / "runs" / "navigator-suite")
    measure.add_argument("--jobs", type=int, default=2, help="seeds measured at once")
    page = commands.add_parser("render", help="write docs/navigator.md's tables")
    page.add_argument("--check", action="store_true")
    args = parser.parse_args()
    if args.command == "run":
        run(args.seeds, args.scratch, args.jobs)
        return render(check=False)
    return render(args.check)


if __name__ == "__main__":
    sys.exit(main())

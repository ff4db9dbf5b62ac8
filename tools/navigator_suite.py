"""Measure the shipped navigator where it was never trained, and write docs/navigator.md's tables.

``run`` trains, for each seed, the shipped navigator, its ablations (without boundary
following; with avoidance trained in the paper's training world only) and the paper's navigator
as reproduced (``fuzzyengine train RULESET --seed S``; CONTROLLERS),
then runs each, and the force-field baseline, over the generalisation suite (``fuzzyengine
suite FAMILY``: every generated world x start) and in the two hand-made worlds
(worlds/local_minimum.yaml, worlds/new_environment.yaml; ``fuzzyengine run --json``), and keeps
every summary in docs/navigator/results.json.  It then draws the first world of each kind with
the shipped navigator's (seed FIGURE_SEED) and the force field's trajectories from its starts
(``fuzzyengine plot run``) into docs/navigator/trajectories.png.  Each is a command a user can
run; this script only strings them together and keeps their outputs.

``render`` rewrites the tables of docs/navigator.md (between ``<!-- suite:NAME -->`` and
``<!-- /suite:NAME -->``) from results.json; ``--check`` exits 1 instead when they differ
(tests/test_navigator_doc.py does the same), so the page cannot drift from the measurement.

Usage:
    python tools/navigator_suite.py run [--seeds 0 1 2 3 4] [--jobs 2] [--scratch DIR]
        [--only NAME ...]
    python tools/navigator_suite.py render [--check]
"""

from __future__ import annotations

import argparse
import json
import platform
import shutil
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))
from page_blocks import render_blocks  # the tools folder, as a script sees it

ROOT = Path(__file__).resolve().parent.parent
NAVIGATOR = ROOT / "rulesets" / "navigator"
CONTROLLERS = {   # what is trained and measured for every seed, by its name in results.json
    "navigator": NAVIGATOR / "navigator.yaml",
    "no_boundary_following": NAVIGATOR / "ablation_no_boundary_following.yaml",
    "paper_training_world": NAVIGATOR / "ablation_paper_training_world.yaml",
    "paper": NAVIGATOR / "ruleset.yaml",
}
LABELS = {"navigator": "navigator", "no_boundary_following": "without boundary following",
          "paper_training_world": "avoidance trained in the paper's world only",
          "paper": "paper's navigator"}
BASELINE = NAVIGATOR / "selector.yaml"   # declares the force field
FIGURE = ROOT / "docs" / "navigator" / "trajectories.png"
FIGURE_SEED = "1"                         # the README's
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


def measure(name: str, seed: int, scratch: Path) -> dict[str, Any]:
    """Train controller ``name`` (CONTROLLERS) for ``seed`` and measure it."""
    started = time.perf_counter()
    folder = scratch / name / f"seed-{seed}"
    fuzzyengine("train", str(CONTROLLERS[name]), "--seed", str(seed), "--out",
                str(folder / "train"), "--quiet")
    learned = folder / "train" / "learned.yaml"
    entry = {"suite": suite(learned, folder / "suite"), "worlds": worlds(learned)}
    print(f"{name}, seed {seed}: {time.perf_counter() - started:.0f} s", file=sys.stderr)
    return entry


def draw(scratch: Path) -> None:
    """FIGURE: the first world of each kind, the navigator's and the force field's runs."""
    panels = scratch / "figure"
    (panels / "trajectories").mkdir(parents=True, exist_ok=True)
    (panels / "worlds").mkdir(exist_ok=True)
    runs = {"navigator": scratch / "navigator" / f"seed-{FIGURE_SEED}" / "suite",
            "force field": scratch / "force-field"}
    for kind in json.loads(RESULTS.read_text())["force_field"]["suite"]:
        if kind == "all":
            continue
        world = f"{FAMILY.stem}_{kind}_000"
        shutil.copy(runs["navigator"] / "worlds" / f"{world}.yaml", panels / "worlds")
        for label, folder in runs.items():   # panels in the order of their file names
            shutil.copy(folder / "trajectories" / f"{world}.json",
                        panels / "trajectories" / f"{kind}, {label}.json")
    fuzzyengine("plot", "run", str(panels / "trajectories"), "--title",
                f"The first world of each kind: the navigator (seed {FIGURE_SEED}) and the "
                "force field from its starts", "-o", str(FIGURE))


def run(seeds: list[int], scratch: Path, jobs: int, only: list[str]) -> None:
    """Measure (module docstring), ``jobs`` trainings at a time; write results.json, FIGURE.
    With ``only``, measure those controllers and keep the others' entries of results.json
    (after a change that cannot affect them, such as the selector's following mode)."""
    kept = json.loads(RESULTS.read_text(encoding="utf-8"))["seeds"] if only else {}
    results: dict[str, Any] = {
        "rulesets": {name: str(path.relative_to(ROOT)) for name, path in CONTROLLERS.items()},
        "family": str(FAMILY.relative_to(ROOT)),
        "machine": f"{platform.machine()}, Python {platform.python_version()}",
        "force_field": {"suite": suite(BASELINE, scratch / "force-field", "--controller",
                                       "force-field"),
                        "worlds": worlds(BASELINE, "--controller", "force-field")}}
    tasks = [(name, seed) for name in only or CONTROLLERS for seed in seeds]
    with ThreadPoolExecutor(jobs) as pool:   # each task's work runs in its own processes
        entries = list(pool.map(lambda task: measure(*task, scratch), tasks))
    results["seeds"] = {str(seed): {name: entries[tasks.index((name, seed))]
                                    if (name, seed) in tasks else kept[str(seed)][name]
                                    for name in CONTROLLERS} for seed in seeds}
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    RESULTS.write_text(json.dumps(results, indent=2) + "\n", encoding="utf-8")
    draw(scratch)


def tables(results: dict[str, Any]) -> dict[str, str]:
    """docs/navigator.md's tables from results.json, by marker name."""
    kinds = list(results["force_field"]["suite"])
    head = "| controller | " + " | ".join(kinds) + " |\n|---|" + "---|" * len(kinds) + "\n"
    measured = [("force field", results["force_field"])] + [
        (f"{LABELS[name]}, seed {seed}", entry[name])
        for name in LABELS for seed, entry in results["seeds"].items()]
    rows = [(label, entry["suite"]) for label, entry in measured]
    reached = head + "".join(
        f"| {name} | " + " | ".join(f"{s[k]['reached']}/{s[k]['episodes']}" for k in kinds) + " |\n"
        for name, s in rows)
    outcomes = "| controller | " + " | ".join(OUTCOMES) + " | path / shortest, median [max] |\n" \
        + "|---|" + "---|" * (len(OUTCOMES) + 1) + "\n" + "".join(
            f"| {name} | " + " | ".join(str(s["all"][o]) for o in OUTCOMES)
            + f" | {_ratio(s['all'])} |\n" for name, s in rows)
    hand = "| controller | " + " | ".join(WORLDS) + " |\n|---|" + "---|" * len(WORLDS) + "\n" + \
        "".join(f"| {name} | " + " | ".join(_episode(w[n]) for n in WORLDS) + " |\n"
                for name, w in [(label, entry["worlds"]) for label, entry in measured])
    return {"bar": bar(results), "reached": reached, "outcomes": outcomes, "worlds": hand}


BAR = 0.95   # issue 13: reached collision-free in at least 95 % of the suite's episodes


def bar(results: dict[str, Any]) -> str:
    """Each controller against issue 13's bar, over the seeds: the suite's episodes reached
    collision-free (lowest and highest seed), seeds at the bar, collisions in clutter, the
    median path ratio (the median over seeds), both hand-made worlds reached."""
    lines = ["| controller | reached, fewest [most] of " + str(_episodes(results))
             + f" | seeds at {BAR:.0%} | clutter episodes collided | path / shortest, median "
             "| seeds reaching both hand-made worlds |\n|---|---|---|---|---|---|\n"]
    for name in LABELS:
        entries = [entry[name] for entry in results["seeds"].values()]
        reached = [e["suite"]["all"]["reached"] for e in entries]
        at_bar = sum(e["suite"]["all"]["reached"] >= BAR * e["suite"]["all"]["episodes"]
                     for e in entries)
        ratios = sorted(e["suite"]["all"]["path_ratio_median"] or float("inf") for e in entries)
        both = sum(all(e["worlds"][w]["reached_goal"] and not e["worlds"][w]["collisions"]
                       for w in WORLDS) for e in entries)
        lines.append(f"| {LABELS[name]} | {min(reached)} [{max(reached)}] | {at_bar} of "
                     f"{len(entries)} | {sum(e['suite']['clutter']['collided'] for e in entries)}"
                     f" | {ratios[len(ratios) // 2]:.2f} | {both} of {len(entries)} |\n")
    return "".join(lines)


def _episodes(results: dict[str, Any]) -> int:
    episodes: int = results["force_field"]["suite"]["all"]["episodes"]
    return episodes


def _ratio(summary: dict[str, Any]) -> str:
    median, top = summary["path_ratio_median"], summary["path_ratio_max"]
    return "-" if median is None else f"{median:.2f} [{top:.2f}]"


def _episode(result: dict[str, Any]) -> str:
    what = "reached" if result["reached_goal"] else result["end"].replace("_", " ")
    return f"{what}, {result['steps']} steps, {result['collisions']} collisions"


def render(check: bool) -> int:
    """Rewrite (or, ``check``, compare) the page's tables; 1 if a check fails."""
    return render_blocks(PAGE, tables(json.loads(RESULTS.read_text(encoding="utf-8"))), "suite",
                         "python tools/navigator_suite.py render", check)


def main() -> int:
    """Parse the command line and do it."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    commands = parser.add_subparsers(dest="command", required=True)
    measure = commands.add_parser("run", help="train and measure; write results.json")
    measure.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2, 3, 4])
    measure.add_argument("--scratch", type=Path, default=ROOT / "runs" / "navigator-suite")
    measure.add_argument("--jobs", type=int, default=2, help="trainings measured at once")
    measure.add_argument("--only", nargs="+", default=[], choices=list(CONTROLLERS),
                         help="measure only these; keep the others' results")
    page = commands.add_parser("render", help="write docs/navigator.md's tables")
    page.add_argument("--check", action="store_true")
    args = parser.parse_args()
    if args.command == "run":
        run(args.seeds, args.scratch, args.jobs, args.only)
        return render(check=False)
    return render(args.check)


if __name__ == "__main__":
    sys.exit(main())

"""The navigator's behaviours learned in the robot worlds (Beom & Cho 1995, IV-D and IV-E).

Trains, for every seed, the avoidance behaviour (35,000 steps in worlds/paper_training.yaml)
under five rulesets of rulesets/navigator - learning with the 27 expert seeds (``seeds``), from
scratch (``no_seeds``), with the seeds frozen (``frozen``), without learning (``no_learning``:
alpha = 0) and without exploration noise (``no_explore``) - and the goal-seeking behaviour (8
starts x 10 trials in worlds/paper_goal_seeking.yaml) as declared (``F2=pi/2``) and with the
declared fix of its zig-zag (``F2=pi/8``, variant_fine_steering.yaml), and that with expert
goal-seeking seeds (``seeded``, navigator.yaml, the navigator the README ships).  Prints, with the
spread over seeds (median [min, max]):

- avoidance: failures per 1,000 steps over the first 1,000, the first 5,000 and the last 5,000
  steps, with the distance travelled (m) and 0.5 m free-space cells visited per 5,000 steps
  beside them, the trapped restarts, max |omega_2|; and the learned rules run noise-free (no
  exploration, no learning) for 5,000 steps in the training world and in
  worlds/new_environment.yaml (Fig. 12);
- goal seeking: trials at the goal (of 80), wall contacts, the first start's steps in trials 1
  and 10, and the learned rules run noise-free from each start: steps, path length over the
  straight distance, the share of steps near the goal's bearing (|psi| < pi/8) at which the
  steering reverses its sign (the zig-zag) and its mean |dtheta| there; and the learned
  surfaces at z = 5 m: v and dtheta at psi = 0, +-pi/4, +-pi/2, +-3pi/4;
- the navigator (issue 5, "what it must show"): both behaviours trained as the navigator is
  (variant_fine_steering.yaml: ``fuzzyengine train``, full budgets), then, from the start to
  the goal of worlds/local_minimum.yaml and worlds/new_environment.yaml, the navigator of
  selector.yaml, the same without its blocked-way memory (``plain``: eq. 29's switch alone, with
  Gamma floored and the gate on obstacles in range and nearer than the goal) and the force
  field (tuned on paper_training.yaml), each ``fuzzyengine run --json``; and the learned (and
  untrained) avoidance from 20 random starts of 500 steps in the new environment
  (``--random-starts --seed SEED``).  One table row per seed.

Measured on this machine (seeds 0-4, 650 s with 2 processes), median [min, max]: failures
per 1,000 steps over the first / last 5,000 steps - seeds 1.2 [0.8, 1.2] / 0.4 [0, 0.6],
no seeds 1.0 [0.6, 1.4] / 0 [0, 0.6], frozen seeds 1.2 [1.0, 2.2] / 0 [0, 0.8], no learning
28.8 [24.8, 34] / 27.8 [26.8, 35.6], no exploration 13.2 [11, 14.4] / 14.2 [9.2, 15.6] with
max |omega_2| = 0 exactly; cells per 5,000 steps about 100-130 of 359 when learning, 40 without
exploration.  Goal seeking F2=pi/2: 80/80 for every seed, noise-free path 5.3 [1.2, 5.8] times
the straight line (circling or zig-zag); F2=pi/8: 80/80 for 4 seeds (one stuck at a wall,
30/80), path 1.04 [1.04, 1.34].

The navigator (``--only navigator``, 285 s with 1 process, numpy 1.26), seeds 0-4: avoidance
failures per 1,000 steps over the last 5,000 steps 0.4, 0, 0.6, 0.4, 0 (the <= 0.3 bar missed
by seeds 0, 2, 3: 2, 3 and 2 failures, in the 0.9 m corridor and at pillar and wall ends, with
sigma_theta = 0.3 still exploring; sigma_theta = 0.2 gives 0.2, 0.2, 0, 0.8 for seeds 0-3).
local_minimum: the navigator reaches the goal with no collision for every seed (381, 411, 205,
386, 254 steps); without the memory 4 of 5 (seed 2 loops at the U's mouth); the force field
stalls in the U (86 steps).  new_environment: the navigator reaches the goal for seed 4 only
(985 steps), with no collision for any seed (the earlier hit-point memory: no seed, seed 2 with
35 collisions); seeds 0-2 reach the strip west of the goal's shelf and turn back there (the
shelf's tip lies on the straight line to the goal, and neither behaviour's one-step choice
climbs the 0.4 m to pass it), seed 3 is led round the alcove to the south-east; without the
memory seeds 1 and 4 reach it (1421, 483 steps); the force field stalls (131 steps).  Random
starts, learned avoidance: 1/1, 0/0, 2/2, 3/2, 0/0 of 20 failed/collided (bar: <= 4 / <= 2);
untrained 20/20 for every seed.

    python benchmarks/bench_navigator_training.py [--seeds 0 1 2 3 4]
        [--steps 35000] [--jobs 2] [--json results.json] [--only training|navigator]
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import math
import sys
import tempfile
import time
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np

from fuzzyengine.cli import main as cli
from fuzzyengine.inference.evaluation import infer_one
from fuzzyengine.learning.learner import learned_centres
from fuzzyengine.learning.session import Context
from fuzzyengine.reproduction.measures import noise_free_failures, rollout
from fuzzyengine.training.protocol import Episodic
from fuzzyengine.training.robot_plant import RobotPlant
from fuzzyengine.training.train import curve_rows, train

ROOT = Path(__file__).resolve().parent.parent
NAVIGATOR = ROOT / "rulesets" / "navigator"
AVOIDANCE = {"seeds": "ruleset.yaml", "no_seeds": "ablation_no_seeds.yaml",
             "frozen": "ablation_frozen_seeds.yaml", "no_learning": "ablation_no_learning.yaml",
             "no_explore": "ablation_no_exploration.yaml"}
GOAL = {"F2=pi/2": "ruleset.yaml", "F2=pi/8": "variant_fine_steering.yaml",
        "seeded": "navigator.yaml"}   # F2 = pi/8 and expert goal-seeking seeds
NEW_WORLD = ROOT / "worlds" / "new_environment.yaml"
NAVIGATOR_RULES = NAVIGATOR / "variant_fine_steering.yaml"   # both behaviours, F2 = pi/8
NAVIGATOR_WORLDS = {"local_minimum": ROOT / "worlds" / "local_minimum.yaml",
                    "new_environment": NEW_WORLD}
CONTROLLERS = {"nav": "navigator", "plain": "navigator", "ff": "force_field"}
"""Per world: the navigator, the navigator without selector.yaml's blocked-way memory (eq. 29's
switch alone, Gamma floored), and the force field."""
PLAIN = "kind: ruleset\nname: plain\ninclude: [learned.yaml]\nselector:\n  terms: {held: '0'}\n"
EVALUATION_STEPS = 5000
PSI = (0.0, math.pi / 4, -math.pi / 4, math.pi / 2, -math.pi / 2, 3 * math.pi / 4,
       -3 * math.pi / 4)


def avoidance_run(variant: str, seed: int, steps: int) -> dict[str, Any]:
    """One avoidance training run and its measures."""
    with tempfile.TemporaryDirectory() as out:
        started = time.perf_counter()
        trained = train(NAVIGATOR / AVOIDANCE[variant], out, seed,
                                 behaviour="avoidance", steps=steps).trained[0]
        seconds = time.perf_counter() - started
    windows = curve_rows(trained, 5000)
    first = curve_rows(trained, 1000)[0]
    steering = trained.context.learning.action_names.index("dtheta")
    return {
        "variant": variant, "seed": seed, "seconds": seconds,
        "fail_1k": first["failures"], "fail_first5k": windows[0]["failures"] / 5,
        "fail_last5k": windows[-1]["failures"] / 5,
        "travel_first5k": windows[0]["travel_m"], "travel_last5k": windows[-1]["travel_m"],
        "cells_first5k": windows[0]["cells"], "cells_last5k": windows[-1]["cells"],
        "free_cells": windows[0]["free_cells"],
        "trapped": sum(r.cause == "trapped" for r in trained.records),
        "omega2_max": float(np.abs(trained.session.learner.actor[:, steering]).max()),
        "eval_training": noise_free_failures(trained, None, EVALUATION_STEPS),
        "eval_new_world": noise_free_failures(trained, NEW_WORLD, EVALUATION_STEPS),
        "curve": [w["failures"] for w in curve_rows(trained, 1000)],
    }


def robot_plant(context: Context) -> RobotPlant:
    """The robot plant a behaviour trained in."""
    plant = context.world.plant
    assert isinstance(plant, RobotPlant)
    return plant


REVERSAL = {"input": "psi", "output": "dtheta", "band": math.pi / 8}
"""The zig-zag measure: steering sign reversals while the goal lies within pi/8 of the heading."""


def goal_run(variant: str, seed: int, steps: int) -> dict[str, Any]:
    """One goal-seeking training run and its measures (``steps`` unused: 8 x 10 trials)."""
    with tempfile.TemporaryDirectory() as out:
        started = time.perf_counter()
        trained = train(NAVIGATOR / GOAL[variant], out, seed,
                                 behaviour="goal_seeking").trained[0]
        seconds = time.perf_counter() - started
    context = trained.context
    centres = learned_centres(context.learning, trained.session.learner.actor)[0]
    protocol = robot_plant(context).protocol
    assert isinstance(protocol, Episodic)
    rolls = [rollout(context, centres, s, REVERSAL) for s in protocol.starts]
    first = [r.steps for r in trained.records if r.trial <= 10]
    surface = [infer_one(context.tables, np.array([psi, 5.0]), centres) for psi in PSI]
    return {
        "variant": variant, "seed": seed, "seconds": seconds,
        "reached": sum(r.cause == "goal" for r in trained.records),
        "contacts": int(trained.session.plant["contacts"][0]),
        "s1_trial1": first[0], "s1_trial10": first[-1],
        "eval_steps": float(np.mean([r["steps"] for r in rolls])),
        "eval_path_ratio": float(np.mean([r["path_ratio"] for r in rolls])),
        "eval_flip_share": float(np.mean([r["reversal_share"] for r in rolls])),
        "eval_turn_near": float(np.mean([r["turn_near"] for r in rolls])),
        "v_at_psi": [round(float(s[0]), 3) for s in surface],
        "dtheta_at_psi": [round(float(s[1]), 2) for s in surface],
        "v_max_at_0": bool(surface[0][0] >= max(s[0] for s in surface)),
    }


def spread(values: list[float]) -> str:
    """Median [min, max]."""
    return f"{np.median(values):.3g} [{min(values):.3g}, {max(values):.3g}]"


def table(results: list[dict[str, Any]], columns: list[str]) -> str:
    """A Markdown table: one row per variant, each column's spread over seeds."""
    variants = list(dict.fromkeys(r["variant"] for r in results))
    lines = ["| variant | " + " | ".join(columns) + " |",
             "| --- |" + " --- |" * len(columns)]
    for variant in variants:
        mine = [r for r in results if r["variant"] == variant]
        lines.append(f"| {variant} | " + " | ".join(spread([float(r[c]) for r in mine])
                                                     for c in columns) + " |")
    return "\n".join(lines)


def run_json(*argv: str) -> dict[str, Any]:
    """``fuzzyengine run ARGV --json``, in this process, as a dict."""
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        cli(["run", *argv, "--json"])
    result: dict[str, Any] = json.loads(printed.getvalue())
    return result


def navigator_run(variant: str, seed: int, steps: int) -> dict[str, Any]:
    """Both behaviours trained (``fuzzyengine train``), then the navigator and the force field
    from each world's start to its goal, and the learned avoidance from 20 random starts of
    500 steps in the new environment (``variant`` unused)."""
    with tempfile.TemporaryDirectory() as out:
        started = time.perf_counter()
        avoidance = train(NAVIGATOR_RULES, out, seed, steps=steps).trained[0]
        windows = curve_rows(avoidance, 5000)
        learned = str(Path(out) / "learned.yaml")
        (Path(out) / "plain.yaml").write_text(PLAIN, encoding="utf-8")
        result: dict[str, Any] = {"variant": "navigator", "seed": seed,
                                  "fail_first5k": windows[0]["failures"] / 5,
                                  "fail_last5k": windows[-1]["failures"] / 5}
        for world, path in NAVIGATOR_WORLDS.items():
            for short, controller in CONTROLLERS.items():
                rules = str(Path(out) / "plain.yaml") if short == "plain" else learned
                r = run_json(rules, "--world", str(path), "--controller", controller)
                result.update({f"{world}.{short}.reached": int(r["reached_goal"]),
                               f"{world}.{short}.collisions": r["collisions"],
                               f"{world}.{short}.stalled": int(r["stalled"]),
                               f"{world}.{short}.steps": r["steps"]})
        for name, rules in (("learned", learned), ("untrained", str(NAVIGATOR_RULES))):
            summary = run_json(rules, "--world", str(NEW_WORLD), "--controller", "avoidance",
                               "--episodes", "20", "--max-steps", "500", "--random-starts",
                               "--seed", str(seed))["summary"]
            result.update({f"random.{name}.failed": summary["failed"],
                           f"random.{name}.collided": summary["collided"]})
        result["seconds"] = time.perf_counter() - started
    return result


def _job(task: tuple[str, str, int, int]) -> dict[str, Any]:
    kind, variant, seed, steps = task
    work: Callable[[str, int, int], dict[str, Any]] = {
        "a": avoidance_run, "g": goal_run, "n": navigator_run}[kind]
    return work(variant, seed, steps)


def navigator_table(results: list[dict[str, Any]]) -> str:
    """One row per seed: the avoidance failures per 1,000 steps over the first and last 5,000
    steps, each world's end / collisions / steps (navigator, navigator without the blocked-way
    memory, force field), random-start failures and collisions of the learned (and untrained)
    avoidance."""
    head = ["seed", "fail/1k first 5k", "fail/1k last 5k",
            *(f"{w} {c}" for w in NAVIGATOR_WORLDS for c in CONTROLLERS),
            "random failed / collided", "untrained failed / collided"]
    lines = ["| " + " | ".join(head) + " |", "| --- |" + " --- |" * (len(head) - 1)]
    for r in results:
        cells = [str(r["seed"]), f"{r['fail_first5k']:.1f}", f"{r['fail_last5k']:.1f}"]
        for world in NAVIGATOR_WORLDS:
            for short in CONTROLLERS:
                key = f"{world}.{short}."
                end = "reached" if r[key + "reached"] else (
                    "stalled" if r[key + "stalled"] else "not reached")
                cells.append(f"{end}, {r[key + 'collisions']} coll., {r[key + 'steps']} steps")
        for name in ("learned", "untrained"):
            cells.append(f"{r[f'random.{name}.failed']} / {r[f'random.{name}.collided']} of 20")
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2, 3, 4])
    parser.add_argument("--steps", type=int, default=35000, help="avoidance step budget")
    parser.add_argument("--jobs", type=int, default=2, help="processes")
    parser.add_argument("--json", type=Path, help="write every run's measures here")
    parser.add_argument("--only", choices=["training", "navigator"],
                        help="only the behaviours' training runs, or only the navigator runs")
    args = parser.parse_args(argv)
    tasks = [] if args.only == "navigator" else \
        [("a", v, s, args.steps) for v in AVOIDANCE for s in args.seeds] + \
        [("g", v, s, 0) for v in GOAL for s in args.seeds]
    if args.only != "training":
        tasks += [("n", "navigator", s, args.steps) for s in args.seeds]
    started = time.perf_counter()
    with ProcessPoolExecutor(args.jobs) as pool:
        results = list(pool.map(_job, tasks))
    avoid = [r for r in results if "fail_1k" in r]
    goal = [r for r in results if "reached" in r]
    navigator = [r for r in results if r["variant"] == "navigator"]
    print(f"seeds {args.seeds}; {args.steps:,} avoidance steps; "
          f"{time.perf_counter() - started:.0f} s with {args.jobs} processes\n")
    if navigator:
        print("Navigator (variant_fine_steering.yaml) against the force field, start to goal; "
              "learned avoidance from 20 random starts in the new environment:\n")
        print(navigator_table(navigator) + "\n")
    if not avoid:
        return 0
    print("Avoidance (failures per 1,000 steps; travel m and cells per 5,000 steps):\n")
    print(table(avoid, ["fail_1k", "fail_first5k", "fail_last5k", "travel_first5k",
                        "travel_last5k", "cells_first5k", "cells_last5k", "trapped",
                        "omega2_max", "eval_training", "eval_new_world", "seconds"]))
    print(f"\nfree cells: {avoid[0]['free_cells']}\n\nGoal seeking:\n")
    print(table(goal, ["reached", "contacts", "s1_trial1", "s1_trial10", "eval_steps",
                       "eval_path_ratio", "eval_flip_share", "eval_turn_near", "seconds"]))
    print("\nLearned surfaces at z = 5 m, psi = 0, +-pi/4, +-pi/2, +-3pi/4 (per seed):")
    for r in goal:
        print(f"  {r['variant']} seed {r['seed']}: v {r['v_at_psi']} (max at 0: "
              f"{r['v_max_at_0']}); dtheta {r['dtheta_at_psi']}")
    if args.json:
        args.json.write_text(json.dumps(results, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())

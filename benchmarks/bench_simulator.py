"""Simulator speed in the paper's training world (16 obstacles, 18 beam sensors).

    python benchmarks/bench_simulator.py

Targets (issue 4): one step of a single robot <= 50 us; >= 1,000,000 robot-steps per minute
for a batch of 256 robots.  Robots start from random collision-free poses and wander at top
speed with a reactive rule (turn left by 0.6 rad while the front suits d2..d4 see something
within 0.6 m, else a random turn within +-0.3 rad; fixed seeds), so the steps mix
open space, near misses (where the swept-disc test runs) and some collisions.  Only the
``step`` calls are timed; each figure is the median of several runs, in wall-clock time (the
targets) and in this thread's CPU time (steadier when the machine is shared).  One robot takes
the simulator's path on Python floats, a batch its path on arrays.
"""

from __future__ import annotations

import argparse
import math
import statistics
import time
from pathlib import Path

import numpy as np

from fuzzyengine.world import Simulator, load_world
from fuzzyengine.world.geometry import obstacle_clearances

WORLD = Path(__file__).resolve().parent.parent / "worlds" / "paper_training.yaml"


def random_poses(world, count: int, rng: np.random.Generator) -> np.ndarray:
    """``count`` poses whose robot disc clears every obstacle by 5 cm."""
    poses: list[tuple[float, float, float]] = []
    while len(poses) < count:
        x, y = rng.uniform(0.3, 9.7, 2)
        if obstacle_clearances(world, np.array([[x, y]])).min() > world.robot.radius + 0.05:
            poses.append((x, y, rng.uniform(-math.pi, math.pi)))
    return np.array(poses)


def wander(observation: dict[str, np.ndarray], top_speed: float,
           rng: np.random.Generator) -> np.ndarray:
    """The benchmark's policy (module docstring): (N, 2) actions from the observations."""
    front = np.minimum(np.minimum(observation["d2"], observation["d3"]), observation["d4"])
    turn = np.where(front < 0.6, 0.6, rng.uniform(-0.3, 0.3, front.shape))
    return np.stack([np.full(front.shape, top_speed), turn], axis=1)


def seconds_per_step(simulator: Simulator, robots: int, steps: int, repeats: int,
                     seed: int) -> tuple[float, float, float]:
    """Median wall-clock and CPU time of one batched step, and the fraction of robot-steps
    that collided."""
    rng = np.random.default_rng(seed)
    world = simulator.worlds[0]
    timings, cpu_timings, collided = [], [], 0
    for _ in range(repeats):
        state = simulator.initial_state(random_poses(world, robots, rng))
        observation = simulator.observe(state)
        elapsed = cpu = 0.0
        for _ in range(steps):
            action = wander(observation, world.robot.top_speed, rng)
            start, cpu_start = time.perf_counter(), time.thread_time()
            result = simulator.step(state, action)
            elapsed += time.perf_counter() - start
            cpu += time.thread_time() - cpu_start
            state, observation = result.state, result.observation
            collided += int(result.collided.sum())
        timings.append(elapsed / steps)
        cpu_timings.append(cpu / steps)
    return (statistics.median(timings), statistics.median(cpu_timings),
            collided / (repeats * steps * robots))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeats", type=int, default=5, help="timed runs per figure")
    args = parser.parse_args()
    world = load_world(WORLD)
    simulator = Simulator(world)
    scene = simulator.scene
    print(f"world {world.name}: {len(world.obstacles)} obstacles, {world.sensors.count} "
          f"sensors; per-cell lists of {scene.segment_cells.shape[0]} segments and "
          f"{scene.circle_cells.shape[0]} circles")
    single, cpu, hits = seconds_per_step(simulator, 1, 2000, args.repeats, seed=1)
    verdict = "meets" if single * 1e6 <= 50 else "misses"
    print(f"single robot: {single * 1e6:7.1f} us per step ({cpu * 1e6:.1f} us CPU; {verdict} "
          f"the <= 50 us target; {hits:.1%} of steps collided)")
    batch, cpu, hits = seconds_per_step(simulator, 256, 200, args.repeats, seed=2)
    rate = 256 / batch * 60
    verdict = "meets" if rate >= 1e6 else "misses"
    print(f"batch of 256: {batch * 1e3:7.2f} ms per step = {rate:,.0f} robot-steps per minute "
          f"({256 / cpu * 60:,.0f} by CPU time; {verdict} the >= 1,000,000 target; {hits:.1%} "
          "of robot-steps collided)")


if __name__ == "__main__":
    main()

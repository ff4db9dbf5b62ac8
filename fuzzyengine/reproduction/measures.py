"""Measures of a variant's behaviour trained for every seed.

Run in the training job itself, on the :class:`~fuzzyengine.training.train.Trained` of each
seed it produced: the learning curve of a continuing protocol (:func:`curve_measures`) and the
trials of an episodic one (:func:`trial_measures`).  Each returns, per seed, ``(scalars,
series)``: the numbers the report summarises over seeds, and what the figures draw for that
seed (the failures per curve window; the steps of each trial by start).  The noise-free runs
of the learned rules step every seed's agent in one batch (each as it would alone).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from ..inference.evaluation import infer_one
from ..learning.learner import learned_centres
from ..learning.loop import prepare, run
from ..learning.session import Context, Session
from ..training.protocol import Episodic
from ..training.robot_plant import RobotPlant, robot_world
from ..training.train import NO_TRIAL_LIMIT, Trained, curve_rows

Measured = tuple[dict[str, float], Any]
PER = 1000
"""Failure rates are given per this many steps."""


def curve_measures(trained: Sequence[Trained], experiment: dict[str, Any]) -> list[Measured]:
    """A learning curve's measures (schemas/reproduction.schema.json, ``learning_curve``) for
    each seed's training; the last summary window is the last full one (the last one if none
    is full)."""
    steps = experiment["evaluation_steps"]
    worlds = [("noise_free_training", None), *(
        (f"noise_free_{label}", Path(world))
        for label, world in experiment.get("evaluation_worlds", {}).items())]
    noise_free = {name: noise_free_failures(trained, world, steps) for name, world in worlds}
    measured = []
    for row, item in enumerate(trained):
        scalars, curve = _curve_measures(item, experiment)
        scalars.update({name: rates[row] for name, rates in noise_free.items()})
        measured.append((scalars, curve))
    return measured


def _curve_measures(trained: Trained, experiment: dict[str, Any]) -> Measured:
    """One seed's learning-curve measures but the noise-free runs."""
    window = experiment["summary_window"]
    summary = curve_rows(trained, window)
    full = [row for row in summary if row["last_step"] - row["first_step"] + 1 == window]
    first, last = summary[0], (full or summary)[-1]
    scalars: dict[str, float] = {
        "fail_first": _rate(first), "fail_last": _rate(last),
        "travel_first": first["travel_m"], "travel_last": last["travel_m"],
        "cells_first": first["cells"], "cells_last": last["cells"],
        "free_cells": first["free_cells"],
        "trapped": sum(r.cause == "trapped" for r in trained.records),
        "trials": len(trained.records)}
    actor = trained.session.learner.actor
    for column, name in enumerate(trained.context.learning.action_names):
        scalars[f"max_weight_{name}"] = float(np.abs(actor[:, column]).max())
    curve = [row["failures"] for row in curve_rows(trained, experiment["window"])]
    return scalars, curve


def _rate(row: dict[str, float]) -> float:
    """Failures per :data:`PER` steps in a curve row."""
    return PER * row["failures"] / (row["last_step"] - row["first_step"] + 1)


def noise_free_failures(trained: Sequence[Trained], world: Path | None, steps: int
                        ) -> list[float]:
    """For each seed's training, failures per 1,000 steps of its learned rules run with no
    exploration and no learning (alpha = beta = 0, sigma = 0), in the training world or
    ``world``, under the same protocol (restarts after a failure, new starts when trapped);
    every seed's agent in one batch, drawing from its own seed's streams."""
    first = trained[0]
    training = first.training.with_overrides(world=world) if world else first.training
    document = first.context.document
    context = prepare(document.path, robot_world(training, document), first.context.seed,
                      training.behaviour)
    context = replace(context, learning=context.learning.noise_free())
    parts = []
    for item in trained:
        part = Session.start(replace(context, seed=item.context.seed), [0])
        part.learner = replace(part.learner, actor=item.session.learner.actor.copy())
        parts.append(part)
    records = run(context, Session.joined(parts), NO_TRIAL_LIMIT, steps=steps)
    return [PER * sum(r.failed for r in records if r.seed == item.context.seed) / steps
            for item in trained]


def trial_measures(trained: Sequence[Trained], experiment: dict[str, Any]) -> list[Measured]:
    """An episodic protocol's measures (schema: ``episodic_trials``) for each seed's
    training."""
    return [_trial_measures(item, experiment) for item in trained]


def _trial_measures(trained: Trained, experiment: dict[str, Any]) -> Measured:
    """One seed's episodic measures."""
    protocol = trained.training.protocol
    assert isinstance(protocol, Episodic)  # the spec's checks: an episodic training
    steps: dict[str, list[int]] = {start: [] for start in protocol.starts}
    for record in trained.records:
        steps[protocol.start_of(record.trial - 1)].append(record.steps)
    first = steps[protocol.starts[0]]
    scalars: dict[str, float] = {
        "reached": sum(r.cause == "goal" for r in trained.records),
        "trials": len(trained.records),
        "reached_share": sum(r.cause == "goal" for r in trained.records) / len(trained.records),
        "contacts": int(trained.session.plant["contacts"][0]),
        "first_trial": first[0], "last_trial": first[-1],
        "first_start_falls": float(first[-1] < first[0])}
    context = trained.context
    centres = learned_centres(context.learning, trained.session.learner.actor)[0]
    rolls = [rollout(context, centres, start, experiment.get("reversal"))
             for start in protocol.starts]
    for key in rolls[0]:
        scalars[f"eval_{key}"] = float(np.mean([r[key] for r in rolls]))
    return scalars, steps


def rollout(context: Context, centres: np.ndarray, start: str,
            reversal: dict[str, Any] | None) -> dict[str, float]:
    """The learned rules (``centres``) from ``start`` without noise or learning, until the goal
    or the protocol's step limit: steps, path length over the straight distance, and with
    ``reversal`` the share of steps with |input| < band at which the output reverses its sign,
    and the output's mean magnitude there."""
    plant = context.world.plant
    assert isinstance(plant, RobotPlant) and isinstance(plant.protocol, Episodic)
    protocol, simulator = plant.protocol, plant.simulator
    state = simulator.start_state(start, goal=protocol.goal)
    observation = simulator.observe(state)
    x0, y0 = state.x[0], state.y[0]
    names = context.tables.input_names
    outputs = context.tables.output_names
    column = outputs.index(reversal["output"]) if reversal else 0
    path, flips, magnitudes, previous = 0.0, 0, [], 0.0
    steps = protocol.max_steps
    for step in range(protocol.max_steps):
        action = infer_one(context.tables, np.array([observation[n][0] for n in names]),
                           centres)
        if reversal and abs(observation[reversal["input"]][0]) < reversal["band"]:
            magnitudes.append(abs(action[column]))
            flips += action[column] * previous < 0
        previous = float(action[column])
        result = simulator.step(state, {name: action[i:i + 1] for i, name in enumerate(outputs)})
        path += math.hypot(result.state.x[0] - state.x[0], result.state.y[0] - state.y[0])
        state, observation = result.state, result.observation
        if result.reached[0]:
            steps = step + 1
            break
    straight = math.hypot(state.goal_x[0] - x0, state.goal_y[0] - y0)
    measured = {"steps": float(steps), "path_ratio": path / straight}
    if reversal:
        measured["reversal_share"] = flips / max(len(magnitudes), 1)
        measured["turn_near"] = float(np.mean(magnitudes)) if magnitudes else 0.0
    return measured

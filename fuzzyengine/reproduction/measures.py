"""Measures of one training run (a variant's behaviour trained for one seed).

Run in the training job itself, on the :class:`~fuzzyengine.training.train.Trained` it
produced: the learning curve of a continuing protocol (:func:`curve_measures`) and the trials
of an episodic one (:func:`trial_measures`).  Each returns ``(scalars, series)``: the numbers
the report summarises over seeds, and what the figures draw for this seed (the failures per
curve window; the steps of each trial by start).
"""

from __future__ import annotations

import math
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


def curve_measures(trained: Trained, experiment: dict[str, Any]) -> Measured:
    """A learning curve's measures (schemas/reproduction.schema.json, ``learning_curve``); the
    last summary window is the last full one (the last one if none is full)."""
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
    steps = experiment["evaluation_steps"]
    scalars["noise_free_training"] = noise_free_failures(trained, None, steps)
    for label, world in experiment.get("evaluation_worlds", {}).items():
        scalars[f"noise_free_{label}"] = noise_free_failures(trained, Path(world), steps)
    curve = [row["failures"] for row in curve_rows(trained, experiment["window"])]
    return scalars, curve


def _rate(row: dict[str, float]) -> float:
    """Failures per :data:`PER` steps in a curve row."""
    return PER * row["failures"] / (row["last_step"] - row["first_step"] + 1)


def noise_free_failures(trained: Trained, world: Path | None, steps: int) -> float:
    """Failures per 1,000 steps of the learned rules run with no exploration and no learning
    (alpha = beta = 0, sigma = 0), in the training world or ``world``, under the same
    protocol (restarts after a failure, new starts when trapped)."""
    training = trained.training.with_overrides(world=world) if world else trained.training
    document, seed = trained.context.document, trained.context.seed
    context = prepare(document.path, robot_world(training, document), seed, training.behaviour)
    learning = replace(context.learning, alpha=0.0, beta=0.0,
                       noise_sigma=np.zeros_like(context.learning.noise_sigma))
    context = replace(context, learning=learning)
    session = Session.start(context, [0])
    session.learner = replace(session.learner, actor=trained.session.learner.actor.copy())
    records = run(context, session, NO_TRIAL_LIMIT, steps=steps)
    return PER * sum(r.failed for r in records) / steps


def trial_measures(trained: Trained, experiment: dict[str, Any]) -> Measured:
    """An episodic protocol's measures (schema: ``episodic_trials``)."""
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

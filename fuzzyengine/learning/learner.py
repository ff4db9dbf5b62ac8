"""One learning step, composed from the equations in the order documented in :mod:`.updates`.

:func:`strengths` gives μ(t) from the inputs (the engine's inference); :func:`critique` runs
steps 2-4 (prediction, TD error, critic and actor updates); :func:`act` runs step 6 (rule
traces, the action, eligibilities).  Between them the caller decides which agents' trials end
(:func:`~.state.reset_trials` starts their next trial).  All are pure: state in, state out.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..arrays import FloatArray
from ..compiler.tables import BehaviourTables
from ..inference.evaluation import apply_range_policy, defuzzify, dense_firing, infer_fired
from .spec import ActionSpec
from .state import LearnerState
from .tables import LearningTables
from .updates import (
    SCHEDULES,
    actor_step,
    clip_centres,
    critic_step,
    eligibility_step,
    predictions,
    rule_centres,
    rule_traces,
    snap_to_zero,
    td_errors,
    terminal_predictions,
    threshold_signal,
    weighted_sums,
)


def strengths(behaviour: BehaviourTables, inputs: FloatArray) -> FloatArray:
    """Firing strengths μ ``(N, R)`` of inputs ``(N, I)``, under the behaviour's declared
    ``out_of_range`` policy (the outputs are defuzzified later, with the learned centres)."""
    return dense_firing(behaviour, apply_range_policy(behaviour, inputs))


def critique(tables: LearningTables, state: LearnerState, mu: FloatArray, reinforcement: FloatArray,
             failed: NDArray[Any]) -> tuple[LearnerState, FloatArray]:
    """Eqs. 22, 21, 23, 24 at time t: the new state and the TD errors r̂(t), ``(N, M)``.

    ``mu`` μ(t) ``(N, R)``; ``reinforcement`` r(t) ``(N, M)``; ``failed`` ``(N,)`` marks
    agents whose state x(t) is a failure (p(t) = 0 there if declared ``zero``).
    """
    prediction = predictions(state.critic, mu, tables.prediction, tables.xi)
    if tables.failure_prediction == "zero":
        prediction = terminal_predictions(prediction, failed)
    td = td_errors(reinforcement, prediction, state.previous, tables.gamma, state.first)
    critic = critic_step(state.critic, td, state.trace, tables.beta)
    actor = actor_step(state.actor, td, state.eligibility, tables.alpha, tables.learnable)
    if tables.previous_prediction == "recomputed":
        prediction = predictions(critic, mu, tables.prediction, tables.xi)
    return LearnerState(critic, actor, state.eligibility, state.trace, prediction,
                        state.first), td


def exploration_scale(actions: Sequence[ActionSpec], steps: NDArray[np.int64]) -> FloatArray:
    """σ(k)/σ(0) ``(N, M)`` of each action at each agent's learning step k (``steps``, the
    agents' step counters: saved state, so a resumed run follows the same schedule); 1 for an
    action without a schedule."""
    scale = np.ones((len(steps), len(actions)))
    for m, action in enumerate(actions):
        schedule = action.schedule
        if schedule is not None and action.sigma > 0.0:
            fraction = np.minimum(steps / schedule.over_steps, 1.0)
            scale[:, m] = SCHEDULES[schedule.kind](schedule.final / action.sigma, fraction)
    return scale


def act(tables: LearningTables, behaviour: BehaviourTables, state: LearnerState, mu: FloatArray,
        noise: FloatArray, inputs: FloatArray | None = None, given: FloatArray | None = None
        ) -> tuple[FloatArray, LearnerState]:
    """Eqs. 14, 26 (or Barto's threshold unit), 25 at time t: the actions u(t) ``(N, M)`` and
    the new state.  ``noise`` is ``(N, M)`` normals, each scaled by its action's σ(0): standard
    normals times :func:`exploration_scale`; ``inputs`` ``(N, I)``, if given, lets
    :func:`outputs` take inference's fast path; ``given``, if the caller already has them, is
    :func:`outputs` of ``state`` (so they are not inferred twice)."""
    if tables.mapping == "threshold":
        activation = snap_to_zero(weighted_sums(state.actor, mu), tables.zero_tolerance)
        signal = threshold_signal(activation, tables.noise_sigma * noise)
        action = tables.action_offset + tables.scale * signal
    else:
        if given is None:
            given = outputs(tables, behaviour, state, mu, inputs)
        crisp = given[:, tables.action_outputs]
        action = snap_to_zero(crisp, tables.zero_tolerance) + tables.noise_sigma * noise
        signal = action
    trace = rule_traces(state.trace, mu, tables.lam)
    eligibility = eligibility_step(state.eligibility, signal, mu, tables.rho)
    return action, LearnerState(state.critic, state.actor, eligibility, trace, state.previous,
                                np.zeros_like(state.first))


def outputs(tables: LearningTables, behaviour: BehaviourTables, state: LearnerState,
            mu: FloatArray, inputs: FloatArray | None = None) -> FloatArray:
    """The behaviour's noise-free outputs ``(N, O)`` under each agent's learned centres.

    Inference takes one set of centres ``(R, O)``, so agents are done one by one: from the
    strengths ``mu`` (:func:`~fuzzyengine.inference.evaluation.defuzzify`), or, given the ``inputs`` they
    came from, by the single-sample fast path from those strengths
    (:func:`~fuzzyengine.inference.evaluation.infer_fired`, the same numbers several times
    faster).
    """
    if not len(mu):
        return np.zeros((0, len(behaviour.output_names)))
    centres = learned_centres(tables, state.actor)
    if inputs is not None:
        return np.stack([infer_fired(behaviour, inputs[k], mu[k], centres[k])
                         for k in range(len(mu))])
    return np.concatenate([defuzzify(behaviour, mu[k:k + 1], centres[k])
                           for k in range(len(mu))])


def learned_centres(tables: LearningTables, actor: FloatArray) -> FloatArray:
    """Every rule's output-set centres ``(N, R, O)`` under actor weights ``actor``.

    Learned columns: eq. 26 (``centres``; clipped into the output's universe, which only a
    seed's offset can leave: eq. 26 moves it by up to F/(K + 1) about the expert's value), or
    g + F·sign(ω) with sign(0) = +1 and the zero tolerance applied (``threshold``:
    the set each rule's vote selects; with crisp premises, where one rule fires at a time, a
    weighted average of these centres is the threshold unit's noise-free action).  The other
    columns are the compiled centres.
    """
    if tables.mapping == "threshold":
        sign = np.where(snap_to_zero(actor, tables.zero_tolerance) >= 0.0, 1.0, -1.0)
        learned = np.where(np.isnan(tables.offset), np.nan,
                           tables.action_offset[None, :, None]
                           + tables.scale[None, :, None] * sign)
    else:
        learned = clip_centres(rule_centres(actor, tables.scale, tables.sharpness,
                                            tables.offset), tables.universe)
    centres = np.repeat(tables.base_centres[None, :, :], actor.shape[0], axis=0)
    centres[:, :, tables.action_outputs] = learned.transpose(0, 2, 1)
    return centres

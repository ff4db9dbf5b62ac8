"""Compiled learning constants of one behaviour: read-only arrays beside its BehaviourTables.

Produced by :func:`compile_learning` from the declared :class:`~.spec.BehaviourLearning` and
the behaviour's compiled tables; never changed by learning (the changing numbers are in
:class:`~.state.LearnerState`).  Shapes use M = learned actions, R = rules, O = outputs.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from ..arrays import Array
from ..compiler.tables import BehaviourTables, frozen_array
from ..model.declarations import Behaviour
from .spec import BehaviourLearning


@dataclass(frozen=True, eq=False)
class LearningTables:
    """Everything the learner needs about one behaviour, apart from its state.

    ``action_names`` (M,) the learned outputs and ``action_outputs`` (M,) their index among the
    behaviour's outputs.  ``scale`` F, ``sharpness`` K, ``action_offset`` g, ``noise_sigma``:
    (M,).  ``offset`` (M, R): the centre eq. 26 adds to a rule's learned term: g_m for a rule
    whose consequent is ``?``, a seed's given centre, NaN for a rule that does not set the
    output.  ``learnable`` (M, R): whether ω_mn is updated (False for frozen seeds and rules
    not setting output m).  ``base_centres`` (R, O): the compiled per-rule centres that the
    learned columns replace.  ``universe`` (M, 2) (or (1, 2) for all): each learned output's
    universe, into which learned centres are clipped.  The rest are the declared scalars and
    choices.
    """

    behaviour: str
    mapping: str
    prediction: str
    failure_prediction: str
    previous_prediction: str
    alpha: float
    beta: float
    gamma: float
    rho: float
    lam: float
    xi: float
    zero_tolerance: float
    critic_init: tuple[float, float]
    action_names: tuple[str, ...]
    action_outputs: Array
    scale: Array
    sharpness: Array
    action_offset: Array
    noise_sigma: Array
    offset: Array
    learnable: Array
    base_centres: Array
    universe: Array = field(default_factory=lambda: frozen_array([[-np.inf, np.inf]]))

    @property
    def actions(self) -> int:
        """M, the number of learned actions."""
        return len(self.action_names)

    @property
    def rules(self) -> int:
        """R, the number of rules."""
        return int(self.offset.shape[1])

    def noise_free(self) -> LearningTables:
        """The same tables with no exploration and no learning (alpha = beta = 0, sigma = 0):
        learned rules run as they are, to measure them."""
        return replace(self, alpha=0.0, beta=0.0, noise_sigma=frozen_array(
            np.zeros_like(self.noise_sigma)))


def compile_learning(spec: BehaviourLearning, behaviour: Behaviour,
                     tables: BehaviourTables) -> LearningTables:
    """The learning tables of ``behaviour`` (checked by :func:`~.spec.check_learning`)."""
    seeds = dict(spec.seeds)
    outputs = list(tables.output_names)
    count = len(behaviour.rules)
    offset = np.full((len(spec.actions), count), np.nan)
    learnable = np.zeros((len(spec.actions), count), dtype=bool)
    for m, action in enumerate(spec.actions):
        for n, rule in enumerate(behaviour.rules):
            consequent = next((c for c in rule.consequents if c.variable == action.output), None)
            if consequent is None:
                continue
            if consequent.learned:
                offset[m, n], learnable[m, n] = action.g, True
            elif consequent.centre is not None:
                offset[m, n] = consequent.centre
                learnable[m, n] = seeds.get(rule.tag) == "initial"
    return LearningTables(
        behaviour=spec.behaviour, mapping=spec.mapping, prediction=spec.prediction,
        failure_prediction=spec.failure_prediction,
        previous_prediction=spec.previous_prediction, alpha=spec.alpha, beta=spec.beta,
        gamma=spec.gamma, rho=spec.rho, lam=spec.lam, xi=spec.xi,
        zero_tolerance=spec.zero_tolerance, critic_init=spec.critic_init,
        action_names=tuple(a.output for a in spec.actions),
        action_outputs=frozen_array([outputs.index(a.output) for a in spec.actions], int),
        scale=frozen_array([a.F for a in spec.actions]),
        sharpness=frozen_array([a.K for a in spec.actions]),
        action_offset=frozen_array([a.g for a in spec.actions]),
        noise_sigma=frozen_array([a.sigma for a in spec.actions]),
        universe=frozen_array([tables.outputs[outputs.index(a.output)].universe
                               for a in spec.actions]).reshape(-1, 2),
        offset=frozen_array(offset), learnable=frozen_array(learnable, bool),
        base_centres=frozen_array(tables.consequents.centres))

"""Reinforcement learning of rule bases (issue 3): actor-critic with traces, declared in YAML.

- :mod:`.spec`: the ``learning:`` section, checked (:func:`check_learning`) and frozen
  (:func:`build_learning`);
- :mod:`.tables`: compiled learning constants; :mod:`.state`: the learner's explicit state;
- :mod:`.updates`: the equations (paper eqs. 14, 21-26), their order per step documented there;
  :mod:`.learner`: one step composed from them;
- :mod:`.plant`: what a plant provides (the cart-pole and the robot simulator implement it);
  :mod:`.loop`: the batched training loop over any plant;
- :mod:`.checkpoint`, :mod:`.export`, :mod:`.streams`: files and randomness.

This package knows the Plant protocol and nothing of robots or worlds: training a ruleset in
the world its ``training:`` section declares is :mod:`fuzzyengine.training`.
"""

from __future__ import annotations

from .spec import BehaviourLearning, LearningSpec, build_learning, check_learning

__all__ = ["BehaviourLearning", "LearningSpec", "build_learning", "check_learning"]

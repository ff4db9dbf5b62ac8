"""Reinforcement learning of rule bases (issue 3): actor-critic with traces, declared in YAML.

- :mod:`.spec`: the ``learning:`` section, checked (:func:`check_learning`) and frozen
  (:func:`build_learning`);
- :mod:`.tables`: compiled learning constants; :mod:`.state`: the learner's explicit state;
- :mod:`.updates`: the equations (paper eqs. 14, 21-26), their order per step documented there;
  :mod:`.learner`: one step composed from them;
- :mod:`.plant`: what a world provides (the cart-pole and the robot simulator);
  :mod:`.loop`: the batched training loop; :mod:`.train`: training in one world, resumable;
- :mod:`.protocol`: the ``training:`` section (continuing and episodic trial protocols), run
  by the robot plant (:mod:`fuzzyengine.training.robot_plant`); :mod:`.declared`: ``fuzzyengine train``
  for a ruleset that declares its training, behaviour after behaviour;
- :mod:`.checkpoint`, :mod:`.export`, :mod:`.streams`: files and randomness.

Only the spec is imported here, so that the validation pass can use :func:`check_learning`
without importing the training loop (which itself loads rulesets through validation).
"""

from __future__ import annotations

from .spec import BehaviourLearning, LearningSpec, build_learning, check_learning

__all__ = ["BehaviourLearning", "LearningSpec", "build_learning", "check_learning"]

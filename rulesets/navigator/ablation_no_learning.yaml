# yaml-language-server: $schema=../../schemas/ruleset.schema.json
# The baseline "without learning": no expert seeds and alpha = 0 (eq. 24), so every centre stays
# at its offset g (v = 0.20 m/s, dtheta = 0) and the robot drives on the exploration noise
# alone; the protocol, noise and failure detector are those of the learning runs.
kind: ruleset
name: navigator-no-learning
description: The navigator's initial rule base with exploration noise, never learned.
include: [ablation_no_seeds.yaml]
learning:
  behaviours:
    avoidance:
      parameters: {alpha: 0.0}
    goal_seeking:
      parameters: {alpha: 0.0}

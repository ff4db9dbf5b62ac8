# yaml-language-server: $schema=../../schemas/ruleset.schema.json
# The navigator of Beom & Cho (1995): the avoidance and goal-seeking behaviours, each in its own
# file so either can be swapped by editing this list.  learning.yaml adds how both learn (Table I,
# eqs. 14-26, the reinforcement signals of eqs. 17, 18) and the training protocols (IV-D, IV-E);
# the behaviour selector (eqs. 27-29) is in selector.yaml.
kind: ruleset
name: navigator
description: Sensor-based navigation with fuzzy logic and reinforcement learning (Beom & Cho 1995).
include: [avoidance.yaml, goal_seeking.yaml, force_field.yaml, selector.yaml, learning.yaml]

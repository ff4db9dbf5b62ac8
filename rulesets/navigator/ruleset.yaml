# yaml-language-server: $schema=../../schemas/ruleset.schema.json
# The navigator of Beom & Cho (1995): the avoidance and goal-seeking behaviours, each in its own
# file so either can be swapped by editing this list.  The learning parameters (Table I),
# reinforcement signals (eqs. 17, 18) and the behaviour selector (eqs. 27-29) are added by the
# learning and navigator issues.
kind: ruleset
name: navigator
description: Sensor-based navigation with fuzzy logic and reinforcement learning (Beom & Cho 1995).
include: [avoidance.yaml, goal_seeking.yaml]

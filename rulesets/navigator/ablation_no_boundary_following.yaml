# yaml-language-server: $schema=../../schemas/ruleset.schema.json
# Ablation (docs/navigator.md): the shipped navigator (navigator.yaml) without its third
# behaviour, boundary following: the selector's choice is selector.yaml's (eq. 29 with Gamma
# floored and the blocked-way memory of max_latch steps), which selector_bug.yaml replaced. The
# learned behaviours are the same: training does not run the selector.
kind: ruleset
name: navigator-no-boundary-following
description: The shipped navigator with selector.yaml's choice (no boundary-following mode).
include: [navigator.yaml]
constants:
  max_latch: 120   # selector.yaml's
selector:
  choose:
    - {behaviour: avoidance, when: "avoid > 0"}
    - {behaviour: goal_seeking}

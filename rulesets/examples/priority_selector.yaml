# yaml-language-server: $schema=../../schemas/ruleset.schema.json
# A second behaviour selector, declared with no code: a priority arbiter over three behaviours
# (two small fuzzy ones and an expression behaviour), for the paper robot's worlds (sensor
# suits d1..d5, heading error psi). The first choice rule that holds wins:
#   escape   when the front suit is very near (turn on the spot towards the more open side),
#   avoid    when anything ahead is near,
#   seek     otherwise.
# Run: fuzzyengine run rulesets/examples/priority_selector.yaml --world worlds/new_environment.yaml
kind: ruleset
name: priority-example
description: A priority selector over avoid, seek and an expression 'escape' behaviour.
behaviours:
  avoid:
    description: Steer away from the nearer of the front-right (d2) and front-left (d4) suits.
    inputs:
      d2: &suit
        universe: [0.2, 1.8]
        terms:
          near: {shape: left_shoulder, params: [0.3, 0.8]}
          far: {shape: right_shoulder, params: [0.3, 0.8]}
      d4: *suit
    outputs:
      v: &speed
        universe: [0.0, 0.4]
        rule_sets: {shape: triangle, half_width: 0.05, initial_centre: 0.2}
        no_rule_fired: {action: error}   # near and far cover every reading
      dtheta: &turn
        universe: [-1.6, 1.6]
        rule_sets: {shape: triangle, half_width: 0.1, initial_centre: 0.0}
        no_rule_fired: {action: error}
    rules: |
      if d2 is near and d4 is far then v is 0.1, dtheta is 0.8
      if d2 is far and d4 is near then v is 0.1, dtheta is -0.8
      if d2 is near and d4 is near then v is 0.05, dtheta is 1.0
      if d2 is far and d4 is far then v is 0.15, dtheta is 0.6
  seek:
    description: Turn towards the goal; full speed only when it is ahead.
    inputs:
      psi:
        universe: [-3.141592653589793, 3.141592653589793]
        terms:
          right: {shape: left_shoulder, params: [-1.0, 0.0]}
          ahead: {shape: triangle, params: [-1.0, 0.0, 1.0]}
          left: {shape: right_shoulder, params: [0.0, 1.0]}
    outputs: {v: *speed, dtheta: *turn}
    rules: |
      if psi is right then v is 0.1, dtheta is -0.8
      if psi is ahead then v is 0.3, dtheta is 0.0
      if psi is left then v is 0.1, dtheta is 0.8
controllers:
  escape:
    kind: expression
    description: Stop and turn on the spot towards the side whose suits read farther.
    inputs: {d1: scalar, d2: scalar, d4: scalar, d5: scalar}
    outputs:
      v: "0"
      dtheta: "1.2 when d4 + d5 >= d1 + d2 else -1.2"
selector:
  name: priority
  description: The first rule that holds chooses; no state, no prediction.
  inputs: {d2: scalar, d3: scalar, d4: scalar}
  choose:
    - {behaviour: escape, when: "d3 < 0.35"}
    - {behaviour: avoid, when: "min(d2, d3, d4) < 0.6"}
    - {behaviour: seek}

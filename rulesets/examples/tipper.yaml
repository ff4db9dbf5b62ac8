# yaml-language-server: $schema=../../schemas/ruleset.schema.json
# The classic tipping problem: a small Mamdani system showing every part of a ruleset.
kind: ruleset
name: tipper
description: How much to tip, from service and food quality.
behaviours:
  tipping:
    description: Mamdani min/max with a centroid on 101 points.
    inputs:
      service:
        universe: [0, 10]
        terms:
          poor:      {shape: gaussian, params: [0, 1.5]}
          good:      {shape: gaussian, params: [5, 1.5]}
          excellent: {shape: gaussian, params: [10, 1.5]}
      food:
        universe: [0, 10]
        terms:
          rancid:    {shape: left_shoulder, params: [1, 6]}
          delicious: {shape: right_shoulder, params: [4, 9]}
    outputs:
      tip:
        universe: [0, 30]
        terms:
          cheap:    {shape: triangle, params: [0, 5, 10]}
          average:  {shape: triangle, params: [10, 15, 20]}
          generous: {shape: triangle, params: [20, 25, 30]}
        defuzzifier: {method: centroid, points: 101}
        no_rule_fired: {action: default, value: 15, warn: true}
    operators: {conjunction: min, disjunction: max, implication: min, aggregation: max}
    out_of_range: {action: clamp}
    rules: |
      if service is poor or food is rancid then tip is cheap
      if service is good then tip is average
      if service is excellent or food is delicious then tip is generous

# yaml-language-server: $schema=../../schemas/ruleset.schema.json
# The obstacle-avoidance behaviour of Beom & Cho (1995), section III: five sensor-suit distances
# d1..d5 (right to left) in, speed v and heading change dtheta out, one rule per combination of
# the three terms of each suit (3^5 = 243 rules, eq. 8-11), each with its own narrow triangular
# output set whose centre is learned (eq. 26). Decisions the paper leaves open are marked
# "decide" in ../../shared/paper/model.md; each is declared and explained here.
kind: ruleset
name: navigator-avoidance
description: Obstacle avoidance from five sensor suits (Beom & Cho 1995, eqs. 2, 8-13, 26).
behaviours:
  avoidance:
    description: >
      Max-min composition with a centre of gravity on a discrete universe (eqs. 12-13).
    inputs:
      # d_i = R + min over the suit's readings (eq. 2), so each universe is [R, R + delta_max]
      # = [0.2, 1.8] m with R = 0.20 m and delta_max = 8R.
      # decide (Fig. 6 lost): a partition of unity with cores at 3R, 5R, 7R, the suit values at
      # which the paper's action surfaces (Figs. 10, 11) hold the other suits; at most two terms
      # of a suit are non-zero at once, so at most 2^5 = 32 of the 243 rules fire.
      # d1 = right suit (sensors 1-3), d2 front-right (4-7), d3 front (8-11), d4 front-left
      # (12-15), d5 left (16-18); metres from the robot's centre.
      d1: &suit
        description: The suit's reading, R + the nearest of its sensors' ranges, m (eq. 2).
        universe: [0.2, 1.8]
        terms:
          VN: {shape: left_shoulder, params: [0.6, 1.0]}
          NR: {shape: triangle, params: [0.6, 1.0, 1.4]}
          FR: {shape: right_shoulder, params: [1.0, 1.4]}
      d2: *suit
      d3: *suit
      d4: *suit
      d5: *suit
    outputs:
      v:
        description: Speed command, m/s.
        # eq. 26 keeps v centres within g_1 +- F_1/(K_m + 1) = 0.20 +- 0.15/1.1 m/s.
        universe: [0.0, 0.4]
        # decide: the output sets' fixed width (Fig. 6 lost): narrow triangles.
        rule_sets: {shape: triangle, half_width: 0.05, initial_centre: 0.2}
        # decide p (eq. 12): 101 points.
        defuzzifier: {method: centroid, points: 101}
        no_rule_fired: {action: error}   # the input partitions cover every situation
      dtheta:
        description: Heading change per step, rad (positive = to the left).
        # eq. 26 keeps dtheta centres within +- F_2/(K_m + 1) = +-(pi/2)/1.1 = +-1.428 rad.
        universe: [-1.6, 1.6]
        rule_sets: {shape: triangle, half_width: 0.1, initial_centre: 0.0}
        # decide q (eq. 13): 101 points.
        defuzzifier: {method: centroid, points: 101}
        no_rule_fired: {action: error}
    operators: {conjunction: min, disjunction: max, implication: min, aggregation: max}
    out_of_range: {action: clamp}   # readings are clipped to [delta_min, delta_max] already
    rules:
      # Every combination of the suits' terms, first suit slowest; centres to be learned.
      - "grid d1, d2, d3, d4, d5 then v is ?, dtheta is ?"
      # The paper's 27 expert rules (Fig. 9c), switchable here.
      - {file: expert_seeds.rules, tag: seed, enabled: true}

# yaml-language-server: $schema=../../schemas/ruleset.schema.json
# The goal-seeking behaviour of Beom & Cho (1995), section III: heading error psi and goal
# distance z in, speed v and heading change dtheta out, one rule per combination of the 7 x 4
# terms (28 rules, eqs. 15-16), each with its own narrow triangular output set whose centre is
# learned (eq. 26).
kind: ruleset
name: navigator-goal-seeking
description: Goal seeking from heading error and goal distance (Beom & Cho 1995, eqs. 15-16, 26).
behaviours:
  goal_seeking:
    inputs:
      psi:
        description: >
          Heading error to the goal, rad, in (-pi, pi]; positive = goal to the left.
        universe: [-3.141592653589793, 3.141592653589793]
        # decide (Fig. 6 lost): seven terms, finer near zero where r_2 (eq. 18) rewards
        # |psi| < pi/8; a partition of unity with breakpoints at 0, +-pi/8, +-pi/4, +-pi/2.
        terms:
          NB: {shape: left_shoulder, params: [-1.5707963267948966, -0.7853981633974483]}
          NM: {shape: triangle, params: [-1.5707963267948966, -0.7853981633974483, -0.39269908169872414]}
          NS: {shape: triangle, params: [-0.7853981633974483, -0.39269908169872414, 0.0]}
          ZZ: {shape: triangle, params: [-0.39269908169872414, 0.0, 0.39269908169872414]}
          PS: {shape: triangle, params: [0.0, 0.39269908169872414, 0.7853981633974483]}
          PM: {shape: triangle, params: [0.39269908169872414, 0.7853981633974483, 1.5707963267948966]}
          PB: {shape: right_shoulder, params: [0.7853981633974483, 1.5707963267948966]}
      z:
        description: Distance to the goal, m (the 10 m x 10 m world's diagonal is 14.1 m).
        universe: [0.0, 14.2]
        # decide (Fig. 6 lost): very near / near / far / very far with cores at 0.2, 1, 2.5, 5 m.
        terms:
          VN: {shape: left_shoulder, params: [0.2, 1.0]}
          NR: {shape: triangle, params: [0.2, 1.0, 2.5]}
          FR: {shape: triangle, params: [1.0, 2.5, 5.0]}
          VF: {shape: right_shoulder, params: [2.5, 5.0]}
    outputs:
      v:
        description: Speed command, m/s; eq. 26 keeps centres within 0.20 +- 0.15/1.1.
        universe: [0.0, 0.4]
        rule_sets: {shape: triangle, half_width: 0.05, initial_centre: 0.2}
        defuzzifier: {method: centroid, points: 101}
        no_rule_fired: {action: error}
      dtheta:
        description: Heading change per step, rad; eq. 26 keeps centres within +-1.428.
        universe: [-1.6, 1.6]
        rule_sets: {shape: triangle, half_width: 0.1, initial_centre: 0.0}
        defuzzifier: {method: centroid, points: 101}
        no_rule_fired: {action: error}
    operators: {conjunction: min, disjunction: max, implication: min, aggregation: max}
    out_of_range: {action: clamp}
    rules: |
      # Every combination of psi's and z's terms (psi slowest); centres to be learned.
      grid psi, z then v is ?, dtheta is ?

# yaml-language-server: $schema=../../schemas/ruleset.schema.json
# Beyond the paper (issue 13): a third behaviour that follows an obstacle's boundary at a
# declared distance D on a declared side, as the Bug family's "boundary following" mode
# (Lumelsky & Stepanov 1987); selector_bug.yaml chooses it. Two rule bases, one per side,
# mirror images of each other: follow_right keeps the boundary on the robot's right (it goes
# round an obstacle anticlockwise), follow_left on its left. Expert rules with fixed centres:
# nothing here learns (learning.yaml names only avoidance and goal seeking), so training leaves
# these tables as written.
# Inputs: the wall-side suit (d1 right / d5 left, phi = -+90 deg), the front-side suit (d2 / d4,
# -+45 deg; its nearest ray, -+67.5 deg, meets a wall parallel at D at D / sin 67.5 = 1.08 D)
# and the front suit d3; metres from the robot's centre (eq. 2), as avoidance.yaml reads them.
# D = 0.4 m = 2R (a gap of R = 0.2 m between the robot's rim and the boundary). Decision and
# reason: the suite's doors are 0.7-1.2 m wide (worlds/families/generalisation.yaml); rounding
# a door jamb at D crosses the wall's line D from the jamb's end, leaving the other jamb
# 0.7 - D = 0.3 m from the robot's centre, 0.1 m from its rim at the narrowest door; with
# D = 0.5 the rim would touch it. The corridors (0.8-1.2 m) leave at least 0.4 m to the far wall.
kind: ruleset
name: navigator-boundary-following
description: >-
  Boundary following at D = 0.4 m (2R) on the right (follow_right) or the left (follow_left),
  from the side, front-side and front sensor suits; expert rules, fixed centres.
behaviours:
  follow_right:
    description: >
      Keep the boundary on the right at D = 0.4 m: turn left when something is ahead or the
      boundary is nearer than D or converging, right when it recedes or is lost (round a
      convex corner), straight when parallel at D.
    inputs:
      # side suit: near (< D), at D, far (>= D + 0.2: lost, the corner has passed)
      d1: &side
        description: The wall-side suit, R + its nearest reading, m (eq. 2).
        universe: [0.2, 1.8]
        terms:
          N: {shape: left_shoulder, params: [0.3, 0.4]}
          M: {shape: triangle, params: [0.3, 0.4, 0.6]}
          F: {shape: right_shoulder, params: [0.4, 0.6]}
      # front-side suit: the same three terms shifted by the factor 1.08 of a parallel wall
      d2: &front_side
        description: The front-side suit, R + its nearest reading, m (eq. 2).
        universe: [0.2, 1.8]
        terms:
          N: {shape: left_shoulder, params: [0.33, 0.43]}
          M: {shape: triangle, params: [0.33, 0.43, 0.65]}
          F: {shape: right_shoulder, params: [0.43, 0.65]}
      # front suit: blocked within 0.5 m (gap 0.3 m), clear beyond 0.9 m: turning 0.6 rad a
      # step at 0.05 m/s turns a quarter in 3 steps while moving 0.04 m, so a wall met head on
      # at 0.9 m is turned from well before the gap falls to R.
      d3: &front
        description: The front suit, R + its nearest reading, m (eq. 2).
        universe: [0.2, 1.8]
        terms:
          BLK: {shape: left_shoulder, params: [0.5, 0.9]}
          CLR: {shape: right_shoulder, params: [0.5, 0.9]}
    outputs:
      v: &v
        description: Speed command, m/s.
        universe: [0.0, 0.4]
        rule_sets: {shape: triangle, half_width: 0.05, initial_centre: 0.2}
        defuzzifier: {method: centroid, points: 101}
        no_rule_fired: {action: error}   # the three partitions cover every situation
      dtheta: &dtheta
        description: Heading change per step, rad (positive = to the left).
        universe: [-1.6, 1.6]
        rule_sets: {shape: triangle, half_width: 0.1, initial_centre: 0.0}
        defuzzifier: {method: centroid, points: 101}
        no_rule_fired: {action: error}
    operators: {conjunction: min, disjunction: max, implication: min, aggregation: max}
    out_of_range: {action: clamp}
    rules: |
      # Something ahead: slow, turn away from the boundary's side (an inside corner, or the
      # obstacle met head on, which then lies on the right).
      if d3 is BLK and d1 is N and d2 is N then v is 0.05, dtheta is 0.7
      if d3 is BLK and d1 is N and d2 is M then v is 0.05, dtheta is 0.7
      if d3 is BLK and d1 is N and d2 is F then v is 0.05, dtheta is 0.7
      if d3 is BLK and d1 is M and d2 is N then v is 0.05, dtheta is 0.6
      if d3 is BLK and d1 is M and d2 is M then v is 0.05, dtheta is 0.6
      if d3 is BLK and d1 is M and d2 is F then v is 0.05, dtheta is 0.6
      if d3 is BLK and d1 is F and d2 is N then v is 0.05, dtheta is 0.6
      if d3 is BLK and d1 is F and d2 is M then v is 0.05, dtheta is 0.6
      if d3 is BLK and d1 is F and d2 is F then v is 0.05, dtheta is 0.6
      # Clear ahead: hold D and parallel. Converging (d2 near) or too near: turn left.
      if d3 is CLR and d1 is N and d2 is N then v is 0.12, dtheta is 0.35
      if d3 is CLR and d1 is N and d2 is M then v is 0.2, dtheta is 0.15
      if d3 is CLR and d1 is N and d2 is F then v is 0.2, dtheta is 0.05
      if d3 is CLR and d1 is M and d2 is N then v is 0.15, dtheta is 0.25
      if d3 is CLR and d1 is M and d2 is M then v is 0.3, dtheta is 0.0
      # receding (the boundary turns away, a convex corner begins): turn right gently
      if d3 is CLR and d1 is M and d2 is F then v is 0.2, dtheta is -0.12
      if d3 is CLR and d1 is F and d2 is N then v is 0.15, dtheta is 0.25
      if d3 is CLR and d1 is F and d2 is M then v is 0.2, dtheta is 0.0
      # lost (the corner has passed behind): circle right at about D (0.12 m/s = 0.03 m a step
      # over 0.08 rad: radius 0.37 m) until the boundary is seen again
      if d3 is CLR and d1 is F and d2 is F then v is 0.12, dtheta is -0.08
  follow_left:
    description: The mirror image of follow_right (boundary on the left; d5, d4, d3; dtheta negated).
    inputs:
      d5: *side
      d4: *front_side
      d3: *front
    outputs:
      v: *v
      dtheta: *dtheta
    operators: {conjunction: min, disjunction: max, implication: min, aggregation: max}
    out_of_range: {action: clamp}
    rules: |
      if d3 is BLK and d5 is N and d4 is N then v is 0.05, dtheta is -0.7
      if d3 is BLK and d5 is N and d4 is M then v is 0.05, dtheta is -0.7
      if d3 is BLK and d5 is N and d4 is F then v is 0.05, dtheta is -0.7
      if d3 is BLK and d5 is M and d4 is N then v is 0.05, dtheta is -0.6
      if d3 is BLK and d5 is M and d4 is M then v is 0.05, dtheta is -0.6
      if d3 is BLK and d5 is M and d4 is F then v is 0.05, dtheta is -0.6
      if d3 is BLK and d5 is F and d4 is N then v is 0.05, dtheta is -0.6
      if d3 is BLK and d5 is F and d4 is M then v is 0.05, dtheta is -0.6
      if d3 is BLK and d5 is F and d4 is F then v is 0.05, dtheta is -0.6
      if d3 is CLR and d5 is N and d4 is N then v is 0.12, dtheta is -0.35
      if d3 is CLR and d5 is N and d4 is M then v is 0.2, dtheta is -0.15
      if d3 is CLR and d5 is N and d4 is F then v is 0.2, dtheta is -0.05
      if d3 is CLR and d5 is M and d4 is N then v is 0.15, dtheta is -0.25
      if d3 is CLR and d5 is M and d4 is M then v is 0.3, dtheta is 0.0
      if d3 is CLR and d5 is M and d4 is F then v is 0.2, dtheta is 0.12
      if d3 is CLR and d5 is F and d4 is N then v is 0.15, dtheta is -0.25
      if d3 is CLR and d5 is F and d4 is M then v is 0.2, dtheta is 0.0
      if d3 is CLR and d5 is F and d4 is F then v is 0.12, dtheta is 0.08

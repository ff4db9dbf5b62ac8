# yaml-language-server: $schema=../../schemas/ruleset.schema.json
# Beyond the paper (issue 13): a third behaviour that follows an obstacle's boundary at a
# declared distance D on a declared side, as the Bug family's "boundary following" mode
# (Lumelsky & Stepanov 1987); selector_bug.yaml chooses it. Rule bases per side, mirror
# images of each other: follow_right keeps the boundary on the robot's right (it goes round an
# obstacle anticlockwise), follow_left on its left; acquire_right / acquire_left take over from
# the hit point until the boundary is on that side (they differ from follow_* in two cells; the
# rest is shared, follow_right_shared.rules / follow_left_shared.rules). Expert rules with
# fixed centres: nothing here learns (learning.yaml names only avoidance and goal seeking), so
# training leaves these tables as written.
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
  with an acquisition phase for each (acquire_right, acquire_left),
  from the side, front-side and front sensor suits; expert rules, fixed centres.
behaviours:
  follow_right:
    description: >
      Keep the boundary on the right at D = 0.4 m: turn left when something is ahead or the
      boundary is nearer than D or converging, right when it recedes or is lost (round a
      convex corner), straight when parallel at D.
    inputs:
      # side suit: near (< D), at D, far (>= D + 0.2: receding, or lost once a corner has passed)
      d1: &side
        description: The wall-side suit, R + its nearest reading, m (eq. 2).
        universe: [0.2, 1.8]
        terms:
          N: {shape: left_shoulder, params: [0.3, 0.4]}
          M: {shape: triangle, params: [0.3, 0.4, 0.6]}
          F: {shape: right_shoulder, params: [0.4, 0.6]}
      # front-side suit: near, at D, far shifted by the factor 1.08 of a parallel wall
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
    operators: &operators {conjunction: min, disjunction: max, implication: min, aggregation: max}
    out_of_range: {action: clamp}
    rules:
      - {file: follow_right_shared.rules}
      - |
        # Something ahead but nothing near ahead-right (a wall met ahead would be seen there
        # too: at a gap g ahead, the front-right suit's nearest ray meets it at 1.08 g): what
        # blocks is ahead-left, and the way on is to the right, the boundary's side; with the
        # boundary far or lost, a convex corner has passed behind (an L bend of a corridor, a
        # door jamb): turn right, round it. Turning left here, as at a hit point, U-turned at
        # every such bend.
        if d3 is BLK and d1 is M and d2 is F then v is 0.05, dtheta is -0.3
        if d3 is BLK and d1 is F and d2 is F then v is 0.05, dtheta is -0.5
  follow_left:
    description: The mirror image of follow_right (the boundary on the left; d5, d4, d3).
    inputs: {d5: *side, d4: *front_side, d3: *front}
    outputs: {v: *v, dtheta: *dtheta}
    operators: *operators
    out_of_range: {action: clamp}
    rules:
      - {file: follow_left_shared.rules}
      - |
        if d3 is BLK and d5 is M and d4 is F then v is 0.05, dtheta is 0.3
        if d3 is BLK and d5 is F and d4 is F then v is 0.05, dtheta is 0.5
  # Acquisition (selector_bug.yaml chooses these from the hit point until the side suit first
  # sees the boundary within D + 0.2 m): as follow_*, except that with the boundary not yet
  # seen on the side, something ahead is the obstacle just met, to be turned away from.
  acquire_right:
    description: Put the obstacle met ahead on the right (follow_right until it is there).
    inputs: {d1: *side, d2: *front_side, d3: *front}
    outputs: {v: *v, dtheta: *dtheta}
    operators: *operators
    out_of_range: {action: clamp}
    rules:
      - {file: follow_right_shared.rules}
      - |
        if d3 is BLK and d1 is M and d2 is F then v is 0.05, dtheta is 0.6
        if d3 is BLK and d1 is F and d2 is F then v is 0.05, dtheta is 0.6
  acquire_left:
    description: The mirror image of acquire_right.
    inputs: {d5: *side, d4: *front_side, d3: *front}
    outputs: {v: *v, dtheta: *dtheta}
    operators: *operators
    out_of_range: {action: clamp}
    rules:
      - {file: follow_left_shared.rules}
      - |
        if d3 is BLK and d5 is M and d4 is F then v is 0.05, dtheta is -0.6
        if d3 is BLK and d5 is F and d4 is F then v is 0.05, dtheta is -0.6
# Turning round on the spot, 0.5 rad a step (a half turn in about 6 steps), to follow the same
# boundary the other way (selector_bug.yaml, when the robot is back at its hit point).
controllers:
  turn_left:
    kind: expression
    description: Turn left on the spot, 0.5 rad a step.
    inputs: {}
    outputs: {v: "0", dtheta: "0.5"}
  turn_right:
    kind: expression
    description: Turn right on the spot, 0.5 rad a step.
    inputs: {}
    outputs: {v: "0", dtheta: "-0.5"}
  # Something near on the side the follower does not read (selector_bug.yaml): turn on the
  # spot away from the nearest reading, which a turn on the spot cannot hit.
  evade:
    kind: expression
    description: Turn on the spot, 0.5 rad a step, away from the nearest reading.
    inputs: {readings: vector, sensor_angles: vector}
    terms:
      nearest_angle: "min_over(sensor_angles where readings <= min_over(readings))"
    outputs:
      v: "0.05 when abs(nearest_angle) > 0.8 else 0"   # creep on only with it well to the side
      dtheta: "-0.5 when nearest_angle > 0 else 0.5"

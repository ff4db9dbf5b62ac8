# yaml-language-server: $schema=../../schemas/ruleset.schema.json
# The baseline of Beom & Cho (1995), section IV-F: Borenstein & Koren's virtual force field,
# declared as an expression behaviour beside the navigator's two fuzzy behaviours, so a run
# swaps it for the navigator by name (`fuzzyengine run ... --controller force-field`).
# selector.yaml includes this file and adds the behaviour selector.
kind: ruleset
name: navigator-force-field
description: Virtual force field (Borenstein & Koren 1989) over the 18 range readings.
include: [avoidance.yaml, goal_seeking.yaml]
constants:
  # The two force constants (IV-F: "two force constants were well tuned"), tuned on
  # worlds/paper_training.yaml only and reused unchanged in new_environment.yaml and
  # local_minimum.yaml. Tuning: towards each of paper_training's four start points taken as a
  # goal (tolerance 0.2 m), 12 episodes of at most 1500 steps from random starts, i.e.
  #   fuzzyengine run rulesets/navigator/selector.yaml --world worlds/paper_training.yaml \
  #     --controller force-field --goal X,Y,0.2 --episodes 12 --random-starts --seed 7 \
  #     --max-steps 1500
  # over k_att in {0.1, 0.2, 0.35, 0.5, 0.75, 1, 1.5} x k_rep in {0.0005, 0.001, 0.002, 0.003,
  # 0.005, 0.01, 0.02}; criterion: no failed episode (collision or near collision), then the
  # most goals reached. Best: 19 of 48 reached, 0 failed, 29 stalled (a goal behind an
  # obstacle is a local minimum of the field), shared with (1, 0.005) and (1.5, 0.005);
  # neighbours reach 16-18. Only the ratio k_rep / k_att steers; k_att also caps the speed.
  k_att: 0.75     # attraction of the goal, m/s (the speed is the forward part of the resultant)
  k_rep: 0.003    # repulsion of one reading at 1 m, m^3/s (it falls as 1/delta^2)
controllers:
  force_field:
    kind: expression
    description: >
      Each reading delta_j inside the sensors' range pushes the robot away from its sensor's
      direction phi_j with k_rep / delta_j^2 (falling with distance); the goal pulls with k_att
      along the heading error psi. The resultant (F_x ahead, F_y to the left, robot frame) sets
      the heading change (turn towards it) and the speed (its forward part, within the top
      speed). Where the forces cancel the speed falls to 0: the local minimum of Fig. 17 (D).
    inputs: {readings: vector, sensor_angles: vector, psi: scalar, max_range: scalar,
             top_speed: scalar}
    terms:
      push: "k_rep / readings^2 when readings < max_range else 0"   # a max-range reading sees nothing
      F_x: "k_att * cos(psi) - sum(push * cos(sensor_angles))"
      F_y: "k_att * sin(psi) - sum(push * sin(sensor_angles))"
    outputs:
      v: "clip(F_x, 0, top_speed)"
      dtheta: "atan2(F_y, F_x)"      # the simulator clips it to the robot's +-90 degrees

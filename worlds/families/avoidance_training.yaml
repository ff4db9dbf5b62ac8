# yaml-language-server: $schema=../../schemas/world_family.schema.json
# Training worlds for the shipped navigator's avoidance behaviour (issue 13, item 3): the five
# kinds of the generalisation suite (generalisation.yaml) drawn from another seed, so that the
# suite's worlds stay ones the navigator has never seen. rulesets/navigator/navigator.yaml
# trains avoidance over these and the paper's training world (worlds/paper_training.yaml),
# moving to another world every 1,000 steps.
kind: world_family
name: avoidance_training
description: >-
  Clutter, corridors, U traps, rooms with doors and a trap in clutter for training avoidance,
  four of each, in the paper's 10 m x 10 m arena, for the paper's robot.
seed: 1301                     # not the suite's 13: other worlds of the same kinds
robot_world: ../robots/paper_robot.yaml
bounds: {x: [0, 10], y: [0, 10]}
# Training draws its own random starts (new_start); one start per world only has the
# generator check that the world is connected for the robot.
starts_per_world: 1
goal_tolerance: 0.2
retries: 20
kinds:
  clutter:
    worlds: 4
    count: [10, 16]            # denser than the suite (8-14): more to learn from per step
    radius: [0.15, 0.45]
    min_gap: 0.6
  corridor:
    worlds: 4
    # Wider than the suite's 0.8-1.2 m: a new start keeps the robot's rim 0.3 m from the
    # walls (learning.yaml's new_start), which needs 2 x (0.2 + 0.3) = 1.0 m and some room
    # to draw it in.
    width: [1.1, 1.5]
    turns: [2, 4]
    dead_ends: [0, 2]
    wall_thickness: 0.2
  trap:
    worlds: 4
    depth: [1.2, 2.0]
    width: [1.6, 2.4]
    opening_degrees: [-30, 30]
    wall_thickness: 0.2
  rooms:
    worlds: 4
    rooms: [2, 4]
    door_width: [0.7, 1.2]
    door_offset: [0.5, 3.0]
    wall_thickness: 0.2
  mixed:
    worlds: 4
    trap: {depth: [1.2, 1.8], width: [1.6, 2.2], opening_degrees: [-20, 20], wall_thickness: 0.2}
    clutter: {count: [5, 9], radius: [0.15, 0.4], min_gap: 0.6}

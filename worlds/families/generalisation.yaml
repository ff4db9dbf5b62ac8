# yaml-language-server: $schema=../../schemas/world_family.schema.json
# A generalisation suite (issue 13): procedurally generated worlds of five kinds for the paper's
# robot, none of them seen in training. `fuzzyengine suite` runs a controller over every world
# x start and reports, per kind, how often it reaches the goal collision-free, collides, stalls
# or times out, and how long its path is against the shortest collision-free one.
kind: world_family
name: generalisation
description: >-
  Clutter, corridors, U traps, rooms with doors and a trap in clutter, in the paper's 10 m x
  10 m arena, for the paper's robot (R = 0.20 m, 18 sensors, five suits).
seed: 13
# Decision: the robot comes from a world file by path, not by `include:`: an include would merge
# the robot world's keys (bounds, sensors...) into this document, and includes may not leave
# this file's folder, where the shared robot (worlds/robots/) is not.
robot_world: ../robots/paper_robot.yaml
bounds: {x: [0, 10], y: [0, 10]}
starts_per_world: 4            # 5 kinds x 10 worlds x 4 starts = 200 episodes
goal_tolerance: 0.2            # as every paper world's goal
retries: 20
kinds:
  clutter:
    worlds: 10
    count: [8, 14]
    radius: [0.15, 0.45]
    min_gap: 0.6               # 1.5 x 2R: every gap between discs lets the robot through
  corridor:
    worlds: 10
    width: [0.8, 1.2]          # 2R = 0.4 m; 0.8 m leaves the sensors (max range 1.6 m) both walls
    turns: [2, 4]
    dead_ends: [0, 2]
    wall_thickness: 0.2
  trap:
    worlds: 10
    depth: [1.2, 2.0]          # worlds/local_minimum.yaml: 1.6 m deep, 2.0 m wide, opening 0
    width: [1.6, 2.4]
    opening_degrees: [-30, 30]
    wall_thickness: 0.2
  rooms:
    worlds: 10
    rooms: [2, 4]
    door_width: [0.7, 1.2]
    door_offset: [0.5, 3.0]
    wall_thickness: 0.2
  mixed:
    worlds: 10
    trap: {depth: [1.2, 1.8], width: [1.6, 2.2], opening_degrees: [-20, 20], wall_thickness: 0.2}
    clutter: {count: [5, 9], radius: [0.15, 0.4], min_gap: 0.6}

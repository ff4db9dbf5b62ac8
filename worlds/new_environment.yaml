# yaml-language-server: $schema=../schemas/world.schema.json
# A second, different environment for the "new environment" tests of Beom & Cho (1995): the
# avoidance rules learned in paper_training.yaml run here unchanged (Fig. 12), and the combined
# navigator is compared with the force field from start S to goal G (Fig. 17). Its layout (the
# figures are lost) holds what Fig. 17 reports for the force field: a narrow gap between two
# blocks where a fixed-gain field steers into a corner (C), a concave alcove facing the goal
# direction where the forces cancel (D), and a goal close to obstacles.
kind: world
name: new_environment
description: >-
  An office-like layout with a doorway, a narrow gap, an alcove and a goal beside obstacles.
include: [robots/paper_robot.yaml]   # R = 0.20 m, 18 sensors, suits d1..d5 (eq. 2), dt = 0.25 s
obstacles:
  - {shape: rectangle, name: partition_south, min: [3.8, 0.0], max: [4.1, 3.4]}
  - {shape: rectangle, name: partition_north, min: [3.8, 4.4], max: [4.1, 7.0]}   # doorway y 3.4..4.4
  - {shape: circle, name: column_west, centre: [1.9, 5.4], radius: 0.6}
  - {shape: circle, name: column_south, centre: [6.2, 1.6], radius: 0.4}
  - {shape: rectangle, name: gap_west, min: [5.4, 3.0], max: [6.6, 3.8]}
  - {shape: rectangle, name: gap_east, min: [7.2, 3.0], max: [8.6, 3.8]}            # 0.6 m gap with gap_west
  # the alcove: a chevron open towards the west; the straight line from S to G runs into it
  - {shape: polygon, name: alcove, vertices: [[5.6, 5.2], [6.0, 4.8], [7.8, 6.6], [6.0, 8.4], [5.6, 8.0], [6.95, 6.6], [6.0, 5.65]]}
  - {shape: wall, name: shelf, points: [[8.0, 9.0], [8.0, 8.2], [9.3, 8.2]]}        # thin walls beside G
  - {shape: rotated_rectangle, name: desk, centre: [2.2, 8.6], size: [1.6, 0.6], angle_degrees: 15}
  - {shape: polygon, name: cabinet, vertices: [[9.0, 5.0], [10.0, 5.0], [10.0, 6.2], [9.3, 6.0]]}
starts:
  S: {x: 1.0, y: 1.0, heading_degrees: 45}
goals:
  # Decision: as in paper_goal_seeking.yaml, reached = the centre within R of G.
  G: {x: 8.7, y: 8.8, tolerance: 0.2, description: "in the corner of the shelf, beside obstacles"}

# yaml-language-server: $schema=../schemas/world.schema.json
# The avoidance-behaviour training environment of Beom & Cho (1995), section IV-A and Fig. 9:
# 10 m x 10 m with sixteen obstacles. The paper's figure is lost, so this layout is designed to
# hold the situations its trajectories show (model.md, "Robot, sensors, world"): corridors
# (obstacles 1-2 and 2-top wall), concave corners and pockets (3-4 with the top wall, the thin
# L wall 9, the wedge 15), pillars (circles 5, 6, 12, 16), slanted walls (7, 11), a convex
# polygon and a stub from a wall (8, 10, 14), and open space (the centre and the bottom right).
# Every passage is at least 0.8 m (4 R) wide. Used to learn the avoidance rule base (~35,000
# steps, restarts from the pose of t - 2 reversed; the starts below are for fresh trials).
kind: world
name: paper_training
description: >-
  The paper's training environment (redesigned: its figure is lost): sixteen obstacles in
  10 m x 10 m with corridors, corners, pillars and open space.
include: [robots/paper_robot.yaml]   # R = 0.20 m, 18 sensors, suits d1..d5 (eq. 2), dt = 0.25 s
obstacles:
  # --- top: two corridors and a pocket ---
  - {shape: rectangle, name: corridor_south, min: [1.0, 7.0], max: [5.5, 7.4]}       # 1
  - {shape: rectangle, name: corridor_north, min: [1.0, 8.3], max: [4.6, 8.7]}       # 2: 0.9 m corridor with 1
  - {shape: rectangle, name: pocket_floor, min: [6.8, 7.6], max: [9.0, 8.0]}         # 3
  - {shape: rectangle, name: pocket_side, min: [8.6, 8.0], max: [9.0, 10.0]}         # 4: pocket open to the west
  # --- middle ---
  - {shape: circle, name: pillar_west, centre: [2.0, 5.5], radius: 0.45}             # 5
  - {shape: circle, name: pillar_centre, centre: [4.3, 5.0], radius: 0.35}           # 6
  - {shape: rotated_rectangle, name: slant_north, centre: [6.5, 5.7], size: [2.0, 0.35], angle_degrees: 35}  # 7
  - {shape: polygon, name: east_block, vertices: [[8.3, 4.2], [9.6, 3.8], [9.4, 5.6]]}  # 8
  - {shape: wall, name: thin_corner, points: [[1.4, 3.0], [3.4, 3.0], [3.4, 4.3]]}   # 9: a thin L wall
  # --- bottom ---
  - {shape: rectangle, name: south_stub, min: [5.0, 0.0], max: [5.4, 1.8]}           # 10: a stub from the south wall
  - {shape: rotated_rectangle, name: slant_south, centre: [7.6, 2.3], size: [1.4, 0.4], angle_degrees: -20}  # 11
  - {shape: circle, name: pillar_south, centre: [2.2, 1.4], radius: 0.5}             # 12
  - {shape: polygon, name: boulder, vertices: [[4.0, 2.3], [4.8, 2.5], [5.0, 3.3], [4.4, 3.8], [3.9, 3.2]]}  # 13
  - {shape: rectangle, name: west_stub, min: [0.0, 6.0], max: [0.6, 6.5]}            # 14: a stub from the west wall
  - {shape: wall, name: wedge, points: [[8.2, 0.0], [9.2, 1.2]]}                     # 15: a narrowing wedge with the floor
  - {shape: circle, name: pillar_east, centre: [6.7, 3.9], radius: 0.3}              # 16
starts:
  open_centre: {x: 5.6, y: 4.4, heading_degrees: 90, description: open space between the pillars}
  south_west: {x: 1.0, y: 2.6, heading_degrees: 0, description: heading east under the thin L wall}
  corridor: {x: 1.6, y: 7.85, heading_degrees: 0, description: "inside the 0.9 m corridor"}
  north_east: {x: 7.5, y: 9.0, heading_degrees: 0, description: "inside the pocket, facing its side"}

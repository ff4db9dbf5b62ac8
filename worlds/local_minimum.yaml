# yaml-language-server: $schema=../schemas/world.schema.json
# A local-minimum world (Beom & Cho 1995, section IV-F, Figs. 16(c)-(d) and 17 "D"): a concave
# U-shaped trap stands between the start and the goal, its opening towards the start. A
# potential-field controller (Borenstein & Koren's virtual force field) drives into the U, where
# the goal's attraction and the walls' repulsion cancel and the robot stalls; the fuzzy
# navigator's behaviour selector must leave the U and go round it.
kind: world
name: local_minimum
description: >-
  A U-shaped trap (1.6 m deep, 2.0 m wide inside) on the straight line from start to goal,
  open towards the start.
include: [robots/paper_robot.yaml]   # R = 0.20 m, 18 sensors, suits d1..d5 (eq. 2), dt = 0.25 s
obstacles:
  - shape: polygon
    name: trap
    description: the U, open to the west; its inside is 4.4..6.0 m by 4.0..6.0 m
    vertices: [[4.4, 3.6], [6.4, 3.6], [6.4, 6.4], [4.4, 6.4], [4.4, 6.0], [6.0, 6.0], [6.0, 4.0], [4.4, 4.0]]
starts:
  S: {x: 1.5, y: 5.0, heading_degrees: 0, description: facing the trap's opening}
goals:
  G: {x: 8.5, y: 5.0, tolerance: 0.2, description: "straight ahead, behind the trap"}

# yaml-language-server: $schema=../../schemas/world.schema.json
# The robot, range sensors and sensor suits of Beom & Cho (1995), shared by every paper world
# (they `include:` this file and add their own obstacles, starts and goals). On its own it is a
# valid world too: an empty 10 m x 10 m arena. Every decision below cites the paper, as its
# model is restated in model.md ("Robot, sensors, world"; kept with the paper, not in this
# repository).
kind: world
name: paper_robot
description: >-
  The paper's disc robot (R = 0.20 m, 0.35 m/s) with 18 beam sensors and five sensor suits,
  in an empty 10 m x 10 m arena.
bounds: {x: [0, 10], y: [0, 10]}   # model.md: the world is 10 m x 10 m
robot:
  radius: 0.20                     # R (model.md; section IV-A)
  top_speed: 0.35                  # 35 cm/s (section IV-A)
  # Decision: the paper gives no time step; the reference build used 0.25 s. At top speed one
  # step moves 0.0875 m = 0.44 R, so the suits' readings change smoothly from step to step.
  # Collisions between steps are caught by the simulator's swept-disc test, not only by the
  # eq. 17 threshold.
  time_step: 0.25
  # The actions are (v, dtheta), dtheta an "incremental steering angle" (section III-A): the
  # heading turns by dtheta, then the robot moves v * dt along it. A step's swept disc is then
  # exactly a capsule, so the collision test is exact.
  kinematics: turn_then_move
  # Decision: Table I's F_2 = pi/2 keeps every learned dtheta centre within
  # +-(pi/2)/(K_m + 1) = +-81.8 degrees (eq. 26), so a 90 degree limit never clips a rule's
  # action; only exploration noise can be clipped (and the simulator reports it).
  max_turn_degrees: 90
  # v centres stay within g_1 +- F_1/(K_m + 1) = 0.20 +- 0.136 m/s > 0 (eq. 26): no reversing.
  reverse: false
sensors:
  count: 18
  spacing_degrees: 11.25           # phi_j = (j - 9.5) * 11.25 deg: sensor 1 at -95.625 (right)
  # Decision: beam width = the 11.25 degree spacing, so the 18 sectors tile the front fan
  # -101.25 .. +101.25 degrees without gaps or overlaps: anything in front is seen by one
  # sensor (two on a shared edge), the "ideal" sensor of section IV-A. A Polaroid beam (about
  # +-15 degrees) would let neighbouring sensors, and so neighbouring suits, see the same
  # obstacle.
  beam_width_degrees: 11.25
  # Decision: delta_min = 0.01 m = 0.05 R. It must be below 0.1 R: the avoidance failure test
  # (eq. 17) fires when min d_i < R (1 + 0.1), i.e. when a reading drops below 0.02 m.
  min_range: 0.01
  max_range: 1.6                   # delta_max = 8 R (section IV-A)
  # No noise: the paper's simulated sensors are ideal (section II, "in the simulation study").
sensor_groups:
  # Eq. (2): five suits of 3, 4, 4, 4, 3 neighbouring sensors; d_i = R + min delta_j over the
  # suit, in direction phi_i = (pi/4)(i - 3) (eq. 3). Sensor 1 is the rightmost (-95.6 deg), so
  # d1 looks right (phi_1 = -90 deg) and d5 left (+90 deg).
  d1: {sensors: [1, 2, 3], description: "right (phi_1 = -90 deg)"}
  d2: {sensors: [4, 5, 6, 7], description: "front right (phi_2 = -45 deg)"}
  d3: {sensors: [8, 9, 10, 11], description: "front (phi_3 = 0)"}
  d4: {sensors: [12, 13, 14, 15], description: "front left (phi_4 = +45 deg)"}
  d5: {sensors: [16, 17, 18], description: "left (phi_5 = +90 deg)"}

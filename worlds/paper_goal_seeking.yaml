# yaml-language-server: $schema=../schemas/world.schema.json
# The goal-seeking training of Beom & Cho (1995), section IV-E and Figs. 13-14: eight start
# poses, each with its own heading, and the goal G = (36R, 4R) = (7.2, 0.8) m; ten trials per
# start, a trial ending at the goal. The goal-seeking behaviour is designed "irrespective of
# obstacle location" (section I), so this world is the empty 10 m x 10 m arena: only its sides
# are walls. Two starts are the paper's, (4R, 36R, 180 deg) and (20R, 20R, 135 deg); the other
# six (Fig. 13 is lost) are spread over the arena so that the eight headings are the eight
# multiples of 45 degrees and the goal starts ahead, behind and on both sides of the robot,
# 2.3 to 9.1 m away.
kind: world
name: paper_goal_seeking
description: >-
  The empty arena of the goal-seeking training: goal (7.2, 0.8) m and eight start poses.
include: [robots/paper_robot.yaml]   # R = 0.20 m, 18 sensors, suits d1..d5 (eq. 2), dt = 0.25 s
starts:
  # psi: the goal's bearing from the heading at the start (positive = to the left)
  s1: {x: 0.8, y: 7.2, heading_degrees: 180, description: "(4R, 36R, 180 deg), the paper's Fig. 14(a); psi = +135 deg"}
  s2: {x: 4.0, y: 4.0, heading_degrees: 135, description: "(20R, 20R, 135 deg), the paper's Fig. 14(b); psi = 180 deg"}
  s3: {x: 1.0, y: 1.0, heading_degrees: 270, description: "goal to the left, psi = +88 deg"}
  s4: {x: 4.0, y: 9.0, heading_degrees: 45, description: "goal behind on the right, psi = -114 deg"}
  s5: {x: 9.0, y: 9.0, heading_degrees: 90, description: "goal behind, psi = +168 deg"}
  s6: {x: 9.0, y: 4.5, heading_degrees: 225, description: "goal ahead on the left, psi = +19 deg"}
  s7: {x: 6.0, y: 6.0, heading_degrees: 0, description: "goal to the right, psi = -77 deg"}
  s8: {x: 5.6, y: 2.4, heading_degrees: 315, description: "goal straight ahead, psi = 0"}
goals:
  # Decision: the paper says only "arrives at the goal position"; reached = the robot's centre
  # within R of G (the robot's body covers the goal point).
  G: {x: 7.2, y: 0.8, tolerance: 0.2, description: "(36R, 4R)"}

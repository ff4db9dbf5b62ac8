# yaml-language-server: $schema=../../schemas/ruleset.schema.json
# Beyond the paper (issue 13): the behaviour selector of selector.yaml (eqs. 27-29, Gamma
# floored) with a Bug-family boundary-following mode (Lumelsky & Stepanov 1987; the leaving
# test of "tangent bug"/DistBug: leave when the way to the goal is seen to be free and the robot
# is nearer the goal than where it met the obstacle). Every name not redefined here, and every
# constant's derivation, is selector.yaml's.
# Why: eq. 29's one-step prediction cannot see a trap or a wall with a door in it; the
# blocked-way memory of selector.yaml (hold avoidance while the way is blocked, for at most
# max_latch steps) leaves the choice of path to the learned avoider, which circled inside the
# local-minimum world's U for 2,000 steps (seed 1) and reached the goal in none of the
# generalisation suite's 12 rooms episodes (20 worlds x 3 starts then). A boundary follower
# with a hit-point memory always makes progress round an obstacle and cannot re-enter the U it
# has left (it leaves only nearer the goal than it met the obstacle); where it comes back to
# the hit point without leaving (Bug1's test), it turns round and goes the other way.
kind: ruleset
name: navigator-bug
description: >-
  The navigator's selector (eqs. 27-29) with a Bug-family boundary-following mode: follow
  the boundary met on the way to the goal until the way is free and the goal nearer than at
  the hit point.
include: [selector.yaml, boundary_following.yaml]
constants:
  # The blocked-way memory of selector.yaml is off (held is never 1): the boundary-following
  # mode below replaces it; eq. 29 (Gamma floored) still chooses between avoidance and goal
  # seeking outside that mode, for obstacles off the straight line to the goal.
  max_latch: 0
  # hit: the way to the goal is blocked by an obstacle point within D_hit of the robot's
  # centre along the straight line to the goal (and within `clearance` of it, selector.yaml).
  # D_hit = 0.8 m = 4R: the follower's front suit starts turning at 0.9 m (boundary_following.yaml),
  # so the follower takes over before its own turn would have begun.
  D_hit: 0.8
  # or: avoidance has acted for hit_latch steps in a row (state `avoided`: chosen by eq. 29
  # outside the following mode) with the way to the goal blocked (selector.yaml's `blocked`). Why: a learned avoider that turns away before
  # the obstacle comes within D_hit slides along a wall at about 1 m and never makes a hit;
  # seed 2 did so at the long walls of the family's rooms and corridors (181 of 200 reached;
  # rooms 30 of 40). With this test: 196 (rooms 40); seed 1 the same 195. hit_latch = 20 steps
  # (5 s, about 1 m at avoidance's speeds): a short swerve stays eq. 29's; a slide along a
  # wall becomes a hit. Counted from the step avoidance takes over, not from when eq. 29 first
  # preferred it (selector.yaml's latch): counted that way, a leave was followed by a hit at the
  # next step, and at a corridor's mouth the robot left, hit and turned back (seed 4, the
  # family's corridor 8: 4 of 4 starts timed out; counted from the takeover, 40 of 40 corridor
  # episodes reached).
  hit_latch: 20
  # leave (DistBug's test, Kamon & Rivlin 1997): the free way F towards the goal would bring the
  # robot nearer the goal than the nearest it has been since the hit point by leave_margin:
  # z - F < z_min - leave_margin. F = the distance along the straight line to the goal to the
  # nearest obstacle point within `clearance` of it (the sensors' reach R + max_range = 1.8 m
  # when none), less D_follow, where goal seeking would hand back to the follower.
  # leave_margin = 2R = 0.4 m (DistBug's "step": at least the follow distance, or the follower
  # would leave the back wall of a U it is following, where z - F = z_min - D_follow).
  leave_margin: 0.4
  D_follow: 0.4     # m, the follow distance D of boundary_following.yaml
  # and F itself beyond D_hit + 0.2 m: a leave that a hit would undo at the next step would
  # re-choose the side at every step
  F_leave: 1.0
  # a reading at least open_range counts as a free way when choosing the side (below)
  open_range: 1.6
  # goal in reach (term go_goal): the goal within the sensors' reach (R + max_range = 1.8 m),
  # within 45 degrees of the heading, and no obstacle point nearer than the goal within
  # goal_clearance of the straight line to it; goal_clearance = R + 0.1 m, the swept disc and
  # half a radius to spare (selector.yaml's clearance, 2R, is the margin for deciding that the
  # way is blocked further off).
  goal_clearance: 0.3
selector:
  state:
    # following: 1 while the boundary-following mode is on
    following: {initial: 0.0, update: follow}
    # the nearest the goal has been since the boundary was met (DistBug's d_min)
    z_min: {initial: 0.0, update: "z when hit > 0 else min(z_min, z)"}
    # the side the boundary is kept on: +1 right (go round to the left), -1 left
    side: {initial: 1.0, update: side_now}
    # 1 once the boundary has been seen on the side since the hit point (acquired_now)
    acquired: {initial: 0.0, update: acquired_now}
    # Dead reckoning in a frame of the robot's own (the selector reads no coordinates): the
    # heading is the sum of the turns so far (turn_then_move applies dtheta whole, and no
    # behaviour here asks for more than the robot's 90 degrees); terms x, y below.
    heading: {initial: 0.0, update: "heading + dtheta"}
    # the hit point, the heading there, and the steps since (all reset where a loop is found)
    hit_x: {initial: 0.0, update: "x when hit > 0 or looping > 0 else hit_x"}
    hit_y: {initial: 0.0, update: "y when hit > 0 or looping > 0 else hit_y"}
    hit_heading: {initial: 0.0, update: "heading when hit > 0 or looping > 0 else hit_heading"}
    followed: {initial: 0.0, update: "0 when hit > 0 or looping > 0 else followed + 1"}
    # where (and heading which way) the boundary was first seen on the side since the hit
    # point: the start of the lap that the loop test (looping) closes
    lap_x: {initial: 0.0, update: "x when acquired_now > 0 and acquired < 1 else lap_x"}
    lap_y: {initial: 0.0, update: "y when acquired_now > 0 and acquired < 1 else lap_y"}
    lap_heading:
      initial: 0.0
      update: "heading when acquired_now > 0 and acquired < 1 else lap_heading"
    # 1 while turning round on the spot after a loop (turning_now)
    turning: {initial: 0.0, update: turning_now}
    # steps in a row that avoidance acted (chosen outside the following mode)
    avoided: {initial: 0.0, update: "avoided + 1 when follow < 1 and avoid > 0 else 0"}
  terms:
    # an obstacle point on the straight line to the goal within D_hit (along_goal, across_goal
    # of selector.yaml); the goal must lie in the sensors' fan for the line to be seen
    on_line: >-
      1 when any(readings < max_range and along_goal > 0 and along_goal < min(z, D_hit)
                 and across_goal < clearance)
      else 0
    # whether the goal lies in the sensors' fan
    in_fan: "1 when abs(psi) <= max_over(sensor_angles) else 0"
    # Goal in reach (constants above): nothing to go round, drive at it. Without it, a goal at
    # the end of a dead-end pocket 0.8-1.2 m wide was never reached: the pocket's walls lie
    # within selector.yaml's clearance (2R) of the line to the goal, so the way looked blocked,
    # the robot hit, followed the wall out of the pocket and round the corridor for 2,000 steps
    # (the family's corridors 0, 5 and 6: all 12 starts timed out on seed 1 with avoidance
    # trained over the generated worlds; corridor 0's 4 on seed 4). With it, the family's 40
    # corridor episodes: seed 1 28 -> 36 reached, seed 4 37 -> 40; with the lap point of the
    # loop test below as well, 40 on both.
    go_goal: >-
      1 when in_fan > 0 and abs(psi) < 0.7854 and z < max_range + robot_radius
             and not any(readings < max_range and along_goal > 0 and along_goal < z
                         and across_goal < goal_clearance)
      else 0
    hit: >-
      1 when following < 1 and go_goal < 1
             and (on_line > 0 or (blocked > 0 and avoided >= hit_latch))
      else 0
    # DistBug's leaving test (constants above); in_fan (above) since nothing can be seen free
    # with the goal outside the sensors' fan
    F_seen: >-
      min(min_over(along_goal where readings < max_range and along_goal > 0
                   and across_goal < clearance),
          max_range + robot_radius)
    # and not in the first 8 steps (2 s) after the hit: a hit by hit_latch, with the blocking
    # point beyond F_leave, met the leaving test at once, and the robot changed mode at every
    # step in a corridor's corner (seed 2, the family's corridor 6: 3 of 4 starts timed out)
    leave: >-
      1 when following > 0
             and (go_goal > 0 or (followed >= 8 and in_fan > 0 and F_seen > F_leave
                                  and z - (F_seen - D_follow) < z_min - leave_margin))
      else 0
    follow: "1 when hit > 0 or (following > 0 and leave < 1) else 0"
    # the side (decided at the hit point, as tangent bug turns towards the nearer end of the
    # blocking boundary): the free ray (reading >= open_range) nearest the goal's bearing on
    # either side; go round on the side whose free ray is nearer the goal, left on a tie or if
    # none is free
    free_left: min_over(sensor_angles - psi where readings >= open_range and sensor_angles > psi)
    free_right: min_over(psi - sensor_angles where readings >= open_range and sensor_angles < psi)
    # the robot's position from the goal, in the dead-reckoned frame: the goal lies at
    # heading + psi, z away
    x: "-z * cos(heading + psi)"
    y: "-z * sin(heading + psi)"
    # A loop (Bug1's test): back within D of the lap's start (lap_x, lap_y: where the boundary
    # was first seen on the side after the hit) after 40 steps, heading the same way (within
    # 60 degrees; a pass back down a corridor 0.8 m wide comes within D of it the other way).
    # The leaving test never held on the way round, so go round the other way: flip the side,
    # and turn round on the spot until the new side suit sees the boundary within 0.6 m, or
    # half a turn. Seed 1 (its behaviours learned before this test), the family's clutter: 36
    # of 40 reached, the rest circling two pillars for 2,000 steps; with it 40 (trap 39 -> 40).
    # Why the lap's start, not the hit point: a hit by on_line is up to D_hit = 0.8 m off the
    # boundary, which the follower then keeps at D = 0.4 m, so the laps never came back within
    # D of it: seed 4 (avoidance trained over the generated worlds) circled the new
    # environment's chevron for 2,000 steps; from the lap's start it reached the goal in 763.
    looping: >-
      1 when following > 0 and followed > 40 and acquired > 0
             and sqrt((x - lap_x)^2 + (y - lap_y)^2) < 0.4 and cos(heading - lap_heading) > 0.5
      else 0
    # A hit within D of the last hit point, heading the same way: this boundary was gone round
    # on that side before without reaching the goal, so take the other side. Seed 4, in
    # worlds/new_environment.yaml: it left the chevron near the goal, met the L-shaped wall
    # round it, and went back round the chevron on the same side for 2,000 steps; with this
    # test it reached the goal in 761.
    repeat_hit: >-
      1 when hit > 0 and sqrt((x - hit_x)^2 + (y - hit_y)^2) < D_follow
             and cos(heading - hit_heading) > 0.5
      else 0
    side_now: >-
      (-side when repeat_hit > 0 else (1 when free_left <= free_right else -1)) when hit > 0
      else (-side when looping > 0 else side)
    # Acquisition (boundary_following.yaml's acquire_*): from the hit point until the side suit
    # first sees the boundary within D + 0.2 m = 0.6 m (the follower's F term), something ahead
    # is the obstacle just met and is turned away from; afterwards it is a boundary going on
    # round a convex corner, turned towards. One rule base for both turned every corridor's L
    # bend into a U-turn (seed 1, the family's 40 corridor episodes: 1 reached); one that
    # always turned towards spun on the spot at the hit point (rooms: 0 of 40).
    # side_gap: R + the nearest reading of the side suit (d1: sensors beyond -67.5 deg, d5:
    # beyond +67.5 deg), as the follower reads it.
    side_gap: >-
      min_over(readings where sensor_angles < -1.1781) + robot_radius when side_now > 0
      else min_over(readings where sensor_angles > 1.1781) + robot_radius
    # opposite_gap: R + the nearest reading on the side away from the boundary (beyond the
    # front suit's 22.5 deg), which the follower does not read. Within 0.33 m (a gap of 0.13 m)
    # the robot turns away from it on the spot (boundary_following.yaml's evade) until it is
    # clear: seed 1, a pillar beside the wall followed in the family's mixed kind, was hit
    # while the follower sped up with its front clear. The learned avoidance in evade's place
    # drove on between two pillars on seed 0 (3 of the clutter's 40 episodes collided). Not
    # more than 0.33: in a corridor 0.8 m wide, following at D = 0.4 m leaves 0.4 m to the
    # other wall.
    opposite_gap: >-
      min_over(readings where sensor_angles > 0.3927) + robot_radius when side_now > 0
      else min_over(readings where sensor_angles < -0.3927) + robot_radius
    # Acquiring with nothing within 0.9 m (the front suit's CLR): goal seeking, towards the
    # obstacle met on the way. A hit by hit_latch can come at up to 1.8 m, where acquire_*'s
    # gentle circle towards its side (radius 0.37 m) never reached it: seed 1 circled in the
    # open beside the family's trap 0 for 2,000 steps.
    nearest: "min_over(readings) + robot_radius"
    acquired_now: "1 when (acquired > 0 and hit < 1 and looping < 1) or side_gap < 0.6 else 0"
    turning_now: >-
      1 when looping > 0 or (turning > 0 and follow > 0 and acquired_now < 1
                             and cos(heading - hit_heading) > -0.9)
      else 0
  choose:
    - {behaviour: goal_seeking, when: "go_goal > 0"}
    - {behaviour: evade, when: "follow > 0 and opposite_gap < 0.33"}
    - {behaviour: turn_left, when: "turning_now > 0 and side_now < 0"}
    - {behaviour: turn_right, when: "turning_now > 0"}
    - behaviour: acquire_right
      when: "follow > 0 and side_now > 0 and acquired_now < 1 and nearest < 0.9"
    - {behaviour: acquire_left, when: "follow > 0 and acquired_now < 1 and nearest < 0.9"}
    - {behaviour: goal_seeking, when: "follow > 0 and acquired_now < 1"}
    - {behaviour: follow_right, when: "follow > 0 and side_now > 0"}   # go round to the left
    - {behaviour: follow_left, when: "follow > 0"}                     # go round to the right
    - {behaviour: avoidance, when: "avoid > 0"}   # eq. 29 outside the mode (selector.yaml)
    - {behaviour: goal_seeking}

# yaml-language-server: $schema=../../schemas/ruleset.schema.json
# The navigator of Beom & Cho (1995) with its behaviour selector (section III-F, eqs. 27-29):
# the avoidance and goal-seeking behaviours, the force-field baseline (force_field.yaml), and the
# selector that picks a behaviour at each step. Run it with
#   fuzzyengine run rulesets/navigator/selector.yaml --world worlds/local_minimum.yaml
# (--controller navigator, the default; or --controller force-field).
# The paper's constants do not work (model.md, "Scale trap"); selector_paper.yaml keeps them so
# the failure can be measured. The constants below are derived in the comments; beyond the
# paper, Gamma is floored, obstacles beyond the goal are ignored, and a memory keeps avoidance
# chosen while the way to the goal is blocked (constants Gamma_min, clearance, max_latch).
# The trained navigator: train both behaviours with the goal-seeking steering fix, then run
#   fuzzyengine train rulesets/navigator/variant_fine_steering.yaml --seed S --out runs/nav
#   fuzzyengine run runs/nav/learned.yaml --world worlds/local_minimum.yaml --json
# (with Table I's F_2 = pi/2 the learned goal seeking turns one way at every psi and circles;
# measured over seeds 0-4 in benchmarks/bench_navigator_training.py).
kind: ruleset
name: navigator
description: Sensor-based navigation with fuzzy logic and reinforcement learning (Beom & Cho 1995).
include: [avoidance.yaml, goal_seeking.yaml, force_field.yaml]
constants:
  # Units (decision): the potentials are measured in time units u = one 0.25 s control step, so
  # speeds are in m/u and a_max in m/u^2. Table I's a_max = 0.01 (its unit garbled, "m^2/sec")
  # read as m/s^2 makes the denominator of eq. 27, 2 a_max (e_j - R) - v^2 cos^2 phi_j, negative
  # for every sensor ahead at every range at cruise speed (2 * 0.01 * 1.6 = 0.032 < 0.2^2 =
  # 0.04): the marginal avoidance time is negative and E_rep flips sign. Read as 0.01 m/u^2
  # (0.16 m/s^2), a robot at 0.2 m/s = 0.05 m/u needs v^2 / (2 a_max) = 0.125 m to stop, and the
  # denominator is positive beyond that: E_rep grows as an obstacle nears, as the text says.
  time_unit: 0.25   # s per time unit u (the worlds' control step)
  a_max: 0.01       # m/u^2, Table I (eqs. 27, 28)
  # Eq. 27's denominator floored: below the stopping distance the marginal avoidance time is
  # negative ("cannot avoid"); flooring 2 a_max delta - (v cos phi)^2 at D_min makes E_rep
  # largest there instead of flipping sign. D_min = 2 a_max * 0.025 m: a reading 2.5 cm beyond
  # the stopping distance already counts as the worst case.
  D_min: 0.0005     # m^2/u^2 (eq. 27)
  # K_r (eq. 27): E_rep = K_r / (marginal avoidance time in u), and E_att (eq. 28) changes by
  # O(1) u per step: slowing or turning away costs time to the goal (cruising on at 0.3 m/s
  # towards a goal 5 m ahead: -0.33 u; slowing to 0.1 m/s and turning 0.8 rad: +4.5 u). K_r
  # sets where an obstacle ahead outweighs that cost: with K_r = 20 u^2 a wall across the four
  # front sensors makes the selector (at Gamma = 1/2) prefer that avoiding action from 0.86 m
  # (4.3 R, half the sensors' range) in, and cruising beyond (tests/test_selector.py). With
  # hand-made behaviours from 24 random starts in the new environment, K_r = 5 and 10 collide
  # (8 and 5 episodes); 20 and 40 do not.
  K_r: 20.0         # u^2 (eq. 27)
  # chi (eq. 29): Gamma' = 1/(1 + exp(-chi Pi)). With equal changes, Pi = (2 Gamma - 1) f(c) and
  # the map Gamma -> Gamma' has slope chi f(c) / 2 at 1/2: bistable (two stable Gammas, the
  # paper's "stickiness") only when chi f(c) > 2. chi = 3 is just past that for the f(c) of a
  # robot cruising to its goal (c = -0.33, f = 0.85: stable Gammas 0.87 and 0.13): a latched
  # behaviour gives way once the other's change is lower by a few units
  # (0.5 |c_g - c_a| > |logit Gamma| ~ 2), not never. With hand-made behaviours chi = 1 to 10
  # reach the goal in the new environment; 30 latches and stalls. Table I's 0.0003 keeps
  # Gamma within 0.5 +- 0.0003 when the changes are equal: no memory at all.
  chi: 3.0          # (eq. 29)
  # Gamma's floor (decide; eq. 29): the recursion saturates, Gamma reached 1e-300 within ten
  # steps of avoidance, and then Pi = -(1 - Gamma) f(c_g) < 0 whatever the changes are: the
  # choice latched for ever (the learned navigator circled the arena for 2,000 steps). Keeping
  # Gamma in [0.1, 0.9] bounds the memory: a latched behaviour gives way once the other's
  # change is lower by 2 ln 9 = 4.4 units (at z = 5 m and cruise speed, the E_att between
  # heading at the goal and 75 degrees off it), which eq. 29 alone never allows after a long
  # latch. The stable Gammas of the chi comment (0.87, 0.13) lie inside the floor.
  Gamma_min: 0.1
  # The blocked-way memory (decide; beyond the paper: leave when the way to the goal is seen
  # to be free, rather than by Lumelsky & Stepanov's Bug2 hit-point test): the one-step
  # prediction of eqs. 27-29 cannot see a trap, so out of a U the goal-seeking action always
  # looks better (E_att falls, E_rep is 0 behind the robot) and the navigator re-entered the
  # U at once. Once avoidance is chosen it stays chosen while an obstacle is in range and the
  # way to the goal is blocked - an obstacle point within `clearance` of the straight line to
  # the goal and nearer than the goal, or the goal outside the sensors' fan (nothing can be
  # seen to be free there) - for at most `max_latch` steps. clearance: 2R = 0.4 m, the robot's
  # radius and as much again (the swept disc touches points within R). max_latch: 120 steps =
  # 30 s = 9 m at 0.3 m/s, about the path round the local-minimum world's U (9.6 m outside) -
  # a bound so that an avoider that circles or loses the wall gives goal seeking a chance
  # again.
  # It replaced a Bug2 hit-point memory (hold until 0.3 m nearer the goal than where avoidance
  # began), which kept avoidance chosen for 120 steps beside the new environment's shelf,
  # where something is always in range. Measured with learned behaviours
  # (variant_fine_steering.yaml, seeds 0-4, numpy 1.26; benchmarks/bench_navigator_training.py
  # --only navigator): in local_minimum.yaml both memories reach the goal on every seed with no
  # collision, eq. 29 alone (Gamma floored) on 4 of 5 (seed 2 loops at the U's mouth). In
  # new_environment.yaml the hit-point memory reached it on no seed (seed 2: 35 collisions),
  # this one on 1 of 5 (seed 4) with no collision on any seed, eq. 29 alone on 2 of 5 (seeds
  # 1, 4): the issue's "every seed" is not met. Seeds 0-2 reach the strip west of the shelf
  # and turn back there: the shelf's tip (8.0, 9.0) lies on the straight line to the goal,
  # and neither behaviour's one-step choice climbs the 0.4 m north needed to pass it.
  clearance: 0.4    # m (2R)
  max_latch: 120    # steps
selector:
  name: navigator
  description: >
    The bistable switch of eq. 29 over the changes of E = E_rep + E_att (eqs. 27, 28) that the
    avoidance and goal-seeking actions would cause over one step.
  inputs: {readings: vector, sensor_angles: vector, psi: scalar, z: scalar, time_step: scalar,
           robot_radius: scalar, max_range: scalar}
  candidates: {c_a: avoidance, c_g: goal_seeking}   # c_a = (Delta E)_avoidance, c_g = (Delta E)_goal
  potential:
    variables:
      gap: readings                  # e_j - R = delta_j, m (eq. 27)
      bearing: sensor_angles         # phi_j, rad from the heading
      # an obstacle counts when in range and nearer than the goal (decide, eq. 27): one beyond
      # the goal is not on the way to it, and a goal 0.6 m from a wall (the new environment's
      # shelf) could otherwise never be approached (at z = 5 m a wall 0.7 m ahead outweighs E_att).
      seen: "1 when readings < max_range and readings + robot_radius < z else 0"
      speed: last_v * time_unit      # v, m/u: the speed of the action last applied
      heading_error: psi             # psi (eq. 28)
      distance: z                    # ||X - X_g||, m (eq. 28)
    prediction:
      # One step of the robot's kinematics under a candidate (v, dtheta): turn by dtheta, then
      # move v * time_step along the new heading. Each reading is an obstacle point at e_j from
      # the centre in direction phi_j (eq. 1); the goal is a point at z in direction psi.
      step: v * time_step
      ray: readings + robot_radius
      turned: sensor_angles - dtheta
      gap: sqrt(ray^2 - 2 * ray * step * cos(turned) + step^2) - robot_radius
      bearing: atan2(ray * sin(turned), ray * cos(turned) - step)
      seen: seen
      speed: v * time_unit
      goal_turned: psi - dtheta
      distance: sqrt(z^2 - 2 * z * step * cos(goal_turned) + step^2)
      heading_error: atan2(z * sin(goal_turned), z * cos(goal_turned) - step)
    terms:
      along: speed * cos(bearing)    # v cos phi_j, the speed towards obstacle point j
      # Eq. 27 over the forward sensors with an obstacle in range, denominator floored.
      E_rep: >-
        sum(K_r * a_max * along / max(2 * a_max * gap - along^2, D_min)
            where seen > 0 and along > 0)
      toward: speed * cos(heading_error)
      E_att: (sqrt(2 * toward^2 + 4 * a_max * distance) - toward) / a_max   # eq. 28
    value: E_rep + E_att
  state:
    # eq. 29's recursion, Gamma kept in [Gamma_min, 1 - Gamma_min] (the floor above)
    Gamma: {initial: 0.5, update: "clip(1 / (1 + exp(-chi * Pi)), Gamma_min, 1 - Gamma_min)"}
    last_v: {initial: 0.0, update: v}                           # the chosen action's speed
    # The blocked-way memory (constants above): whether avoidance was chosen at the last step,
    # and for how many steps in a row it has been chosen.
    was_avoiding: {initial: 0.0, update: avoid}
    latch: {initial: 0.0, update: "latch + 1 when avoid > 0 else 0"}
  terms:
    Pi: Gamma * exp(0.5 * c_a) - (1 - Gamma) * exp(0.5 * c_g)   # eq. 29, f(x) = e^(0.5 x)
    # decide (which sensors count): with no obstacle in range and nearer than the goal (as
    # `seen` above) there is nothing to avoid, and goal seeking is chosen whatever eq. 29 says
    # (a learned avoider circles in open space, and eq. 28 alone sometimes prefers its turn:
    # E_att depends on the heading).
    near: "1 when min_over(readings) < min(max_range, z - robot_radius) else 0"
    # each reading's obstacle point along and across the straight line to the goal (eq. 1)
    along_goal: (readings + robot_radius) * cos(sensor_angles - psi)
    across_goal: abs((readings + robot_radius) * sin(sensor_angles - psi))
    blocked: >-
      1 when abs(psi) > max_over(sensor_angles)
        or any(readings < max_range and along_goal > 0 and along_goal < z
               and across_goal < clearance)
      else 0
    # the blocked-way memory: avoidance stays chosen while the way is blocked, up to the bound
    held: "1 when near > 0 and was_avoiding > 0 and blocked > 0 and latch < max_latch else 0"
    avoid: "1 when near > 0 and (Pi < 0 or held > 0) else 0"
  choose:
    - {candidate: c_a, when: "avoid > 0"}   # Pi < 0 selects avoidance (III-F), or held
    - {candidate: c_g}                      # otherwise goal seeking

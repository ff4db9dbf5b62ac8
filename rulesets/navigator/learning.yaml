# yaml-language-server: $schema=../../schemas/ruleset.schema.json
# How the navigator of Beom & Cho (1995) learns (section III-E) and trains (sections IV-C..E).
# Included by ruleset.yaml; every choice the paper leaves open is marked "decide" in the
# restatement of its model the project was built from (model.md, kept with the paper, not in
# this repository) and declared here with the equation it concerns. Train with
#   fuzzyengine train rulesets/navigator --out runs/navigator
# Variants without editing code: ablation_*.yaml beside this file (no seeds, frozen seeds, no
# exploration, no learning, a finer goal-seeking steering range).
kind: ruleset
name: navigator-learning
description: Table I, eqs. 14-26 and the training protocols of sections IV-C..E.
include: [avoidance.yaml, goal_seeking.yaml]   # the behaviours that learn (valid on its own, too)
constants:
  R: 0.20          # m, the robot's radius (section IV-A; worlds/robots/paper_robot.yaml)
  epsilon: 0.1     # eq. 17's safety factor

learning:
  description: >-
    Actor-critic with traces (Barto, Sutton & Anderson 1983) moving each rule's output centre
    (eq. 26); Table I's parameters for both behaviours, plus Gaussian exploration noise, the one
    addition to the paper.
  behaviours:
    avoidance:
      actor: {mapping: centres, zero_weights: offset}   # eq. 26; all omega = 0 gives f = g
      critic: {prediction: bipolar_sigmoid, xi: 1.5}    # eq. 22, xi of Table I
      parameters: {alpha: 0.8, beta: 0.8, gamma: 0.95, rho: 0.85, lambda: 0.5}   # Table I
      # IV-C: "the initial weights of the ACE are set to small nonzero values" (decide: uniform
      # in +-0.01 from the run's seed); actor weights omega and every trace start at 0.
      initial: {critic: {low: -0.01, high: 0.01}}
      td:
        # Eq. 21 at a failure that ends a trial: p(t) = 0, as Barto et al. (a failure has no
        # future); p(t-1) as predicted at t-1 (eq. 21 literally).
        failure_prediction: zero
        previous_prediction: as_predicted
      # The round-off trap (model.md): the centroid of symmetric output sets comes out ~1e-17,
      # not 0, and eq. 26 is scale-invariant (f depends on omega / max|omega| only), so that
      # round-off alone would grow full-size steering centres. Noise-free actions within 1e-9
      # of 0 count as exactly 0 (a real action is never that small: 1e-9 rad, 1e-9 m/s).
      zero_tolerance: 1.0e-9
      # The 27 expert rules (Fig. 9c; avoidance.yaml, tag 'seed', enabled: true/false there or
      # in ablation_no_seeds.yaml). decide: 'initial' - their centres are where eq. 26 starts
      # ("roughly determined ... and then they can be tuned", IV-D), so eq. 26 moves them by
      # up to F/(K + 1) about the expert's value. ablation_frozen_seeds.yaml declares 'frozen'.
      seeds: {seed: initial}
      outputs:
        v:
          F: 0.15      # F_1 = 15 cm/s (Table I; F is per action, model.md)
          K: 0.1       # K_m (Table I)
          g: 0.20      # g_1 = 20 cm/s: centres in 0.20 +- 0.136 m/s
          # The one addition to the paper: Gaussian noise on the applied action (Barto's ASE
          # explores with noise; without it, with g_2 = 0, dtheta stays 0, e_2 = 0 by eq. 25 and
          # steering never learns). sigma_v = 0.02 m/s (decide; a quick independent build).
          exploration: {noise: gaussian, sigma: 0.02}
          # Eq. 17: r = -1.0 when min(d1..d5) < R (1 + epsilon) ("-1, 0" in the text is -1.0).
          reinforcement: "-1.0 when min(d1, d2, d3, d4, d5) < R * (1 + epsilon) else 0"
        dtheta:
          F: 1.5707963267948966   # F_2 = pi/2 rad (Table I): centres in +-1.428 rad
          K: 0.1
          g: 0.0                  # g_2 = 0
          exploration: {noise: gaussian, sigma: 0.3}   # sigma_theta = 0.3 rad/step (decide)
          reinforcement: "-1.0 when min(d1, d2, d3, d4, d5) < R * (1 + epsilon) else 0"   # eq. 17
      failures:
        # Eq. 17's failure detector ends the trial (IV-D: "a trial ... until a collision"); a
        # collision found by the simulator's swept-disc test between steps ends it too.
        near_collision: "min(d1, d2, d3, d4, d5) < R * (1 + epsilon)"
    goal_seeking:
      actor: {mapping: centres, zero_weights: offset}   # eq. 26
      # Eq. 22 as the paper uses it ("herein"). A known consequence, kept as the paper has it:
      # eq. 18's rewards are positive and their return reaches 1/(1 - gamma) = 20, beyond G's
      # range (-1, 1), so in rewarded states the TD error stays near 1 + gamma - 1 = 0.95 and
      # eq. 24 keeps pushing the most-used rules' centres the way they already point.
      critic: {prediction: bipolar_sigmoid, xi: 1.5}
      parameters: {alpha: 0.8, beta: 0.8, gamma: 0.95, rho: 0.85, lambda: 0.5}   # Table I
      initial: {critic: {low: -0.01, high: 0.01}}       # IV-C, as avoidance
      td: {failure_prediction: zero, previous_prediction: as_predicted}   # eq. 21, as avoidance
      zero_tolerance: 1.0e-9                            # the round-off trap, as avoidance
      outputs:
        v:
          F: 0.15
          K: 0.1
          g: 0.20
          exploration: {noise: gaussian, sigma: 0.02}
          # Eq. 18's r_1 = +1 when psi(t-1) - psi(t) > 0. psi is signed (-pi, pi], so read on
          # |psi| (decide, model.md): +1 when the heading error shrinks. prev(psi) on a trial's
          # first step is psi itself: r_1 = 0 there.
          reinforcement: "1.0 when abs(prev(psi)) - abs(psi) > 0 else 0"
        dtheta:
          F: 1.5707963267948966
          K: 0.1
          g: 0.0
          exploration: {noise: gaussian, sigma: 0.3}
          # Eq. 18's r_2 = +1 when psi(t) < pi/8, read on |psi| (decide): the heading error is
          # small.
          reinforcement: "1.0 when abs(psi) < pi / 8 else 0"
      # No declared failure: the goal-seeking behaviour ignores obstacles (section I); a wall
      # of the arena only stops the robot (training.behaviours.goal_seeking.protocol).

training:
  description: The training protocols of sections IV-D (avoidance) and IV-E (goal seeking).
  behaviours:
    avoidance:
      world: ../../worlds/paper_training.yaml   # the 16-obstacle environment of Fig. 9
      protocol:
        kind: continuing
        collisions: fail        # IV-D: a trial lasts "until a collision occurs"
        steps: 35000            # IV-D: "the number of total learning steps gets larger than 35,000"
        first_start: random     # decide: the paper's first pose is lost; a random free pose
        after_failure:
          # IV-D: the next trial starts "at the position and direction opposite to the heading
          # angle at time step t-2"; actor weights kept, the rest reset (learning.state).
          steps_back: 2
          heading: reversed
        new_start:
          # decide: a new start is a uniformly drawn pose whose rim is >= 0.3 m (1.5 R) from
          # every obstacle, from the agent's seeded generator.
          clearance: 0.3
        trapped:
          # IV-D: "in some cases the mobile robot may be trapped. In such cases, a new start
          # position and a heading angle must be given". decide: two tests over the robot's last
          # positions (counted across failure restarts), either of which gives a new start:
          confined:
            # the last 100 positions (25 s at 0.25 s per step; 5 m of path at cruise speed) all
            # within 0.4 m (2 R) of their mean: it circles, dithers or bounces between failures;
            steps: 100
            radius: 0.4
          looping:
            # the declared coverage term (not in the paper), so that lapping a small circuit
            # does not count as success: the last 1,000 positions (50 m of path at cruise speed)
            # in fewer than 25 distinct 0.5 m cells. Exploring robots visit 40-70 cells per
            # 1,000 steps here; a robot lapping a pillar, 15-20.
            steps: 1000
            cells: 25
            cell_size: 0.5
      curve:
        windows: [1000, 5000]   # failures per 1,000 steps (Fig. 9) and per 5,000 (the report)
        cell_size: 0.5          # free-space coverage: 0.5 m cells visited per window
    goal_seeking:
      world: ../../worlds/paper_goal_seeking.yaml   # the empty arena, goal G = (36R, 4R)
      protocol:
        kind: episodic
        # decide: the goal-seeking behaviour is designed "irrespective of obstacle location"
        # (section I) and its failure detector is eq. 18 (IV-C: "moves away from the goal");
        # a wall of the arena only stops the robot (the simulator's contact), and the trial
        # goes on. Contacts are counted and reported.
        collisions: stop
        goal: G
        starts: [s1, s2, s3, s4, s5, s6, s7, s8]    # Fig. 13: eight start poses
        trials_per_start: 10                         # IV-E: "until the tenth trial"
        order: by_start        # IV-E: ten trials from one start, then the next; weights carried over
        # decide: a trial not at the goal after 2,000 steps (500 s; the arena's diagonal is
        # 14 m = 280 steps at 0.2 m/s) is cut off.
        max_steps: 2000

# yaml-language-server: $schema=../../schemas/ruleset.schema.json
# The navigator the README ships: the paper's (ruleset.yaml, as reproduced) with the declared
# changes that make it dependable, each with the figure that chose it.  The reproduction keeps
# ruleset.yaml and its variants as the paper has them.
# 1. variant_fine_steering.yaml: goal seeking's steering scale F_2 = pi/8 instead of pi/2 (with
#    pi/2 the learned goal seeking circles; see that file).
# 2. Expert seeds for goal seeking (goal_seeds.rules): with the paper's learning alone, goal
#    seeking never learned from starts s1-s5 on seed 1 (50 of its 80 trials ended at the
#    2,000-step cap; 100,000 of its 102,925 steps), because eq. 18 rewards only a shrinking or
#    small heading error and a robot that turns the wrong way from a start never finds that
#    reward.  Seeded, all 80 trials reach the goal on each of seeds 0-9 (6,839-6,957 steps per
#    seed; unseeded, seed 0: 8,130; tests/test_robot_training.py checks seed 1).
# 3. Learning tunes the seeds by at most F_2/(K_m + 1) = 0.089 rad (F_2 = pi/32): with pi/8's
#    +-0.357 rad the paper's rewards (which only ever push a used rule's centre further the way
#    it points, learning.yaml) moved the straight-ahead ZZ cells to +0.32 rad on seed 1, so the
#    robot turned 18 degrees a step with the goal dead ahead; with pi/32 they stay within
#    +-0.06 rad (seeds 0-9).
# Measured with benchmarks/bench_navigator_training.py, goal-seeking variant 'seeded'.
# 4. selector_bug.yaml: a Bug-family boundary-following mode (boundary_following.yaml, expert
#    rules, D = 2R, with an acquisition phase from the hit point; DistBug's leaving test,
#    Bug1's loop test) over the eq. 27-29 selector; each of its decisions is commented there
#    with the figure that chose it. Every seed over the whole generalisation family and both
#    hand-made worlds, beside the force field, the paper's navigator and this one without
#    boundary following (ablation_no_boundary_following.yaml): docs/navigator.md
#    (tools/navigator_suite.py).
kind: ruleset
name: navigator-shipped
description: >-
  The paper's navigator with expert-seeded goal seeking (tuned within 0.09 rad) and a
  Bug-family boundary-following mode in its selector, the configuration the README trains and
  runs.
include: [variant_fine_steering.yaml, selector_bug.yaml]
behaviours:
  goal_seeking:
    rules:
      # The grid of goal_seeking.yaml, every one of whose 28 cells a seed replaces.
      - "grid psi, z then v is ?, dtheta is ?"
      - {file: goal_seeds.rules, tag: seed, enabled: true}
learning:
  behaviours:
    goal_seeking:
      seeds: {seed: initial}   # learning starts at the expert's centres, as avoidance's does
      outputs:
        dtheta:
          F: 0.09817477042468103   # F_2 = pi/32 (point 3 above); eq. 26 range +-0.089 rad
training:
  behaviours:
    avoidance:
      # 5. Avoidance trains over the paper's training world and the 20 generated worlds of
      #    avoidance_training.yaml (another seed than the suite's), a new one every 1,000
      #    steps (35 worlds visited in the 35,000 steps). Beside the same navigator with
      #    avoidance trained in the paper's world alone (ablation_paper_training_world.yaml):
      #    docs/navigator.md.
      world: [../../worlds/paper_training.yaml, ../../worlds/families/avoidance_training.yaml]
      protocol:
        new_world: {steps: 1000}

# yaml-language-server: $schema=../../schemas/ruleset.schema.json
# Beyond the paper: a declared fix for the zig-zag of the learned goal-seeking steering.
# Eq. 26 is scale-invariant (a centre depends on omega_n / max_l |omega_l| only), so learning
# drives the most-used rules' centres to their extremes, +-F_2/(K_m + 1). With Table I's
# F_2 = pi/2 that is 1.43 rad (82 degrees) per step: at psi ~ 0 the ZZ rules' full-size turn
# throws the heading across NS/PS into NM/PM, whose turn throws it back - a zig-zag.
# Here F_2 = pi/8 for goal seeking only: the largest learned turn, 0.357 rad (20.5 degrees),
# is below the half-width of ZZ (pi/8 = 22.5 degrees, goal_seeking.yaml), so a full-size turn
# at psi ~ 0 stays within ZZ's neighbours; turning round from psi = pi takes 9 steps instead
# of 2. Everything else (noise, rewards, protocol) is unchanged.
# The navigator of selector.yaml is trained with this file: with F_2 = pi/2 the learned
# goal-seeking steering of seed 1 turns right by 0.7-1.4 rad at every psi (z = 5 m; it reaches
# the training goal by spiralling), and the navigator circled the arena; with F_2 = pi/8 each
# of seeds 0-4 turns towards the goal for 0.4 <= |psi| <= 1.2 rad (seed 1 not when the goal
# is behind, |psi| > 2), with a +-0.35 rad zig-zag left at psi = 0.
kind: ruleset
name: navigator-fine-steering
description: The navigator with goal-seeking steering centres in +-pi/8 / 1.1 rad (F_2 = pi/8).
include: [ruleset.yaml]
learning:
  behaviours:
    goal_seeking:
      outputs:
        dtheta:
          F: 0.39269908169872414   # F_2 = pi/8 (Table I: pi/2); eq. 26 range +-0.357 rad

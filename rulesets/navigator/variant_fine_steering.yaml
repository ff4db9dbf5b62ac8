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

# yaml-language-server: $schema=../../schemas/ruleset.schema.json
# The navigator as the paper states it: no exploration noise, and no expert seeds. With g_2 = 0
# every dtheta centre starts at 0, so the noise-free dtheta is 0 (the zero tolerance removes the
# ~1e-17 round-off of symmetric centroids), its eligibility e_2 is 0 by eq. 25, and by eq. 24
# the steering weights omega_2 stay exactly 0: steering can never learn. Speed still learns
# (v > 0, so e_1 > 0). sigma = 0 is no noise (deep merge keeps the 'gaussian' key).
kind: ruleset
name: navigator-no-exploration
description: The navigator without exploration noise or expert seeds (the paper's equations alone).
include: [ablation_no_seeds.yaml]
learning:
  behaviours:
    avoidance:
      outputs:
        v: {exploration: {noise: gaussian, sigma: 0}}
        dtheta: {exploration: {noise: gaussian, sigma: 0}}
    goal_seeking:
      outputs:
        v: {exploration: {noise: gaussian, sigma: 0}}
        dtheta: {exploration: {noise: gaussian, sigma: 0}}

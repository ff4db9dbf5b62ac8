# yaml-language-server: $schema=../../schemas/sweep.schema.json
# A sweep of the navigator's avoidance learning (issue 15): `fuzzyengine sweep
# rulesets/navigator/sweep.yaml --out runs/sweep` trains four variants for five seeds each
# (20 tasks) in the paper's training world, then runs every learned behaviour frozen and
# noise-free: in the training world, and from 10 random free starts in the unseen new
# environment.  benchmarks/bench_scaling.py times it on one and two workers (docs/scaling.md).
kind: sweep
name: navigator avoidance, four variants
description: >-
  The avoidance behaviour trained for 2,000 steps in worlds/paper_training.yaml: as declared
  (27 expert seed rules), without the seeds, without exploration noise, and with half the
  steering noise; then run frozen for 1,000 noise-free steps in the training world and from 10
  random free starts of 300 steps in worlds/new_environment.yaml.
seeds: 5
training: {behaviours: [avoidance], steps: 2000}
variants:
  declared:
    ruleset: ruleset.yaml
  no_seeds:
    description: learned from scratch (the ablation of Fig. 9a)
    ruleset: ablation_no_seeds.yaml
  no_exploration:
    description: no exploration noise (the paper's equations alone)
    ruleset: ablation_no_exploration.yaml
  half_steering_noise:
    description: sigma_theta = 0.15 rad/step instead of 0.3
    ruleset: ruleset.yaml
    overrides:
      learning:
        behaviours:
          avoidance:
            outputs:
              dtheta: {exploration: {noise: gaussian, sigma: 0.15}}
worlds:
  paper: ../../worlds/paper_training.yaml
evaluations:
  frozen:
    kind: noise_free
    steps: 1000
  unseen:
    kind: random_starts
    world: ../../worlds/new_environment.yaml
    episodes: 10
    max_steps: 300
    clearance: 0.2
    controllers: {avoidance: {controller: avoidance}}
metrics:
  - training/avoidance/failures_per_1000_steps
  - frozen/avoidance/failures_per_1000_steps
  - unseen/avoidance/failed
  - unseen/avoidance/collided

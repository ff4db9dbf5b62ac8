# yaml-language-server: $schema=../../schemas/sweep.schema.json
# The cart-pole's learning rates swept (issue 15): `fuzzyengine sweep rulesets/cartpole/sweep.yaml
# --out runs/cartpole-sweep` trains the ASE/ACE of Barto et al. (1983) for 30 trials per seed
# with the declared rates and with each rate a tenth, then runs each learned controller
# frozen and noise-free: how long it balances, and how often the pole falls.
kind: sweep
name: cart-pole learning rates
description: >-
  The ASE/ACE of Barto, Sutton & Anderson (1983) trained for 30 trials per seed on their
  cart-pole, with the declared learning rates (alpha = 1000, beta = 0.5) and with each a tenth;
  each learned controller then balances frozen and noise-free for 20,000 steps (400 s).
seeds: 3
training: {trials: 30}
variants:
  declared:
    ruleset: cartpole.yaml
  slow_actor:
    description: the ASE's learning rate a tenth (alpha = 100)
    ruleset: cartpole.yaml
    overrides:
      learning: {behaviours: {balance: {parameters: {alpha: 100}}}}
  slow_critic:
    description: the ACE's learning rate a tenth (beta = 0.05)
    ruleset: cartpole.yaml
    overrides:
      learning: {behaviours: {balance: {parameters: {beta: 0.05}}}}
worlds:
  barto: ../../worlds/cartpole.yaml
evaluations:
  frozen:
    kind: noise_free
    steps: 20000
metrics:
  - training/balance/failures
  - training/balance/longest_trial_steps
  - frozen/balance/failures
  - frozen/balance/longest_trial_steps

# yaml-language-server: $schema=../../schemas/ruleset.schema.json
# Barto, Sutton & Anderson (1983), "Neuronlike adaptive elements that can solve difficult
# learning control problems": the ASE/ACE learning to balance a pole, written as a ruleset.
# The state space is cut into their 162 boxes (3 x 3 x 6 x 3), one crisp term per interval
# and one rule per box (a grid): exactly one rule fires at any state.  Train with
#   fuzzyengine train rulesets/cartpole/cartpole.yaml --world worlds/cartpole.yaml
kind: ruleset
name: cartpole
description: >-
  Bang-bang balancing of a pole on a cart; the rule of each of the 162 boxes learns whether
  to push left or right (Barto's ASE), judged by a learned failure prediction (the ACE).
constants:
  x_limit: 2.4                          # m: the track ends (world: failure.x)
  theta_limit: 0.20943951023931956      # rad: 12 degrees (world: failure.theta_degrees)

behaviours:
  balance:
    description: >-
      The 1983 boxes, each a half-open interval [a, b) of one input, so that exactly one box
      holds any state.  A box is a trapezoid that rises to 1 at a and falls to 0 at b, each
      within one float: (a-, a, b-, b), where a- is the float just below a (0.7999999999999999
      below 0.8, -5.0e-324 below 0).  No float lies strictly between a- and a, so the
      membership of every float input is exactly 1 in its box and exactly 0 elsewhere.
    inputs:
      x:                                # cart position, m: boxes split at -0.8, 0.8
        universe: [-2.4, 2.4]
        terms:
          left:   {shape: trapezoid, params: [-.inf, -.inf, -0.8000000000000002, -0.8]}
          centre: {shape: trapezoid, params: [-0.8000000000000002, -0.8, 0.7999999999999999, 0.8]}
          right:  {shape: trapezoid, params: [0.7999999999999999, 0.8, .inf, .inf]}
      x_dot:                            # cart velocity, m/s: split at -0.5, 0.5
        universe: [-10.0, 10.0]
        terms:
          left:   {shape: trapezoid, params: [-.inf, -.inf, -0.5000000000000001, -0.5]}
          slow:   {shape: trapezoid, params: [-0.5000000000000001, -0.5, 0.49999999999999994, 0.5]}
          right:  {shape: trapezoid, params: [0.49999999999999994, 0.5, .inf, .inf]}
      theta:                            # pole angle, rad: split at -6, -1, 0, 1, 6 degrees
        universe: [-0.20943951023931956, 0.20943951023931956]     # +-12 degrees
        terms:
          n12: {shape: trapezoid, params: [-.inf, -.inf, -0.1047197551196598, -0.10471975511965978]}
          n6:  {shape: trapezoid, params: [-0.1047197551196598, -0.10471975511965978, -0.0174532925199433, -0.017453292519943295]}
          n1:  {shape: trapezoid, params: [-0.0174532925199433, -0.017453292519943295, -5.0e-324, 0.0]}
          p1:  {shape: trapezoid, params: [-5.0e-324, 0.0, 0.017453292519943292, 0.017453292519943295]}
          p6:  {shape: trapezoid, params: [0.017453292519943292, 0.017453292519943295, 0.10471975511965977, 0.10471975511965978]}
          p12: {shape: trapezoid, params: [0.10471975511965977, 0.10471975511965978, .inf, .inf]}
      theta_dot:                        # pole angular velocity, rad/s: split at -50, 50 degrees/s
        universe: [-10.0, 10.0]
        terms:
          left:   {shape: trapezoid, params: [-.inf, -.inf, -0.8726646259971649, -0.8726646259971648]}
          slow:   {shape: trapezoid, params: [-0.8726646259971649, -0.8726646259971648, 0.8726646259971647, 0.8726646259971648]}
          right:  {shape: trapezoid, params: [0.8726646259971647, 0.8726646259971648, .inf, .inf]}
    outputs:
      force:                            # N, on the cart
        universe: [-10.0, 10.0]
        # Each rule's own set, centred where its box pushes; learning (below) decides the
        # sign, so every rule starts at '?', centred at 0.
        rule_sets: {shape: triangle, half_width: 1.0, initial_centre: 0.0}
        defuzzifier: {method: weighted_average}
        no_rule_fired: {action: error}
    operators: {conjunction: min, disjunction: max, implication: min, aggregation: max}
    out_of_range: {action: clamp, warn: false}
    rules: |
      grid x, x_dot, theta, theta_dot then force is ?

learning:
  description: The ASE/ACE of Barto, Sutton & Anderson (1983) with their parameters.
  behaviours:
    balance:
      # The ASE: force = 10 N * sign(sum_n w_n mu_n + noise); with crisp boxes this is w of
      # the one box the state is in.
      actor: {mapping: threshold}
      # The ACE: p = sum_n v_n mu_n (no squashing).
      critic: {prediction: linear}
      parameters:
        alpha: 1000       # ASE learning rate
        beta: 0.5         # ACE learning rate
        gamma: 0.95       # ACE discount
        rho: 0.9          # ASE eligibility decay (their delta)
        lambda: 0.8       # ACE trace decay
      initial:
        critic: {low: 0.0, high: 0.0}      # both weight vectors start at 0, as in pole.c
      td:
        failure_prediction: zero           # p(t) = 0 at a failure: it has no future
        previous_prediction: recomputed    # both predictions of r^ from the same weights (pole.c)
      zero_tolerance: 0.0                  # sums of weights over one crisp box are exact
      outputs:
        force:
          F: 10.0
          g: 0.0
          exploration: {noise: gaussian, sigma: 0.01}
          # r(t) = -1 at a failure, else 0.  The failure itself (|x| > 2.4 m or |theta| > 12
          # degrees) is the world's, which ends the trial: no 'failures' need declaring here.
          reinforcement: "-1 when abs(theta) > theta_limit or abs(x) > x_limit else 0"

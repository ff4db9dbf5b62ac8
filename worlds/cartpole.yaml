# yaml-language-server: $schema=../schemas/cartpole.schema.json
# The cart-pole of Barto, Sutton & Anderson (1983), "Neuronlike adaptive elements that can
# solve difficult learning control problems", IEEE Trans. SMC 13(5), and its Appendix.
kind: cartpole
name: barto1983
description: >-
  A 0.1 kg, 1 m pole on a 1 kg cart on a 4.8 m track, pushed by +-10 N; Euler steps of 0.02 s.
  Every trial starts upright at rest in the middle of the track.
dynamics:
  gravity: 9.8             # m/s^2
  cart_mass: 1.0           # kg
  pole_mass: 0.1           # kg
  pole_half_length: 0.5    # m: l is half the pole's length
  cart_friction: 0.0005    # mu_c (the paper's value)
  pole_friction: 0.000002  # mu_p (the paper's value)
  time_step: 0.02          # s: tau
  integrator: euler
force_limit: 10.0          # N: the controller's bang-bang force is +-10 N
failure:                   # a trial fails when |x| > 2.4 m or |theta| > 12 degrees
  x: 2.4
  theta_degrees: 12
initial_state: {x: 0.0, x_dot: 0.0, theta_degrees: 0.0, theta_dot_degrees: 0.0}
trials:
  # Sutton & Anderson's pole.c: a trial of 100,000 steps (33 simulated minutes) without failure
  # ends the run as balanced.
  max_steps: 100000
  stop_at_max_steps: true

# yaml-language-server: $schema=../../schemas/ruleset.schema.json
# The navigator's selector with Table I's constants and eq. 27 as printed, kept so that its
# failure can be measured (model.md, "Scale trap"): selector.yaml with the paper's a_max,
# K_r and chi in SI units (seconds), and the repulsive potential summed over every sensor
# with no floor on its denominator. Measured with hand-made behaviours (84 episodes in the
# three paper worlds, tests/test_selector.py for single situations): |E_rep| has median
# 3e-4 and 90% of its values within 4e-5..2e-3 (with rare spikes and sign flips where the
# denominator crosses 0), while the attractive changes are 0.1..12 per step, so obstacles play
# no part in the choice (72 of the 84 episodes collide; selector.yaml: none); and
# Gamma = 1/(1 + e^(-chi Pi)) stays within 0.5 +- 0.0003 for equal changes (0.5 +- 0.015 in 95%
# of the steps): nothing is bistable.
kind: ruleset
name: navigator
description: The navigator's selector with the paper's constants (Table I, eqs. 27-29), which fail.
include: [selector.yaml]
constants:
  time_unit: 1.0    # s: the potentials in seconds, speeds in m/s
  a_max: 0.01       # m/s^2 (Table I: "0.01 m^2/sec")
  K_r: 0.0003       # Table I (eq. 27)
  chi: 0.0003       # Table I (eq. 29)
selector:
  description: >
    Eq. 29's switch over the changes of E = E_rep + E_att (eqs. 27, 28) with Table I's
    constants and eq. 27 as printed (every sensor, denominator not floored).
  potential:
    terms:
      E_rep: sum(K_r * a_max * along / (2 * a_max * gap - along^2))   # eq. 27 as printed

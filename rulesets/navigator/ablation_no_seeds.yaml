# yaml-language-server: $schema=../../schemas/ruleset.schema.json
# The navigator without the 27 expert seed rules (Fig. 9a: "all the rules ... completely
# unknown"): the same ruleset with the seed item of avoidance.yaml switched off (the learning
# section's seed policy then applies to no rule).
kind: ruleset
name: navigator-no-seeds
description: The navigator with every avoidance rule learned from scratch (no expert seeds).
include: [ruleset.yaml]
behaviours:
  avoidance:
    rules:
      - "grid d1, d2, d3, d4, d5 then v is ?, dtheta is ?"
      - {file: expert_seeds.rules, tag: seed, enabled: false}

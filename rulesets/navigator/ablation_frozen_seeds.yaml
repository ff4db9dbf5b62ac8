# yaml-language-server: $schema=../../schemas/ruleset.schema.json
# The navigator with the 27 expert seed rules frozen: their centres are the expert's and are
# never learned (learning.yaml declares 'initial': eq. 26 starts from them and moves them).
kind: ruleset
name: navigator-frozen-seeds
description: The navigator with the 27 expert rules fixed, the other 216 learned.
include: [ruleset.yaml]
learning:
  behaviours:
    avoidance:
      seeds: {seed: frozen}

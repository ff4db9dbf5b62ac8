# yaml-language-server: $schema=../../schemas/ruleset.schema.json
# Ablation (docs/navigator.md): the shipped navigator (navigator.yaml) with its avoidance
# trained in the paper's training world alone (worlds/paper_training.yaml, as the paper and
# ruleset.yaml do), not also over the generated worlds of worlds/families/avoidance_training.yaml.
# Everything else, the selector included, is the shipped navigator's.
kind: ruleset
name: navigator-paper-training-world
description: The shipped navigator with avoidance trained in the paper's training world only.
include: [navigator.yaml]
training:
  behaviours:
    avoidance:
      world: ../../worlds/paper_training.yaml
      protocol:
        new_world: null   # one world: nowhere to move to

# pre-commit hooks (https://pre-commit.com) offered by this repository; docs/cli.md, "pre-commit".
# A repository that keeps its configs elsewhere overrides `files:` in its .pre-commit-config.yaml;
# one that validates every YAML file adds `args: [--skip-without-kind]`, so YAML that is not a
# fuzzyengine config (no top-level `kind:` line) is skipped.
- id: fuzzyengine-validate
  name: fuzzyengine validate
  description: Check fuzzyengine rulesets and worlds (schema and semantic passes).
  entry: fuzzyengine validate
  language: python
  files: (^|/)(rulesets|worlds)/.+\.ya?ml$
  types: [yaml]
  pass_filenames: true

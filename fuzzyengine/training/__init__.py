"""Training a ruleset as it declares: protocols, the robot as a learning plant, world loading,
training runs written to a folder and resumed."""

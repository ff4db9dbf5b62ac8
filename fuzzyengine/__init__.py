"""fuzzyengine: a declarative fuzzy rule engine that compiles rulesets to numpy tables.

The front door (each stage is public, see docs/design.md)::

    from fuzzyengine import load, validate, compile_ruleset
    engine = compile_ruleset(load("rulesets/examples/tipper.yaml"))
    engine.infer({"service": 3.0, "food": 8.0})      # {'tip': ...}
"""

from __future__ import annotations

from .compiler import Engine, compile_ruleset
from .errors import ConfigError, Diagnostic, FuzzyEngineError, InputError, Location
from .validate import load, validate

__all__ = ["ConfigError", "Diagnostic", "Engine", "FuzzyEngineError", "InputError", "Location",
           "compile_ruleset", "load", "validate"]
__version__ = "0.1.0"

"""fuzzyengine: a declarative fuzzy rule engine that compiles rulesets to numpy tables.

The front door, each stage public (docs/design.md, "The Python API"): :func:`load` a ruleset
(every problem raised at once as a :class:`ConfigError`), or :func:`validate` files for a list
of :class:`Diagnostic`; :func:`compile_ruleset` into an :class:`Engine`; :meth:`Engine.infer`
on a ``{name: value}`` dict, one input vector (I,) or a batch (N, I) in the behaviour's input
order (``engine.behaviour().input_names``)::

    >>> import numpy as np
    >>> from fuzzyengine import compile_ruleset, load, validate
    >>> validate("rulesets/examples/tipper.yaml")
    []
    >>> engine = compile_ruleset(load("rulesets/examples/tipper.yaml"))
    >>> engine.behaviour().input_names
    ('service', 'food')
    >>> engine.infer({"service": 3.0, "food": 8.0})
    {'tip': 18.79347...}
    >>> engine.infer(np.array([[3.0, 8.0], [9.0, 1.0]])).round(2)
    array([[18.79],
           [14.8 ]])
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from .errors import ConfigError, Diagnostic, FuzzyEngineError, InputError, Location

if TYPE_CHECKING:
    from .config.validation import load, validate
    from .inference.engine import Engine, compile_ruleset

__all__ = ["ConfigError", "Diagnostic", "Engine", "FuzzyEngineError", "InputError", "Location",
           "compile_ruleset", "load", "validate"]
__version__ = "0.1.0"


def __getattr__(name: str) -> Any:
    """The front door's heavy names (jsonschema, lark, numpy, the compiler), imported when first
    used: ``import fuzzyengine.cli`` runs this package's ``__init__`` first, and ``fuzzyengine
    --help`` should not pay for the compiler (tests/test_startup.py)."""
    if name in ("load", "validate"):
        from .config import validation
        value = getattr(validation, name)
    elif name in ("Engine", "compile_ruleset"):
        from .inference import engine
        value = getattr(engine, name)
    else:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *__all__})

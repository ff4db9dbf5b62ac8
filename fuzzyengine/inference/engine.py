"""The Engine: a compiled ruleset and batched inference on its tables, the public front door.

:func:`compile_ruleset` compiles every behaviour (:func:`~fuzzyengine.compiler.behaviour.compile_behaviour`)
into an :class:`Engine`; :meth:`Engine.infer` takes a dict of numbers or arrays, one input vector
or a batch, and runs :mod:`fuzzyengine.inference.evaluation` on the behaviour's tables.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import TYPE_CHECKING, Any, overload

import numpy as np
import numpy.typing as npt

from ..arrays import Array
from ..compiler.tables import BehaviourTables
from ..errors import InputError
from . import evaluation as inference
from .compiled import require

if TYPE_CHECKING:  # (the model loads only to compile: cached tables need none of it)
    from ..model.declarations import Ruleset

__all__ = ["Engine", "compile_ruleset"]



@dataclass(frozen=True)
class Engine:
    """The compiled ruleset: tables per behaviour (read-only mapping), and inference on them.

    ``backend``: ``"numpy"``, or ``"numba"`` (the ``numba`` extra) for compiled loops where
    they apply: Mamdani centroids and grid rule bases' firing, in batches and single samples;
    the same numbers either way (:mod:`.compiled`)."""

    tables: Mapping[str, BehaviourTables]
    backend: str = "numpy"

    def __post_init__(self) -> None:
        require(self.backend)

    def behaviour(self, name: str | None = None) -> BehaviourTables:
        """The tables of behaviour ``name`` (may be omitted when there is only one)."""
        if name is None:
            if len(self.tables) != 1:
                raise InputError(f"this ruleset has {len(self.tables)} behaviours "
                                 f"({', '.join(self.tables)}); say which: --behaviour NAME "
                                 "(behaviour=NAME in Python)")
            return next(iter(self.tables.values()))
        if name not in self.tables:
            raise InputError(f"no behaviour '{name}'; expected one of {', '.join(self.tables)}")
        return self.tables[name]

    @overload
    def infer(self, inputs: Mapping[str, float], behaviour: str | None = None
              ) -> dict[str, float]: ...

    @overload
    def infer(self, inputs: Mapping[str, npt.ArrayLike], behaviour: str | None = None
              ) -> dict[str, Array]: ...

    @overload
    def infer(self, inputs: npt.ArrayLike, behaviour: str | None = None) -> Array: ...

    def infer(self, inputs: Mapping[str, Any] | npt.ArrayLike, behaviour: str | None = None
              ) -> dict[str, float] | dict[str, Array] | Array:
        """Crisp outputs of ``behaviour`` (which may be omitted when there is only one).

        A ``{input: number}`` dict gives ``{output: float}``; a dict of arrays (N,) gives
        ``{output: array (N,)}``; an array (I,) in input order (``behaviour().input_names``)
        gives (O,), and (N, I) gives (N, O), in one batched evaluation.

        >>> from fuzzyengine import load
        >>> engine = compile_ruleset(load("rulesets/examples/tipper.yaml"))
        >>> engine.infer({"service": 3.0, "food": 8.0})
        {'tip': 18.79347...}
        >>> engine.infer({"service": [3.0, 9.0], "food": [8.0, 1.0]})["tip"].round(2)
        array([18.79, 14.8 ])
        >>> engine.infer(np.array([[3.0, 8.0], [9.0, 1.0]])).round(2)
        array([[18.79],
               [14.8 ]])
        """
        tables = self.behaviour(behaviour)
        if type(inputs) is dict or isinstance(inputs, Mapping):
            floats = _floats(tables, inputs)
            if floats is not None:
                return dict(zip(tables.output_names,
                                inference.infer_values(tables, floats, self.backend), strict=True))
            if all(np.ndim(value) == 0 for value in inputs.values()):
                values = inference.infer_one(tables, inference.inputs_from_mapping(tables, inputs),
                                             backend=self.backend)
                return dict(zip(tables.output_names, (float(v) for v in values), strict=True))
            inference.inputs_from_mapping(tables, dict.fromkeys(inputs, 0.0))  # names checked
            columns = np.broadcast_arrays(*(np.asarray(inputs[n], dtype=float)
                                            for n in tables.input_names))
            outputs = inference.infer_batch(tables, np.stack(columns, axis=-1),
                                            backend=self.backend)
            return dict(zip(tables.output_names, outputs.T, strict=True))
        array = np.asarray(inputs, dtype=float)
        if array.ndim == 1:
            return inference.infer_one(tables, array, backend=self.backend)
        return inference.infer_batch(tables, array, backend=self.backend)


def _floats(tables: BehaviourTables, inputs: Mapping[str, Any]) -> list[float] | None:
    """The values of a dict naming exactly the behaviour's inputs, when all are Python floats
    (the common case, checked cheaply); None otherwise (the general path checks the rest)."""
    if len(inputs) != len(tables.input_names):
        return None
    try:
        values = list(map(inputs.__getitem__, tables.input_names))
    except KeyError:
        return None
    return values if set(map(type, values)) == _FLOAT else None


_FLOAT = {float}
"""The one type :func:`_floats` takes (not a subclass, not a numpy scalar)."""


def compile_ruleset(ruleset: Ruleset, backend: str = "numpy") -> Engine:
    """An :class:`Engine` with the compiled tables of every behaviour of ``ruleset``, batches
    run by ``backend`` (:class:`Engine`)."""
    from ..compiler.behaviour import compile_behaviour  # the model's too: not for cached tables

    return Engine(MappingProxyType({b.name: compile_behaviour(b) for b in ruleset.behaviours}),
                  backend)

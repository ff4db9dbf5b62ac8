"""Shared test helpers, Hypothesis settings without a clock, and the conformance marker.

Hypothesis fails an example that takes over 200 ms (its default ``deadline``) and a strategy
that generates slowly (the ``too_slow`` health check): both are times, which fail under load
for no defect, so the suite's profile turns them off.  Every other health check stays on, and
a test's own ``settings`` still set its number of examples.

:func:`count_calls` measures work without a clock: the number of function calls, Python and
built-in, that a piece of code makes (cProfile counts each call, and each resumption of a
generator, as one).  Unlike a time, the count does not depend on the machine or on its load,
so a test can bound how work grows (linear against quadratic, once against once per call)
and fail only for a defect.

Tests marked ``conformance`` compare with pyfuzzylite 8.0.6, which pins numpy < 2.  The test
extra leaves pyfuzzylite out, so the suite runs on the numpy a plain install gets (2.x); there
the conformance tests are skipped, with the reason below.  .ci/run runs them in a second
virtualenv (``pip install -e '.[test,conformance]'``, then ``pytest -m conformance``), where
pyfuzzylite must import: they are never skipped for its absence there.

The suite keeps lark's tables and compiled rulesets in a cache folder of its own (made when
the run starts, removed when it ends), not in the user's: the commands it runs, in this
process and in the ones it starts, would fill that with rulesets of temporary folders.
"""

from __future__ import annotations

import cProfile
import functools
import importlib.util
import os
import shutil
import tempfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from types import CodeType, ModuleType
from typing import Any, TypeVar

import pytest
from hypothesis import HealthCheck, settings

from fuzzyengine.config.resources import CACHE_ENV

T = TypeVar("T")
TOOLS = Path(__file__).resolve().parent.parent / "tools"

settings.register_profile("no_clock", deadline=None, suppress_health_check=[HealthCheck.too_slow])
settings.load_profile("no_clock")


@dataclass(frozen=True)
class Work:
    """What a piece of code called: ``calls`` in all, and the Python functions among them."""

    calls: int
    functions: frozenset[CodeType]

    @property
    def files(self) -> set[str]:
        """The source files of the Python functions called."""
        return {code.co_filename for code in self.functions}


def count_calls(function: Callable[[], T]) -> tuple[T, Work]:
    """``function()``'s result, and the work it did."""
    profiler = cProfile.Profile()
    profiler.enable()
    try:
        result = function()
    finally:
        profiler.disable()
    entries = profiler.getstats()
    return result, Work(sum(entry.callcount for entry in entries),
                        frozenset(e.code for e in entries if isinstance(e.code, CodeType)))


@functools.cache
def _tool(name: str) -> ModuleType:
    spec = importlib.util.spec_from_file_location(name, TOOLS / f"{name}.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(name="load_tool")
def load_tool_fixture() -> Callable[[str], ModuleType]:
    """A script of ``tools/`` loaded as a module, by its name (once per process)."""
    return _tool


@pytest.fixture(name="count_calls")
def count_calls_fixture() -> Callable[[Callable[[], Any]], tuple[Any, Work]]:
    """:func:`count_calls` (module docstring)."""
    return count_calls


CONFORMANCE_REASON = ("pyfuzzylite pins numpy<2: pip install -e '.[conformance]' in a second "
                      "venv, then pytest -m conformance")


_made_cache: list[str] = []


def pytest_configure(config: pytest.Config) -> None:
    """The suite's own cache folder, unless one is given (pytest-xdist's workers inherit the
    controller's)."""
    if CACHE_ENV not in os.environ:
        _made_cache.append(tempfile.mkdtemp(prefix="fuzzyengine-test-cache-"))
        os.environ[CACHE_ENV] = _made_cache[-1]


def pytest_unconfigure(config: pytest.Config) -> None:
    for folder in _made_cache:
        shutil.rmtree(folder, ignore_errors=True)
        os.environ.pop(CACHE_ENV, None)


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """Without pyfuzzylite, skip each ``conformance`` test with :data:`CONFORMANCE_REASON`
    (first, so it is the reason shown, also for an empty parametrisation)."""
    if importlib.util.find_spec("fuzzylite") is not None:
        return
    skip = pytest.mark.skip(reason=CONFORMANCE_REASON)
    for item in items:
        if item.get_closest_marker("conformance") is not None:
            item.add_marker(skip, append=False)

"""The C export of every engine of pyfuzzylite's corpus that imports (tests/test_conformance.py):
compiled with the system's C compiler, it gives our engine's numbers within 1e-9 (and its
statuses) on the engine's dataset inputs and on 10,000 inputs of tests/test_export_c.py's
kinds.  An engine using a feature the C export refuses is skipped with the feature named."""

from __future__ import annotations

from pathlib import Path

import pytest
from test_conformance import ENGINES, EXAMPLES, read_dataset
from test_export_c import assert_agrees, needs_cc

from fuzzyengine.errors import ConfigError
from fuzzyengine.interop import import_ruleset
from fuzzyengine.interop.c_export import export_c

pytestmark = pytest.mark.conformance  # skipped without pyfuzzylite (conftest.py)


@needs_cc
@pytest.mark.parametrize("name", ENGINES)
@pytest.mark.filterwarnings("ignore::RuntimeWarning")  # numpy's, on the engine's NaN rows
def test_the_corpus_engines_in_c_give_our_numbers(name: str, tmp_path: Path) -> None:
    assert EXAMPLES is not None
    try:
        ruleset = import_ruleset(EXAMPLES / f"{name}.fll")
    except ConfigError as error:
        pytest.skip(f"does not import: {error.diagnostics[0].message}")
    columns, data = read_dataset((EXAMPLES / f"{name}.fll").with_suffix(".fld"))
    for behaviour in ruleset.behaviours:
        try:
            export_c(ruleset, behaviour.name)
        except ConfigError as error:
            pytest.skip(error.diagnostics[0].message)
        inputs = [columns.index(v.name) for v in behaviour.inputs]
        assert_agrees(ruleset, behaviour.name, tmp_path / behaviour.name,
                      extra=data[:2000, inputs])

"""The ``octave`` FIS dialect against Octave's fuzzy-logic-toolkit itself: its example files
and 50 random files of :mod:`fis_generator`, evaluated by Octave's evalfis (101 points) and by
fuzzyengine on the same rows, within 1e-6.  Octave runs once for the module (it starts slowly).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from fis_generator import random_fis
from octave_runs import TOOLKIT, evaluated_by_octave

from fuzzyengine.inference.engine import compile_ruleset
from fuzzyengine.interop import import_ruleset

pytestmark = pytest.mark.octave

EXAMPLES = ("cubic_approximator", "heart_disease_risk", "investment_portfolio",
            "linear_tip_calculator", "mamdani_tip_calculator", "sugeno_tip_calculator")
"""All six; investment_portfolio and sugeno_tip_calculator have codes .3 (a membership cubed,
a Sugeno degree to the power 1/3): the power hedges ``^3`` and ``^0.3333333333333333``."""
GENERATED = 50



@pytest.fixture(scope="module", name="octave")
def octave_fixture(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A folder of NAME.fis, NAME.in.csv and Octave's NAME.out.csv for every file."""
    if TOOLKIT is None:
        pytest.skip("needs octave's fuzzy-logic-toolkit (apt install octave-fuzzy-logic-toolkit)")
    rng = np.random.default_rng(18)
    texts = {name: (TOOLKIT / f"{name}.fis").read_text(encoding="utf-8") for name in EXAMPLES}
    texts.update({f"random{k}": random_fis(rng, f"Random-{k}") for k in range(GENERATED)})
    return evaluated_by_octave(tmp_path_factory.mktemp("octave"), texts, rng)


def _compare(folder: Path, name: str) -> None:
    ours = compile_ruleset(import_ruleset(folder / f"{name}.fis", dialect="octave"))
    rows = np.loadtxt(folder / f"{name}.in.csv", delimiter=",", ndmin=2)
    theirs = np.loadtxt(folder / f"{name}.out.csv", delimiter=",", ndmin=2)
    np.testing.assert_allclose(ours.infer(rows), theirs, rtol=0, atol=1e-6, equal_nan=True,
                               err_msg=name)


@pytest.mark.parametrize("name", EXAMPLES)
def test_toolkit_examples_give_octaves_numbers(octave: Path, name: str) -> None:
    _compare(octave, name)


def test_random_files_give_octaves_numbers(octave: Path) -> None:
    for k in range(GENERATED):
        _compare(octave, f"random{k}")

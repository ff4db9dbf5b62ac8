"""The ``octave`` FIS dialect against Octave's fuzzy-logic-toolkit itself: its example files
and 50 random files of :mod:`fis_generator`, evaluated by Octave's evalfis (101 points) and by
fuzzyengine on the same rows, within 1e-6.  Octave runs once for the module (it starts slowly).
"""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from fis_generator import random_fis, ranges

from fuzzyengine.errors import ConfigError
from fuzzyengine.inference.engine import compile_ruleset
from fuzzyengine.interop import import_ruleset

pytestmark = pytest.mark.octave

TOOLKIT = max((found for root in ("/usr/share/octave/packages", Path.home() / ".local/share/octave")
               for found in Path(root).glob("fuzzy-logic-toolkit-*")), default=None)
"""The installed toolkit's folder (its example files are read from there)."""
EXAMPLES = ("cubic_approximator", "heart_disease_risk", "investment_portfolio",
            "linear_tip_calculator", "mamdani_tip_calculator", "sugeno_tip_calculator")
CUBED = {"investment_portfolio", "sugeno_tip_calculator"}
"""Examples with codes .3 (Octave: a membership cubed), which fuzzyengine's hedges lack."""
GENERATED = 50
ROWS = 20

SCRIPT = """pkg load fuzzy-logic-toolkit
names = strsplit(fileread('names.txt'));
for i = 1:numel(names)
  if isempty(names{i}) continue; end
  fis = readfis([names{i} '.fis']);
  x = dlmread([names{i} '.in.csv'], ',');
  y = nan(rows(x), columns(fis.output));
  for r = 1:rows(x)
    try  % a Sugeno system where no rule fires is an error
      y(r, :) = evalfis(x(r, :), fis, 101);
    end
  end
  dlmwrite([names{i} '.out.csv'], y, 'precision', '%.17g');
end
"""


@pytest.fixture(scope="module", name="octave")
def octave_fixture(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A folder of NAME.fis, NAME.in.csv and Octave's NAME.out.csv for every file."""
    if shutil.which("octave") is None or TOOLKIT is None:
        pytest.skip("needs octave and its fuzzy-logic-toolkit (apt install octave "
                    "octave-fuzzy-logic-toolkit)")
    folder = tmp_path_factory.mktemp("octave")
    rng = np.random.default_rng(18)
    texts = {name: (TOOLKIT / f"{name}.fis").read_text(encoding="utf-8") for name in EXAMPLES}
    texts.update({f"random{k}": random_fis(rng, f"Random-{k}") for k in range(GENERATED)})
    for name, text in texts.items():
        (folder / f"{name}.fis").write_text(text, encoding="utf-8")
        bounds = ranges(text)
        rows = bounds[:, 0] + rng.random((ROWS, len(bounds))) * (bounds[:, 1] - bounds[:, 0])
        np.savetxt(folder / f"{name}.in.csv", rows, delimiter=",", fmt="%.17g")
    (folder / "names.txt").write_text(" ".join(texts), encoding="utf-8")
    (folder / "evaluate.m").write_text(SCRIPT, encoding="utf-8")
    # about 20 s on a 2-core machine
    done = subprocess.run(["octave", "--no-gui", "--no-window-system", "-q", "evaluate.m"],
                          cwd=folder, timeout=600, capture_output=True, text=True, check=False)
    assert done.returncode == 0, done.stderr
    return folder


def _compare(folder: Path, name: str) -> None:
    ours = compile_ruleset(import_ruleset(folder / f"{name}.fis", dialect="octave"))
    rows = np.loadtxt(folder / f"{name}.in.csv", delimiter=",", ndmin=2)
    theirs = np.loadtxt(folder / f"{name}.out.csv", delimiter=",", ndmin=2)
    np.testing.assert_allclose(ours.infer(rows), theirs, rtol=0, atol=1e-6, equal_nan=True,
                               err_msg=name)


@pytest.mark.parametrize("name", sorted(set(EXAMPLES) - CUBED))
def test_toolkit_examples_give_octaves_numbers(octave: Path, name: str) -> None:
    _compare(octave, name)


@pytest.mark.parametrize("name", sorted(CUBED))
def test_toolkit_examples_with_cubes_are_refused_where_written(octave: Path, name: str) -> None:
    with pytest.raises(ConfigError) as caught:
        import_ruleset(octave / f"{name}.fis", dialect="octave")
    found = caught.value.diagnostics[0]
    assert found.code == "E081" and "x^3" in found.message
    assert ".3" in (octave / f"{name}.fis").read_text().splitlines()[found.location.line - 1]


def test_random_files_give_octaves_numbers(octave: Path) -> None:
    for k in range(GENERATED):
        _compare(octave, f"random{k}")

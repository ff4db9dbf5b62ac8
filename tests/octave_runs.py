"""Running Octave's fuzzy-logic-toolkit once on many FIS files (the tests marked octave).

    folder = evaluated_by_octave(tmp_path, {"name": fis_text, ...}, rng)
    folder / "name.in.csv", folder / "name.out.csv"   # the rows and evalfis(x, fis, 101)

Octave starts slowly, so one script reads every file with the toolkit's readfis and evaluates
each row with evalfis; a row it cannot evaluate (a Sugeno system where no rule fires stops
evalfis with an error) is NaN.
"""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from fis_generator import ranges

TOOLKIT = max((found for root in ("/usr/share/octave/packages", Path.home() / ".local/share/octave")
               for found in Path(root).glob("fuzzy-logic-toolkit-*")), default=None)
"""The installed toolkit's folder (its example files are read from there)."""
ROWS = 20
"""Random rows per file, uniform over its inputs' ranges."""

SCRIPT = """pkg load fuzzy-logic-toolkit
names = strsplit(fileread('names.txt'));
for i = 1:numel(names)
  if isempty(names{i}) continue; end
  fis = readfis([names{i} '.fis']);
  x = dlmread([names{i} '.in.csv'], ',');
  y = nan(rows(x), columns(fis.output));
  for r = 1:rows(x)
    try
      y(r, :) = evalfis(x(r, :), fis, 101);
    end
  end
  dlmwrite([names{i} '.out.csv'], y, 'precision', '%.17g');
end
"""


def evaluated_by_octave(folder: Path, texts: dict[str, str], rng: np.random.Generator) -> Path:
    """``folder`` with NAME.fis, NAME.in.csv (:data:`ROWS` random rows) and Octave's
    NAME.out.csv for every file of ``texts``; skips the test without octave and the toolkit."""
    if shutil.which("octave") is None or TOOLKIT is None:
        pytest.skip("needs octave and its fuzzy-logic-toolkit (apt install octave "
                    "octave-fuzzy-logic-toolkit)")
    for name, text in texts.items():
        (folder / f"{name}.fis").write_text(text, encoding="utf-8")
        bounds = ranges(text)
        rows = bounds[:, 0] + rng.random((ROWS, len(bounds))) * (bounds[:, 1] - bounds[:, 0])
        np.savetxt(folder / f"{name}.in.csv", rows, delimiter=",", fmt="%.17g")
    (folder / "names.txt").write_text(" ".join(texts), encoding="utf-8")
    (folder / "evaluate.m").write_text(SCRIPT, encoding="utf-8")
    done = subprocess.run(["octave", "--no-gui", "--no-window-system", "-q", "evaluate.m"],
                          cwd=folder, timeout=600,  # a hang guard: about 20 s here
                          capture_output=True, text=True, check=False)
    assert done.returncode == 0, done.stderr
    return folder

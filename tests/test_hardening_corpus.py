"""The negative corpus through the command line: every broken fixture, as users run it.

``tests/fixtures/invalid/NAME.yaml`` are broken rulesets and DSL snippets; their snapshots
``NAME.expected`` are checked by ``tests/test_validate.py`` against :func:`validate`.  Here the
same corpus goes through ``fuzzyengine validate``: in-process (:func:`fuzzyengine.cli.main`)
one fixture at a time, and once as a subprocess over the whole folder.  Each must print
exactly its snapshot, exit 1, and never show a Python traceback.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from fuzzyengine.cli import main

REPO = Path(__file__).resolve().parent.parent
CORPUS = REPO / "tests" / "fixtures" / "invalid"
FIXTURES = sorted(CORPUS.glob("*.yaml"))
WARNINGS_ONLY = {"semantic_coverage_gap", "semantic_warnings", "selector_unchosen_candidate"}
"""Fixtures of warnings alone (``load_with_diagnostics`` tests use them): valid, exit 0."""


def _relative(text: str) -> str:
    return text.replace(f"{REPO}{os.sep}", "")


def _summary(snapshot: str) -> str:
    """The summary line for a snapshot: its diagnostics are the lines of the form
    ``FILE:LINE:COL: error[...]`` (a message may quote such text, escaped, on its own line)."""
    heads = re.findall(r"^\S+:\d+:\d+: (error|warning)\[", snapshot, re.M)
    errors, warnings = heads.count("error"), heads.count("warning")
    status = "invalid" if errors else "valid"
    return (f"{status}: {errors} error{'s' * (errors != 1)}, "
            f"{warnings} warning{'s' * (warnings != 1)}\n")


def test_the_corpus_is_large_and_every_fixture_has_a_snapshot() -> None:
    assert len(FIXTURES) >= 80
    assert {p.stem for p in CORPUS.glob("*.expected")} == {p.stem for p in FIXTURES}


@pytest.mark.parametrize("fixture", FIXTURES, ids=lambda p: p.stem)
def test_the_cli_prints_the_snapshot_and_exits_1(fixture: Path, monkeypatch: pytest.MonkeyPatch,
                                                 capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.chdir(REPO)
    code = main(["validate", str(fixture.relative_to(REPO))])
    out, err = capsys.readouterr()
    snapshot = fixture.with_suffix(".expected").read_text(encoding="utf-8")
    assert _relative(out) == snapshot
    assert err == _summary(snapshot)
    assert code == (0 if fixture.stem in WARNINGS_ONLY else 1)
    assert "Traceback" not in out + err


def test_only_the_declared_fixtures_are_warnings_alone() -> None:
    alone = {p.stem for p in FIXTURES
             if ": error[" not in p.with_suffix(".expected").read_text(encoding="utf-8")}
    assert alone == WARNINGS_ONLY


def test_one_subprocess_over_the_whole_corpus_prints_every_snapshot_in_order() -> None:
    # The timeout is a hang guard: this took 7.7 s on this 2-core machine shared with other
    # work (load average about 5), 10 s pinned to one core beside a CPU hog: 30 times less.
    result = subprocess.run([sys.executable, "-m", "fuzzyengine.cli", "validate",
                             str(CORPUS.relative_to(REPO))], cwd=REPO, capture_output=True,
                            text=True, timeout=300, check=False)
    snapshots = "".join(p.with_suffix(".expected").read_text(encoding="utf-8") for p in FIXTURES)
    assert result.returncode == 1
    assert "Traceback" not in result.stdout + result.stderr
    assert _relative(result.stdout) == snapshots
    assert result.stderr == _summary(snapshots)

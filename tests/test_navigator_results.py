"""The navigator's headline result, cheaply: trained behaviours and the declared selector go
round the local minimum that stalls the force field (Beom & Cho 1995, IV-F, Figs. 16-17).

The full check - every seed 0-4, the full training budgets, both test worlds, the 20
random-start episodes - is a benchmark (benchmarks/bench_navigator_training.py, about four
minutes); here one fixed seed trains with a reduced budget (5,000 avoidance steps, 3 trials
per goal-seeking start: about 7 s).  With that budget seeds 0-4 all reach the goal.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from fuzzyengine.cli import main
from fuzzyengine.training.train import train

ROOT = Path(__file__).resolve().parent.parent
NAVIGATOR = ROOT / "rulesets" / "navigator" / "variant_fine_steering.yaml"
LOCAL_MINIMUM = str(ROOT / "worlds" / "local_minimum.yaml")


@pytest.fixture(scope="module")
def learned(tmp_path_factory: pytest.TempPathFactory) -> str:
    """Both behaviours of the shipped navigator, trained with seed 0 and a reduced budget."""
    out = tmp_path_factory.mktemp("navigator")
    train(NAVIGATOR, out, 0, steps=5000, trials=3)
    return str(out / "learned.yaml")


def run_json(capsys: pytest.CaptureFixture[str], *argv: str) -> dict:
    code = main(["run", *argv, "--json"])
    out, err = capsys.readouterr()
    assert (code, err) == (0, ""), err
    result: dict = json.loads(out)
    return result


def test_the_trained_navigator_goes_round_the_local_minimum(capsys, learned: str) -> None:
    result = run_json(capsys, learned, "--world", LOCAL_MINIMUM)
    assert (result["reached_goal"], result["collisions"], result["near_collisions"]) == \
        (True, 0, 0)
    assert result["switches"] >= 2          # it avoided the U and sought the goal again
    assert result["steps"] < 1000           # not by wandering: the straight line is 140 steps


def test_the_force_field_tuned_elsewhere_stalls_there(capsys, learned: str) -> None:
    result = run_json(capsys, learned, "--world", LOCAL_MINIMUM, "--controller", "force-field")
    assert (result["reached_goal"], result["stalled"]) == (False, True)


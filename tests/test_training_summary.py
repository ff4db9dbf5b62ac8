"""The end-of-training summary: figures derived by hand from made-up trial records."""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np

from fuzzyengine.learning.session import TrialRecord
from fuzzyengine.training.protocol import BehaviourTraining, Continuing, Curve, Episodic, WorldTrials
from fuzzyengine.training.summary import summarize
from fuzzyengine.training.train import Trained

EPISODIC = Episodic(goal="G", starts=("s1", "s2"), trials_per_start=2, order="round_robin",
                    max_steps=500)
CONTINUING = Continuing(steps=3000, first_start=None, steps_back=10, reverse_heading=True,
                        clearance=0.3, trapped=None)


def trained(protocol: Any, records: list[TrialRecord], total_steps: list[int],
            curve: Curve | None = None) -> Trained:
    """A Trained with only what the summary reads."""
    session = SimpleNamespace(agents=np.arange(len(total_steps)),
                              counters={"total_steps": np.array(total_steps)})
    training = BehaviourTraining("b", Path("w.yaml"), protocol, curve)
    return Trained(training, None, session, tuple(records))  # type: ignore[arg-type]


def record(trial: int, steps: int, failed: bool, cause: str, total: int, agent: int = 0
           ) -> TrialRecord:
    return TrialRecord(agent, trial, steps, failed, cause, total, 0)


def test_episodic_counts_and_a_last_trial_at_the_cap_warns() -> None:
    # round_robin over (s1, s2): trials 1, 3 from s1 and 2, 4 from s2; the last from s2 (4)
    # ended at the cap (no failure, no cause): 1 capped of 4, 1 failed (trial 1).
    records = [record(1, 30, True, "collision", 30), record(2, 200, False, "goal", 230),
               record(3, 100, False, "goal", 330), record(4, 500, False, "", 830)]
    summary = summarize(trained(EPISODIC, records, [830]))
    assert summary.line == ("b: 4 trials, 2 reached the goal, 1 failed, 1 ended at the step cap "
                            "(500 steps)")
    assert summary.warning == ("b: 1 of 4 trials ended at the step cap and 1 failed; the last "
                               "trial from 1 of 2 starts did not reach the goal: learning did "
                               "not take")


def test_episodic_without_a_miss_at_the_end_does_not_warn() -> None:
    records = [record(1, 500, False, "", 500), record(2, 200, False, "goal", 700),
               record(3, 100, False, "goal", 800), record(4, 50, False, "goal", 850)]
    assert summarize(trained(EPISODIC, records, [850])).warning is None


def test_continuing_rates_per_thousand_steps_in_the_first_and_last_window() -> None:
    # 3,000 steps, window 1,000: failures ending at steps 100, 400, 900 (first window: 3),
    # 2,500 (last window: 1) -> 3.0 and 1.0 per 1,000 steps; fewer at the end: no warning.
    records = [record(k + 1, 1, True, "collision", s) for k, s in enumerate((100, 400, 900, 2500))]
    summary = summarize(trained(CONTINUING, records, [3000], Curve((1000,), 0.5)))
    assert summary.line == ("b: 3,000 steps, 4 trials; failures per 1,000 steps 3.0 in the "
                            "first 1,000 steps, 1.0 in the last 1,000")
    assert summary.warning is None


def test_continuing_that_fails_as_often_at_the_end_warns() -> None:
    # two agents of 2,000 steps, window 500 (the first declared): agent 0 fails at 100 and
    # 1,900, agent 1 at 1,600 and 1,700 -> first 1 in 1,000 steps (1.0), last 3 in 1,000 (3.0).
    records = [record(1, 1, True, "c", 100), record(2, 1, True, "c", 1900),
               record(1, 1, True, "c", 1600, agent=1), record(2, 1, True, "c", 1700, agent=1)]
    summary = summarize(trained(CONTINUING, records, [2000, 2000], Curve((500, 1000), 0.5)))
    assert "1.0 in the first 500 steps, 3.0 in the last 500" in summary.line
    assert summary.warning == ("b: 3.0 failures per 1,000 steps in the last 500 steps, not "
                               "fewer than the 1.0 of the first: learning did not take")


def test_world_trials_report_the_longest_and_never_warn() -> None:
    records = [record(1, 40, True, "world", 40), record(2, 300, False, "", 340)]
    summary = summarize(trained(WorldTrials(2), records, [340]))
    assert summary == type(summary)("b: 2 trials, 1 failed, the longest 300 steps, the last "
                                    "300", None)
    agents = [*records, record(1, 7, True, "world", 7, agent=1)]
    assert summarize(trained(WorldTrials(2), agents, [340, 7])).line == (
        "b: 3 trials, 2 failed, the longest 300 steps, the last 7 to 300 (one per agent)")

"""What a training run learned, in a line per behaviour, and a warning where learning did not take.

``fuzzyengine train`` prints these at the end, so that a run whose learning failed says so
instead of leaving the user to find it in metrics.csv:

- a continuing protocol (one long run cut by failures): failures per 1,000 steps in the
  first and in the last window (the first declared curve window, else 1,000 steps); it warns
  when the last window fails at least as often as the first did;
- an episodic protocol (trials from start poses to a goal): trials that reached the goal,
  failed, or ended at the step cap; it warns when the last trial from some start ended at the
  cap or failed (the learned behaviour still misses from there);
- world trials (a plant with its own trials, e.g. the cart-pole): trials, failures, the
  longest trial and the last; no warning (reaching the world's step limit is its success).

Counts are over all agents.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from ..learning.session import TrialRecord
from .protocol import Continuing, Episodic, WorldTrials
from .train import Trained

DEFAULT_WINDOW = 1000
"""Steps per window of a continuing protocol without a declared curve."""


@dataclass(frozen=True)
class Summary:
    """One behaviour's line, and its warning if learning did not take (else None)."""

    line: str
    warning: str | None


def summarize(trained: Trained) -> Summary:
    """The summary of one behaviour's training (module docstring)."""
    protocol, name = trained.training.protocol, trained.training.behaviour
    records = trained.records
    if isinstance(protocol, Episodic):
        return _episodic(name, records, protocol, len(trained.session.agents))
    if isinstance(protocol, Continuing):
        curve = trained.training.curve
        window = curve.windows[0] if curve is not None and curve.windows else DEFAULT_WINDOW
        steps = trained.session.counters["total_steps"].tolist()
        return _continuing(name, records, [int(s) for s in steps], window)
    assert isinstance(protocol, WorldTrials)
    return _world_trials(name, records)


def _world_trials(name: str, records: Sequence[TrialRecord]) -> Summary:
    """Trials, failures, the longest trial and the last (of each agent: what learning came
    to); never a warning."""
    longest = max((r.steps for r in records), default=0)
    line = (f"{name}: {len(records):,} trials, {sum(r.failed for r in records):,} failed, "
            f"the longest {longest:,} steps")
    last = {r.agent: r.steps for r in sorted(records, key=lambda r: (r.agent, r.trial))}
    if len(last) == 1:
        line += f", the last {next(iter(last.values())):,}"
    elif last:
        line += f", the last {min(last.values()):,} to {max(last.values()):,} (one per agent)"
    return Summary(line, None)


def _episodic(name: str, records: Sequence[TrialRecord], protocol: Episodic,
              agents: int) -> Summary:
    """Reached, failed and capped trials; a warning if the last trial from some start (of
    some agent) ended at the cap or failed."""
    capped = sum(_at_cap(r) for r in records)
    reached = sum(r.cause == "goal" for r in records)
    failed = sum(r.failed for r in records)
    line = (f"{name}: {len(records):,} trials, {reached:,} reached the goal, {failed:,} failed, "
            f"{capped:,} ended at the step cap ({protocol.max_steps:,} steps)")
    last: dict[tuple[int, str], TrialRecord] = {}
    for record in sorted(records, key=lambda r: (r.agent, r.trial)):
        last[record.agent, protocol.start_of(record.trial - 1)] = record
    missed = [r for r in last.values() if r.failed or _at_cap(r)]
    warning = None
    if missed:
        warning = (f"{name}: {capped:,} of {len(records):,} trials ended at the step cap and "
                   f"{failed:,} failed; the last trial from {len(missed)} of "
                   f"{len(last)} starts{f' (over {agents} agents)' if agents > 1 else ''} did "
                   "not reach the goal: learning did not take")
    return Summary(line, warning)


def _at_cap(record: TrialRecord) -> bool:
    """Whether an episodic trial ended at its step cap (neither the goal nor a failure)."""
    return not record.failed and record.cause == ""


def _continuing(name: str, records: Sequence[TrialRecord], steps: Sequence[int],
                window: int) -> Summary:
    """Failures per 1,000 steps in the first and the last window of every agent's run; a
    warning if the last is not below the first."""
    first = last = 0
    covered_first = covered_last = 0
    for agent, total in enumerate(steps):
        start_last = max(total - window, 0)
        failures = [r.total_steps for r in records if r.failed and r.agent == agent]
        first += sum(s <= window for s in failures)
        last += sum(s > start_last for s in failures)
        covered_first += min(window, total)
        covered_last += total - start_last
    rate_first = 1000 * first / covered_first if covered_first else 0.0
    rate_last = 1000 * last / covered_last if covered_last else 0.0
    line = (f"{name}: {sum(steps):,} steps, {len(records):,} trials; failures per 1,000 steps "
            f"{rate_first:.1f} in the first {window:,} steps, {rate_last:.1f} in the last "
            f"{window:,}")
    warning = None
    if rate_last > 0 and rate_last >= rate_first:
        warning = (f"{name}: {rate_last:.1f} failures per 1,000 steps in the last {window:,} "
                   f"steps, not fewer than the {rate_first:.1f} of the first: learning did "
                   "not take")
    return Summary(line, warning)

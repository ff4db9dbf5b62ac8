"""fuzzyengine.progress: a tqdm bar on a terminal, plain periodic lines elsewhere, nothing when
quiet; rates measured from the first update, on a clock the tests control."""

from __future__ import annotations

import io
from collections.abc import Iterator

import pytest

from fuzzyengine import progress
from fuzzyengine.progress import Progress


class Terminal(io.StringIO):
    """A stream that says it is a terminal."""

    def isatty(self) -> bool:
        return True


@pytest.fixture
def clock(monkeypatch: pytest.MonkeyPatch) -> Iterator[list[float]]:
    """A clock set by hand: ``clock[0]`` is the time in seconds."""
    now = [100.0]
    monkeypatch.setattr(progress, "clock", lambda: now[0])
    yield now


def test_plain_lines_every_few_seconds_and_at_the_end(clock: list[float]) -> None:
    stream = io.StringIO()
    bar = Progress("train avoidance", 1000, "steps", stream=stream)
    for time, done in ((0.0, 0), (1.0, 100), (3.5, 350), (4.0, 400)):
        clock[0] = 100.0 + time
        bar.update(done, failures=int(done // 100))
    clock[0] = 105.0
    bar.update(500, failures=5, trapped=1)
    bar.close()
    bar.close()                                             # once only
    assert stream.getvalue().splitlines() == [
        "train avoidance: 350/1,000 steps (35%), 100 steps/s, ETA 6 s, failures=3",
        "train avoidance: 500/1,000 steps (50%), 100 steps/s, ETA 5 s, failures=5, trapped=1"]


def test_the_rate_of_a_resumed_task_counts_only_this_run(clock: list[float]) -> None:
    stream = io.StringIO()
    with Progress("train balance", 100, "trials", stream=stream) as bar:
        bar.update(60, steps=12_000)                        # resumed at 60 trials
        clock[0] += 10.0
        bar.update(80, steps=15_500)
    assert stream.getvalue() == ("train balance: 80/100 trials (80%), 2 trials/s, ETA 10 s, "
                                 "steps=15,500\n")


def test_without_a_total_there_is_no_eta(clock: list[float]) -> None:
    stream = io.StringIO()
    with Progress("reproduce", None, "runs", stream=stream) as bar:
        bar.update(0)
        clock[0] += 4.0
        bar.update(2.5, mean=0.125)
    assert stream.getvalue() == "reproduce: 2.5 runs, 37.5 runs/min, mean=0.125\n"  # < 1/s


def test_quiet_shows_nothing_even_on_a_terminal(clock: list[float]) -> None:
    stream = Terminal()
    with Progress("train", 10, "steps", quiet=True, stream=stream) as bar:
        for done in range(11):
            clock[0] += 5.0
            bar.update(done, failures=1)
    assert stream.getvalue() == ""


def test_a_terminal_gets_a_tqdm_bar_with_fields(clock: list[float]) -> None:
    stream = Terminal()
    with Progress("train avoidance", 100, "steps", stream=stream) as bar:
        bar.update(0)
        bar.update(50, failures=3)
        bar.update(100, failures=4)
    shown = stream.getvalue().split("\r")[-1]
    assert shown.startswith("train avoidance: 100%|")
    assert "100/100" in shown and "steps/s" in shown and "failures=4" in shown


def test_nothing_is_printed_before_the_first_update(clock: list[float]) -> None:
    for stream in (io.StringIO(), Terminal()):
        Progress("train", 10, "steps", stream=stream).close()
        assert stream.getvalue() == ""

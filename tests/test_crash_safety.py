"""Crash safety of ``fuzzyengine train`` (issue 8, item 4), with real processes and signals.

A training killed with SIGKILL at moments drawn from a fixed seed always leaves a checkpoint
that loads and a metrics.jsonl whose rows are a prefix of the uninterrupted run's; running the
same command again resumes, and the final checkpoint, learned.yaml, metrics.csv and
metrics.jsonl are bit-identical to an uninterrupted run's.  Ctrl-C (SIGINT) and SIGTERM save a
checkpoint at the current step and exit cleanly (130, 143) without a traceback; a stop signal
that is ignored when training starts (SIGINT in a background job: ``fuzzyengine train ... &``
from a script) stays ignored.

The suite itself may run with SIGINT ignored (a background job, CI without a terminal), and a
child inherits that: the trainings that are to be stopped by a signal are started with the
stop signals at their defaults, as at a terminal (:func:`at_a_terminal`), and the in-process
ones install the handlers they expect, so none depends on how pytest was started.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from types import FrameType

import numpy as np
import pytest

from fuzzyengine.learning.checkpoint import load_checkpoint
from fuzzyengine.training.resumable import TrainingInterrupted
from fuzzyengine.training.train import train

ROOT = Path(__file__).resolve().parent.parent
RULESET = ROOT / "rulesets" / "cartpole" / "cartpole.yaml"
WORLD = ROOT / "worlds" / "cartpole.yaml"
TRIALS = 60
"""Trials of every run here: 6,268 steps (about 1 s), the pole learning as it goes."""
RESULTS = ("learned.yaml", "metrics.csv", "metrics.jsonl")
KILLS = 4
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


def command(out: Path, *extra: str) -> list[str]:
    """``fuzzyengine train`` of the cart-pole into ``out``."""
    return [sys.executable, "-m", "fuzzyengine.cli", "train", str(RULESET), "--world",
            str(WORLD), "--trials", str(TRIALS), "--out", str(out), *extra]


def at_a_terminal() -> None:
    """In a child, before it runs the command: SIGINT and SIGTERM at their defaults, as a shell
    at a terminal starts a command, whatever the test process inherited (a background job's
    SIGINT is ignored, and so would be its children's)."""
    for number in STOP_SIGNALS:
        signal.signal(number, signal.SIG_DFL)


@contextmanager
def handling(number: int, handler: Callable[[int, FrameType | None], object] | int
             ) -> Iterator[None]:
    """Within, ``handler`` handles signal ``number``; the previous handler after."""
    previous = signal.signal(number, handler)
    try:
        yield
    finally:
        signal.signal(number, previous)


def not_reached(number: int, _frame: FrameType | None) -> None:
    """A handler for the test's own signals while training runs: training replaces it and
    puts it back, so it is never called."""
    raise AssertionError(f"{signal.Signals(number).name} reached the test's handler")


@pytest.fixture(scope="module")
def reference(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The folder of an uninterrupted run (in this process: the same code and seed)."""
    out = tmp_path_factory.mktemp("reference")
    train(RULESET, out, 0, world=WORLD, trials=TRIALS)
    return out


def assert_same_results(folder: Path, reference: Path) -> None:
    """The checkpoint's arrays and metadata and every result file are bit-identical."""
    arrays, metadata = load_checkpoint(folder / "checkpoint-balance.npz")
    expected, expected_metadata = load_checkpoint(reference / "checkpoint-balance.npz")
    assert arrays.keys() == expected.keys() and metadata == expected_metadata
    for name, values in expected.items():
        assert arrays[name].dtype == values.dtype and arrays[name].tobytes() == values.tobytes()
    for name in RESULTS:
        assert (folder / name).read_bytes() == (reference / name).read_bytes(), name


def saved(path: Path) -> tuple[int, int] | None:
    """Which checkpoint file is at ``path`` (inode and modification time), if any."""
    try:
        status = path.stat()
    except FileNotFoundError:
        return None
    return status.st_ino, status.st_mtime_ns


def complete_lines(path: Path) -> list[bytes]:
    """The lines of ``path`` that end with a newline (a killed writer may leave a torn one)."""
    lines = path.read_bytes().splitlines(keepends=True) if path.exists() else []
    return [line for line in lines if line.endswith(b"\n")]


def wait_for(condition: object, process: subprocess.Popen[bytes], timeout: float = 120.0
             ) -> bool:
    """Poll ``condition()`` until true (True) or ``process`` ends (False).  ``timeout`` is a
    hang guard: the longest wait here took 3.1 s on this 2-core machine shared with other
    work (load average about 5), 5.0 s pinned to one core beside a CPU hog: 24 times less."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if callable(condition) and condition():
            return True
        if process.poll() is not None:
            return False
        time.sleep(0.005)
    raise AssertionError("training made no progress in time")


def test_sigkill_at_random_moments_then_resume_equals_an_uninterrupted_run(
        tmp_path: Path, reference: Path) -> None:
    out = tmp_path / "killed"
    checkpoint = out / "checkpoint-balance.npz"
    expected_rows = (reference / "metrics.jsonl").read_bytes().splitlines(keepends=True)
    rng = np.random.default_rng(20261213)
    kills = 0
    for _ in range(KILLS):
        before = saved(checkpoint)
        process = subprocess.Popen(command(out, "--quiet", "--checkpoint-every", "300"),
                                   stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        if wait_for(lambda before=before: saved(checkpoint) != before, process):
            time.sleep(rng.uniform(0.0, 0.4))  # a moment after this process's first save
            process.send_signal(signal.SIGKILL)
        _, err = process.communicate()
        if process.returncode == 0:
            break                                  # it finished first: nothing left to kill
        assert process.returncode == -signal.SIGKILL, err.decode()
        kills += 1
        _, metadata = load_checkpoint(checkpoint)  # always a whole checkpoint
        rows = complete_lines(out / "metrics.jsonl")
        assert rows == expected_rows[:len(rows)]   # nothing duplicated, nothing out of order
        assert len(rows) >= sum(metadata["trials"])  # every checkpointed trial was logged
    assert kills >= 1
    (out / ".checkpoint-balance.npz.stale0000.tmp").write_bytes(b"half a checkpoint")  # a torn write
    finished = subprocess.run(command(out, "--quiet", "--checkpoint-every", "300"),
                              capture_output=True, check=False)
    assert finished.returncode == 0, finished.stderr.decode()
    assert_same_results(out, reference)
    assert not list(out.glob(".*.tmp"))


@pytest.mark.parametrize(("number", "code"), [(signal.SIGINT, 130), (signal.SIGTERM, 143)],
                         ids=["SIGINT", "SIGTERM"])
def test_a_stop_signal_saves_the_current_step_and_exits_cleanly(
        tmp_path: Path, reference: Path, number: signal.Signals, code: int) -> None:
    out = tmp_path / "stopped"
    log = out / "metrics.jsonl"
    lines = int(np.random.default_rng(number).integers(5, 30))
    # No periodic checkpoint: the one found afterwards was saved on the signal.
    process = subprocess.Popen(command(out, "--checkpoint-every", "1000000"),
                               stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                               preexec_fn=at_a_terminal)
    assert wait_for(lambda: len(complete_lines(log)) >= lines, process)
    process.send_signal(number)
    _, err = process.communicate()
    stderr = err.decode()
    assert process.returncode == code, stderr
    assert "Traceback" not in stderr
    _, metadata = load_checkpoint(out / "checkpoint-balance.npz")
    steps = metadata["total_steps"][0]
    assert (f"fuzzyengine train: stopped by {number.name} after {steps:,} steps; checkpoint "
            f"saved to {out / 'checkpoint-balance.npz'}; run the same command again to resume") in stderr
    assert steps > 0 and len(complete_lines(log)) == metadata["trials"][0]
    resumed = subprocess.run(command(out, "--quiet"), capture_output=True, check=False)
    assert resumed.returncode == 0, resumed.stderr.decode()
    assert_same_results(out, reference)


def test_interrupted_in_process_at_a_known_step_resumes_identically(
        tmp_path: Path, reference: Path) -> None:
    def interrupt(record: object) -> None:
        if getattr(record, "trial", 0) == 25:
            os.kill(os.getpid(), signal.SIGINT)

    with handling(signal.SIGINT, not_reached), handling(signal.SIGTERM, not_reached):
        with pytest.raises(TrainingInterrupted) as raised:
            train(RULESET, tmp_path, 0, world=WORLD, trials=TRIALS, progress=interrupt,
                  checkpoint_every=10**6)
        assert raised.value.signal_number == signal.SIGINT
        _, metadata = load_checkpoint(tmp_path / "checkpoint-balance.npz")
        assert metadata["trials"] == [25]                     # saved at the step trial 25 ended
        assert raised.value.steps == metadata["total_steps"][0]
        assert all(signal.getsignal(n) is not_reached for n in STOP_SIGNALS)  # handlers restored
    train(RULESET, tmp_path, 0, world=WORLD, trials=TRIALS)
    assert_same_results(tmp_path, reference)


class StillTrainingError(Exception):
    """Training went on to the trial the test waited for."""


@pytest.mark.parametrize("number", STOP_SIGNALS, ids=lambda n: signal.Signals(n).name)
def test_a_stop_signal_ignored_before_training_stays_ignored(
        tmp_path: Path, number: signal.Signals) -> None:
    def interrupt(record: object) -> None:
        trial = getattr(record, "trial", 0)
        if trial == 25:
            os.kill(os.getpid(), number)
        if trial == 30:                                   # five trials on: not stopped
            raise StillTrainingError

    with handling(number, signal.SIG_IGN):
        try:  # a TrainingInterrupted is a KeyboardInterrupt: it would stop the whole session
            with pytest.raises(StillTrainingError):
                train(RULESET, tmp_path, 0, world=WORLD, trials=TRIALS, progress=interrupt,
                      checkpoint_every=10**6)
        except TrainingInterrupted as stopped:
            pytest.fail(f"the ignored {number.name} stopped training: {stopped}")
        assert signal.getsignal(number) is signal.SIG_IGN

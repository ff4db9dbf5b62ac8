"""Batch scoring on a real Dask cluster (``distributed.LocalCluster``: a scheduler and worker
processes on the loopback address) gives the bytes scoring in this process gives, reports a
bad row by its line, keeps a bounded number of chunks in flight, and says what to install
when Dask is missing."""

from __future__ import annotations

import pickle
import sys
from functools import partial
from pathlib import Path

import numpy as np
import pytest
from test_cluster_helpers import loopback_cluster

from fuzzyengine.cli import main
from fuzzyengine.cluster import SCHEDULER_VARIABLE, ordered_results
from fuzzyengine.commands.batch_csv import CHUNK_ROWS
from fuzzyengine.errors import InputError, NoRuleFiredError

distributed = pytest.importorskip("distributed", reason="the cluster under test is Dask's")

ROOT = Path(__file__).resolve().parent.parent
TIPPER = str(ROOT / "rulesets/examples/tipper.yaml")
ROWS = 2 * CHUNK_ROWS + 1000
"""Three chunks: the cluster scores them as three tasks, possibly out of order."""


@pytest.fixture(scope="module")
def scheduler(tmp_path_factory: pytest.TempPathFactory) -> str:
    """The address of a LocalCluster of two single-threaded worker processes."""
    with loopback_cluster(tmp_path_factory.mktemp("cluster")) as cluster:
        yield cluster.scheduler_address


@pytest.fixture(scope="module")
def batch(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A CSV of ROWS tipper inputs (the last ones outside the universe: clamped)."""
    x = np.random.default_rng(31).uniform(-1.0, 11.0, (ROWS, 2))
    path = tmp_path_factory.mktemp("cluster") / "in.csv"
    path.write_text("service,food\n" + "".join(f"{a!r},{b!r}\n" for a, b in x.tolist()),
                    encoding="utf-8")
    return path


def scored(tmp_path: Path, source: Path, *options: str) -> bytes:
    """The file ``infer --batch`` writes with ``options``."""
    out = tmp_path / f"out{len(list(tmp_path.iterdir()))}{source.suffix}"
    assert main(["infer", TIPPER, "--batch", str(source), "-o", str(out), *options]) == 0
    return out.read_bytes()


def test_a_csv_scored_on_the_cluster_is_the_file_scored_here(tmp_path: Path, batch: Path,
                                                             scheduler: str) -> None:
    here = scored(tmp_path, batch)
    assert here.count(b"\n") == ROWS + 1
    assert scored(tmp_path, batch, "--scheduler", scheduler) == here
    assert scored(tmp_path, batch, "--scheduler", scheduler, "--backend", "numba") == here


def test_the_environment_names_the_scheduler_too(tmp_path: Path, batch: Path, scheduler: str,
                                                 monkeypatch: pytest.MonkeyPatch) -> None:
    here = scored(tmp_path, batch)
    monkeypatch.setenv(SCHEDULER_VARIABLE, scheduler)
    assert scored(tmp_path, batch) == here


def test_workers_start_a_local_cluster_of_their_own(tmp_path: Path) -> None:
    source = tmp_path / "small.csv"
    source.write_text("service,food\n3,8\n9,1\n", encoding="utf-8")
    assert scored(tmp_path, source, "--workers", "1") == scored(tmp_path, source)


def test_a_parquet_file_scored_on_the_cluster_is_the_file_scored_here(tmp_path: Path,
                                                                      scheduler: str) -> None:
    pa = pytest.importorskip("pyarrow")
    pq = pytest.importorskip("pyarrow.parquet")
    x = np.random.default_rng(32).uniform(0.0, 10.0, (ROWS, 2))
    source = tmp_path / "in.parquet"
    pq.write_table(pa.table({"service": x[:, 0], "food": x[:, 1]}), source)
    here = pq.read_table(pa.BufferReader(scored(tmp_path, source)))
    there = pq.read_table(pa.BufferReader(scored(tmp_path, source, "--scheduler", scheduler)))
    assert here.num_rows == ROWS and there.equals(here)


@pytest.mark.parametrize(("chunk", "line", "words", "then_unreadable"), [
    (1, "nan,5\n", "NaN", False),  # the tipper's policy refuses it: a worker's error, its row
    (2, "3\n", "expected 2 numeric columns", False),  # the reader's, while chunks are in flight
    (1, "nan,5\n", "NaN", True)])  # and a row the reader refuses in the next chunk too
def test_a_bad_row_in_a_later_chunk_is_named_by_its_line_and_nothing_is_written(
        tmp_path: Path, batch: Path, scheduler: str, capsys: pytest.CaptureFixture[str],
        chunk: int, line: str, words: str, then_unreadable: bool) -> None:
    """A bad row 5 rows into a later chunk: the message names its line, as scoring here does;
    so it does when the next chunk cannot be read, though the cluster reads that chunk while
    the bad one is scored."""
    lines = batch.read_text(encoding="utf-8").splitlines(keepends=True)
    bad = 1 + chunk * CHUNK_ROWS + 5  # index in lines: the header is line 1
    lines[bad] = line
    if then_unreadable:
        lines[bad + CHUNK_ROWS] = "3\n"
    source = tmp_path / "bad.csv"
    source.write_text("".join(lines), encoding="utf-8")
    messages = []
    for options in ([], ["--scheduler", scheduler]):
        out = tmp_path / "out.csv"
        assert main(["infer", TIPPER, "--batch", str(source), "-o", str(out), *options]) == 1
        assert not out.exists()
        messages.append(capsys.readouterr().err)
    assert messages[0] == messages[1]
    assert f"bad.csv:{bad + 1}: " in messages[0] and words in messages[0]


def test_no_more_than_the_bound_is_in_flight(scheduler: str) -> None:
    """Items are taken from the stream only as results go out: at most ``in_flight`` ahead."""
    taken = []

    def items():
        for k in range(12):
            taken.append(k)
            yield k

    with distributed.Client(scheduler) as client:
        results = ordered_results(client, pow, 2, items(), in_flight=3)
        first = next(results)
        ahead = len(taken)
        rest = list(results)
    assert [first, *rest] == [2 ** k for k in range(12)]
    assert ahead == 3


def test_policy_errors_keep_their_row_across_processes() -> None:
    for error in (InputError("outside", 7), NoRuleFiredError("none fired", 9)):
        copy = pickle.loads(pickle.dumps(error))
        assert (type(copy), str(copy), copy.row) == (type(error), str(error), error.row)


def test_cluster_options_are_usage_errors_where_they_cannot_apply(
        tmp_path: Path, batch: Path, monkeypatch: pytest.MonkeyPatch,
        capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["infer", TIPPER, "--input", "service=3", "--input", "food=8",
                 "--workers", "2"]) == 2
    assert "give --batch" in capsys.readouterr().err
    assert main(["infer", TIPPER, "--batch", str(batch), "--workers", "2",
                 "--scheduler", "tcp://127.0.0.1:1"]) == 2
    assert "not both" in capsys.readouterr().err
    monkeypatch.setitem(sys.modules, "distributed", None)  # as if dask were not installed
    assert main(["infer", TIPPER, "--batch", str(batch), "-o", str(tmp_path / "o.csv"),
                 "--workers", "2"]) == 2
    assert "pip install 'fuzzyengine[dask]'" in capsys.readouterr().err
    assert not (tmp_path / "o.csv").exists()


def _square_after(job: tuple[int, float]) -> int:
    """A job whose running time varies, so that jobs finish out of order."""
    import time

    value, pause = job
    time.sleep(pause)
    return value * value


def test_jobs_give_their_results_in_job_order_wherever_they_ran(scheduler: str) -> None:
    """In this process, in a local pool and on the cluster: the same list, in job order,
    though the jobs finish in another; ``done`` once per job."""
    from fuzzyengine.cluster import gathered

    jobs = [(k, 0.02 * ((7 * k) % 5)) for k in range(10)]
    expected = [k * k for k in range(10)]
    with distributed.Client(scheduler) as client:
        for processes, on in ((1, None), (2, None), (2, client)):
            calls: list[int] = []
            assert gathered(_square_after, jobs, processes, on, partial(calls.append, 1)) == expected
            assert len(calls) == len(jobs)

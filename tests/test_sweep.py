"""fuzzyengine sweep: a tiny declared sweep (2 variants x 1 world x 2 seeds, 300 steps each).

Checks the files written, that the summary's median [min, max] are those of the task files,
that overrides reach the training and that their errors are located in the sweep file, that a
re-run skips finished tasks (and runs only what a change of the spec added), that a failed task
is reported while the others finish (exit 1), and that the results are the same in one process,
in two, on a real Dask LocalCluster, and when a worker of that cluster is killed mid-sweep.
"""

from __future__ import annotations

import csv
import json
import shutil
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from test_cluster_helpers import killing_a_busy_worker, loopback_cluster

from fuzzyengine.cli import main
from fuzzyengine.config.source import load_document, overlaid, parse_yaml, subdocument
from fuzzyengine.errors import ConfigError
from fuzzyengine.sweeps import load_sweep, sweep

ROOT = Path(__file__).resolve().parent.parent
NAVIGATOR = ROOT / "rulesets" / "navigator" / "ruleset.yaml"
WORLDS = ROOT / "worlds"
METRICS = ["training/avoidance/failures", "unseen/unseen/path_length_m",
           "starts/learned/failed", "frozen/avoidance/failures_per_1000_steps"]

TINY = f"""\
kind: sweep
name: tiny
description: The navigator's avoidance for 300 steps, as declared and without actor learning.
seeds: 2
training: {{behaviours: [avoidance], steps: 300}}
variants:
  declared: {{ruleset: {NAVIGATOR}}}
  frozen_actor:
    ruleset: {NAVIGATOR}
    overrides:
      learning: {{behaviours: {{avoidance: {{parameters: {{alpha: 0.0}}}}}}}}
worlds:
  paper: {WORLDS / 'paper_training.yaml'}
evaluations:
  unseen:
    kind: episodes
    controller: {{controller: avoidance}}
    max_steps: 60
    runs: {{unseen: {{world: {WORLDS / 'new_environment.yaml'}, start: S}}}}
  starts:
    kind: random_starts
    world: {WORLDS / 'new_environment.yaml'}
    episodes: 3
    max_steps: 40
    controllers: {{learned: {{controller: avoidance}}}}
  frozen:
    kind: noise_free
    steps: 200
metrics: [{", ".join(METRICS)}]
"""
KEYS = [f"{v}/paper/seed-{s}" for v in ("declared", "frozen_actor") for s in (0, 1)]


def write_spec(folder: Path, text: str = TINY) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "tiny.yaml"
    path.write_text(text, encoding="utf-8")
    return path


def task_metrics(out: Path) -> dict[str, dict[str, Any]]:
    """Each task's metrics by its key (the timings left out: they are the run's, not the
    task's)."""
    return {key: json.loads((out / "tasks" / f"{key}.json").read_text())["metrics"]
            for key in KEYS}


@pytest.fixture(scope="module")
def swept(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """The tiny sweep run in this process (API) and in two processes (the command line)."""
    base = tmp_path_factory.mktemp("sweep")
    spec = write_spec(base)
    done = sweep(spec, base / "one")
    assert (done.tasks, done.ran, done.resumed, done.failed) == (4, 4, 0, ())
    assert main(["sweep", str(spec), "--out", str(base / "two"), "--jobs", "2",
                 "--quiet"]) == 0
    return {"spec": spec, "one": base / "one", "two": base / "two"}


def test_a_sweep_writes_a_file_per_task_the_learned_rules_and_the_summary(
        swept: dict[str, Path]) -> None:
    out = swept["one"]
    for key in KEYS:
        document = json.loads((out / "tasks" / f"{key}.json").read_text())
        variant, world, seed = key.split("/")
        assert (document["task"]["variant"], document["task"]["world"],
                f"seed-{document['task']['seed']}") == (variant, world, seed)
        assert set(METRICS) <= set(document["metrics"])
        assert (out / "learned" / key / "learned.yaml").is_file()
        assert (out / "learned" / key / "metrics.csv").is_file()
    assert (out / "summary.csv").is_file() and (out / "summary.md").is_file()
    assert not (out / "failed.json").exists()
    pytest.importorskip("matplotlib")
    for metric in METRICS:
        assert (out / "figures" / f"{metric.replace('/', '-')}.png").stat().st_size > 1000


def test_the_summary_is_the_median_min_and_max_over_seeds_of_the_task_files(
        swept: dict[str, Path]) -> None:
    out = swept["one"]
    metrics = task_metrics(out)
    with (out / "summary.csv").open() as handle:
        rows = list(csv.DictReader(handle))
    assert [(r["variant"], r["world"], r["seeds"]) for r in rows] == [
        ("declared", "paper", "2"), ("frozen_actor", "paper", "2")]
    for row in rows:
        for metric in METRICS:
            values = [metrics[f"{row['variant']}/paper/seed-{s}"][metric] for s in (0, 1)]
            assert float(row[f"{metric} median"]) == pytest.approx(np.median(values))
            assert float(row[f"{metric} min"]) == min(values)
            assert float(row[f"{metric} max"]) == max(values)
    text = (out / "summary.md").read_text()
    assert "| declared | paper | 2 |" in text and "| frozen_actor | paper | 2 |" in text


def test_an_override_reaches_the_training(swept: dict[str, Path]) -> None:
    """Alpha = 0 (eq. 24): the actor never learns, so every rule keeps its initial centre whatever the
    seed, while the declared variant's learned rules differ from seed to seed."""

    def rules(variant: str, seed: int) -> list[str]:
        text = (swept["one"] / "learned" / variant / "paper" / f"seed-{seed}" /
                "learned.yaml").read_text()
        return [line for line in text.splitlines() if "Learned by" not in line]

    assert rules("frozen_actor", 0) == rules("frozen_actor", 1)
    assert rules("declared", 0) != rules("declared", 1)
    task = json.loads((swept["one"] / "tasks/frozen_actor/paper/seed-0.json").read_text())
    assert task["task"]["overrides"] == {
        "learning": {"behaviours": {"avoidance": {"parameters": {"alpha": 0.0}}}}}


def test_an_overlay_merges_over_the_ruleset_and_locates_its_values_in_its_file() -> None:
    sweep_text = "o:\n  learning: {behaviours: {avoidance: {parameters: {alpha: -1}}}}\n"
    overrides = subdocument(parse_yaml(sweep_text, "sweep.yaml"), ("o",))
    with overlaid(NAVIGATOR, overrides):
        document = load_document(NAVIGATOR)
        with pytest.raises(ConfigError) as caught:
            from fuzzyengine.config.validation import load

            load(NAVIGATOR)
    parameters = document.data["learning"]["behaviours"]["avoidance"]["parameters"]
    assert parameters["alpha"] == -1 and parameters["beta"] == 0.8  # the rest as declared
    assert str(caught.value).startswith("sweep.yaml:2:")
    assert load_document(NAVIGATOR).data["learning"]["behaviours"]["avoidance"][
        "parameters"]["alpha"] == 0.8  # only within the context


def test_results_do_not_depend_on_the_number_of_processes(swept: dict[str, Path]) -> None:
    assert task_metrics(swept["one"]) == task_metrics(swept["two"])
    assert (swept["one"] / "summary.csv").read_text() == (swept["two"] / "summary.csv").read_text()


def test_a_rerun_skips_finished_tasks_and_runs_what_the_spec_added(
        swept: dict[str, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "out"
    shutil.copytree(swept["one"], out)
    before = {key: (out / "tasks" / f"{key}.json").stat().st_mtime_ns for key in KEYS}
    assert main(["sweep", str(swept["spec"]), "--out", str(out), "--quiet"]) == 0
    assert "4 tasks: 0 run, 4 finished before, 0 failed" in capsys.readouterr().err
    assert {key: (out / "tasks" / f"{key}.json").stat().st_mtime_ns for key in KEYS} == before
    # a third seed, and the frozen variant's override changed: only those tasks run
    changed = TINY.replace("seeds: 2", "seeds: 3").replace("alpha: 0.0", "alpha: 0.1")
    spec = write_spec(tmp_path / "changed", changed)
    done = sweep(spec, out)
    assert (done.tasks, done.ran, done.resumed) == (6, 4, 2)
    assert (out / "tasks" / "declared/paper/seed-2.json").is_file()
    assert json.loads((out / "tasks/frozen_actor/paper/seed-0.json").read_text())[
        "task"]["overrides"]["learning"]["behaviours"]["avoidance"]["parameters"]["alpha"] == 0.1


def test_a_failed_task_is_reported_the_others_finish_and_a_rerun_completes(
        swept: dict[str, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """A file where one task's learned folder must go: that task fails (an OSError), is
    reported with its parameters, and the sweep exits 1 with every other task's result."""
    out = tmp_path / "out"
    blocker = out / "learned" / "frozen_actor" / "paper" / "seed-1"
    blocker.parent.mkdir(parents=True)
    blocker.write_text("in the way\n")
    assert main(["sweep", str(swept["spec"]), "--out", str(out), "--quiet"]) == 1
    err = capsys.readouterr().err
    assert "4 tasks: 4 run, 0 finished before, 1 failed" in err
    assert "task frozen_actor/paper/seed-1 failed: FileExistsError" in err
    failed = json.loads((out / "failed.json").read_text())
    assert [(f["task"]["variant"], f["task"]["seed"]) for f in failed] == [("frozen_actor", 1)]
    assert "## Failed tasks (1)" in (out / "summary.md").read_text()
    assert sorted(p.relative_to(out / "tasks").as_posix() for p in out.glob("tasks/*/*/*")) \
        == [f"{key}.json" for key in KEYS if key != "frozen_actor/paper/seed-1"]
    blocker.unlink()
    done = sweep(swept["spec"], out)
    assert (done.ran, done.resumed, done.failed) == (1, 3, ())
    assert not (out / "failed.json").exists()
    assert task_metrics(out) == task_metrics(swept["one"])


def test_results_on_a_dask_cluster_are_the_results_here(swept: dict[str, Path],
                                                         tmp_path: Path) -> None:
    """The tasks on a real LocalCluster (sweep --workers 2): the same task results."""
    pytest.importorskip("distributed", reason="the cluster is Dask's")
    out = tmp_path / "dask"
    assert main(["sweep", str(swept["spec"]), "--out", str(out), "--workers", "2",
                 "--quiet"]) == 0
    assert task_metrics(out) == task_metrics(swept["one"])


def test_a_worker_killed_mid_sweep_loses_nothing_and_repeats_nothing(
        swept: dict[str, Path], tmp_path: Path) -> None:
    """SIGKILL a worker process of a LocalCluster while it runs a task: Dask runs its task
    again elsewhere, and every task's result is there once, equal to the uninterrupted run's."""
    distributed = pytest.importorskip("distributed", reason="the cluster is Dask's")
    out = tmp_path / "killed"
    with loopback_cluster(tmp_path / "cluster") as cluster, \
            distributed.Client(cluster) as client, killing_a_busy_worker(client) as killed:
        done = sweep(swept["spec"], out, client=client)
    assert killed and done.failed == ()
    assert sorted(p.relative_to(out / "tasks").as_posix() for p in out.glob("tasks/**/*")
                  if p.is_file()) == sorted(f"{key}.json" for key in KEYS)
    assert task_metrics(out) == task_metrics(swept["one"])


def test_errors_are_located_before_anything_trains(tmp_path: Path,
                                                   capsys: pytest.CaptureFixture[str]) -> None:
    bad = (TINY.replace("alpha: 0.0", "alpha: -1")
           .replace("controller: {controller: avoidance}", "controller: {controller: avoid}"))
    spec = write_spec(tmp_path / "bad", bad)
    assert main(["sweep", str(spec), "--out", str(tmp_path / "out")]) == 1
    err = capsys.readouterr().err
    lines = TINY.splitlines()
    alpha = next(n for n, line in enumerate(lines, 1) if "alpha" in line)
    controller = next(n for n, line in enumerate(lines, 1) if "{controller: avoidance}" in line)
    assert f"tiny.yaml:{alpha}:" in err and "must be a number >= 0; found number -1" in err
    assert f"tiny.yaml:{controller}:" in err and "no controller 'avoid'" in err
    assert not (tmp_path / "out" / "tasks").exists()


def test_metrics_and_worlds_are_checked(tmp_path: Path) -> None:
    bad = (TINY.replace("starts/learned/failed", "starts/learnt/failed")
           .replace("frozen/avoidance/failures_per_1000_steps", "frozen/avoidance/speed"))
    with pytest.raises(ConfigError) as caught:
        load_sweep(write_spec(tmp_path / "metrics", bad))
    text = str(caught.value)
    assert "'starts' has no group 'learnt'; expected one of learned" in text
    assert "'frozen/avoidance' has no metric 'speed'" in text
    family = TINY.replace("paper: " + str(WORLDS / "paper_training.yaml"),
                          "paper: " + str(WORLDS / "families" / "generalisation.yaml"))
    with pytest.raises(ConfigError, match=r"E594.*must be a 'kind: world' file"):
        load_sweep(write_spec(tmp_path / "family", family))
    missing = TINY.replace("new_environment.yaml, start", "nowhere.yaml, start")
    with pytest.raises(ConfigError, match=r"E591.*nowhere.yaml' must be a file"):
        load_sweep(write_spec(tmp_path / "missing", missing))

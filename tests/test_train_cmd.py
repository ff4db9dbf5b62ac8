"""``fuzzyengine train`` as users run it: the files it writes, resuming, and the learned ruleset
running under ``infer`` with the learner's noise-free actions."""

from __future__ import annotations

import contextlib
import csv
import io
import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from fuzzyengine.cli import main
from fuzzyengine.config.validation import validate
from fuzzyengine.learning.learner import outputs, strengths
from fuzzyengine.training.train import train as train_ruleset

ROOT = Path(__file__).resolve().parent.parent
NAVIGATOR = ROOT / "rulesets" / "navigator"
SHORT = ("--steps", "300", "--trials", "1")


def train(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(["train", *argv])
    out, err = capsys.readouterr()
    return code, out, err


@pytest.fixture(scope="module")
def trained(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, int, str, str]:
    """The navigator trained on the short budget (SHORT) once for the tests that read what it
    wrote (each works on a copy, :func:`copy_of`): its folder, exit code, stdout and stderr.
    Three tests ran this same command, about 17 s each, mostly goal seeking's 8 trials."""
    folder = tmp_path_factory.mktemp("trained")
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(["train", str(NAVIGATOR), "--out", str(folder), *SHORT])
    return folder, code, out.getvalue(), err.getvalue()


def copy_of(trained: tuple[Path, int, str, str], tmp_path: Path) -> Path:
    """A copy of the trained folder in ``tmp_path``, for a test to train further in."""
    folder, code, _, err = trained
    assert code == 0, err
    return Path(shutil.copytree(folder, tmp_path / "trained"))


def rows(path: Path) -> list[dict[str, str]]:
    with path.open(encoding="utf-8") as handle:
        return list(csv.DictReader(handle))


def test_train_writes_the_learned_ruleset_metrics_curves_and_checkpoints(
        trained: tuple[Path, int, str, str]) -> None:
    tmp_path, code, out, err = trained
    assert code == 0, err
    names = ["checkpoint-avoidance.npz", "checkpoint-goal_seeking.npz", "learned.yaml",
             "metrics.csv", "metrics.jsonl", "curve-avoidance-1000.csv",
             "curve-avoidance-5000.csv"]
    assert out.splitlines() == [str(tmp_path / name) for name in names]
    assert "train avoidance: 300/300 steps (100%)" in err
    assert "train goal_seeking: 8/8 trials (100%)" in err and "goal=" in err
    goal = [r for r in rows(tmp_path / "metrics.csv") if r["behaviour"] == "goal_seeking"]
    assert [r["start"] for r in goal] == [f"s{k}" for k in range(1, 9)]
    assert [r["trial"] for r in goal] == [str(k) for k in range(1, 9)]
    (curve,) = rows(tmp_path / "curve-avoidance-1000.csv")
    assert (curve["first_step"], curve["last_step"], curve["free_cells"]) == ("1", "300", "359")
    failures = sum(r["failed"] == "1" for r in rows(tmp_path / "metrics.csv")
                   if r["behaviour"] == "avoidance")
    assert int(curve["failures"]) == failures
    assert not [d for d in validate(tmp_path / "learned.yaml") if d.severity == "error"]
    assert_jsonl_holds_the_trials_of_the_csv(tmp_path)
    # The summary per behaviour, from the same rows (its arithmetic: test_training_summary).
    reached = sum(r["cause"] == "goal" for r in goal)
    assert (f"goal_seeking: 8 trials, {reached} reached the goal, "
            f"{sum(r['failed'] == '1' for r in goal)} failed") in err
    trials = sum(r["behaviour"] == "avoidance" for r in rows(tmp_path / "metrics.csv"))
    rate = 1000 * failures / 300  # 300 steps, shorter than the 1,000-step window
    assert (f"avoidance: 300 steps, {trials} trials; failures per 1,000 steps {rate:.1f} in the "
            f"first 1,000 steps, {rate:.1f} in the last 1,000") in err


def assert_jsonl_holds_the_trials_of_the_csv(tmp_path: Path) -> None:
    """metrics.jsonl loads with a 3-line loop and holds metrics.csv's rows, typed."""
    with (tmp_path / "metrics.jsonl").open(encoding="utf-8") as handle:
        trials = [json.loads(line) for line in handle]
    assert list(trials[0]) == ["behaviour", "agent", "trial", "start", "steps", "failed",
                               "cause", "total_steps"]
    as_csv = [{**row, "start": row["start"] or None, "failed": row["failed"] == "1",
               **{k: int(row[k]) for k in ("agent", "trial", "steps", "total_steps")}}
              for row in rows(tmp_path / "metrics.csv")]
    assert trials == as_csv
    assert {t["behaviour"] for t in trials} == {"avoidance", "goal_seeking"}
    assert [t["start"] for t in trials if t["behaviour"] == "goal_seeking"] == [
        f"s{k}" for k in range(1, 9)]


def test_the_learned_ruleset_gives_the_learners_noise_free_actions(
        capsys: pytest.CaptureFixture[str], tmp_path: Path,
        trained: tuple[Path, int, str, str]) -> None:
    tmp_path = copy_of(trained, tmp_path)
    resumed = train_ruleset(NAVIGATOR / "ruleset.yaml", tmp_path, 0, steps=300, trials=1)
    situation = {"d1": 0.5, "d2": 0.6, "d3": 0.4, "d4": 1.8, "d5": 1.8, "psi": 0.7, "z": 3.0}
    for trained in resumed.trained:
        context, session = trained.context, trained.session
        names = context.tables.input_names
        x = np.array([[situation[n] for n in names]])
        expected = outputs(context.learning, context.tables, session.learner,
                           strengths(context.tables, x))[0]
        code, out, _ = train_free_infer(capsys, tmp_path / "learned.yaml",
                                        context.behaviour.name, names, situation)
        assert code == 0
        given = json.loads(out)["outputs"]
        assert [given[n] for n in context.tables.output_names] == expected.tolist()


def train_free_infer(capsys: pytest.CaptureFixture[str], ruleset: Path, behaviour: str,
                     names: tuple[str, ...], values: dict[str, float]) -> tuple[int, str, str]:
    code = main(["infer", str(ruleset), "--behaviour", behaviour, "--json",
                 *(f"--input={n}={values[n]!r}" for n in names)])
    out, err = capsys.readouterr()
    return code, out, err


def test_running_again_resumes_and_equals_an_uninterrupted_run(
        capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    paused, whole = tmp_path / "paused", tmp_path / "whole"
    common = (str(NAVIGATOR), "--behaviour", "avoidance", "--quiet", "--checkpoint-every", "100")
    assert train(capsys, *common, "--out", str(paused), "--steps", "250")[0] == 0
    first = rows(paused / "curve-avoidance-1000.csv")
    assert train(capsys, *common, "--out", str(paused), "--steps", "500")[0] == 0
    assert train(capsys, *common, "--out", str(whole), "--steps", "500")[0] == 0
    assert first[0]["last_step"] == "250"
    for name in ("metrics.csv", "metrics.jsonl", "curve-avoidance-1000.csv", "learned.yaml"):
        assert (paused / name).read_text() == (whole / name).read_text(), name


def test_a_checkpoint_of_another_run_is_refused(capsys: pytest.CaptureFixture[str],
                                                tmp_path: Path) -> None:
    common = (str(NAVIGATOR), "--behaviour", "avoidance", "--quiet", "--steps", "50",
              "--out", str(tmp_path))
    assert train(capsys, *common)[0] == 0
    code, _, err = train(capsys, *common, "--seed", "1")
    assert code == 1 and "seed is 0 in the checkpoint but 1 here" in err


def test_a_second_training_into_the_same_folder_is_refused(capsys: pytest.CaptureFixture[str],
                                                           tmp_path: Path) -> None:
    """Another process holding the folder's lock (a real one, as a second train would be):
    train refuses with exit 2 and writes nothing; once it has gone, the same command runs."""
    import subprocess
    import sys

    holder = subprocess.Popen(
        [sys.executable, "-c", "import sys; from pathlib import Path; "
         "from fuzzyengine.atomic import folder_lock\n"
         f"with folder_lock(Path({str(tmp_path)!r})):\n"
         "    print('locked', flush=True); sys.stdin.read()"],
        stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout is not None and holder.stdout.readline() == "locked\n"
        common = (str(NAVIGATOR), "--behaviour", "avoidance", "--quiet", "--steps", "50",
                  "--out", str(tmp_path))
        code, _, err = train(capsys, *common)
        assert code == 2 and f"{tmp_path} is being written by another fuzzyengine process" in err
        assert sorted(p.name for p in tmp_path.iterdir()) == [".fuzzyengine.lock"]
    finally:
        holder.communicate("", timeout=60)
    assert train(capsys, *common)[0] == 0


def test_seeds_train_in_one_batch_each_into_its_folder_as_its_own_run(
        capsys: pytest.CaptureFixture[str], tmp_path: Path,
        trained: tuple[Path, int, str, str]) -> None:
    """``--seeds 0,1`` writes DIR/seed-0 and DIR/seed-1 with exactly the files, byte for
    byte (checkpoints too: numpy writes no time into them), that ``--seed S`` writes alone:
    both behaviours, the continuing one with its curves (whose odometry arrays are padded in
    the batch) and the episodic one."""
    single_zero, code, _, err = trained
    assert code == 0, err
    single_one = tmp_path / "single-1"
    assert train(capsys, str(NAVIGATOR), "--seed", "1", "--out", str(single_one), *SHORT,
                 "--quiet")[0] == 0
    batched = tmp_path / "batched"
    code, out, err = train(capsys, str(NAVIGATOR), "--seeds", "0,1", "--out", str(batched),
                           *SHORT, "--quiet")
    assert code == 0, err
    for seed, alone in ((0, single_zero), (1, single_one)):
        folder = batched / f"seed-{seed}"
        names = sorted(p.name for p in alone.iterdir())
        assert sorted(p.name for p in folder.iterdir()) == names
        for name in names:
            assert (folder / name).read_bytes() == (alone / name).read_bytes(), (seed, name)
    assert out.splitlines() == [line.replace(str(single_zero), str(batched / f"seed-{seed}"))
                                for seed in (0, 1) for line in trained[2].splitlines()]
    summaries = [line.split(":")[:2] for line in err.splitlines() if "warning" not in line]
    assert summaries == [["seed 0", " avoidance"], ["seed 0", " goal_seeking"],
                         ["seed 1", " avoidance"], ["seed 1", " goal_seeking"]]
    assert all(line.startswith("fuzzyengine train: warning: seed ")
               for line in err.splitlines() if "warning" in line)


@pytest.mark.parametrize(("given", "message"), [
    ("3-1", "expected seeds as A-B ranges (A <= B) or whole numbers >= 0, separated by commas, "
            "e.g. 0-9 or 0,3,5; found '3-1' in '3-1'"),
    ("0,x", "found 'x' in '0,x'"),
    ("-1", "found '-1' in '-1'"),
    ("0-3,2", "expected each seed once; found 2 more than once in '0-3,2'"),
    ("0-999,5000", "expected at most 1,000 seeds; found more in '0-999,5000'")])
def test_seeds_must_be_ranges_or_lists_of_distinct_seeds(
        capsys: pytest.CaptureFixture[str], tmp_path: Path, given: str, message: str) -> None:
    with pytest.raises(SystemExit) as exited:
        main(["train", str(NAVIGATOR), "--out", str(tmp_path), "--seeds", given])
    assert exited.value.code == 2
    err = capsys.readouterr().err
    assert "argument --seeds: expected " in err and message in err
    assert not list(tmp_path.iterdir())


def test_seeds_parse_ranges_and_lists_and_exclude_seed(capsys: pytest.CaptureFixture[str],
                                                       tmp_path: Path) -> None:
    from fuzzyengine.commands._common import seed_list

    assert seed_list("0-9") == tuple(range(10))
    assert seed_list("0,3,5") == (0, 3, 5) and seed_list(" 7 ") == (7,)
    assert seed_list("4-5,0") == (4, 5, 0)
    with pytest.raises(SystemExit) as exited:
        main(["train", str(NAVIGATOR), "--out", str(tmp_path), "--seed", "1", "--seeds", "0-1"])
    assert exited.value.code == 2
    assert "argument --seeds: not allowed with argument --seed" in capsys.readouterr().err


def test_a_world_with_its_own_protocol_trains_for_trials(
        capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    code, out, err = train(capsys, str(ROOT / "rulesets" / "cartpole" / "cartpole.yaml"),
                           "--world", str(ROOT / "worlds" / "cartpole.yaml"), "--trials", "3",
                           "--out", str(tmp_path), "--quiet")
    assert code == 0, err
    assert out.splitlines() == [str(tmp_path / n) for n in (
        "checkpoint-balance.npz", "learned.yaml", "metrics.csv", "metrics.jsonl")]
    assert len(rows(tmp_path / "metrics.csv")) == 3
    # --quiet: no progress lines, but still the one summary line per behaviour, which says
    # what the metrics say: 3 trials, each ended by a failure, the longest as long as the
    # longest row, the last as long as the last row
    longest = max(int(r["steps"]) for r in rows(tmp_path / "metrics.csv"))
    failed = sum(int(r["failed"]) for r in rows(tmp_path / "metrics.csv"))
    last = rows(tmp_path / "metrics.csv")[-1]["steps"]
    assert err.splitlines() == [f"balance: 3 trials, {failed} failed, the longest {longest} "
                                f"steps, the last {last}"]


def test_usage_errors(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    cartpole = str(ROOT / "rulesets" / "cartpole" / "cartpole.yaml")
    code, _, err = train(capsys, cartpole, "--out", str(tmp_path))
    assert code == 2
    assert ("the ruleset declares no training: give a world and trials (or steps) "
            "(--world, --trials, --steps)") in err
    with pytest.raises(SystemExit) as exited:
        main(["train", str(NAVIGATOR), "--out", str(tmp_path), "--steps", "0"])
    assert exited.value.code == 2
    assert "argument --steps: must be a whole number >= 1; found '0'" in capsys.readouterr().err
    code, _, err = train(capsys, str(NAVIGATOR), "--behaviour", "avoidance", "--out",
                         str(tmp_path), "--world", str(ROOT / "worlds" / "cartpole.yaml"))
    assert code == 1 and "kind" in err


def test_training_one_behaviour_keeps_the_others_learned_centres(
        capsys: pytest.CaptureFixture[str], tmp_path: Path,
        trained: tuple[Path, int, str, str]) -> None:
    tmp_path = copy_of(trained, tmp_path)
    both = (tmp_path / "learned.yaml").read_text()
    assert train(capsys, str(NAVIGATOR), "--behaviour", "goal_seeking", "--out", str(tmp_path),
                 "--quiet", "--trials", "1")[0] == 0
    assert (tmp_path / "learned.yaml").read_text() == both          # nothing new, nothing lost
    assert "v is ?" not in both

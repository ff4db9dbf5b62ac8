"""fuzzyengine reproduce: a tiny declared reproduction, run end to end (1 seed, short budgets).

Checks the files written, the content of results.json, that the report's verdicts are the
bars applied to the measured values, that bad specs fail with located diagnostics before
anything trains, and that results do not depend on the number of worker processes.  The
committed report (docs/reproduction) is checked against its results.json and the README.
"""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

import pytest
from test_cluster_helpers import killing_a_busy_worker, loopback_cluster

from fuzzyengine.cli import main
from fuzzyengine.config.validation import validate
from fuzzyengine.errors import ConfigError
from fuzzyengine.reproduction import load_spec, reproduce
from fuzzyengine.reproduction.figures import figure_names
from fuzzyengine.reproduction.report import TABLE_END, TABLE_START, report_markdown
from fuzzyengine.reproduction.results import BARS
from fuzzyengine.training.train import train

ROOT = Path(__file__).resolve().parent.parent
NAVIGATOR = ROOT / "rulesets" / "navigator"
WORLDS = ROOT / "worlds"

TINY = f"""\
kind: reproduction
name: tiny
description: The navigator's avoidance trained for 400 steps, run for a few hundred.
seeds: 1
variants:
  navigator: {{ruleset: {NAVIGATOR / 'ruleset.yaml'}, behaviours: [avoidance], steps: 400}}
  no_learning: {{ruleset: {NAVIGATOR / 'ablation_no_learning.yaml'}, behaviours: [avoidance],
                steps: 400}}
experiments:
  a_curves:
    kind: learning_curve
    title: curves
    behaviour: avoidance
    variants: {{learned: navigator, frozen: no_learning}}
    window: 1000
    summary_window: 1000
    evaluation_steps: 100
    evaluation_worlds: {{unseen: {WORLDS / 'new_environment.yaml'}}}
  b_runs:
    kind: trajectories
    title: runs
    controller: {{variant: navigator, controller: avoidance}}
    max_steps: 60
    runs: {{unseen: {{world: {WORLDS / 'new_environment.yaml'}, start: S}}}}
  d_surface:
    kind: surfaces
    title: surface
    variant: navigator
    behaviour: avoidance
    panels: [{{output: v, x: d1, y: d3, fixed: {{d2: 1.0, d4: 1.0, d5: 1.0}}}}]
    profiles:
      v_d1: {{output: v, input: d1, values: [1.8, 1.0, 0.2], fixed: {{d2: 1, d3: 1, d4: 1, d5: 1}}}}
  e_compare:
    kind: comparison
    title: compare
    controllers:
      learned: {{variant: navigator, controller: avoidance}}
      field: {{ruleset: {NAVIGATOR / 'ruleset.yaml'}, controller: force_field}}
    max_steps: 60
    runs: {{trap: {{world: {WORLDS / 'local_minimum.yaml'}, start: S, goal: G}}}}
  starts:
    kind: random_starts
    title: starts
    world: {WORLDS / 'new_environment.yaml'}
    episodes: 3
    max_steps: 40
    clearance: 0.2
    goal_distance: 0.0
    controllers:
      learned: {{variant: navigator, controller: avoidance}}
      untrained: {{ruleset: {NAVIGATOR / 'ablation_no_seeds.yaml'}, controller: avoidance}}
claims:
  - {{section: S, claim: "no learning fails a lot", measure: a_curves/frozen/fail_first,
     bar: {{at_least: 5}}}}
  - {{section: S, claim: "impossible", measure: a_curves/learned/fail_first, bar: {{at_most: -1}}}}
  - {{claim: "3 episodes", measure: starts/untrained/episodes, bar: {{equals: 3}}}}
  - {{claim: "the field runs once", measure: e_compare/field/runs_clean,
     bar: {{between: [0, 1]}}, over: median}}
"""


def write_spec(folder: Path, text: str = TINY) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "tiny.yaml"
    path.write_text(text, encoding="utf-8")
    return path


@pytest.fixture(scope="module")
def runs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """The tiny reproduction run with one worker (API) and with two (the command line)."""
    base = tmp_path_factory.mktemp("reproduction")
    spec = write_spec(base)
    reproduce(spec, base / "one", jobs=1)
    code = main(["reproduce", str(spec), "--out", str(base / "two"), "--jobs", "2", "--quiet"])
    assert code == 0
    return {"one": base / "one", "two": base / "two"}


def results(folder: Path) -> dict[str, Any]:
    document: dict[str, Any] = json.loads((folder / "results.json").read_text())
    return document


def test_the_run_writes_results_report_learned_rules_trajectories_and_figures(
        runs: dict[str, Path]) -> None:
    out = runs["one"]
    assert (out / "results.json").is_file() and (out / "report.md").is_file()
    assert (out / "learned" / "navigator" / "seed-0" / "learned.yaml").is_file()
    assert (out / "learned" / "no_learning" / "seed-0" / "metrics.csv").is_file()
    assert (out / "trajectories" / "b_runs" / "unseen-seed-0.json").is_file()
    pytest.importorskip("matplotlib")
    for name in ("a_curves", "b_runs", "d_surface", "e_compare"):
        assert (out / f"{name}.png").stat().st_size > 1000
        assert (out / f"{name}.svg").is_file()
    assert not (out / "starts.png").exists()  # random starts draw no figure


def test_results_hold_every_metric_per_seed(runs: dict[str, Path]) -> None:
    document = results(runs["one"])
    assert document["seeds"] == [0]
    curves = document["experiments"]["a_curves"]["groups"]
    for group in ("learned", "frozen"):
        for metric in ("fail_first", "fail_last", "travel_first", "cells_last", "trapped",
                       "max_weight_v", "max_weight_dtheta", "noise_free_training",
                       "noise_free_unseen"):
            assert len(curves[group][metric]) == 1, (group, metric)
    # alpha = 0: the actor never moves, so its weights stay exactly 0
    assert curves["frozen"]["max_weight_dtheta"] == [0]
    assert curves["learned"]["max_weight_dtheta"][0] > 0
    assert len(document["experiments"]["a_curves"]["series"]["learned"][0]) == 1  # 400 steps
    compare = document["experiments"]["e_compare"]["groups"]
    assert set(compare) == {"learned", "field", "learned_in_trap", "field_in_trap"}
    assert compare["field_in_trap"]["steps"][0] <= 60
    starts = document["experiments"]["starts"]["groups"]
    assert starts["untrained"]["episodes"] == [3]
    profile = document["experiments"]["d_surface"]["groups"]["profiles"]
    assert {"v_d1_at_0", "v_d1_at_2", "v_d1_peak_first", "v_d1_falls_away"} <= set(profile)


def test_claims_are_the_bars_applied_to_the_measured_values(runs: dict[str, Path]) -> None:
    document = results(runs["one"])
    report = (runs["one"] / "report.md").read_text()
    for claim in document["claims"]:
        name, group, metric = claim["measure"].split("/")
        values = document["experiments"][name]["groups"][group][metric]
        assert claim["values"] == values
        kind, bar = next(iter(claim["bar"].items()))
        expected = all(BARS[kind](v, bar) for v in values)
        assert claim["met"] is expected
        verdict = "met" if expected else "**not met**"
        row = next(line for line in report.splitlines() if line.startswith(f"| {claim['claim']} |"))
        assert row.endswith(f"| {verdict} |")
    impossible = next(c for c in document["claims"] if c["claim"] == "impossible")
    assert impossible["met"] is False
    assert "over 1 seed |" in report
    run = document["run"]
    assert (f"\n\nMeasured with numpy {run['numpy']} and Python {run['python']} "
            f"({run['platform']}): {run['wall_seconds']:.0f} s wall time with 1 worker on ") \
        in claims(report)


def test_results_do_not_depend_on_the_number_of_workers(runs: dict[str, Path]) -> None:
    one, two = results(runs["one"]), results(runs["two"])
    assert one.pop("run")["jobs"] == 1 and two.pop("run")["jobs"] == 2
    assert one == two


def test_results_on_a_dask_cluster_are_the_results_here(runs: dict[str, Path],
                                                         tmp_path: Path) -> None:
    """The jobs as tasks on a real LocalCluster (reproduce --workers 2): the same results."""
    pytest.importorskip("distributed", reason="the cluster is Dask's")
    out = tmp_path / "dask"
    assert main(["reproduce", str(runs["one"].parent / "tiny.yaml"), "--out", str(out),
                 "--workers", "2", "--quiet"]) == 0
    here, there = results(runs["one"]), results(out)
    assert here.pop("run")["jobs"] == 1 and there.pop("run")["jobs"] == "dask"
    assert there == here


def test_a_worker_killed_mid_run_loses_nothing(runs: dict[str, Path], tmp_path: Path) -> None:
    """SIGKILL a worker process of a LocalCluster while it runs a job: Dask reruns its tasks
    elsewhere (the nanny restarts the worker), and the results are the uninterrupted run's."""
    distributed = pytest.importorskip("distributed", reason="the cluster is Dask's")
    with loopback_cluster(tmp_path / "cluster") as cluster, \
            distributed.Client(cluster) as client, killing_a_busy_worker(client) as killed:
        reproduce(runs["one"].parent / "tiny.yaml", tmp_path / "killed", jobs=1, client=client)
    assert killed
    here, there = results(runs["one"]), results(tmp_path / "killed")
    here.pop("run")
    there.pop("run")
    assert there == here


def test_seeds_trained_in_one_batch_measure_what_each_seed_measures_alone(
        runs: dict[str, Path], tmp_path: Path) -> None:
    """Two seeds: each variant trains them as one batch (and runs their noise-free
    evaluations as one), yet seed 0 measures exactly what it measures alone (the run with one
    seed), and seed 1 keeps the files that training seed 1 alone writes."""
    reproduce(write_spec(tmp_path), tmp_path / "two-seeds", seeds=2, jobs=1)
    both, alone = results(tmp_path / "two-seeds"), results(runs["one"])
    assert both["seeds"] == [0, 1]
    for name, experiment in alone["experiments"].items():
        for part in ("groups", "series"):
            for key, values in experiment[part].items():
                paired = both["experiments"][name][part][key]
                if part == "series":
                    assert paired[0] == values[0] and len(paired) == 2, (name, key)
                    continue
                for metric, per_seed in values.items():
                    assert paired[metric][0] == per_seed[0], (name, key, metric)
                    assert len(paired[metric]) == 2, (name, key, metric)
    train(NAVIGATOR / "ruleset.yaml", tmp_path / "seed-1", 1, behaviour="avoidance", steps=400)
    kept = tmp_path / "two-seeds" / "learned" / "navigator" / "seed-1"
    for name in ("learned.yaml", "metrics.csv", "curve-avoidance-1000.csv"):
        assert (kept / name).read_bytes() == (tmp_path / "seed-1" / name).read_bytes(), name


def located(text: str, tmp_path: Path) -> list[tuple[str, int]]:
    """The (code, line) of each diagnostic of ``text`` as a reproduction spec."""
    path = write_spec(tmp_path, text)
    with pytest.raises(ConfigError) as caught:
        load_spec(path)
    listed = [(d.code, d.location.line) for d in caught.value.diagnostics]
    assert listed == [(d.code, d.location.line) for d in validate(path)]  # validate agrees
    return listed


def line_of(text: str, needle: str) -> int:
    return next(n for n, line in enumerate(text.splitlines(), 1) if needle in line)


def test_an_unknown_variant_a_missing_file_and_a_bad_claim_are_located(tmp_path: Path) -> None:
    text = (TINY.replace("{variant: navigator, controller: avoidance}\n    max_steps: 60",
                         "{variant: navigatr, controller: avoidance}\n    max_steps: 60", 1)
            .replace("local_minimum.yaml", "no_such_world.yaml")
            .replace("starts/untrained/episodes", "starts/untrained/episodez"))
    problems = located(text, tmp_path)
    assert ("E582", line_of(text, "navigatr")) in problems
    assert ("E581", line_of(text, "no_such_world")) in problems
    assert ("E583", line_of(text, "episodez")) in problems


def test_schema_errors_come_first_and_are_located(tmp_path: Path) -> None:
    text = TINY.replace("seeds: 1", "seeds: 0").replace("    window: 1000\n", "    window: big\n")
    problems = located(text, tmp_path)
    assert {line for _, line in problems} == {line_of(text, "seeds: 0"),
                                              line_of(text, "window: big")}
    assert all(code.startswith("E01") for code, _ in problems)


def test_a_variant_must_train_the_behaviours_it_names(tmp_path: Path) -> None:
    text = TINY.replace("behaviours: [avoidance], steps: 400}", "behaviours: [avoid], steps: 400}")
    assert located(text, tmp_path) == [("E585", line_of(text, "[avoid]"))]


def test_the_spec_is_required(capsys: pytest.CaptureFixture[str]) -> None:
    # The engine ships no reproduction of its own: the navigator's spec is named, never assumed.
    with pytest.raises(SystemExit) as stopped:
        main(["reproduce", "--quick"])
    assert stopped.value.code == 2
    assert "the following arguments are required: SPEC" in capsys.readouterr().err


def test_the_shipped_reproduction_is_valid_and_its_quick_block_applies() -> None:
    path = NAVIGATOR / "reproduction.yaml"
    assert validate(path) == []
    full, quick = load_spec(path), load_spec(path, quick=True)
    assert full.seeds == 5 and quick.seeds == 1
    assert quick.variant("navigator").steps is not None
    assert (quick.variant("navigator").steps or 0) < 35_000
    assert re.fullmatch(r"[a-e]_\w+|random_starts", full.experiments[0].name)


def test_a_learning_curve_reads_a_declared_curve_window(tmp_path: Path) -> None:
    text = TINY.replace("    window: 1000\n", "    window: 700\n")
    assert located(text, tmp_path) == [("E585", line_of(text, "window: 700"))]


COMMITTED = ROOT / "docs" / "reproduction"


def claims(text: str) -> str:
    """The claims block (table and what measured it) of a report or the README."""
    start = text.index(TABLE_START)
    return text[start:text.index(TABLE_END, start) + len(TABLE_END)]


def test_the_readme_table_is_the_committed_reports() -> None:
    """README's reproduction table is the claims table of docs/reproduction/report.md, the
    committed output of the full `fuzzyengine reproduce` (so neither is edited by hand;
    ``python tests/test_reproduction.py`` copies it into the README)."""
    report = (COMMITTED / "report.md").read_text(encoding="utf-8")
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    assert "| claim |" in claims(report) and claims(readme) == claims(report)


def test_the_committed_report_is_its_results_reported() -> None:
    """docs/reproduction/report.md is what the report generator makes of the committed
    results.json (so every number in it, and the numpy and Python that measured them, come
    from the run that wrote results.json), and the figures it shows are committed."""
    document = results(COMMITTED)
    spec = load_spec(ROOT / document["spec"])
    assert document["quick"] is False and document["seeds"] == list(range(spec.seeds))
    report = (COMMITTED / "report.md").read_text(encoding="utf-8")
    assert report == report_markdown(document, figure_names(spec), None) + "\n"
    run = document["run"]
    assert f"Measured with numpy {run['numpy']} and Python {run['python']} " in claims(report)
    assert [name for name in figure_names(spec) if not (COMMITTED / f"{name}.png").is_file()] == []


def test_the_readmes_summary_of_the_selector_runs_is_the_committed_results() -> None:
    """The README's 'reaches the goal in the new environment on N seed(s) of 5 (no collision
    on any)' and 'on every seed where the force field stalls' are the committed e_comparison."""
    groups = results(COMMITTED)["experiments"]["e_comparison"]["groups"]
    readme = " ".join((ROOT / "README.md").read_text(encoding="utf-8").split())
    said = re.search(r"the learned navigator escapes the U of the local-minimum world on every "
                     r"seed where the force field stalls, but reaches the goal in the new "
                     r"environment on (\d+) seeds? of (\d+) \(no collision on any\)", readme)
    assert said, "README.md: the summary of the selector runs is gone or reworded"
    trap, unseen = groups["navigator_in_local_minimum"], groups["navigator_in_new_environment"]
    stalls = groups["force_field_in_local_minimum"]["stalled"]
    assert all(reached for reached, stalled in zip(trap["reached_goal"], stalls, strict=True) if stalled)
    assert any(stalls)
    assert (int(said.group(1)), int(said.group(2))) == (sum(unseen["reached_goal"]),
                                                        len(unseen["reached_goal"]))
    assert not any(trap["collisions"]) and not any(unseen["collisions"])


def test_the_readmes_summary_of_fast_learning_is_the_committed_claim() -> None:
    """'on N seeds of M' in the README's summary counts the seeds whose first-5,000-step
    failure rate, with the 27 seed rules, is within the claim's bar."""
    readme = " ".join((ROOT / "README.md").read_text(encoding="utf-8").split())
    said = re.search(r"with the 27 seed rules, failures per 1,000 steps over the first 5,000 "
                     r"stay within the bar on (\d+) seeds of (\d+)", readme)
    assert said, "README.md: the summary of fast learning is gone or reworded"
    claim = next(c for c in results(COMMITTED)["claims"]
                 if c["measure"] == "a_learning_curves/seeds/fail_first")
    within = sum(value <= claim["bar"]["at_most"] for value in claim["values"])
    assert (int(said.group(1)), int(said.group(2))) == (within, len(claim["values"]))


if __name__ == "__main__":
    readme_path = ROOT / "README.md"
    readme_text = readme_path.read_text(encoding="utf-8")
    block = claims((COMMITTED / "report.md").read_text(encoding="utf-8"))
    readme_path.write_text(readme_text.replace(claims(readme_text), block), encoding="utf-8")
    print("README.md: reproduction claims copied from docs/reproduction/report.md")

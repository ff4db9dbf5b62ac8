"""``fuzzyengine run`` as a user runs it: the force-field baseline's measured outcomes, JSON
and text results, batched random starts, trajectory files, and usage errors."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from fuzzyengine.cli import main

ROOT = Path(__file__).resolve().parent.parent
NAVIGATOR = "rulesets/navigator/selector.yaml"
PRIORITY = "rulesets/examples/priority_selector.yaml"
RESULT_KEYS = {"reached_goal", "collisions", "steps", "path_length_m", "stalled", "switches",
               "min_clearance_m", "cells_visited", "near_collisions", "failed", "end", "start"}


@pytest.fixture(autouse=True)
def _in_the_repository(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(ROOT)


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def run_json(capsys: pytest.CaptureFixture[str], *argv: str) -> dict:
    code, out, err = run(capsys, "run", *argv, "--json")
    assert (code, err) == (0, ""), err
    result: dict = json.loads(out)
    return result


@pytest.mark.parametrize(("world", "steps", "path"), [("local_minimum", 86, 4.1646),
                                                      ("new_environment", 131, 8.0819)])
def test_the_force_field_tuned_elsewhere_stalls_in_both_test_worlds(capsys, world: str,
                                                                    steps: int,
                                                                    path: float) -> None:
    result = run_json(capsys, NAVIGATOR, "--world", f"worlds/{world}.yaml",
                      "--controller", "force-field")
    assert set(result) >= RESULT_KEYS
    assert (result["reached_goal"], result["stalled"], result["collisions"]) == (False, True, 0)
    assert (result["steps"], result["path_length_m"]) == (steps, path)
    assert result["controller"] == "force_field" and result["switches"] == 0
    assert set(result["definitions"]) == {"stalled", "failed", "cells_visited"}
    assert result["limits"] == {"max_steps": 2000, "stall_window": 40, "stall_distance": 0.2,
                                "near_collision": 0.02, "cell_size": 0.5}


def test_random_start_episodes_are_batched_seeded_and_summarised(capsys) -> None:
    argv = (PRIORITY, "--world", "worlds/new_environment.yaml", "--episodes", "4",
            "--random-starts", "--max-steps", "300")
    first = run_json(capsys, *argv, "--seed", "1")
    assert set(first) >= {"results", "summary"} and len(first["results"]) == 4
    assert all(set(r) >= RESULT_KEYS for r in first["results"])
    summary = first["summary"]
    assert set(summary) >= {"episodes", "failed", "collided", "reached_goal", "stalled"}
    assert summary["episodes"] == 4
    assert summary["reached_goal"] == sum(r["reached_goal"] for r in first["results"])
    assert summary["failed"] == sum(r["failed"] for r in first["results"])
    assert run_json(capsys, *argv, "--seed", "1") == first
    other = run_json(capsys, *argv, "--seed", "2")
    assert [r["start"] for r in other["results"]] != [r["start"] for r in first["results"]]


def test_text_output_says_what_happened(capsys) -> None:
    code, out, _ = run(capsys, "run", NAVIGATOR, "--world", "worlds/local_minimum.yaml",
                       "--controller", "force-field")
    assert code == 0
    assert out == ("episode 1: stalled after 86 steps, 4.16 m, 0 collisions, 0 near collisions, "
                   "0 switches, min clearance 0.135 m, 9 cells\n")
    code, out, _ = run(capsys, "run", PRIORITY, "--world", "worlds/local_minimum.yaml",
                       "--episodes", "2", "--random-starts", "--max-steps", "50")
    assert code == 0 and out.splitlines()[-1].startswith("summary: 2 episodes, ")


def test_the_trajectory_file_holds_poses_behaviours_and_records(capsys, tmp_path: Path) -> None:
    out = tmp_path / "run.json"
    result = run_json(capsys, NAVIGATOR, "--world", "worlds/local_minimum.yaml",
                      "--max-steps", "25", "--trajectory", str(out))
    document = json.loads(out.read_text(encoding="utf-8"))
    assert document["format"] == "fuzzyengine-trajectory" and document["controller"] == "navigator"
    (episode,) = document["episodes"]
    assert episode["result"] == {k: v for k, v in result.items() if k in episode["result"]}
    assert len(episode["poses"]) == result["steps"] + 1 and episode["poses"][0] == [1.5, 5.0, 0.0]
    assert set(episode["active"]) <= {"avoidance", "goal_seeking"}
    assert len(episode["records"]["Gamma"]) == result["steps"]
    assert document["goal"] == {"x": 8.5, "y": 5.0, "tolerance": 0.2}


def test_a_goal_may_be_given_as_a_point_in_a_world_without_one(capsys) -> None:
    code, _, err = run(capsys, "run", NAVIGATOR, "--world", "worlds/paper_training.yaml",
                       "--controller", "force-field", "--start", "open_centre")
    assert code == 1 and "world 'paper_training' has goals: none; name one with --goal" in err
    result = run_json(capsys, NAVIGATOR, "--world", "worlds/paper_training.yaml",
                      "--controller", "force-field", "--start", "open_centre",
                      "--goal", "3.2,4.6,0.2", "--max-steps", "200")
    assert result["reached_goal"] and result["collisions"] == 0


@pytest.mark.parametrize(("argv", "code", "message"), [
    (("--controller", "nope"), 1, "ruleset 'navigator' has no controller 'nope'; it has "
                                  "navigator (selector)"),
    (("--start", "X"), 1, "world 'local_minimum' has no start pose 'X' (it has: S)"),
    (("--goal", "H"), 1, "world 'local_minimum' has no goal 'H' (it has: G)"),
    (("--goal", "1,2"), 2, "--goal must be a name or X,Y,TOL (three numbers); found '1,2'"),
    (("--start", "S", "--random-starts"), 2, "give --start or --random-starts, not both"),
    (("--episodes", "0"), 2, "argument --episodes: must be a whole number from 1 to 10,000; found '0'"),
])
def test_usage_errors_are_reported_plainly(capsys, argv: tuple[str, ...], code: int,
                                           message: str) -> None:
    """1 for what the documents do not hold, 2 for options (argparse's own exit for a value
    its type refuses)."""
    try:
        found, _, err = run(capsys, "run", NAVIGATOR, "--world", "worlds/local_minimum.yaml",
                            *argv)
    except SystemExit as exc:
        found, err = int(exc.code or 0), capsys.readouterr().err
    assert found == code and message in err, err


def test_a_broken_ruleset_reports_its_diagnostics(capsys, tmp_path: Path) -> None:
    text = (ROOT / PRIORITY).read_text(encoding="utf-8").replace('when: "d3 < 0.35"',
                                                                 'when: "d3 < 0.35 +"')
    path = tmp_path / "broken.yaml"
    path.write_text(text, encoding="utf-8")
    code, _, err = run(capsys, "run", str(path), "--world", "worlds/local_minimum.yaml")
    assert code == 1 and "error[E480]: expected an expression after '+'" in err

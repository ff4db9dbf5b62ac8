"""What learning did, drawn: curves, steps per trial, surface grids, training folders read."""

from __future__ import annotations

import csv
import sys
from pathlib import Path

import numpy as np
import pytest

from fuzzyengine import compile_ruleset, load
from fuzzyengine.cli import main
from fuzzyengine.errors import ConfigError, InputError
from fuzzyengine.plots import (
    PlottingUnavailableError,
    SurfacePanel,
    curve_counts,
    figure_curves,
    figure_surface_grid,
    figure_trials,
    surface_values,
    trained_behaviours,
    trial_steps,
)
from fuzzyengine.training.resumable import COLUMNS
from fuzzyengine.training.train import train

NAVIGATOR = "rulesets/navigator"
CURVE_HEADER = ["agent", "window", "first_step", "last_step", "failures", "trapped", "travel_m",
                "cells", "free_cells"]


def write_csv(path: Path, header: list[str], rows: list[list[object]]) -> None:
    with path.open("w", encoding="utf-8", newline="") as handle:
        writer = csv.writer(handle, lineterminator="\n")
        writer.writerow(header)
        writer.writerows(rows)


def training_folder(folder: Path, failures: list[int], window: int = 100, *, partial: int = 0,
                    trials: dict[str, list[int]] | None = None) -> Path:
    """A folder as ``fuzzyengine train`` writes it: an avoidance curve of ``failures`` per
    ``window`` steps (and a partial window of ``partial`` steps), goal-seeking trials."""
    folder.mkdir(parents=True)
    rows: list[list[object]] = [[0, k + 1, k * window + 1, (k + 1) * window, f, 0, 4.0, 10, 99]
                                for k, f in enumerate(failures)]
    if partial:
        end = len(failures) * window
        rows.append([0, len(failures) + 1, end + 1, end + partial, 5, 0, 1.0, 3, 99])
    write_csv(folder / f"curve-avoidance-{window}.csv", CURVE_HEADER, rows)
    metrics: list[list[object]] = [["avoidance", 0, 1, "", 40, 1, "near_collision", 40]]
    number = 0
    for start, steps in (trials or {"s1": [300, 200], "s2": [90, 80]}).items():
        for value in steps:
            number += 1
            metrics.append(["goal_seeking", 0, number, start, value, 0, "goal", 0])
    write_csv(folder / "metrics.csv", list(COLUMNS), metrics)
    return folder


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


# -- figure_curves and figure_trials ------------------------------------------------------------

def test_curves_are_rates_per_thousand_steps_with_a_band_around_the_mean() -> None:
    pytest.importorskip("matplotlib")
    with_seeds = np.array([[6, 2, 0, 1], [10, 4, 2, 1], [8, 0, 1, 1]])
    figure = figure_curves({"with seeds": with_seeds, "without": [[20, 5, 1, 0]]}, window=500,
                           title="Fig. 9")
    (ax,) = figure.axes
    assert figure.get_suptitle() == "Fig. 9"
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("learning steps", "failures per 1,000 steps")
    first, second = ax.lines
    assert first.get_xdata().tolist() == [500, 1000, 1500, 2000]
    assert first.get_ydata() == pytest.approx(with_seeds.mean(axis=0) * 2)
    assert second.get_ydata() == pytest.approx([40, 10, 2, 0])
    band = ax.collections[0].get_paths()[0].vertices
    for x, mean in zip(first.get_xdata(), first.get_ydata(), strict=True):
        ys = band[np.isclose(band[:, 0], x), 1]
        assert ys.min() <= mean <= ys.max()
        assert (ys.min(), ys.max()) == pytest.approx((with_seeds[:, x // 500 - 1].min() * 2,
                                                      with_seeds[:, x // 500 - 1].max() * 2))
    legend = ax.get_legend()
    assert [t.get_text() for t in legend.get_texts()] == ["with seeds (3 seeds)",
                                                          "without (1 seed)"]
    assert legend.get_title().get_text() == "500-step windows; mean over seeds, band: min-max"


def test_trials_have_one_line_per_start_from_trial_one() -> None:
    pytest.importorskip("matplotlib")
    steps = {"s1": np.array([[300, 200, 150], [320, 180, 170]]),
             "s2": np.array([[90, 80, 85], [70, 60, 65]])}
    figure = figure_trials(steps, title="Fig. 14")
    (ax,) = figure.axes
    assert len(ax.lines) == 2 and len(ax.collections) == 2
    assert ax.lines[0].get_xdata().tolist() == [1, 2, 3]
    assert ax.lines[1].get_ydata() == pytest.approx([80, 70, 75])
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("trial", "steps to the goal")
    legend = ax.get_legend()
    assert [t.get_text() for t in legend.get_texts()] == ["start s1", "start s2"]
    assert legend.get_title().get_text() == "mean of 2 seeds, band: min-max"


@pytest.mark.parametrize(("call", "message"), [
    (lambda: figure_curves({}, window=10, title="t"), "at least one curve"),
    (lambda: figure_curves({"a": [[1]]}, window=0, title="t"), "window must be a whole number"),
    (lambda: figure_curves({"a": [[[1]]]}, window=5, title="t"), "'a' must be a non-empty 2-D"),
    (lambda: figure_trials({"s1": []}, title="t"), "'s1' must be a non-empty 2-D"),
], ids=["no-curves", "window", "3-d", "empty"])
def test_bad_figure_data_is_refused(call, message: str) -> None:  # type: ignore[no-untyped-def]
    pytest.importorskip("matplotlib")
    with pytest.raises(InputError, match=message):
        call()


# -- figure_surface_grid ------------------------------------------------------------------------

def test_surface_grid_draws_each_panel_from_surface_values() -> None:
    pytest.importorskip("matplotlib")
    ruleset = load(f"{NAVIGATOR}/ruleset.yaml")
    behaviour = ruleset.behaviour("avoidance")
    assert behaviour is not None
    tables = compile_ruleset(ruleset).behaviour("avoidance")
    fixed = {"d2": 0.6, "d4": 1.0, "d5": 1.4}
    panels = [SurfacePanel("v", "d1", "d3", fixed, "v, seeds"),
              SurfacePanel("dtheta", "d1", "d5", {"d2": 0.6, "d3": 1.0, "d4": 1.4}, "dtheta")]
    centres = np.where(np.isnan(tables.consequents.centres), 0.25, tables.consequents.centres)
    figure = figure_surface_grid(behaviour, panels, title="Figs. 10, 11", centres=centres,
                                 points=9)
    v_panel, v_bar, steer_panel, _ = figure.axes
    assert figure.get_suptitle() == "Figs. 10, 11"
    assert v_panel.get_title() == "v, seeds\nd2 = 0.6, d4 = 1, d5 = 1.4"
    assert (v_panel.get_xlabel(), steer_panel.get_ylabel()) == ("d1 (m)", "d5 (m)")
    assert v_bar.get_ylabel() == "v (m/s)"
    expected = surface_values(tables, "d1", "d3", fixed, 9, centres=centres)[2]["v"]
    assert np.asarray(v_panel.collections[0].get_array()).reshape(9, 9) == \
        pytest.approx(expected)
    with pytest.raises(InputError, match="has no output speed"):
        figure_surface_grid(behaviour, [SurfacePanel("speed", "d1", "d3", fixed, "x")],
                            title="t")


# -- training folders ---------------------------------------------------------------------------

def test_curves_are_read_per_run_full_windows_only(tmp_path: Path) -> None:
    one = training_folder(tmp_path / "s0", [5, 1, 0], partial=40)
    two = training_folder(tmp_path / "s1", [7, 2, 1, 0])
    assert trained_behaviours([one, two]) == {"avoidance": "curve", "goal_seeking": "trials"}
    window, counts, notes = curve_counts([one, two], "avoidance")
    assert window == 100 and counts.tolist() == [[5, 1, 0], [7, 2, 1]]
    partial = f"{one / 'curve-avoidance-100.csv'}:5: left out a partial window of 40 steps"
    assert notes == [partial, "every series cut to as many windows as the shortest has: 3"]
    with pytest.raises(InputError, match="share windows: 100"):
        curve_counts([one, two], "avoidance", 5000)


def test_trials_are_read_per_start_in_order(tmp_path: Path) -> None:
    one = training_folder(tmp_path / "s0", [1], trials={"s1": [300, 200, 100], "s2": [9]})
    two = training_folder(tmp_path / "s1", [1], trials={"s1": [310, 190], "s2": [8]})
    steps, notes = trial_steps([one, two], "goal_seeking")
    assert {k: v.tolist() for k, v in steps.items()} == {"s1": [[300, 200], [310, 190]],
                                                          "s2": [[9], [8]]}
    assert notes == ["every series cut to as many trials from s1 as the shortest has: 2"]
    with pytest.raises(InputError, match="no trials of 'steer'"):
        trial_steps([one], "steer")


def test_trials_without_starts_are_one_series_per_run(tmp_path: Path) -> None:
    """A plant's trials (the cart-pole's) have no start and no curve: steps per trial, as
    metrics.csv lists them."""
    folder = tmp_path / "cartpole"
    folder.mkdir()
    write_csv(folder / "metrics.csv", list(COLUMNS),
              [["balance", 0, k + 1, "", steps, 1, "world", 0] for k, steps in
               enumerate([21, 25, 19])])
    assert trained_behaviours([folder]) == {"balance": "trials"}
    steps, notes = trial_steps([folder], "balance")
    assert {k: v.tolist() for k, v in steps.items()} == {"": [[21, 25, 19]]} and notes == []


def test_malformed_training_files_are_diagnosed(tmp_path: Path) -> None:
    folder = training_folder(tmp_path / "s0", [1, 2])
    write_csv(folder / "curve-avoidance-100.csv", ["agent", "window"], [[0, 1]])
    with pytest.raises(ConfigError) as caught:
        curve_counts([folder], "avoidance")
    (problem,) = caught.value.diagnostics
    assert problem.code == "E530" and "first_step, last_step, failures missing" in \
        problem.message
    write_csv(folder / "curve-avoidance-100.csv", CURVE_HEADER,
              [[0, 1, 1, 100, 3, 0, 1, 1, 1], [0, 2, 101, 200, "lots", 0, 1, 1, 1]])
    with pytest.raises(ConfigError) as caught:
        curve_counts([folder], "avoidance")
    (problem,) = caught.value.diagnostics
    assert (problem.code, str(problem.location)) == ("E531", f"{problem.location.file}:3:5")
    assert "'failures' must be a whole number; found 'lots'" in problem.message


def test_a_real_training_folder_gives_its_curve(tmp_path: Path) -> None:
    train(f"{NAVIGATOR}/ruleset.yaml", tmp_path / "run", seed=1, behaviour="avoidance",
                   steps=1000)
    window, counts, notes = curve_counts([tmp_path / "run"], "avoidance")
    assert window == 1000 and counts.shape == (1, 1) and counts[0, 0] > 0 and not notes


# -- the command --------------------------------------------------------------------------------

def test_plot_learning_writes_curves_and_trials(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    pytest.importorskip("matplotlib")
    runs = [str(training_folder(tmp_path / f"s{k}", [5 - k, 1, 0], partial=20)) for k in range(2)]
    curve, trials = tmp_path / "curve.png", tmp_path / "trials.svg"
    code, out, err = run(capsys, "plot", "learning", *runs, "--behaviour", "avoidance",
                         "-o", str(curve))
    assert (code, out) == (0, f"wrote {curve}\n") and curve.stat().st_size > 10_000
    assert err.count("note: ") == 2 and "left out a partial window of 20 steps" in err
    code, _, _ = run(capsys, "plot", "learning", *runs, "--behaviour", "goal_seeking",
                     "-o", str(trials))
    text = trials.read_text(encoding="utf-8")
    assert code == 0 and "steps to the goal per trial over 2 runs" in text and "start s2" in text


def test_plot_learning_draws_the_cartpole_run_the_tour_trains(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    pytest.importorskip("matplotlib")
    code, _, err = run(capsys, "train", "rulesets/cartpole/cartpole.yaml", "--world",
                       "worlds/cartpole.yaml", "--trials", "3", "--out", str(tmp_path / "run"),
                       "--quiet")
    assert code == 0, err
    figure = tmp_path / "learning.svg"
    code, out, err = run(capsys, "plot", "learning", str(tmp_path / "run"), "-o", str(figure))
    text = figure.read_text(encoding="utf-8")
    assert (code, out, err) == (0, f"wrote {figure}\n", "")
    assert "'balance': steps per trial over 1 run" in text
    assert "every trial" in text and "steps per trial" in text


def test_plot_learning_errors(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    folder = str(training_folder(tmp_path / "s0", [1, 0]))
    out = str(tmp_path / "x.png")
    code, _, err = run(capsys, "plot", "learning", folder, "-o", out)
    assert code == 1 and "trained 2 behaviours (avoidance, goal_seeking); choose one" in err
    code, _, err = run(capsys, "plot", "learning", folder, str(tmp_path / "no"), "-o", out)
    assert code == 2 and "no training run at" in err and "Traceback" not in err
    code, _, err = run(capsys, "plot", "learning", folder, "--behaviour", "steer", "-o", out)
    assert code == 1 and "no behaviour 'steer'; they trained: avoidance, goal_seeking" in err
    code, _, err = run(capsys, "plot", "learning", folder, "--behaviour", "goal_seeking",
                       "--window", "10", "-o", out)
    assert code == 1 and "--window applies to learning curves" in err
    code, _, err = run(capsys, "plot", "learning", folder, "--behaviour", "avoidance",
                       "--window", "7", "-o", out)
    assert code == 1 and "in windows of 7 steps; they share windows: 100" in err
    assert not Path(out).exists()


def test_missing_matplotlib_gives_the_install_hint(monkeypatch, capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    folder = str(training_folder(tmp_path / "s0", [1, 0]))
    monkeypatch.setitem(sys.modules, "matplotlib.figure", None)
    with pytest.raises(PlottingUnavailableError, match="pip install 'fuzzyengine\\[plot\\]'"):
        figure_trials({"s1": [[1, 2]]}, title="t")
    code, _, err = run(capsys, "plot", "learning", folder, "--behaviour", "avoidance",
                       "-o", str(tmp_path / "x.png"))
    assert code == 2 and "plotting needs matplotlib" in err and "Traceback" not in err

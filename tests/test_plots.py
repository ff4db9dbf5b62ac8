"""Plots: the surface grid against single inferences, term curves against their formulas, and
figures and the ``plot`` command as a user sees them (titles, labels, files, exit codes)."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from fuzzyengine import compile_ruleset, load
from fuzzyengine.cli import main
from fuzzyengine.errors import InputError
from fuzzyengine.inference.evaluation import infer_one
from fuzzyengine.plots import (
    PlottingUnavailableError,
    plot_surface,
    plot_terms,
    surface_inputs,
    surface_values,
    term_curves,
    unit_of,
)

TIPPER = "rulesets/examples/tipper.yaml"
NAVIGATOR = "rulesets/navigator"

# At c = -1 one rule fires at each corner of (a, b): near/near at 0.2, far/near at 0.8 (explicit),
# near/far at 0.5 (a '?' rule at the initial centre).  Halfway (a or b = 1) two rules fire at 0.5
# and their clipped, equal, disjoint triangles give the mean of the two centres.
STEER = """\
kind: ruleset
name: steer
behaviours:
  steer:
    inputs:
      a: &distance
        description: Distance ahead, m.
        universe: [0, 2]
        terms:
          near: {shape: left_shoulder, params: [0.5, 1.5]}
          far: {shape: right_shoulder, params: [0.5, 1.5]}
      b: *distance
      c:
        description: Heading error, rad (positive = left).
        universe: [-1, 1]
        terms:
          neg: {shape: left_shoulder, params: [-0.5, 0.5]}
          pos: {shape: right_shoulder, params: [-0.5, 0.5]}
    outputs:
      speed:
        description: Speed command, m/s.
        universe: [0, 1]
        rule_sets: {shape: triangle, half_width: 0.1, initial_centre: 0.5}
        defuzzifier: {method: centroid, points: 101}
        no_rule_fired: {action: error}
    rules: |
      grid a, b, c then speed is ?
      if a is near and b is near and c is neg then speed is 0.2
      if a is far and b is near and c is neg then speed is 0.8
"""


@pytest.fixture(scope="module")
def steer(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("steer") / "steer.yaml"
    path.write_text(STEER, encoding="utf-8")
    return path


@pytest.fixture(scope="module")
def navigator():  # type: ignore[no-untyped-def]
    ruleset = load(f"{NAVIGATOR}/ruleset.yaml")
    return ruleset, compile_ruleset(ruleset)


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


# -- surface_values (no matplotlib) -------------------------------------------------------------

def test_surface_values_give_hand_computed_centroids(steer: Path) -> None:
    tables = compile_ruleset(load(steer)).behaviour()
    grid_x, grid_y, z = surface_values(tables, "a", "b", {"c": -1.0}, points=5)
    assert grid_x.shape == grid_y.shape == z["speed"].shape == (5, 5)
    assert grid_x[0].tolist() == [0.0, 0.5, 1.0, 1.5, 2.0] and grid_y[:, 0].tolist() == grid_x[0].tolist()
    assert z["speed"][0, [0, 2, 4]] == pytest.approx([0.2, 0.5, 0.8], abs=1e-12)   # along a
    assert z["speed"][[0, 2, 4], 0] == pytest.approx([0.2, 0.35, 0.5], abs=1e-12)  # along b


def test_surface_values_equal_single_inferences_at_grid_points(navigator) -> None:  # type: ignore[no-untyped-def]
    tables = navigator[1].behaviour("avoidance")
    fixed = {"d2": 1.0, "d4": 1.0, "d5": 0.9}
    grid_x, grid_y, z = surface_values(tables, "d1", "d3", fixed, points=21)
    assert set(z) == {"v", "dtheta"}
    for j, i in [(0, 0), (0, 10), (3, 17), (10, 10), (20, 5), (20, 20)]:
        inputs = np.array([grid_x[j, i], 1.0, grid_y[j, i], 1.0, 0.9])
        expected = infer_one(tables, inputs)
        assert [z["v"][j, i], z["dtheta"][j, i]] == pytest.approx(expected, abs=1e-12)
    assert np.ptp(z["v"]) > 0.05, "the expert seeds shape this slice; it must not be flat"


def test_surface_values_use_given_centres(steer: Path) -> None:
    tables = compile_ruleset(load(steer)).behaviour()
    centres = np.full_like(tables.consequents.centres, 0.7)
    z = surface_values(tables, "a", "c", {"b": 1.3}, points=4, centres=centres)[2]
    assert z["speed"] == pytest.approx(np.full((4, 4), 0.7), abs=1e-12)


def test_missing_fixed_inputs_are_named_not_defaulted(navigator) -> None:  # type: ignore[no-untyped-def]
    tables = navigator[1].behaviour("avoidance")
    with pytest.raises(InputError, match=r"over \(d1, d3\) needs a value for every other input; "
                       r"fix d4 in \[0\.2, 1\.8\], d5 in \[0\.2, 1\.8\] \(CLI: --fix NAME=VALUE\)"):
        surface_values(tables, "d1", "d3", {"d2": 1.0})
    middle = surface_inputs(tables, "d1", "d3", {"d2": 0.6}, rest_at_middle=True)
    assert middle == {"d2": 0.6, "d4": 1.0, "d5": 1.0}


@pytest.mark.parametrize(("x", "y", "fixed", "points", "message"), [
    ("d1", "d9", {}, 5, "behaviour 'avoidance' has no input d9; expected one of d1, d2"),
    ("d1", "d1", {}, 5, "two different inputs; found 'd1' for both axes"),
    ("d1", "d3", {"d1": 1.0}, 5, "input d1 is an axis of the surface and cannot also be fixed"),
    ("d1", "d3", {"d2": 2.5}, 5, r"fixed input 'd2' = 2.5 is outside its universe \[0.2, 1.8\]"),
    ("d1", "d3", {"q": 1.0}, 5, "has no input q to fix"),
    ("d1", "d3", {}, 1, "at least 2 points per axis; found 1"),
], ids=["unknown-axis", "same-axis", "axis-fixed", "outside-universe", "unknown-fixed", "points"])
def test_bad_surface_requests_say_what_is_wrong(navigator, x, y, fixed, points, message) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(InputError, match=message):
        surface_values(navigator[1].behaviour("avoidance"), x, y, fixed, points,
                       rest_at_middle=True)


def test_term_curves_follow_the_shape_formulas() -> None:
    tables = compile_ruleset(load(TIPPER)).behaviour()
    xs, food = term_curves(tables, "food", points=201)
    assert xs[0] < 0.0 and xs[-1] > 10.0, "the universe is shown with a margin"
    assert food["rancid"] == pytest.approx(np.clip((6.0 - xs) / 5.0, 0.0, 1.0), abs=1e-12)
    xs, tip = term_curves(tables, "tip", points=201)
    assert list(tip) == ["cheap", "average", "generous"]
    assert tip["cheap"] == pytest.approx(np.clip(1.0 - abs(xs - 5.0) / 5.0, 0.0, 1.0), abs=1e-12)


@pytest.mark.parametrize(("description", "unit"), [
    ("Speed command, m/s.", "m/s"),
    ("Heading change per step, rad (positive = to the left).", "rad"),
    ("Heading error to the goal, rad, in (-pi, pi]; positive = goal to the left.", "rad"),
    ("Distance to the goal, m (the 10 m x 10 m world's diagonal is 14.1 m).", "m"),
    ("Acceleration, m/s^2", "m/s^2"),
    ("Free text, with words.", None),
    ("", None),
])
def test_units_are_read_from_descriptions(description: str, unit: str | None) -> None:
    assert unit_of(description) == unit


# -- figures ------------------------------------------------------------------------------------

def test_terms_figure_has_titles_units_legends_and_rule_centre_ticks(navigator) -> None:  # type: ignore[no-untyped-def]
    pytest.importorskip("matplotlib")
    ruleset, engine = navigator
    figure = plot_terms(ruleset.behaviour("goal_seeking"), tables=engine.behaviour("goal_seeking"))
    psi, z, v, _ = figure.axes
    assert psi.get_title() == "input psi: universe [-3.14159, 3.14159]"
    assert (psi.get_xlabel(), z.get_xlabel(), v.get_xlabel()) == ("psi (rad)", "z (m)", "v (m/s)")
    assert psi.get_ylabel() == "membership"
    assert [t.get_text() for t in psi.get_legend().get_texts()] == ["NB", "NM", "NS", "ZZ", "PS",
                                                                    "PM", "PB"]
    avoidance = plot_terms(ruleset.behaviour("avoidance"), ["v"])
    (panel,) = avoidance.axes
    assert [t.get_text() for t in panel.get_legend().get_texts()] == [
        "rule set at 0.2 (half width 0.05)", "centres of 243 rules"]
    ticks = next(c for c in panel.collections if c.get_label() == "centres of 243 rules")
    assert sorted(s[0][0] for s in ticks.get_segments()) == pytest.approx([0.07, 0.15, 0.2, 0.3])


def test_surface_figure_has_titles_axis_labels_and_colour_bars(steer: Path) -> None:
    pytest.importorskip("matplotlib")
    behaviour = load(steer).behaviour("steer")
    assert behaviour is not None
    figure = plot_surface(behaviour, "a", "c", {"b": 0.5}, points=6)
    panel, colour_bar = figure.axes
    assert panel.get_title() == "output speed"
    assert (panel.get_xlabel(), panel.get_ylabel(), panel.get_zlabel()) == \
        ("a (m)", "c (rad)", "speed (m/s)")
    assert colour_bar.get_ylabel() == "speed (m/s)"
    assert figure.get_suptitle() == ("Behaviour 'steer': control surface over (a, c)\n"
                                     "other inputs held at b = 0.5")
    heatmap = plot_surface(behaviour, "a", "b", points=6, style="heatmap", rest_at_middle=True)
    assert heatmap.axes[0].get_xlabel() == "a (m)"
    assert heatmap.get_suptitle().endswith("held at c = 0 (middle)")


def test_missing_matplotlib_gives_the_install_hint(monkeypatch, steer: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    monkeypatch.setitem(sys.modules, "matplotlib.figure", None)
    behaviour = load(steer).behaviour("steer")
    assert behaviour is not None
    with pytest.raises(PlottingUnavailableError,
                       match=r"^plotting needs matplotlib: pip install 'fuzzyengine\[plot\]'$"):
        plot_terms(behaviour)
    code, _, err = run(capsys, "plot", "terms", str(steer), "-o", "never.png")
    assert code == 2 and "plotting needs matplotlib" in err and not Path("never.png").exists()


# -- the command --------------------------------------------------------------------------------

def test_plot_commands_write_png_and_svg(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    pytest.importorskip("matplotlib")
    png, svg = tmp_path / "terms.png", tmp_path / "surface.svg"
    code, out, _ = run(capsys, "plot", "terms", TIPPER, "--variable", "food", "-o", str(png))
    assert (code, out) == (0, f"wrote {png}\n")
    assert png.read_bytes().startswith(b"\x89PNG\r\n\x1a\n") and png.stat().st_size > 10_000
    code, _, _ = run(capsys, "plot", "surface", NAVIGATOR, "--behaviour", "avoidance", "--x", "d1",
                     "--y", "d3", "--fix", "d2=0.6", "--fix", "d4=1.0", "--fix", "d5=1.4",
                     "--points", "9", "--style", "heatmap", "--output-var", "v", "-o", str(svg))
    text = svg.read_text(encoding="utf-8")
    assert code == 0 and "<svg" in text and "control surface over (d1, d3)" in text


def test_plot_command_exit_codes(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    pytest.importorskip("matplotlib")
    out = str(tmp_path / "x.png")
    code, _, err = run(capsys, "plot", "surface", NAVIGATOR, "--behaviour", "avoidance",
                       "--x", "d1", "--y", "d3", "--fix", "d2=1", "-o", out)
    assert code == 1 and "fix d4 in [0.2, 1.8], d5 in [0.2, 1.8]" in err
    code, _, err = run(capsys, "plot", "terms", NAVIGATOR, "-o", out)
    assert code == 1 and "2 behaviours (avoidance, goal_seeking)" in err
    code, _, err = run(capsys, "plot", "terms", TIPPER, "--variable", "speed", "-o", out)
    assert code == 1 and "has no variable speed; expected one of service, food, tip" in err
    code, _, err = run(capsys, "plot", "surface", TIPPER, "--x", "food", "--y", "service",
                       "--fix", "food=1", "--fix", "food=2", "-o", out)
    assert code == 2 and "--fix given more than once for food" in err
    code, _, err = run(capsys, "plot", "terms", TIPPER, "-o", str(tmp_path / "no" / "x.png"))
    assert code == 2 and "No such file or directory" in err
    assert not Path(out).exists()


@pytest.mark.parametrize(("argv", "message"), [
    (["terms", TIPPER, "-o", "out.jpg"], "must end in .png, .svg, .pdf; found 'out.jpg'"),
    (["surface", TIPPER, "--x", "food", "--y", "service", "--fix", "food", "-o", "o.png"],
     "--fix must look like NAME=VALUE; found 'food'"),
    (["surface", TIPPER, "--x", "food", "--y", "service", "--points", "1", "-o", "o.png"],
     "must be a whole number from 2 to 1,001; found '1'"),
    (["surface", TIPPER, "--x", "food", "--y", "service", "--style", "pie", "-o", "o.png"],
     "invalid choice: 'pie'"),
], ids=["format", "fix-syntax", "points", "style"])
def test_plot_usage_errors_exit_2(capsys, argv: list[str], message: str) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(SystemExit) as stop:
        main(["plot", *argv])
    assert stop.value.code == 2 and message in capsys.readouterr().err

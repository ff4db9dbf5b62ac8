"""Runs drawn in their worlds: figure_runs, the GIF, reading trajectory files, ``plot run``."""

from __future__ import annotations

import json
import shutil
import sys
from pathlib import Path

import pytest

from fuzzyengine.cli import main
from fuzzyengine.errors import ConfigError
from fuzzyengine.plots import PlottingUnavailableError, RunPanel, figure_runs, read_trajectory
from fuzzyengine.plots.animation import frame_steps
from fuzzyengine.plots.runs import panel_colours
from fuzzyengine.world import load_world

WORLD = "worlds/local_minimum.yaml"
NAVIGATOR = "rulesets/navigator"


def document(active: list[str], *, collisions: tuple[int, ...] = (3,), world: str = WORLD,
             goal: dict[str, float] | None = None) -> dict[str, object]:
    """A trajectory document of one straight episode of len(active) steps from (1, 2)."""
    steps = len(active)
    poses = [[1.0 + 0.2 * t, 2.0, 0.0] for t in range(steps + 1)]
    result = {"reached_goal": False, "collisions": len(collisions), "steps": steps,
              "path_length_m": 0.2 * steps, "stalled": False, "end": "max_steps"}
    return {"format": "fuzzyengine-trajectory", "version": 1, "world": world,
            "controller": "nav", "ruleset": "r.yaml", "seed": 4,
            "goal": goal or {"x": 8.5, "y": 5.0, "tolerance": 0.2},
            "episodes": [{"poses": poses, "active": active, "collisions": list(collisions),
                          "records": {}, "result": result}]}


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


@pytest.fixture(scope="module")
def run_json(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A real trajectory file: the untrained navigator, 80 steps in the local-minimum world."""
    path = tmp_path_factory.mktemp("run") / "run.json"
    assert main(["run", NAVIGATOR, "--world", WORLD, "--max-steps", "80",
                 "--trajectory", str(path)]) == 0
    return path


# -- figure_runs --------------------------------------------------------------------------------

def test_panels_share_behaviour_colours_and_one_legend() -> None:
    pytest.importorskip("matplotlib")
    from matplotlib.collections import LineCollection
    from matplotlib.colors import to_hex

    world = load_world(WORLD)
    first = document(["avoid", "avoid", "seek", "seek", "avoid"])
    second = document(["seek"] * 4, collisions=(), goal={"x": 2.0, "y": 8.0, "tolerance": 0.3})
    figure = figure_runs([RunPanel(world, first, "one"), RunPanel(world, second, "two")],
                         title="two runs")
    assert figure.get_suptitle() == "two runs" and len(figure.axes) == 2
    left, right = figure.axes
    assert left.get_title() == "one\nstopped at the step limit after 5 steps, 1.0 m, 1 collisions"
    assert (left.get_xlabel(), left.get_ylabel()) == ("x (m)", "y (m)")
    paths = [next(c for c in ax.collections if isinstance(c, LineCollection))
             for ax in (left, right)]
    colours = [[to_hex(c) for c in p.get_colors()] for p in paths]
    assert len(colours[0]) == 5 and colours[0][0] == colours[0][4] != colours[0][2]
    assert set(colours[1]) == {colours[0][2]}, "'seek' has one colour in both panels"
    assert [ax.get_legend() for ax in figure.axes] == [None, None]
    (legend,) = figure.legends
    labels = [t.get_text() for t in legend.get_texts()]
    assert labels[-2:] == ["behaviour avoid", "behaviour seek"]
    assert {"obstacle", "bounds", "start", "goal", "collision", "robot at the end",
            "run goal"} <= set(labels), "the second run's goal is not the world's: drawn too"
    assert len(labels) == len(set(labels))


def test_a_path_without_behaviours_is_one_line() -> None:
    pytest.importorskip("matplotlib")
    plain = document([])
    plain["episodes"][0]["poses"] = [[1.0, 2.0], [2.0, 2.0], [3.0, 3.0]]  # type: ignore[index]
    plain["episodes"][0]["collisions"] = []  # type: ignore[index]
    figure = figure_runs([RunPanel(load_world(WORLD), plain, "plain")], title="t")
    (ax,) = figure.axes
    (line,) = [line for line in ax.lines if line.get_label() == "episode 1"]
    assert line.get_xdata().tolist() == [1.0, 2.0, 3.0]


def test_frames_keep_the_first_and_last_step_and_stay_under_the_limit() -> None:
    assert frame_steps(10, 120) == list(range(11))
    steps = frame_steps(1999, 120)
    assert steps[0] == 0 and steps[-1] == 1999 and len(steps) <= 120
    assert frame_steps(1, 2) == [0, 1]


# -- reading trajectory files -------------------------------------------------------------------

HEAD = '{"format": "fuzzyengine-trajectory", "version": 1, '


@pytest.mark.parametrize(("text", "code", "message"), [
    ("{not json", "E620", "a trajectory file must be JSON"),
    ('{"format": "other", "version": 1}', "E621", "'format' must be 'fuzzyengine-trajectory'"),
    ('{"format": "fuzzyengine-trajectory", "version": 7}', "E621", "'version' must be 1"),
    (HEAD + '"episodes": []}', "E622", "'episodes' must be a non-empty list"),
    (HEAD + '"episodes": [{"poses": [[1, "x"]]}]}', "E622",
     "'episodes[0].poses' must be a non-empty list of [x, y] or [x, y, heading]"),
    (HEAD + '"episodes": [{"poses": [[1, 2], [2, 2]], "active": ["a", "b"]}]}', "E622",
     "'episodes[0].active' must be one behaviour name per step (1)"),
    (HEAD + '"episodes": [{"poses": [[1, 2], [2, 2]], "collisions": [5]}]}', "E622",
     "'episodes[0].collisions' must be pose indices in [0, 1]"),
    (HEAD + '"world": "/proc/self/environ", "episodes": [{"poses": [[1, 2]]}]}', "E621",
     "'world' must name a world file (.yaml or .yml); found '/proc/self/environ'"),
    (HEAD + '"world": 7, "episodes": [{"poses": [[1, 2]]}]}', "E621",
     "'world' must name a world file (.yaml or .yml); found 7"),
    (HEAD + '"declared_behaviours": "avoidance", "episodes": [{"poses": [[1, 2]]}]}', "E621",
     "'declared_behaviours' must be a list of behaviour names; found 'avoidance'"),
], ids=["syntax", "format", "version", "no-episodes", "poses", "active", "collisions",
        "world-not-yaml", "world-not-text", "declared-not-a-list"])
def test_malformed_trajectory_files_are_diagnosed(tmp_path: Path, text: str, code: str,
                                                  message: str) -> None:
    path = tmp_path / "bad.json"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(ConfigError) as caught:
        read_trajectory(path)
    first = caught.value.diagnostics[0]
    assert first.code == code and message in first.message
    assert first.location.file == str(path)


def test_a_written_trajectory_reads_back(run_json: Path) -> None:
    loaded = read_trajectory(run_json)
    assert loaded == json.loads(run_json.read_text(encoding="utf-8"))
    assert loaded["world"] == WORLD and len(loaded["episodes"]) == 1


# -- the command --------------------------------------------------------------------------------

def test_plot_run_writes_png_svg_and_a_small_gif(capsys, run_json: Path, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    pytest.importorskip("matplotlib")
    from PIL import Image

    png, gif = tmp_path / "run.png", tmp_path / "run.gif"
    code, out, _ = run(capsys, "plot", "run", str(run_json), "-o", str(png), "--gif", str(gif),
                       "--frames", "4")
    assert (code, out) == (0, f"wrote {png}\nwrote {gif}\n")
    assert png.read_bytes().startswith(b"\x89PNG\r\n\x1a\n") and png.stat().st_size > 20_000
    with Image.open(gif) as animation:
        assert animation.format == "GIF" and animation.n_frames == 4
    assert gif.stat().st_size < 5_000_000
    svg = tmp_path / "run.svg"
    code, _, _ = run(capsys, "plot", "run", str(run_json), "--title", "trap", "-o", str(svg))
    text = svg.read_text(encoding="utf-8")
    assert code == 0 and "<svg" in text and "behaviour avoidance" in text and "trap" in text


def test_the_world_is_found_beside_the_trajectory_or_given(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    pytest.importorskip("matplotlib")
    shutil.copytree("worlds", tmp_path / "worlds")
    path = tmp_path / "worlds" / "run.json"
    path.write_text(json.dumps(document(["a"] * 6, world="local_minimum.yaml")),
                    encoding="utf-8")
    code, _, err = run(capsys, "plot", "run", str(path), "-o", str(tmp_path / "a.png"))
    assert code == 0, err
    path.write_text(json.dumps(document(["a"] * 6, world="arena.yaml")), encoding="utf-8")
    code, _, err = run(capsys, "plot", "run", str(path), "-o", str(tmp_path / "b.png"))
    assert code == 2 and "names world 'arena.yaml', which is no file here" in err
    assert "give the world file with --world" in err and "Traceback" not in err
    assert not (tmp_path / "b.png").exists()
    code, _, _ = run(capsys, "plot", "run", str(path), "--world", WORLD,
                     "-o", str(tmp_path / "b.png"))
    assert code == 0 and (tmp_path / "b.png").exists()


def test_plot_run_of_a_folder_draws_one_panel_per_trajectory(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    for name in ("a", "b", "c"):
        (tmp_path / f"{name}.json").write_text(json.dumps(document(["avoid"] * 6)),
                                               encoding="utf-8")
    code, _, err = run(capsys, "plot", "run", str(tmp_path), "-o", str(tmp_path / "all.png"))
    assert code == 0, err
    assert (tmp_path / "all.png").stat().st_size > 0
    code, _, err = run(capsys, "plot", "run", str(tmp_path), "--gif", str(tmp_path / "a.gif"))
    assert code == 2 and "--gif animates one run" in err and not (tmp_path / "a.gif").exists()
    # with a folder, --title names the figure; each panel keeps its file's name
    svg = tmp_path / "all.svg"
    code, _, err = run(capsys, "plot", "run", str(tmp_path), "--title", "three runs",
                       "-o", str(svg))
    text = svg.read_text(encoding="utf-8")
    assert code == 0, err
    assert "three runs" in text and "Runs in" not in text and all(
        f"{name} (" in text for name in "abc")


def test_a_trajectory_naming_a_file_that_is_no_world_prints_none_of_it(
        capsys, tmp_path: Path, run_json: Path) -> None:  # type: ignore[no-untyped-def]
    """A trajectory's ``world`` is read only when it names a YAML file: /proc/self/environ was
    read as a world, and its YAML error showed the environment as the source line."""
    secret = tmp_path / "secret.txt"
    secret.write_text("password=hunter2\n", encoding="utf-8")
    document = json.loads(run_json.read_text(encoding="utf-8"))
    forged = tmp_path / "forged.json"
    forged.write_text(json.dumps({**document, "world": str(secret)}), encoding="utf-8")
    code, out, err = run(capsys, "plot", "run", str(forged), "-o", str(tmp_path / "x.png"))
    assert code == 1 and f"{forged}:1:1: error[E621]" in err
    assert "hunter2" not in out + err


def test_plot_run_errors(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    out = str(tmp_path / "x.png")
    code, _, err = run(capsys, "plot", "run", str(tmp_path), "-o", out)
    assert code == 2 and "holds no trajectory files" in err
    code, _, err = run(capsys, "plot", "run", str(tmp_path / "none.json"), "-o", out)
    assert code == 2 and "No such file or directory" in err
    bad = tmp_path / "bad.json"
    bad.write_text('{"format": "x"}', encoding="utf-8")
    code, _, err = run(capsys, "plot", "run", str(bad), "-o", out)
    assert code == 1 and f"{bad}:1:1: error[E621]" in err
    code, _, err = run(capsys, "plot", "run", str(bad))
    assert code == 2 and "give --output FIGURE, --gif ANIMATION or both" in err
    with pytest.raises(SystemExit) as stop:
        main(["plot", "run", str(bad), "--gif", "x.mp4"])
    assert stop.value.code == 2 and "must end in .gif" in capsys.readouterr().err


def test_missing_matplotlib_gives_the_install_hint(monkeypatch, capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    path = tmp_path / "run.json"
    path.write_text(json.dumps(document(["a"] * 4)), encoding="utf-8")
    monkeypatch.setitem(sys.modules, "matplotlib.figure", None)
    with pytest.raises(PlottingUnavailableError, match="pip install 'fuzzyengine\\[plot\\]'"):
        figure_runs([RunPanel(load_world(WORLD), read_trajectory(path), "t")], title="t")
    for option, name in (("-o", "x.png"), ("--gif", "x.gif")):
        code, _, err = run(capsys, "plot", "run", str(path), option, str(tmp_path / name))
        assert code == 2 and "plotting needs matplotlib" in err and "Traceback" not in err
        assert not (tmp_path / name).exists()


def test_render_trajectory_draws_the_run_figure(tmp_path: Path) -> None:
    pytest.importorskip("matplotlib")
    from fuzzyengine.plots.runs import render_trajectory

    out = render_trajectory(load_world(WORLD), document(["a", "b"] * 3), tmp_path / "r.svg")
    text = out.read_text(encoding="utf-8")
    assert "behaviour a" in text and "behaviour b" in text and "Run of controller" in text


def test_plot_world_draws_a_world_file_and_refuses_another_kind(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    pytest.importorskip("matplotlib")
    out = tmp_path / "world.svg"
    assert main(["plot", "world", "worlds/new_environment.yaml", "-o", str(out)]) == 0
    drawn = out.read_text(encoding="utf-8")
    assert drawn.startswith("<?xml") and "new_environment" in drawn   # the title
    assert capsys.readouterr().out.strip() == f"wrote {out}"
    assert main(["plot", "world", "rulesets/examples/tipper.yaml", "-o", str(out)]) == 1
    assert "'kind' must be 'world'; found string 'ruleset'" in capsys.readouterr().err


def test_a_behaviour_has_one_colour_in_every_figure_of_its_rulesets_runs(
        capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    """Colours go by the ruleset's declared order, not by which behaviour a run met first: run
    alone, goal seeking and avoidance each came first and both were drawn orange."""
    documents = {}
    for controller in ("navigator", "goal_seeking", "avoidance"):
        path = tmp_path / f"{controller}.json"
        code, _, err = run(capsys, "run", f"{NAVIGATOR}/selector.yaml", "--world", WORLD,
                           "--controller", controller, "--max-steps", "60",
                           "--trajectory", str(path))
        assert code == 0, err
        documents[controller] = read_trajectory(path)
    assert documents["navigator"]["declared_behaviours"] == [
        "avoidance", "goal_seeking", "force_field"]   # selector.yaml's includes, in order
    colours = {name: panel_colours([RunPanel(None, d, name)])  # type: ignore[arg-type]
               for name, d in documents.items()}
    assert colours["goal_seeking"]["goal_seeking"] == colours["navigator"]["goal_seeking"]
    assert colours["avoidance"]["avoidance"] == colours["navigator"]["avoidance"]
    assert colours["avoidance"]["avoidance"] != colours["goal_seeking"]["goal_seeking"]

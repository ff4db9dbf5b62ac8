"""fuzzyengine export --to c --controller: expression controllers and whole selectors as C99,
compiled with ``cc -std=c99 -Wall -Wextra -Werror -O2``, give the engine's decisions.

- The force field (rulesets/navigator/force_field.yaml) against ExpressionController.act on
  10,000 random inputs with edges (readings at and beyond the range, zero and tiny readings
  that make infinite pushes, NaN), on the world's 18 sensors and on vectors of 0 to 130.
- A controller using every operator, function and reduction of the expression language.
- The navigator's selector (rulesets/navigator/selector.yaml) learned by a short
  training: a Python run in worlds/local_minimum.yaml is recorded step by step (the inputs
  the controller saw, its actions and chosen behaviour), and the C, fed the same inputs one
  step after another with its state carried, gives the same actions (within 1e-9) and the
  same behaviour at every step; a C restarted at every step does not (the state matters and
  the comparison sees it).  And random observation sequences, many robots at once in Python,
  one after another in C.
- The refusals: E086 located at what has no C counterpart.

Without a C compiler the tests skip, saying so.
"""

from __future__ import annotations

import shutil
import subprocess
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from c_compile_helpers import compile_c, needs_cc

from fuzzyengine.cli import main
from fuzzyengine.control.controllers import Controller, Decision, load_controller
from fuzzyengine.errors import ConfigError
from fuzzyengine.expressions import evaluation
from fuzzyengine.interop.c_controllers import ControllerC, export_controller
from fuzzyengine.runs.episodes import EpisodeLimits, run_episodes, world_inputs
from fuzzyengine.world import load_world

ROOT = Path(__file__).resolve().parent.parent
SELECTOR = ROOT / "rulesets" / "navigator" / "selector.yaml"
LOCAL_MINIMUM = ROOT / "worlds" / "local_minimum.yaml"
TOLERANCE = {"rtol": 1e-9, "atol": 1e-9, "equal_nan": True}

DRIVER = """\
#include <stdio.h>
#include <stdlib.h>
#include "{name}.h"
/* Reads n, then rows of {upper}_INPUTS(n) numbers ("start" restarts a selector); prints the
 * status, the behaviour chosen and the outputs per row. */
static double in[1 << 16];
int main(void) {{
    double out[{upper}_OUTPUTS];
    char word[64];
    int n, i, k, status = 0, active = 0;
    {state}
    if (scanf("%d", &n) != 1) return 1;
    for (;;) {{
        if (scanf("%63s", word) != 1) return 0;
        if (word[0] == 's') {{ {start} continue; }}
        in[0] = strtod(word, NULL);
        for (i = 1; i < {upper}_INPUTS(n); i++) {{
            if (scanf("%63s", word) != 1) return 1;
            in[i] = strtod(word, NULL);
        }}
        {call}
        printf("%d %d", status, active);
        for (k = 0; k < {upper}_OUTPUTS; k++) printf(" %.17g", out[k]);
        printf("\\n");
    }}
}}
"""


def compiled(unit: ControllerC, folder: Path) -> Path:
    """The exported controller compiled with :data:`DRIVER`: the executable."""
    name, upper = unit.name, unit.name.upper()
    if "_state;" in unit.header:
        parts = {"state": f"{name}_state s; {name}_start(&s);", "start": f"{name}_start(&s);",
                 "call": f"status = {name}_step(&s, n, in, out); active = s.active;"}
    else:
        parts = {"state": "", "start": "", "call": f"{name}_act(n, in, out);"}
    return compile_c(folder, {f"{name}.h": unit.header, f"{name}.c": unit.source,
                              "main.c": DRIVER.format(name=name, upper=upper, **parts)})


def rows_of(unit: ControllerC, inputs: Mapping[str, Any], count: int) -> list[list[float]]:
    """``in[]`` of each of ``count`` robots: the scalars, then the vectors, as the header says."""
    scalars = [np.broadcast_to(np.asarray(inputs[n], float), (count,)) for n in unit.scalars]
    vectors = [np.asarray(inputs[n], float) for n in unit.vectors]
    return [[float(s[r]) for s in scalars] + [float(v) for vec in vectors for v in vec[r]]
            for r in range(count)]


def run_c(exe: Path, n: int, steps: Sequence[list[float] | None]
          ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Statuses, chosen behaviours and outputs of the compiled controller on ``steps`` (rows of
    ``in[]``; None restarts the selector)."""
    text = f"{n}\n" + "\n".join("start" if row is None else " ".join(map(repr, row))
                                for row in steps) + "\n"
    done = subprocess.run([str(exe)], input=text, capture_output=True, text=True, check=True,
                          timeout=600)  # a hang guard only
    lines = [line.split() for line in done.stdout.splitlines()]
    return (np.array([int(w[0]) for w in lines]), np.array([int(w[1]) for w in lines]),
            np.array([[float(v) for v in w[2:]] for w in lines]))


# --- the force field --------------------------------------------------------------------------

def field_inputs(rng: np.random.Generator, count: int, n: int, angles: np.ndarray
                 ) -> dict[str, np.ndarray]:
    """Random inputs of the force field with edges: readings in [0, 2.2 max_range] with some
    at the range, zero, tiny (an infinite push) or NaN; psi over (-4, 4) with 0 and +-pi; the
    world's sensor angles or random ones; a top speed of 0 in some rows."""
    max_range = np.where(rng.random(count) < 0.8, 1.6, rng.uniform(0.1, 3.0, count))
    readings = rng.uniform(0, 2.2, (count, n)) * max_range[:, None]
    pick = rng.random((count, n))
    readings[pick < 0.15] = np.broadcast_to(max_range[:, None], (count, n))[pick < 0.15]
    readings[(pick >= 0.15) & (pick < 0.17)] = 0.0
    readings[(pick >= 0.17) & (pick < 0.18)] = 1e-200
    readings[(pick >= 0.18) & (pick < 0.185)] = np.nan
    psi = rng.uniform(-4, 4, count)
    psi[:30] = [0.0, np.pi, -np.pi] * 10
    psi[::211] = np.nan
    sensor = np.broadcast_to(angles, (count, n)).copy()
    own = rng.random(count) < 0.3
    sensor[own] = rng.uniform(-np.pi, np.pi, (int(own.sum()), n))
    top = np.where(rng.random(count) < 0.1, 0.0, rng.uniform(0, 0.5, count))
    return {"readings": readings, "sensor_angles": sensor, "psi": psi,
            "max_range": max_range, "top_speed": top}


@needs_cc
def test_the_force_field_gives_the_engines_actions(tmp_path: Path) -> None:
    unit = export_controller(SELECTOR, "force_field")
    exe = compiled(unit, tmp_path)
    controller = load_controller(SELECTOR, "force_field")
    angles = np.array(load_world(LOCAL_MINIMUM).sensors.angles)
    rng = np.random.default_rng(0)
    for n, count in ((18, 10_000), (0, 50), (3, 200), (8, 200), (16, 200), (130, 200)):
        inputs = field_inputs(rng, count, n, np.resize(angles, n))
        want = controller.act(inputs, {}).actions
        status, _, got = run_c(exe, n, rows_of(unit, inputs, count))
        assert (status == 0).all()
        np.testing.assert_allclose(got, want, **TOLERANCE)
        if n == 18:  # the edges were met: infinite and NaN actions, a speed cut to 0
            assert np.isnan(want).any() and (want[:, 0] == 0).any()
            assert np.isfinite(want).all(axis=1).mean() > 0.9


EVERY_FUNCTION = """\
kind: ruleset
name: every-function
include: [tipper.yaml]
constants: {c: 2.5, h: 0.5}
controllers:
  all:
    kind: expression
    inputs: {x: vector, y: vector, a: scalar, b: scalar}
    terms:
      u: "abs(x) + sqrt(abs(y)) + exp(-abs(a)) + log(abs(b) + h) + sin(x) * cos(y) + tan(a / 4)"
      w: "sign(x - y) + floor(x * c) - ceil(y / c) + atan2(x, y) + clip(x, -1, a)"
      m: "min(x, y, a) + max(b, y) + x^2 + y^0.5 + (x + 3)^-1 + abs(x)^a + 2^b + x^c + -x^h"
      s: "sum(u * w) + count(x < y) + min_over(m where x > 0) + max_over(m where not (y > a))"
      t: "1 when any(x > b and y <= a)"
      r: "(2 when all(x != y or x == a) else 3) + sum(1 when x >= b and a < 0 else -1)"
    outputs:
      p: "s + t + (r when (a > b or not a < 0) else -r)"
      q: "sum(m where x > a) / count(y > b) + min_over(x) - max_over(y) + (1 + 2) * c"
"""
"""A controller reading every function and reduction (beside the tipper: a ruleset has
behaviours)."""


def every_function(folder: Path, text: str = EVERY_FUNCTION) -> Path:
    """EVERY_FUNCTION (or ``text``) written into ``folder``, beside the tipper: its path."""
    folder.mkdir(parents=True, exist_ok=True)
    shutil.copy(ROOT / "rulesets/examples/tipper.yaml", folder)
    (folder / "every.yaml").write_text(text)
    return folder / "every.yaml"


@needs_cc
def test_every_operator_function_and_reduction_is_exported(tmp_path: Path) -> None:
    """The language's every function and reduction appear in EVERY_FUNCTION (so a new one
    fails here until it is exported), and the C gives the engine's numbers."""
    used = {word for word in (*evaluation.FUNCTIONS, *evaluation.REDUCTIONS)
            if f"{word}(" in EVERY_FUNCTION}
    assert used == {*evaluation.FUNCTIONS, *evaluation.REDUCTIONS}
    path = every_function(tmp_path)
    unit = export_controller(path, "all")
    exe = compiled(unit, tmp_path / "c")
    controller = load_controller(path, "all")
    rng = np.random.default_rng(1)
    for n, count in ((7, 2000), (24, 2000), (1, 100)):
        inputs = {"x": rng.normal(0, 2, (count, n)), "y": rng.normal(0, 2, (count, n)),
                  "a": rng.normal(0, 2, count), "b": rng.normal(0, 2, count)}
        inputs["x"][rng.random((count, n)) < 0.05] = 0.0
        inputs["y"][:, 0] = inputs["x"][:, 0] * (rng.random(count) < 0.3)
        want = controller.act(inputs, {}).actions
        got = run_c(exe, n, rows_of(unit, inputs, count))[2]
        np.testing.assert_allclose(got, want, **TOLERANCE)


# --- the navigator's selector -----------------------------------------------------------------

class Recorder:
    """A controller passed through, recording each step's inputs and decision."""

    def __init__(self, controller: Controller) -> None:
        self.controller = controller
        self.name, self.inputs = controller.name, controller.inputs
        self.outputs, self.behaviours = controller.outputs, controller.behaviours
        self.steps: list[tuple[dict[str, np.ndarray], Decision]] = []

    def start(self, count: int) -> dict[str, np.ndarray]:
        return self.controller.start(count)

    def act(self, inputs: Mapping[str, np.ndarray], state: dict[str, np.ndarray]) -> Decision:
        decision = self.controller.act(inputs, state)
        self.steps.append(({k: np.array(v) for k, v in inputs.items()}, decision))
        return decision


def recorded_run(path: Path) -> Recorder:
    """One episode of the selector of ``path`` in the local-minimum world, recorded."""
    world = load_world(LOCAL_MINIMUM)
    recorder = Recorder(load_controller(path))
    start = world.starts[0]
    run_episodes(recorder, world, np.array([[start.x, start.y, start.heading]]), world.goals[0],
                 EpisodeLimits.for_robot(world.robot, 1000))
    return recorder


def assert_same_episode(path: Path, folder: Path) -> None:
    """The C (compiled into ``folder``), fed the recorded inputs step after step, decides as
    the Python run did; a C restarted at every step does not."""
    recorder = recorded_run(path)
    unit = export_controller(path, recorder.name)
    exe = compiled(unit, folder)
    n = len(load_world(LOCAL_MINIMUM).sensors.angles)
    rows = [rows_of(unit, inputs, 1)[0] for inputs, _ in recorder.steps]
    want = np.vstack([d.actions for _, d in recorder.steps])
    chosen = np.concatenate([d.active for _, d in recorder.steps])
    status, active, got = run_c(exe, n, rows)
    assert (status == 0).all()
    np.testing.assert_array_equal(active, chosen)
    np.testing.assert_allclose(got, want, **TOLERANCE)
    assert len(set(chosen)) == 2 and len(rows) > 100  # both behaviours acted
    forgetful = run_c(exe, n, [step for row in rows for step in (None, row)])
    assert (forgetful[1] != chosen).any()


@needs_cc
def test_a_learned_navigator_decides_as_the_engine(tmp_path: Path) -> None:
    """Over an episode, and over random observation sequences.  Not the declared navigator:
    its two behaviours give the same action, so the choice by eq. 29 is a tie (Pi = 0) at
    many steps, decided by the last bit of cos and exp, where C's library and numpy's SIMD
    kernels may differ (3 % of random steps chose differently here)."""
    from fuzzyengine.training.train import train

    train(ROOT / "rulesets/navigator/variant_fine_steering.yaml", tmp_path / "run", 0,
          steps=1500, trials=1)
    learned = tmp_path / "run" / "learned.yaml"
    assert_same_episode(learned, tmp_path / "c")
    assert_same_random_sequences(learned, tmp_path / "c")


def assert_same_random_sequences(path: Path, folder: Path) -> None:
    """200 robots, 40 random steps each (readings at the range, nothing seen, in a few tenths
    of them), stepped together in Python and one after another in the compiled C of
    ``folder``: the same actions and behaviours."""
    controller = load_controller(path)
    unit = export_controller(path, controller.name)
    exe = folder / "run"
    world = load_world(LOCAL_MINIMUM)
    n, count, steps = world.sensors.count, 200, 40
    rng = np.random.default_rng(2)
    state = controller.start(count)
    rows: list[list[list[float]]] = [[] for _ in range(count)]
    wanted = []
    max_range = world.sensors.max_range
    for _ in range(steps):
        clear = (rng.random((count, n)) < 0.4) | (rng.random((count, 1)) < 0.3)
        readings = np.where(clear, max_range,
                            rng.uniform(world.sensors.min_range, max_range, (count, n)))
        suits = rng.uniform(0.2, 1.8, (count, 5))
        observation = {"readings": readings, "psi": rng.uniform(-np.pi, np.pi, count),
                       "z": rng.uniform(0, 12, count),
                       **{f"d{k + 1}": suits[:, k] for k in range(5)}}
        inputs = world_inputs(world, observation, count)
        decision = controller.act(inputs, state)
        state = decision.state
        wanted.append(decision)
        for robot, row in enumerate(rows_of(unit, inputs, count)):
            rows[robot].append(row)
    status, active, got = run_c(exe, n, [step for robot in rows for step in (None, *robot)])
    want = np.stack([d.actions for d in wanted], axis=1).reshape(count * steps, -1)
    chosen = np.stack([d.active for d in wanted], axis=1).ravel()
    assert (status == 0).all()
    np.testing.assert_array_equal(active, chosen)
    np.testing.assert_allclose(got, want, **TOLERANCE)
    assert 0.1 < chosen.mean() < 0.9


# --- refusals and the command ----------------------------------------------------------------

def test_what_has_no_c_counterpart_is_refused_where_it_is_written(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """A function the language gained without a C counterpart: E086 at its call."""
    monkeypatch.setitem(evaluation.FUNCTIONS, "erf", evaluation.Function(np.tanh))
    text = EVERY_FUNCTION.replace('"s + t', '"erf(s) + t')
    path = every_function(tmp_path, text)
    with pytest.raises(ConfigError) as caught:
        export_controller(path, "all")
    (diagnostic,) = caught.value.diagnostics
    line = next(k for k, row in enumerate(text.splitlines(), 1) if "erf(" in row)
    column = text.splitlines()[line - 1].index("erf(") + 1
    assert (diagnostic.code, diagnostic.location.line, diagnostic.location.column) == \
        ("E086", line, column)
    assert "cannot export to C: 'erf()' has no C counterpart" in diagnostic.message


def test_a_state_variable_named_like_a_c_keyword_is_refused(tmp_path: Path) -> None:
    shutil.copytree(SELECTOR.parent, tmp_path / "navigator")
    path = tmp_path / "navigator" / "keyword.yaml"
    path.write_text("kind: ruleset\nname: keyword\ninclude: [selector.yaml]\nselector:\n"
                    "  state:\n    int: {initial: 0.0, update: '1'}\n")
    with pytest.raises(ConfigError, match=r"E086.*state variable 'int' .* a C keyword") as caught:
        export_controller(path, "navigator")
    assert caught.value.diagnostics[0].location.line == 6


def test_the_command_exports_controllers_by_run_s_names(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    selector = str(SELECTOR)
    assert main(["export", selector, "--to", "c", "--controller", "navigator", "-o",
                 str(tmp_path)]) == 0
    assert capsys.readouterr().out.split() == [str(tmp_path / "navigator.h"),
                                               str(tmp_path / "navigator.c")]
    assert main(["export", selector, "--to", "c", "--controller", "force-field", "--prefix",
                 "field", "-o", str(tmp_path)]) == 0
    assert capsys.readouterr().out.split()[0] == str(tmp_path / "field.h")
    assert main(["export", selector, "--to", "c", "--controller", "avoidance", "-o",
                 str(tmp_path)]) == 0
    assert "avoidance_infer" in (tmp_path / "avoidance.h").read_text()
    capsys.readouterr()
    assert main(["export", selector, "--to", "c", "--controller", "nope", "-o",
                 str(tmp_path)]) == 1
    assert "no controller 'nope'" in capsys.readouterr().err
    assert main(["export", selector, "--to", "c", "-o", str(tmp_path)]) == 1  # as before
    assert "one behaviour at a time" in capsys.readouterr().err
    assert main(["export", selector, "--to", "fll", "--controller", "navigator"]) == 2
    assert main(["export", selector, "--to", "c", "--controller", "navigator", "--behaviour",
                 "avoidance", "-o", str(tmp_path)]) == 2
    text = (tmp_path / "navigator.c").read_text()
    assert [line for line in text.splitlines() if line.startswith("#include")] == [
        "#include <math.h>", '#include "navigator.h"']
    assert "malloc" not in text and not [  # no global mutable state
        line for line in text.splitlines()
        if line.startswith("static") and "const" not in line and "(" not in line]

"""fuzzyengine export --to c: the generated C99, compiled by the system's C compiler, gives the
engine's numbers (within 1e-9) and the engine's policies as status codes.

Each behaviour is exported, compiled with ``cc -std=c99 -Wall -Wextra -Werror -O2`` beside a
driver that reads rows of inputs and prints the status and outputs, and run on 10,000 inputs:
uniform over each universe widened by a fifth on both sides, every universe's ends and every
input term's parameters (the shapes' corners), and NaN in some rows.  The expected values are
the engine's raw outputs (NaN where no rule fired) under its policies as the header states
them: ``out_of_range`` first (NaN or outside under ``error``: every output NaN and status
NaN_INPUT / OUT_OF_RANGE), then ``no_rule_fired`` per output (``error``: NaN and status
NO_RULE_FIRED; ``default``: the value).  Behaviours: the shipped ones (the tipper, the
navigator's avoidance and goal seeking, learned by a short training and as declared, the
cart-pole), and 100 random rulesets over every exported shape, norm, hedge, defuzzifier and
policy.  Without a C compiler the tests skip, saying so.
"""

from __future__ import annotations

import dataclasses
import subprocess
from pathlib import Path

import numpy as np
import pytest
from c_compile_helpers import compile_c, needs_cc
from test_differential import random_system

from fuzzyengine.cli import main
from fuzzyengine.compiler.behaviour import compile_behaviour
from fuzzyengine.config.validation import load
from fuzzyengine.inference.evaluation import _evaluate_raw, apply_range_policy
from fuzzyengine.interop.c_export import export_c
from fuzzyengine.model.declarations import (
    Behaviour,
    Defuzzifier,
    NoFirePolicy,
    RangePolicy,
    Ruleset,
)

ROOT = Path(__file__).resolve().parent.parent
STATUS = {"OK": 0, "NO_RULE_FIRED": 1, "OUT_OF_RANGE": 2, "NAN_INPUT": 3}
ROWS = 10_000

DRIVER = """\
#include <stdio.h>
#include <stdlib.h>
#include "{name}.h"
int main(void) {{
    double in[{upper}_INPUTS], out[{upper}_OUTPUTS];
    char word[64];
    for (;;) {{
        int i, k, status;
        for (i = 0; i < {upper}_INPUTS; i++) {{
            if (scanf("%63s", word) != 1) return 0;
            in[i] = strtod(word, NULL);
        }}
        status = {name}_infer(in, out);
        printf("%d", status);
        for (k = 0; k < {upper}_OUTPUTS; k++) printf(" %.17g", out[k]);
        printf("\\n");
    }}
}}
"""


def compiled(ruleset: Ruleset, behaviour: str | None, folder: Path, name: str = "fz") -> Path:
    """The behaviour exported as ``name``, compiled with its driver: the executable."""
    header, source = export_c(ruleset, behaviour, name)
    return compile_c(folder, {f"{name}.h": header, f"{name}.c": source,
                              "main.c": DRIVER.format(name=name, upper=name.upper())})


def run_c(exe: Path, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Statuses (N,) and outputs (N, O) of the compiled behaviour on the rows of ``x``."""
    text = "\n".join(" ".join(repr(float(v)) for v in row) for row in x) + "\n"
    done = subprocess.run([str(exe)], input=text, capture_output=True, text=True, check=True,
                          timeout=600)
    rows = [line.split() for line in done.stdout.splitlines()]
    return (np.array([int(r[0]) for r in rows]),
            np.array([[float(v) for v in r[1:]] for r in rows]).reshape(len(rows), -1))


def expected(behaviour: Behaviour, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The engine's statuses and outputs, row by row, under the header's contract."""
    tables = compile_behaviour(behaviour)
    n_out = len(tables.outputs)
    status, outputs = np.zeros(len(x), int), np.full((len(x), n_out), np.nan)
    action, (low, high) = tables.inputs.range_action, tables.inputs.universes.T
    nan, outside = np.isnan(x).any(axis=1), ((x < low) | (x > high)).any(axis=1)
    refused = (nan | outside) if action == "error" else nan if action != "evaluate" \
        else np.zeros(len(x), bool)
    status[refused & nan] = STATUS["NAN_INPUT"]
    status[refused & ~nan] = STATUS["OUT_OF_RANGE"]
    kept = ~refused
    if kept.any():  # the rows kept, clamped where the policy says so (without its warning)
        quiet = dataclasses.replace(tables.inputs, range_warn=False,
                                    range_action="clamp" if action == "clamp" else "evaluate")
        rows = apply_range_policy(dataclasses.replace(tables, inputs=quiet), x[kept])
        raw = _evaluate_raw(tables, rows, None, "numpy")[0]
        for o, out in enumerate(tables.outputs):
            missing = np.isnan(raw[:, o])
            if out.no_fire_action == "error":
                status[np.flatnonzero(kept)[missing]] = STATUS["NO_RULE_FIRED"]
            else:
                raw[missing, o] = out.no_fire_value
        outputs[kept] = raw
    return status, outputs


def inputs(behaviour: Behaviour, seed: int, rows: int = ROWS) -> np.ndarray:
    """``rows`` inputs: corners of every term and universe, then uniform over each universe
    widened by a fifth, a NaN in every 97th row."""
    rng = np.random.default_rng(seed)
    columns = []
    for variable in behaviour.inputs:
        low, high = variable.universe
        span = high - low
        corners = [low, high, *(p for t in variable.terms for p in t.params if np.isfinite(p))]
        uniform = rng.uniform(low - 0.2 * span, high + 0.2 * span, rows)
        uniform[:len(corners)] = corners[:rows]
        columns.append(rng.permutation(uniform) if len(columns) else uniform)
    x = np.stack(columns, axis=1)
    x[::97, int(rng.integers(x.shape[1]))] = np.nan
    return x


def assert_agrees(ruleset: Ruleset, behaviour: str | None, folder: Path, seed: int = 0,
                  extra: np.ndarray | None = None) -> None:
    """The compiled C of ``behaviour`` gives the engine's statuses, and its outputs within
    1e-9, on :func:`inputs` (and the rows of ``extra``, if given)."""
    chosen = ruleset.behaviour(behaviour) if behaviour else ruleset.behaviours[0]
    assert chosen is not None
    x = inputs(chosen, seed) if extra is None else np.vstack([extra, inputs(chosen, seed)])
    status, outputs = run_c(compiled(ruleset, behaviour, folder), x)
    want_status, want = expected(chosen, x)
    np.testing.assert_array_equal(status, want_status)
    np.testing.assert_allclose(outputs, want, rtol=1e-9, atol=1e-9, equal_nan=True)


@needs_cc
@pytest.mark.parametrize(("path", "behaviour"), [
    ("rulesets/examples/tipper.yaml", None),
    ("rulesets/navigator/ruleset.yaml", "avoidance"),
    ("rulesets/navigator/ruleset.yaml", "goal_seeking"),
    ("rulesets/cartpole/cartpole.yaml", None),
    ("rulesets/examples/priority_selector.yaml", None),
])
def test_shipped_behaviours_give_the_engines_numbers(path: str, behaviour: str | None,
                                                     tmp_path: Path) -> None:
    ruleset = load(ROOT / path)
    for chosen in ([behaviour] if behaviour or len(ruleset.behaviours) == 1
                   else [b.name for b in ruleset.behaviours]):
        assert_agrees(ruleset, chosen, tmp_path / str(chosen))


@needs_cc
def test_power_hedges_are_pow_of_their_exponent(tmp_path: Path) -> None:
    """``^h`` in a premise and a consequent is ``pow(x, h)``, the engine's numbers within 1e-9."""
    text = (ROOT / "rulesets/examples/tipper.yaml").read_text(encoding="utf-8").replace(
        "service is good then tip is average", "service is ^3 good then tip is ^0.7 average"
    ).replace("food is delicious", "food is not ^1.5 delicious")
    (tmp_path / "tipper.yaml").write_text(text, encoding="utf-8")
    ruleset = load(tmp_path / "tipper.yaml")
    source = export_c(ruleset, None, "fz")[1]
    assert "pow(m[1], 3.0)" in source and "pow(m[4], 1.5)" in source and "pow(g, 0.7)" in source
    assert_agrees(ruleset, None, tmp_path / "c")


@needs_cc
def test_a_learned_behaviour_exports_as_it_was_learned(tmp_path: Path) -> None:
    """A short training moves the per-rule centres; the learned ruleset's C gives the learned
    numbers, and they are not the declared ones."""
    from fuzzyengine.training.train import train

    train(ROOT / "rulesets/navigator/ruleset.yaml", tmp_path / "run", behaviour="avoidance",
          steps=400)
    learned = load(tmp_path / "run" / "learned.yaml")
    assert_agrees(learned, "avoidance", tmp_path / "learned")
    declared = compiled(load(ROOT / "rulesets/navigator/ruleset.yaml"), "avoidance",
                        tmp_path / "declared")
    x = inputs(learned.behaviour("avoidance"), 1, 500)  # type: ignore[arg-type]
    assert not np.allclose(run_c(declared, x)[1], run_c(compiled(learned, "avoidance",
                                                                 tmp_path / "again"), x)[1],
                           equal_nan=True)


def _randomised(seed: int) -> Behaviour:
    """A random system (tests/test_differential.py) with random policies, weights kept, an
    activation threshold, hedged consequents left as generated."""
    rng = np.random.default_rng(10_000 + seed)
    kind = "mamdani" if seed % 3 else "takagi_sugeno"
    system = random_system(seed, kind, grid=seed % 5 == 0)
    outputs = []
    for out in system.outputs:
        method = out.defuzzifier
        if kind == "mamdani":
            method = Defuzzifier(str(rng.choice(
                ["centroid", "centroid_midpoint", "centroid_trapezoidal", "bisector",
                 "mean_of_maximum", "smallest_of_maximum", "largest_of_maximum"])),
                resolution=method.resolution if rng.random() < 0.5 else None,
                points=None) if rng.random() < 0.5 else method
            if method.resolution is None and method.points is None:
                method = dataclasses.replace(method, points=int(rng.integers(11, 300)))
        policy = NoFirePolicy("error") if rng.random() < 0.3 else \
            NoFirePolicy("default", float(rng.uniform(*out.universe)))
        outputs.append(dataclasses.replace(out, defuzzifier=method, no_rule_fired=policy))
    threshold = float(rng.choice([0.0, 0.0, 0.05, 0.2]))
    return dataclasses.replace(
        system, outputs=tuple(outputs),
        operators=dataclasses.replace(system.operators, activation_threshold=threshold),
        out_of_range=RangePolicy(str(rng.choice(["evaluate", "clamp", "error"]))))


@needs_cc
@pytest.mark.parametrize("seed", range(100))
# numpy's, in the engine's einstein_product on the rows with a NaN input (NaN out, as expected)
@pytest.mark.filterwarnings("ignore:invalid value encountered in divide:RuntimeWarning")
def test_random_rulesets_give_the_engines_numbers(seed: int, tmp_path: Path) -> None:
    system = _randomised(seed)
    assert_agrees(Ruleset("random", (system,)), None, tmp_path, seed)


def test_the_command_writes_both_files_and_refuses_a_bad_prefix(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    tipper = str(ROOT / "rulesets/examples/tipper.yaml")
    assert main(["export", tipper, "--to", "c", "-o", str(tmp_path / "c")]) == 0
    assert capsys.readouterr().out.split() == [str(tmp_path / "c" / "tipping.h"),
                                               str(tmp_path / "c" / "tipping.c")]
    assert main(["export", tipper, "--to", "c", "-o", str(tmp_path), "--prefix", "int"]) == 2
    assert "must be a C identifier, not a keyword; found 'int'" in capsys.readouterr().err
    assert main(["export", tipper, "--to", "c"]) == 2
    assert main(["export", str(ROOT / "rulesets/navigator/ruleset.yaml"), "--to", "c", "-o",
                 str(tmp_path / "n")]) == 1
    assert "one behaviour at a time" in capsys.readouterr().err
    text = (tmp_path / "c" / "tipping.c").read_text()
    assert "#include <math.h>" in text and "malloc" not in text
    assert [line for line in text.splitlines() if line.startswith("#include")] == [
        "#include <math.h>", '#include "tipping.h"']
    assert not [line for line in text.splitlines()  # no global mutable state
                if line.startswith("static") and "const" not in line and "(" not in line]

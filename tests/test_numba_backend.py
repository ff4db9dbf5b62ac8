"""The optional numba backend (fuzzyengine/inference/compiled.py) gives the numpy path's numbers
bit for bit, wherever it applies, and says clearly when numba is missing."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from fuzzyengine.cli import main
from fuzzyengine.compiler.behaviour import compile_behaviour
from fuzzyengine.config.validation import load
from fuzzyengine.dsl.statements import And, Atom, Consequent, Not, Or, Rule
from fuzzyengine.inference import compiled
from fuzzyengine.inference.engine import Engine, compile_ruleset
from fuzzyengine.inference.evaluation import evaluate
from fuzzyengine.model.declarations import (
    Behaviour,
    Defuzzifier,
    NoFirePolicy,
    Operators,
    OutputVariable,
    RangePolicy,
    RuleSetShape,
    Term,
    Variable,
)

pytest.importorskip("numba", reason="the backend under test is numba (the test extra has it)")

ROOT = Path(__file__).resolve().parent.parent
TIPPER = str(ROOT / "rulesets/examples/tipper.yaml")


def test_the_pairwise_sum_is_numpys_sum_bit_for_bit() -> None:
    """The centroid's sums are only the numpy path's if they add in numpy's order: lengths on
    both sides of its 8-term and 128-term blocks and of several halvings, magnitudes mixed so
    that a different order would round differently (checked: a sequential sum differs)."""
    from fuzzyengine.inference.numba_loops import DEPTH, pairwise_sum

    rng = np.random.default_rng(21)
    frames, sums = np.empty((3, DEPTH), dtype=np.int64), np.empty(DEPTH)
    orders_differ = False
    for n in (0, 1, 7, 8, 9, 127, 128, 129, 136, 255, 256, 257, 1000, 1001, 4097, 100_003):
        rows = rng.random((40, n)) * 10.0 ** rng.integers(-3, 4, (40, 1))
        rows[rows < 0.2] = 0.0
        ours = np.array([pairwise_sum(row, n, frames, sums) for row in rows])
        np.testing.assert_array_equal(ours, rows.sum(axis=-1))
        orders_differ |= bool((np.array([sum(row.tolist()) for row in rows]) != ours).any())
    assert orders_differ


def _unit(name: str) -> Variable:
    return Variable(name, (0.0, 1.0), (Term("up", "right_shoulder", (0.0, 1.0)),
                                       Term("down", "left_shoulder", (0.0, 1.0))))


def _mamdani(method: str, resolution: int | None, **ops: str) -> Behaviour:
    """Two inputs, one output with named terms and per-rule sets; ``and``, ``or``, weights,
    a consequent hedge; no_rule_fired: default."""
    x1, x2 = (lambda t: Atom("x1", t)), (lambda t: Atom("x2", t))
    terms = (Term("low", "triangle", (0.0, 1.0, 2.5)), Term("high", "gaussian", (3.0, 0.6)))
    rules = (Rule(And((x1("up"), x2("up"))), (Consequent("y", "high"),)),
             Rule(Or((x1("down"), x2("up"))), (Consequent("y", "low", hedges=("very",)),), 0.6),
             Rule(x2("down"), (Consequent("y", centre=2.0),)),
             Rule(And((x1("up"), x2("down"))), (Consequent("y", learned=True),), 0.8))
    out = OutputVariable("y", (0.0, 4.0), terms, defuzzifier=Defuzzifier(method, 101, resolution),
                         no_rule_fired=NoFirePolicy("default", -1.0),
                         rule_sets=RuleSetShape("triangle", 0.7, 1.5))
    return Behaviour("b", (_unit("x1"), _unit("x2")), (out,), rules, Operators(**ops),
                     RangePolicy("evaluate"), "mamdani")


SYSTEMS = [("centroid", None, {}), ("centroid_midpoint", 1000, {}),
           ("centroid", None, {"implication": "product", "aggregation": "unbounded_sum"}),
           ("centroid_midpoint", 333, {"implication": "product", "conjunction": "product"}),
           ("centroid", None, {"implication": "min", "aggregation": "unbounded_sum"})]


@pytest.mark.parametrize(("method", "resolution", "ops"), SYSTEMS)
def test_the_numba_backend_gives_the_numpy_numbers_on_every_norm_it_covers(method: str,
                                                                    resolution: int | None,
                                                                    ops: dict[str, str]) -> None:
    """Inside and outside the universes (``evaluate`` extrapolates), a NaN input (no rule
    fires: the declared default); more rows than one chunk; learned centres moved as a learner
    moves them."""
    tables = compile_behaviour(_mamdani(method, resolution, **ops))
    assert compiled.covers(tables.outputs[0].method, tables.consequents.implication,
                           tables.consequents.aggregation)
    rng = np.random.default_rng(22)
    x = np.concatenate([rng.uniform(-0.2, 1.2, (30_000, 2)), [[1.0, 1.0], [0.0, 0.0],
                                                             [np.nan, 0.5], [1.0, 0.0]]])
    numpy_path = evaluate(tables, x).outputs
    assert numpy_path[-2, 0] == -1.0
    np.testing.assert_array_equal(evaluate(tables, x, backend="numba").outputs, numpy_path)
    moved = rng.uniform(0, 4, (4, 1))
    np.testing.assert_array_equal(evaluate(tables, x, moved, backend="numba").outputs,
                                  evaluate(tables, x, moved).outputs)


def _grid(conjunction: str, others: bool = True, aggregation: str = "max",
          gaussians: bool = True) -> Behaviour:
    """A grid rule base over three inputs (overlapping triangles, and gaussians: then every
    term of an input is non-zero at once), some cells without a rule; ``others``: a rule over
    two inputs and an ``or`` rule too (the other two ways rules fire, listed after the cells'
    firings)."""
    width = 0.4 if gaussians else 1 / 3  # without gaussians: two terms at once, the slots
    inputs = tuple(Variable(f"x{i}", (0.0, 1.0), tuple(
        Term(f"t{k}", "gaussian", (k / 3, 0.2 + 0.05 * i)) if k % 2 and gaussians else
        Term(f"t{k}", "triangle", (k / 3 - width, k / 3, k / 3 + width)) for k in range(4)))
        for i in range(3))
    out = OutputVariable("y", (0.0, 4.0), (Term("low", "triangle", (0.0, 1.0, 2.5)),
                                           Term("high", "gaussian", (3.0, 0.6))),
                         defuzzifier=Defuzzifier("centroid", 101),
                         no_rule_fired=NoFirePolicy("default", -1.0))
    rules = [Rule(And(tuple(Atom(f"x{i}", f"t{k}") for i, k in enumerate(cell))),
                  (Consequent("y", "high" if sum(cell) % 2 else "low"),), 1.0 - sum(cell) / 20)
             for cell in np.ndindex(4, 4, 4) if sum(cell) % 5]
    rules += [Rule(And((Atom("x0", "t1"), Atom("x2", "t2"))), (Consequent("y", "high"),)),
              Rule(Or((Atom("x1", "t3"), Atom("x0", "t0"))), (Consequent("y", "low"),), 0.5)
              ] if others else []
    return Behaviour("grid", inputs, (out,), tuple(rules),
                     Operators(conjunction=conjunction, aggregation=aggregation),
                     RangePolicy("evaluate"), "mamdani")


@pytest.mark.parametrize("conjunction", ["min", "product"])
@pytest.mark.parametrize("lookup", [True, False])
def test_grid_rule_bases_fire_the_same_rules_in_the_same_order(monkeypatch, conjunction: str,
                                                              lookup: bool) -> None:
    """The cell-table firings (found through the lookup table, or by searching the sorted
    keys where a rule base has too many cells for one) are the numpy path's, entry by entry."""
    from fuzzyengine.compiler import premises
    from fuzzyengine.inference.firing import cells_apply

    if not lookup:
        monkeypatch.setattr(premises, "MAX_LOOKUP", 0)
    tables = compile_behaviour(_grid(conjunction))
    assert cells_apply(tables) and (len(tables.cells.lookup) > 0) == lookup
    rng = np.random.default_rng(26)
    x = np.concatenate([rng.uniform(-0.1, 1.1, (20_000, 3)), [[np.nan, 0.5, 0.5]]])
    ours, theirs = evaluate(tables, x, backend="numba"), evaluate(tables, x)
    assert len(theirs.firing.rows) > 5 * len(x)  # several cells per row
    for name in ("rows", "rules", "degrees"):
        np.testing.assert_array_equal(getattr(ours.firing, name), getattr(theirs.firing, name))
    np.testing.assert_array_equal(ours.outputs, theirs.outputs)


@pytest.mark.parametrize("system", ["tipper", "avoidance", "grid-min-sum", "grid-product-max",
                                    "grid-and-programs"])
def test_one_sample_through_the_engine_gives_the_same_numbers(system: str) -> None:
    """Single samples (a dict of floats, one row): the plain-Python firing with compiled
    grids, the cell loop on the plain-Python memberships (every rule a cell: ``fast_single``),
    inputs outside the universes and no rule fired (where the batch path takes over)."""
    if system in ("tipper", "avoidance"):
        path = {"tipper": TIPPER, "avoidance": str(ROOT / "rulesets/navigator/avoidance.yaml")}
        engine = compile_ruleset(load(path[system]))
    else:
        conjunction, aggregation = {"grid-min-sum": ("min", "unbounded_sum"),
                                    "grid-product-max": ("product", "max"),
                                    "grid-and-programs": ("min", "max")}[system]
        others = system == "grid-and-programs"
        engine = Engine({"grid": compile_behaviour(_grid(conjunction, others, aggregation,
                                                         gaussians=False))})
    tables = engine.behaviour()
    assert tables.one_sample.fast_single == (system not in ("tipper", "grid-and-programs"))
    assert tables.one_sample.fast_single or tables.one_sample.python_single
    # rules fired in plain Python, each one fold of columns: fired and folded in one call
    assert compiled.reads_fuse(tables) == (system in ("tipper", "grid-and-programs"))
    universes = tables.inputs.universes
    span = universes[:, 1] - universes[:, 0]
    x = np.random.default_rng(27).uniform(universes[:, 0] - 0.05 * span,
                                          universes[:, 1] + 0.05 * span, (1500, len(span)))
    ours = Engine(engine.tables, backend="numba")
    for row in x:
        given = dict(zip(tables.input_names, row.tolist(), strict=True))
        assert ours.infer(given) == engine.infer(given)
        np.testing.assert_array_equal(ours.infer(row), engine.infer(row))


def test_a_not_premise_is_run_in_python_and_gives_the_same_numbers() -> None:
    """A ``not`` rule is no single fold of columns: the one-call loop is not used, the rules
    are fired in Python (its program run) and the grids folded by the compiled loop."""
    import dataclasses

    base = _grid("min", others=True, gaussians=False)
    extra = Rule(Not(Atom("x2", "t1")), (Consequent("y", "high"),), 0.7)
    tables = compile_behaviour(dataclasses.replace(base, rules=(*base.rules, extra)))
    assert tables.one_sample.python_single and not compiled.reads_fuse(tables)
    x = np.random.default_rng(28).uniform(0.0, 1.0, (800, 3))
    numpy_path, numba_path = Engine({"grid": tables}), Engine({"grid": tables}, backend="numba")
    for row in x:
        given = dict(zip(tables.input_names, row.tolist(), strict=True))
        assert numba_path.infer(given) == numpy_path.infer(given)


@pytest.mark.parametrize(("path", "low", "high"), [
    ("rulesets/examples/tipper.yaml", 0.0, 10.0),
    ("rulesets/navigator/avoidance.yaml", 0.0, 2.0),
    ("rulesets/navigator/goal_seeking.yaml", -3.2, 3.2),
    ("rulesets/examples/priority_selector.yaml", 0.0, 1.0)])
def test_the_shipped_behaviours_give_the_same_numbers_through_the_engine(path: str, low: float,
                                                                        high: float) -> None:
    ruleset = load(ROOT / path)
    ours, theirs = compile_ruleset(ruleset, backend="numba"), compile_ruleset(ruleset)
    covered = 0
    for name, tables in theirs.tables.items():
        universes = tables.inputs.universes
        x = np.random.default_rng(23).uniform(np.maximum(universes[:, 0], low),
                                              np.minimum(universes[:, 1], high),
                                              (20_000, len(universes)))
        np.testing.assert_array_equal(ours.infer(x, name), theirs.infer(x, name))
        covered += any(compiled.covers(o.method, tables.consequents.implication,
                                       tables.consequents.aggregation) for o in tables.outputs)
    assert covered  # the compiled loop ran on this ruleset


def test_outputs_the_compiled_loop_does_not_cover_take_the_numpy_path() -> None:
    tables = compile_behaviour(_mamdani("bisector", None))
    assert not compiled.covers("bisector", "min", "max")
    x = np.random.default_rng(24).uniform(0, 1, (500, 2))
    np.testing.assert_array_equal(evaluate(tables, x, backend="numba").outputs,
                                  evaluate(tables, x).outputs)


def test_an_unknown_backend_is_refused_by_name() -> None:
    """By the Engine and by each inference function: never a silent fall-back to numpy."""
    from fuzzyengine.inference.evaluation import infer_one, infer_values

    tables = compile_ruleset(load(TIPPER)).behaviour()
    for call in (lambda: Engine({}, backend="fortran"),
                 lambda: evaluate(tables, np.array([[3.0, 8.0]]), backend="fortran"),
                 lambda: infer_one(tables, np.array([3.0, 8.0]), backend="fortran"),
                 lambda: infer_values(tables, [3.0, 8.0], backend="fortran")):
        with pytest.raises(ValueError, match="unknown backend 'fortran'; expected one of numpy, numba"):
            call()


def test_without_numba_the_backend_says_which_extra_to_install(monkeypatch, tmp_path: Path,
                                                              capsys) -> None:
    """With numba missing (its module unimportable): the API raises BackendUnavailableError, the CLI
    exits 2 (a usage problem) with the same words; numpy needs nothing."""
    compiled._compiled.cache_clear()
    monkeypatch.setitem(sys.modules, "fuzzyengine.inference.numba_loops", None)
    try:
        with pytest.raises(compiled.BackendUnavailableError, match=r"fuzzyengine\[numba\]"):
            compile_ruleset(load(TIPPER), backend="numba")
        batch = tmp_path / "in.csv"
        batch.write_text("service,food\n3,8\n", encoding="utf-8")
        assert main(["infer", TIPPER, "--batch", str(batch), "--backend", "numba"]) == 2
        assert "backend 'numba' needs numba: pip install 'fuzzyengine[numba]'" in capsys.readouterr().err
        assert compile_ruleset(load(TIPPER)).backend == "numpy"
    finally:
        compiled._compiled.cache_clear()


@pytest.mark.parametrize("suffix", [".csv", ".parquet"])
def test_infer_batch_with_the_numba_backend_writes_the_same_file(tmp_path: Path, suffix: str) -> None:
    x = np.random.default_rng(25).uniform(0, 10, (3000, 2))
    source = tmp_path / "in.csv"
    source.write_text("service,food\n" + "".join(f"{a!r},{b!r}\n" for a, b in x.tolist()), encoding="utf-8")
    if suffix == ".parquet":
        pq = pytest.importorskip("pyarrow.parquet")
        import pyarrow as pa
        pq.write_table(pa.table({"service": x[:, 0], "food": x[:, 1]}), tmp_path / "in.parquet")
        source = tmp_path / "in.parquet"
    written = []
    for backend in ("numpy", "numba"):
        out = tmp_path / f"out-{backend}{suffix}"
        assert main(["infer", TIPPER, "--batch", str(source), "-o", str(out), "--backend", backend]) == 0
        written.append(out)
    if suffix == ".csv":
        assert written[0].read_bytes() == written[1].read_bytes()
    else:
        tables = [pq.read_table(path) for path in written]
        assert tables[0].equals(tables[1])


def test_infer_of_one_input_vector_prints_the_same_with_either_backend(capsys) -> None:
    printed = []
    for backend in ("numpy", "numba"):
        assert main(["infer", TIPPER, "--input", "service=3", "--input", "food=8", "--json",
                     "--backend", backend]) == 0
        printed.append(capsys.readouterr().out)
    assert printed[0] == printed[1] and '"tip"' in printed[0]


@pytest.mark.parametrize(("conjunction", "aggregation", "threshold"),
                         [("min", "max", 0.0), ("product", "unbounded_sum", 0.0),
                          ("min", "unbounded_sum", 0.3)])
@pytest.mark.parametrize("kind", ["takagi_sugeno", "mamdani"])
def test_dense_weighted_batches_are_one_compiled_loop_with_the_numpy_numbers(
        kind: str, conjunction: str, aggregation: str, threshold: float) -> None:
    """Weighted outputs of named terms (Takagi-Sugeno values on each row, or the terms'
    centres) from conjunctive rules: the compiled loop fires, merges and weighs them as the
    numpy path's dense passes do, bit for bit: two outputs of different term counts, rules
    on one term (their sum's order), weights and a threshold, a NaN row and rows where a
    rule's degree is 0 (``evaluate`` lets inputs out of the universes)."""
    if kind == "takagi_sugeno":
        a = (Term("c", "constant", (2.0,)), Term("l", "linear", (1.0,), coefficients=(("x1", 3.0),)),
             Term("m", "linear", (-0.5,), coefficients=(("x1", 1.5), ("x2", -2.0))))
        b = (Term("k", "constant", (-1.0,)), Term("n", "linear", (0.25,), coefficients=(("x2", 2.0),)))
    else:
        a = (Term("c", "triangle", (0.0, 1.0, 2.0)), Term("l", "triangle", (1.0, 2.0, 3.0)),
             Term("m", "gaussian", (3.0, 0.5)))
        b = (Term("k", "triangle", (0.0, 0.5, 1.0)), Term("n", "triangle", (2.0, 3.0, 4.0)))
    outputs = tuple(OutputVariable(name, (0.0, 4.0), terms, defuzzifier=Defuzzifier(method),
                                   no_rule_fired=NoFirePolicy("default", -1.0))
                    for name, terms, method in (("y", a, "weighted_average"), ("z", b, "weighted_sum")))
    x1, x2 = (lambda t: Atom("x1", t)), (lambda t: Atom("x2", t))

    def then(y: str, z: str) -> tuple[Consequent, ...]:
        return Consequent("y", y), Consequent("z", z)
    rules = (Rule(And((x1("up"), x2("up"))), then("c", "k")), Rule(x1("down"), then("l", "n"), 0.6),
             Rule(And((x1("up"), x2("down"))), then("c", "n"), 0.8), Rule(x2("down"), then("m", "k")),
             Rule(And((x1("down"), x2("up"))), (Consequent("y", "c"),), 0.4))
    behaviour = Behaviour("b", (_unit("x1"), _unit("x2")), outputs, rules,
                          Operators(conjunction=conjunction, aggregation=aggregation,
                                    activation_threshold=threshold), RangePolicy("evaluate"), kind)
    tables = compile_behaviour(behaviour)
    assert compiled.dense_fuses(tables)
    rng = np.random.default_rng(23)
    x = np.concatenate([rng.uniform(-0.2, 1.2, (20_000, 2)), [[1.0, 1.0], [0.0, 0.0],
                                                             [np.nan, 0.5], [1.0, 0.0]]])
    numpy_path = Engine({"b": tables}).infer(x)
    assert (numpy_path == -1.0).any() and np.isfinite(numpy_path[:-2]).all()
    np.testing.assert_array_equal(Engine({"b": tables}, backend="numba").infer(x), numpy_path)


def test_dense_weighted_rules_the_loop_does_not_cover_take_the_numpy_path() -> None:
    """An ``or`` rule (a premise program) or a hedged consequent: the numpy path's numbers."""
    terms = (Term("c", "constant", (2.0,)), Term("l", "linear", (1.0,), coefficients=(("x1", 3.0),)))
    out = OutputVariable("y", (0.0, 4.0), terms, defuzzifier=Defuzzifier("weighted_average"))
    x = np.random.default_rng(24).uniform(0, 1, (5_000, 2))
    for rule in (Rule(Or((Atom("x1", "up"), Atom("x2", "up"))), (Consequent("y", "c"),)),
                 Rule(Atom("x1", "up"), (Consequent("y", "c", hedges=("very",)),))):
        rules = (rule, Rule(Atom("x1", "down"), (Consequent("y", "l"),)))
        tables = compile_behaviour(Behaviour("b", (_unit("x1"), _unit("x2")), (out,), rules,
                                             Operators(), RangePolicy("clamp"), "takagi_sugeno"))
        assert tables.one_sample.dense_weighted and not compiled.dense_fuses(tables)
        np.testing.assert_array_equal(Engine({"b": tables}, backend="numba").infer(x),
                                      Engine({"b": tables}).infer(x))

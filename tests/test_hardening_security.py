"""Hostile inputs: unsafe YAML tags, code execution, escaping the ruleset's folder, huge inputs.

Nothing from a file is ever constructed as a Python object or evaluated; includes and rules
files stay inside the ruleset's folder (symlinks resolved); every size limit refuses its input
with a message naming the size and the limit *before* the large allocation would happen.
"""

from __future__ import annotations

import ast
import os
import sys
import tracemalloc
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml

import fuzzyengine
import fuzzyengine.config.source as source_module
import fuzzyengine.dsl.parser as dsl_module
import fuzzyengine.model.build as build_module
from fuzzyengine.cli import main
from fuzzyengine.commands import batch_csv
from fuzzyengine.config.source import load_document, parse_yaml
from fuzzyengine.config.validation import load, validate
from fuzzyengine.dsl.parser import parse_rules
from fuzzyengine.errors import ConfigError
from fuzzyengine.expressions.expression import parse_expression
from fuzzyengine.inference.engine import compile_ruleset
from fuzzyengine.inference.explain import explain
from fuzzyengine.limits import MAX_BATCH_LINE_CHARS, MAX_DEPTH, MAX_FILE_BYTES, MAX_NESTING, MAX_RULES

PACKAGE = Path(fuzzyengine.__file__).resolve().parent
TIPPER = Path(__file__).resolve().parent.parent / "rulesets" / "examples" / "tipper.yaml"
GIGABYTE = 1 << 30
PROC_IO = Path("/proc/self/io")


def cli(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str]:
    """Exit code and everything printed (a SystemExit message counts as printed)."""
    try:
        code = main(list(argv))
    except SystemExit as exc:
        code = 1 if isinstance(exc.code, str) else int(exc.code or 0)
        print(exc.code, file=sys.stderr)
    out, err = capsys.readouterr()
    assert "Traceback" not in out + err
    return code, out + err


def ruleset(rules: str, inputs: int = 1, terms: int = 2, extra: str = "") -> str:
    """A valid ruleset text: inputs x0.. with terms t0.. (unit triangles), output y."""
    variables = "".join(
        f"      x{i}:\n        universe: [0, {terms - 1}]\n        terms:\n" + "".join(
            f"          t{k}: {{shape: triangle, params: [{k - 1}, {k}, {k + 1}]}}\n"
            for k in range(terms)) for i in range(inputs))
    return (f"kind: ruleset\nname: r\n{extra}behaviours:\n  b:\n    inputs:\n{variables}"
            "    outputs:\n      y:\n        universe: [0, 1]\n"
            "        rule_sets: {shape: triangle, half_width: 0.1, initial_centre: 0.5}\n"
            f"        no_rule_fired: {{action: default, value: 0.5}}\n    rules: {rules}\n")


def write(folder: Path, name: str, text: str) -> Path:
    path = folder / name
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text, encoding="utf-8")
    return path


# --- YAML is loaded safely --------------------------------------------------------------------

UNSAFE = [
    "!!python/object/apply:os.system [touch {marker}]",
    "!!python/object/new:os.system [touch {marker}]",
    "!!python/object:builtins.dict {{a: 1}}",
    "!!python/name:os.system",
    "!!python/module:os",
    "!!python/tuple [1, 2]",
    "!!python/bytes aGk=",
    "!!python/complex 1+2j",
    "!!python/object/apply:builtins.eval ['open(\"{marker}\", \"w\")']",
]


@pytest.mark.parametrize("tag", UNSAFE, ids=lambda t: t.split()[0])
def test_python_tags_are_refused_by_validate_and_the_cli(tag: str, tmp_path: Path,
                                                         capsys: pytest.CaptureFixture[str]
                                                         ) -> None:
    marker = tmp_path / "pwned"
    evil = write(tmp_path, "evil.yaml", f"kind: ruleset\nname: {tag.format(marker=marker)}\n"
                 "behaviours: {}\n")
    (problem,) = validate(evil)
    assert problem.code == "E002" and problem.location.line == 2
    assert problem.message.startswith("YAML tag 'tag:yaml.org,2002:python/")
    code, printed = cli(capsys, "validate", str(evil))
    assert code == 1 and "error[E002]" in printed
    code, printed = cli(capsys, "infer", str(evil), "--input", "x=1")
    assert code == 1 and "error[E002]" in printed
    assert not marker.exists()


def test_an_aliased_unsafe_node_is_refused_once_where_it_is_defined() -> None:
    with pytest.raises(ConfigError) as caught:
        parse_yaml("a: &x !!python/name:os.system ''\nb: *x\nc: [*x, *x]\n", "alias.yaml")
    assert [(d.code, d.location.line) for d in caught.value.diagnostics] == [("E002", 1)]


def _calls(tree: ast.AST) -> list[tuple[str, ast.Call]]:
    """Every call as (dotted name of what is called, node)."""
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Call):
            parts, func = [], node.func
            while isinstance(func, ast.Attribute):
                parts.append(func.attr)
                func = func.value
            if isinstance(func, ast.Name):
                found.append((".".join([func.id, *reversed(parts)]), node))
    return found


FORBIDDEN_CALLS = {"eval", "exec", "compile", "__import__", "yaml.load", "yaml.unsafe_load",
                   "yaml.full_load", "yaml.load_all", "yaml.unsafe_load_all", "yaml.full_load_all"}
FORBIDDEN_MODULES = {"pickle", "cPickle", "_pickle", "marshal", "shelve", "dill", "cloudpickle",
                     "joblib"}
SAFE_LOADERS = {"SafeLoader", "CSafeLoader", "_Loader", "_FastLoader"}


def test_no_module_of_the_package_can_run_code_from_a_file() -> None:
    problems = []
    for path in sorted(PACKAGE.rglob("*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"), str(path))
        where = path.relative_to(PACKAGE)
        for node in ast.walk(tree):
            names = ([a.name for a in node.names] if isinstance(node, ast.Import) else
                     [node.module or ""] if isinstance(node, ast.ImportFrom) else [])
            problems += [f"{where}: imports {n}" for n in names
                         if n.split(".")[0] in FORBIDDEN_MODULES]
            if isinstance(node, ast.Name) and node.id in ("eval", "exec", "__import__"):
                problems.append(f"{where}:{node.lineno}: uses {node.id}")
        for name, call in _calls(tree):
            keywords = {k.arg: k.value for k in call.keywords}
            if name in FORBIDDEN_CALLS or name.split(".")[0] in FORBIDDEN_MODULES:
                problems.append(f"{where}:{call.lineno}: calls {name}")
            loader = keywords.get("Loader")
            if loader is not None and not (isinstance(loader, (ast.Name, ast.Attribute)) and (
                    getattr(loader, "id", None) or getattr(loader, "attr", None)) in SAFE_LOADERS):
                problems.append(f"{where}:{call.lineno}: {name} with a loader not known safe")
            if name in ("np.load", "numpy.load") and not (
                    isinstance(keywords.get("allow_pickle"), ast.Constant)
                    and keywords["allow_pickle"].value is False):
                problems.append(f"{where}:{call.lineno}: np.load without allow_pickle=False")
            if name == "importlib.import_module" and str(where) != "config/kinds.py":
                problems.append(f"{where}:{call.lineno}: imports a module by name")
    assert problems == []
    assert issubclass(source_module._Loader, yaml.SafeLoader)
    for loader in (source_module._Loader, source_module._FastLoader):  # constructs nothing else
        assert issubclass(loader, yaml.constructor.SafeConstructor)
        assert not issubclass(loader, yaml.constructor.FullConstructor)


def test_a_kind_from_a_file_only_ever_imports_a_module_of_the_package(tmp_path: Path) -> None:
    validate(write(tmp_path, "warm.yaml", "kind: nothing\n"))  # modules validation itself uses
    before = set(sys.modules)
    for kind in ("os", "subprocess.run", "..cli", "fuzzyengine.cli", "Os", "a-b"):
        config = write(tmp_path, "k.yaml", f"kind: {kind!r}\n")
        assert [d.code for d in validate(config)] == ["E012"]
    assert {m for m in set(sys.modules) - before if not m.startswith("fuzzyengine.")} == set()


# --- nothing escapes the ruleset's folder -----------------------------------------------------

def test_includes_cannot_escape_by_path_or_symlink(tmp_path: Path) -> None:
    outside = write(tmp_path, "outside/secret.yaml", "name: stolen\n")
    top = tmp_path / "rulesets"
    (top / "linked").mkdir(parents=True)
    (top / "link.yaml").symlink_to(outside)
    (top / "linked" / "dir").symlink_to(outside.parent, target_is_directory=True)
    names = ["../outside/secret.yaml", str(outside), "link.yaml", "linked/dir/secret.yaml",
             "linked/../../outside/secret.yaml"]
    main_file = write(top, "main.yaml", f"include: {names}\nkind: ruleset\n")
    with pytest.raises(ConfigError) as caught:
        load_document(main_file)
    assert [d.code for d in caught.value.diagnostics] == ["E102"] * len(names)
    assert all("leaves the directory" in d.message for d in caught.value.diagnostics)
    allowed = write(top, "allowed.yaml", "include: [link.yaml]\nkind: ruleset\n")
    assert load_document(allowed, allow_outside=True).data == {"name": "stolen",
                                                               "kind": "ruleset"}


def test_rules_files_cannot_escape_by_path_or_symlink(tmp_path: Path) -> None:
    outside = write(tmp_path, "outside/secret.rules", "if x0 is t0 then y is 0.5\n")
    top = tmp_path / "rulesets"
    top.mkdir()
    (top / "link.rules").symlink_to(outside)
    (top / "dir").symlink_to(outside.parent, target_is_directory=True)
    items = ["../outside/secret.rules", str(outside), "link.rules", "dir/secret.rules"]
    config = write(top, "r.yaml", ruleset("[" + ", ".join(f"{{file: '{i}'}}" for i in items)
                                          + "]"))
    problems = validate(config)
    assert [d.code for d in problems] == ["E105"] * len(items)
    assert all("leaves the ruleset's folder" in d.message for d in problems)


def test_symlink_loops_are_diagnostics_not_tracebacks(tmp_path: Path,
                                                      capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "loop.yaml").symlink_to(tmp_path / "loop.yaml")
    (tmp_path / "loop.rules").symlink_to(tmp_path / "loop.rules")
    includer = write(tmp_path, "inc.yaml", "include: [loop.yaml]\n" + ruleset("'{file: x}'"))
    rules = write(tmp_path, "rules.yaml", ruleset("[{file: loop.rules}]"))
    assert [(d.code, d.message) for d in validate(includer)] == [
        ("E104", "included file 'loop.yaml' is a symlink loop")]
    assert [(d.code, d.message) for d in validate(rules)] == [
        ("E106", "rules file 'loop.rules' is a symlink loop")]
    code, printed = cli(capsys, "validate", str(tmp_path))
    assert code == 1 and printed.count("symlink loop") == 2


# --- size limits, checked before the allocation they prevent -----------------------------------

def _sparse(path: Path, size: int = GIGABYTE) -> Path:
    with path.open("wb") as handle:  # a hole: nothing is written
        handle.truncate(size)
    return path


def bytes_read() -> int | None:
    """Bytes this process has read through read() calls so far (Linux's /proc/self/io
    ``rchar``, which counts a sparse file's holes too); None where it is not kept."""
    try:
        for line in PROC_IO.read_text().splitlines():
            if line.startswith("rchar:"):
                return int(line.split()[1])
    except OSError:
        pass
    return None


def test_a_gigabyte_config_rules_file_or_include_is_refused_unread(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    huge = _sparse(tmp_path / "huge.yaml")
    _sparse(tmp_path / "huge.rules")
    message = f"file is {GIGABYTE} bytes; config files are limited to {MAX_FILE_BYTES} bytes"
    before = bytes_read()
    tracemalloc.start()
    assert [(d.code, d.message) for d in validate(huge)] == [("E001", message)]
    rules = write(tmp_path, "rules.yaml", ruleset("[{file: huge.rules}]"))
    assert [(d.code, d.location.file, d.message) for d in validate(rules)] == [
        ("E001", str(tmp_path / "huge.rules"), message)]
    includer = write(tmp_path, "inc.yaml", "include: [huge.yaml]\nkind: ruleset\n")
    assert [d.message for d in validate(includer)] == [message]
    code, printed = cli(capsys, "validate", str(huge))
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert code == 1 and message in printed
    # Unread, not merely refused after reading: what was read is the small files here and the
    # package's schemas (measured: 125 kB on first use), where the huge files, even only up
    # to the limit, are 16 MiB each.  (A read of the whole gigabyte in chunks takes 0.16 s
    # here: a time limit could not tell.)
    after = bytes_read()
    assert before is None or after is None or after - before < 2**20
    assert peak < MAX_FILE_BYTES


def test_a_gigabyte_line_is_refused_after_its_first_blocks(tmp_path: Path,
                                                          capsys: pytest.CaptureFixture[str]) -> None:
    """Batches stream, so a file's size is no limit; a line is read whole, so one endless line
    is refused once it passes MAX_BATCH_LINE_CHARS, after a block or two, not a gigabyte."""
    batch = _sparse(tmp_path / "huge.csv")
    before = bytes_read()
    code, printed = cli(capsys, "infer", str(TIPPER), "--batch", str(batch))
    after = bytes_read()
    assert code == 1
    assert f"{batch}:1: line longer than {MAX_BATCH_LINE_CHARS:,} characters" in printed
    assert before is None or after is None or after - before < 2 * batch_csv.BLOCK_CHARS + 2**20


def test_a_ten_million_rule_grid_is_refused_from_its_axes(
        tmp_path: Path, count_calls: Callable[..., Any]) -> None:
    def grid(inputs: int) -> Path:
        axes = ", ".join(f"x{i}" for i in range(inputs))
        return write(tmp_path, f"grid{inputs}.yaml", ruleset(f"'grid {axes} then y is ?'",
                                                             inputs=inputs, terms=10))

    configs = {n: grid(n) for n in (7, 8)}
    validate(configs[8])  # the schemas are loaded, and counted, once: not here
    tracemalloc.start()
    problems, seven = count_calls(lambda: validate(configs[7]))
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert [(d.code, d.message) for d in problems] == [(
        "E427", "this grid expands to 10,000,000 rules (10 x 10 x 10 x 10 x 10 x 10 x 10 terms); "
        f"a behaviour may have at most {MAX_RULES:,} rules")]
    assert peak < 20 * 2**20
    # Counted, not timed: an eighth axis makes ten times the rules, but only 8/7 of the
    # inputs and terms to read and check, and refusing from the axes costs no more than that
    # (measured: 1.137 times the calls); counting or building the rules would cost 10 times.
    _, eight = count_calls(lambda: validate(configs[8]))
    assert eight.calls <= 1.2 * seven.calls


def test_the_rule_limit_counts_every_statement_of_a_behaviour(
        monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(dsl_module, "MAX_RULES", 4)
    monkeypatch.setattr(build_module, "MAX_RULES", 4)
    one = "if x0 is t0 then y is 0.5 "
    with pytest.raises(ConfigError) as caught:
        parse_rules(one * 5)
    assert [(d.code, d.location.column) for d in caught.value.diagnostics] == [("E427", 105)]
    assert caught.value.diagnostics[0].message == (
        "more than 4 rule statements; a behaviour may have at most 4 rules")
    text = ruleset(f"['{one * 3}', '{one * 2}']")
    assert [(d.code, d.message) for d in validate_text(text)] == [
        ("E427", "behaviour 'b' has more than 4 rules, the most it may have")]
    text = ruleset(f"['{one * 2}', 'grid x0, x1 then y is ?']", inputs=2)
    assert [(d.code, d.message) for d in validate_text(text)] == [(
        "E427", "this grid expands to 4 rules (2 x 2 terms), 6 with the rules before it; a "
        "behaviour may have at most 4 rules")]


def validate_text(text: str) -> list[object]:
    """Diagnostics of a ruleset given as text (through a real file, as users give it)."""
    import tempfile

    with tempfile.TemporaryDirectory() as folder:
        return validate(write(Path(folder), "t.yaml", text))  # type: ignore[return-value]


def test_alias_bombs_and_cycles_are_refused_before_they_are_built() -> None:
    laughs = "".join(f"l{i}: &l{i} [{', '.join([f'*l{i - 1}'] * 10)}]\n" for i in range(1, 9))
    tracemalloc.start()
    with pytest.raises(ConfigError) as caught:
        parse_yaml("l0: &l0 [a, a, a, a, a, a, a, a, a, a]\n" + laughs, "bomb.yaml")
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert caught.value.diagnostics[0].code == "E005" and peak < 20 * 2**20
    with pytest.raises(ConfigError, match="a node that contains it"):
        parse_yaml("a: &a [1, {b: *a}]\n", "cycle.yaml")
    aliased = parse_yaml("a: &a [1, 2]\nb: *a\nc: [*a, *a]\n", "fine.yaml")
    assert aliased.data == {"a": [1, 2], "b": [1, 2], "c": [[1, 2], [1, 2]]}


def test_the_node_limit_counts_what_aliases_repeat(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(source_module, "MAX_NODES", 11)
    # the mapping, key a, the list and its 3 items, key b, and the 4 nodes *a repeats
    parse_yaml("a: &a [1, 2, 3]\nb: *a\n", "ok.yaml")
    with pytest.raises(ConfigError, match="more than 11 nodes") as caught:
        parse_yaml("a: &a [1, 2, 3]\nb: *a\nc: *a\n", "big.yaml")
    assert caught.value.diagnostics[0].location.line == 3


def test_nesting_limits_of_yaml_rules_and_expressions(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match=f"nested more than {MAX_DEPTH} levels"):
        parse_yaml("a: " + "[" * (MAX_DEPTH + 1) + "]" * (MAX_DEPTH + 1), "deep.yaml")
    parse_yaml("a: " + "[" * (MAX_DEPTH - 1) + "]" * (MAX_DEPTH - 1), "ok.yaml")
    too_deep = "if " + "not (" * MAX_NESTING + "x0 is t0" + ")" * MAX_NESTING + " then y is 0.5"
    with pytest.raises(ConfigError) as caught:
        parse_rules(too_deep)
    assert caught.value.diagnostics[0].code == "E403"
    with pytest.raises(ConfigError) as caught:
        parse_expression("+".join(["x"] * (MAX_NESTING + 1)))
    assert caught.value.diagnostics[0].code == "E487"
    assert parse_expression("+".join(["x"] * MAX_NESTING)).names == {"x"}


def test_a_premise_at_the_nesting_limit_goes_through_every_stage(tmp_path: Path) -> None:
    depth = MAX_NESTING - 1  # 'not' levels around an atom: depth MAX_NESTING, the most allowed
    premise = "not (" * depth + "x0 is t0" + ")" * depth  # an odd count: 1 - t0(x0) = x0
    config = write(tmp_path, "deep.yaml", ruleset(f"'if {premise} then y is 0.25 "
                                                  "if x0 is t0 then y is 0.75'"))
    assert validate(config) == []
    engine = compile_ruleset(load(config))
    assert engine.infer({"x0": 0.0})["y"] == pytest.approx(0.75, abs=1e-12)
    assert engine.infer({"x0": 1.0})["y"] == pytest.approx(0.25, abs=1e-12)
    tables = engine.behaviour()
    assert explain(tables, np.array([0.5])).render().count("not (") == depth


# --- special and unreadable files --------------------------------------------------------------

def test_devices_and_pipes_are_refused_without_blocking(tmp_path: Path,
                                                        capsys: pytest.CaptureFixture[str]
                                                        ) -> None:
    pipe = tmp_path / "pipe.yaml"
    os.mkfifo(pipe)
    for path in (pipe, Path(os.devnull)):
        (problem,) = validate(path)
        assert problem.code == "E001" and problem.message.startswith("not a regular file")
    code, printed = cli(capsys, "infer", str(TIPPER), "--batch", str(pipe))
    assert code == 2 and f"{pipe} is not a regular file" in printed
    assert [p.name for p in tmp_path.iterdir()] == ["pipe.yaml"]  # the walk skips it:
    assert validate(tmp_path) == []

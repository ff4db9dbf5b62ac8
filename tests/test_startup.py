"""Start-up (issue 14): what the command line imports before a command needs it, and lark's
parser cache (``fuzzyengine.config.resources``), which must never break parsing.

By module names, never by a time (a time depends on the machine and its load):
benchmarks/bench_startup.py measures the times.  Each import check runs in a fresh
interpreter, since this one has imported everything already.
"""

from __future__ import annotations

import json
import os
import stat
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest
from lark import Lark, Token, Tree

from fuzzyengine.config import resources
from fuzzyengine.config.resources import CACHE_ENV, build_lalr_parser, cache_dir

ROOT = Path(__file__).resolve().parent.parent

HEAVY = ("numpy", "matplotlib", "tqdm", "lark", "jsonschema", "referencing", "yaml")
"""Libraries ``import fuzzyengine.cli`` and ``fuzzyengine --help`` must not load."""
CLI_MODULES = {"fuzzyengine", "fuzzyengine.cli", "fuzzyengine.commands", "fuzzyengine.errors",
               "fuzzyengine.limits", "fuzzyengine.progress", "fuzzyengine.plots",
               "fuzzyengine.plots.style"}
"""The package's modules the command line may load before a command runs (plus
``fuzzyengine.commands.*``): the plots' style gives the choices of ``plot`` (file types, surface
styles) and imports no matplotlib."""


def loaded_after(code: str, tmp_path: Path) -> set[str]:
    """The modules in ``sys.modules`` after running ``code`` in a fresh interpreter."""
    script = f"import json, sys\n{code}\nprint(json.dumps(sorted(sys.modules)))\n"
    env = {**os.environ, "PYTHONPATH": str(ROOT), CACHE_ENV: str(tmp_path / "cache")}
    done = subprocess.run([sys.executable, "-c", script], cwd=ROOT, env=env,
                          capture_output=True, text=True, check=True)
    modules: list[str] = json.loads(done.stdout.splitlines()[-1])
    return set(modules)


def heavy(modules: set[str], *names: str) -> list[str]:
    return sorted(m for m in modules if m.split(".")[0] in names)


def test_importing_the_cli_loads_no_heavy_module(tmp_path: Path) -> None:
    modules = loaded_after("import fuzzyengine.cli", tmp_path)
    assert heavy(modules, *HEAVY) == []
    package = {m for m in modules if m.startswith("fuzzyengine")}
    assert {m for m in package if not m.startswith("fuzzyengine.commands.")} <= CLI_MODULES, \
        sorted(package)


def test_help_loads_no_heavy_module(tmp_path: Path) -> None:
    modules = loaded_after("from fuzzyengine.cli import main\n"
                           "try:\n    main(['--help'])\nexcept SystemExit:\n    pass", tmp_path)
    assert heavy(modules, *HEAVY) == []
    assert {m for m in modules if m.startswith("fuzzyengine")
            and not m.startswith("fuzzyengine.commands.")} <= CLI_MODULES


def test_validate_loads_neither_the_compiler_nor_plots_nor_a_progress_bar(tmp_path: Path) -> None:
    modules = loaded_after("from fuzzyengine.cli import main\n"
                           "assert main(['validate', 'rulesets/examples/tipper.yaml']) == 0",
                           tmp_path)
    assert heavy(modules, "matplotlib", "tqdm") == []
    for layer in ("compiler", "inference", "reproduction", "training", "runs", "interop",
                  "world", "plants", "learning"):
        assert not any(m.startswith(f"fuzzyengine.{layer}") for m in modules), layer
    assert not any(m.startswith("fuzzyengine.plots.") and m != "fuzzyengine.plots.style"
                   for m in modules)


def test_the_front_door_still_gives_every_name() -> None:
    import fuzzyengine

    for name in fuzzyengine.__all__:
        assert getattr(fuzzyengine, name) is not None
    assert set(fuzzyengine.__all__) <= set(dir(fuzzyengine))
    with pytest.raises(AttributeError):
        fuzzyengine.no_such_name  # noqa: B018
    import fuzzyengine.plots as plots

    for name in plots.__all__:
        assert getattr(plots, name) is not None
    with pytest.raises(AttributeError):
        plots.no_such_name  # noqa: B018


# --- lark's cache ------------------------------------------------------------------------------

SAMPLES = {"rules": ("basic", {}, "if service is poor and not food is bad then tip is cheap\n"
                                  "if service is good then tip is generous with 0.5"),
           "expressions": ("contextual", {"maybe_placeholders": True}, "max(a, 1) + -b * 2")}


def dump(tree: Tree[Token] | Token | None) -> Any:
    """The tree with every token's type and position and every node's position."""
    if isinstance(tree, Token):
        return tree.type, str(tree), tree.line, tree.column, tree.end_line, tree.end_column
    if tree is None:
        return None
    meta = tree.meta
    return (tree.data, [dump(child) for child in tree.children],
            getattr(meta, "line", None), getattr(meta, "column", None),
            getattr(meta, "end_line", None), getattr(meta, "end_column", None))


def parsed(parser: Lark, name: str) -> Any:
    return dump(parser.parse(SAMPLES[name][2]))


def build(name: str, folder: Path | None) -> Lark:
    lexer, options, _ = SAMPLES[name]
    return build_lalr_parser(name, lexer, folder, **options)


@pytest.fixture
def builds(monkeypatch: pytest.MonkeyPatch) -> list[str]:
    """The grammars lark builds tables for (not loaded from a cache), in order."""
    built: list[str] = []
    original = Lark._build_parser

    def counted(self: Lark) -> Any:
        built.append(self.options.start[0] if self.options.start else "?")
        return original(self)

    monkeypatch.setattr(Lark, "_build_parser", counted)
    return built


def cache_files(folder: Path) -> list[Path]:
    return sorted(folder.glob("*.lark-cache"))


@pytest.mark.parametrize("name", sorted(SAMPLES))
def test_the_tables_are_built_once_then_loaded_and_parse_the_same(
        tmp_path: Path, name: str, builds: list[str]) -> None:
    reference = parsed(build(name, None), name)
    assert len(builds) == 1
    first = build(name, tmp_path)
    assert len(builds) == 2 and len(cache_files(tmp_path)) == 1
    second = build(name, tmp_path)
    assert len(builds) == 2  # loaded, not built
    assert parsed(first, name) == parsed(second, name) == reference
    assert not list(tmp_path.glob("*.tmp"))  # written under a temporary name, then renamed


def test_options_and_grammars_have_files_of_their_own(tmp_path: Path) -> None:
    build("rules", tmp_path)
    build_lalr_parser("rules", "contextual", tmp_path)
    build("expressions", tmp_path)
    assert len(cache_files(tmp_path)) == 3


@pytest.mark.parametrize("garbage", [b"", b"not a cache\n", b"\x80\x04\x95garbage" * 50])
def test_a_garbage_file_is_rebuilt_and_replaced(tmp_path: Path, garbage: bytes,
                                                builds: list[str]) -> None:
    build("rules", tmp_path)
    (target,) = cache_files(tmp_path)
    target.write_bytes(garbage)
    assert parsed(build("rules", tmp_path), "rules") == parsed(build("rules", None), "rules")
    builds.clear()
    assert parsed(build("rules", tmp_path), "rules") == parsed(build("rules", None), "rules")
    assert builds == ["start"]  # the second of these only: the file was rewritten whole


def test_a_file_of_another_grammar_under_the_name_is_not_used(tmp_path: Path) -> None:
    build("rules", tmp_path)
    build("expressions", tmp_path)
    rules = next(f for f in cache_files(tmp_path) if f.name.startswith("rules-"))
    expressions = next(f for f in cache_files(tmp_path) if f.name.startswith("expressions-"))
    rules.write_bytes(expressions.read_bytes())  # lark's key inside says it is stale
    assert parsed(build("rules", tmp_path), "rules") == parsed(build("rules", None), "rules")


@pytest.mark.skipif(not hasattr(os, "getuid"), reason="POSIX permissions")
def test_a_read_only_folder_with_garbage_still_parses(tmp_path: Path) -> None:
    folder = tmp_path / "cache"
    folder.mkdir()
    build("rules", folder)
    (target,) = cache_files(folder)
    target.write_bytes(b"garbage")
    folder.chmod(stat.S_IRUSR | stat.S_IXUSR)
    try:
        assert parsed(build("rules", folder), "rules") == parsed(build("rules", None), "rules")
        empty = tmp_path / "empty"
        empty.mkdir(mode=stat.S_IRUSR | stat.S_IXUSR)
        assert parsed(build("rules", empty), "rules") == parsed(build("rules", None), "rules")
        if os.geteuid() != 0:  # root writes where it likes
            assert target.read_bytes() == b"garbage" and not list(empty.iterdir())
    finally:
        folder.chmod(stat.S_IRWXU)


@pytest.mark.skipif(not hasattr(os, "getuid"), reason="POSIX permissions")
def test_an_unreadable_file_still_parses(tmp_path: Path) -> None:
    build("rules", tmp_path)
    (target,) = cache_files(tmp_path)
    target.chmod(0)
    try:
        assert parsed(build("rules", tmp_path), "rules") == parsed(build("rules", None), "rules")
    finally:
        target.chmod(stat.S_IRUSR | stat.S_IWUSR)


def test_the_cache_folder_is_the_users_and_optional(tmp_path: Path,
                                                    monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv(CACHE_ENV, raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert cache_dir() == tmp_path / "xdg" / "fuzzyengine"
    assert (tmp_path / "xdg" / "fuzzyengine").is_dir()
    monkeypatch.setenv("XDG_CACHE_HOME", "relative/ignored")  # the XDG spec: absolute only
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    assert cache_dir() == tmp_path / "home" / ".cache" / "fuzzyengine"
    blocker = tmp_path / "a-file"
    blocker.write_text("in the way")
    monkeypatch.setenv(CACHE_ENV, str(blocker / "cache"))  # cannot be made: no cache
    assert cache_dir() is None
    monkeypatch.setenv(CACHE_ENV, "")  # turned off
    assert cache_dir() is None


@pytest.mark.skipif(not hasattr(os, "getuid"), reason="POSIX permissions")
def test_a_folder_or_file_others_may_write_is_not_used(tmp_path: Path,
                                                       monkeypatch: pytest.MonkeyPatch,
                                                       builds: list[str]) -> None:
    shared = tmp_path / "shared"
    shared.mkdir()
    shared.chmod(0o777)
    monkeypatch.setenv(CACHE_ENV, str(shared))
    assert cache_dir() is None  # its files are unpickled: only the user's own will do
    own = tmp_path / "own"
    own.mkdir(mode=0o700)
    build("rules", own)
    (target,) = cache_files(own)
    target.chmod(0o666)
    builds.clear()
    assert parsed(build("rules", own), "rules") == parsed(build("rules", None), "rules")
    assert builds == ["start", "start"]  # not loaded from the file others may have written


def test_lalr_parser_uses_the_cache_folder(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv(CACHE_ENV, str(tmp_path))
    resources.lalr_parser.cache_clear()
    try:
        parser = resources.lalr_parser("rules", lexer="basic")
        assert len(cache_files(tmp_path)) == 1
        assert parsed(parser, "rules") == parsed(build("rules", None), "rules")
    finally:
        resources.lalr_parser.cache_clear()


@pytest.mark.skipif(not hasattr(os, "getuid"), reason="POSIX permissions")
def test_a_file_written_under_a_loose_umask_is_still_used(tmp_path: Path,
                                                          builds: list[str]) -> None:
    old = os.umask(0o002)
    try:
        build("rules", tmp_path)
    finally:
        os.umask(old)
    (target,) = cache_files(tmp_path)
    assert not target.stat().st_mode & (stat.S_IWGRP | stat.S_IWOTH)
    builds.clear()
    build("rules", tmp_path)
    assert builds == []


# --- validate loads each file once -----------------------------------------------------------


def test_validate_parses_each_file_once(monkeypatch: pytest.MonkeyPatch) -> None:
    from fuzzyengine.config import source, validation

    parsed_files: list[str] = []
    original = source.parse_yaml

    def counted(text: str, file: str) -> source.Document:
        parsed_files.append(file)  # as named: a file validated and included is named twice
        return original(text, file)

    monkeypatch.setattr(source, "parse_yaml", counted)
    assert [d for d in validation.validate("rulesets/navigator") if d.severity == "error"] == []
    assert len(parsed_files) == len(set(parsed_files))  # avoidance.yaml was parsed 72 times
    parsed = {Path(f).resolve() for f in parsed_files}
    folder = {p.resolve() for p in Path("rulesets/navigator").glob("*.yaml")}
    assert folder <= parsed
    # besides, only the declared training worlds (their kinds are checked) and their includes
    assert {p.relative_to(Path("worlds").resolve()).parts[0] for p in parsed - folder} <= {
        "paper_training.yaml", "paper_goal_seeking.yaml", "families", "robots"}


def test_a_shared_include_still_reports_cycles_and_its_own_file_names(tmp_path: Path) -> None:
    from fuzzyengine.config.source import load_document, session
    from fuzzyengine.config.validation import validate

    (tmp_path / "a.yaml").write_text("include: [b.yaml]\nkind: world\n", encoding="utf-8")
    (tmp_path / "b.yaml").write_text("include: [a.yaml]\nname: b\n", encoding="utf-8")
    (tmp_path / "c.yaml").write_text("include: [b.yaml]\nkind: world\n", encoding="utf-8")
    alone = {name: [d.code for d in validate(tmp_path / name)] for name in ("a.yaml", "c.yaml")}
    together = validate(tmp_path / "a.yaml", tmp_path / "c.yaml")
    assert "E103" in alone["a.yaml"] and "E103" in alone["c.yaml"]
    assert sorted(d.code for d in together) == sorted(alone["a.yaml"] + alone["c.yaml"])
    (tmp_path / "d.yaml").write_text("name: d\n", encoding="utf-8")
    with session():
        spelled = load_document(tmp_path / "d.yaml")
        other = load_document(tmp_path / "." / "d.yaml")
        assert load_document(tmp_path / "d.yaml") is spelled
    assert spelled.path == str(tmp_path / "d.yaml") and other.path == str(tmp_path / "." / "d.yaml")
    assert load_document(tmp_path / "d.yaml") is not spelled  # no session: read afresh

"""The compiled-tables cache (``fuzzyengine.inference.table_cache``): a hit gives the tables that
compiling gives, bit for bit and read-only; any change to a file the ruleset was made of, a
torn or foreign entry, or no usable folder compiles afresh; the folder stays bounded."""

from __future__ import annotations

import dataclasses
import hashlib
import os
import pickle
import shutil
import threading
import tracemalloc
from collections.abc import Iterator
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np
import pytest

from fuzzyengine.cli import main
from fuzzyengine.compiler.table_codec import UnreadableTablesError, from_bytes, to_bytes
from fuzzyengine.config import file_reads
from fuzzyengine.config.resources import CACHE_ENV
from fuzzyengine.config.source import recorded_reads
from fuzzyengine.config.validation import load
from fuzzyengine.errors import ConfigError
from fuzzyengine.inference import table_cache
from fuzzyengine.inference.engine import Engine, compile_ruleset

ROOT = Path(__file__).resolve().parent.parent
NAVIGATOR = ROOT / "rulesets" / "navigator"

TOP = """kind: ruleset
name: cached
include: [parts.yaml]
behaviours:
  steer:
    rules:
      - {file: steer.rules}
"""
PARTS = """behaviours:
  steer:
    inputs:
      x:
        universe: [0, 1]
        terms:
          low:  {shape: left_shoulder, params: [0.2, 0.8]}
          high: {shape: right_shoulder, params: [0.2, 0.8]}
    outputs:
      y:
        universe: [0, 1]
        terms:
          small: {shape: triangle, params: [0, 0.2, 0.4]}
          large: {shape: triangle, params: [0.6, 0.8, 1]}
        defuzzifier: {method: centroid, points: 51}
        no_rule_fired: {action: error}
    operators: {conjunction: min, disjunction: max, implication: min, aggregation: max}
    out_of_range: {action: error}
"""
RULES = "if x is low then y is small\nif x is high then y is large\n"


@pytest.fixture(name="cache")
def cache_fixture(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    folder = tmp_path / "cache"
    folder.mkdir(mode=0o700)
    monkeypatch.setenv(CACHE_ENV, str(folder))
    return folder


@pytest.fixture(name="ruleset")
def ruleset_fixture(tmp_path: Path) -> Path:
    """A ruleset made of three files: the top one, an include, a rules file."""
    folder = tmp_path / "ruleset"
    folder.mkdir()
    (folder / "parts.yaml").write_text(PARTS, encoding="utf-8")
    (folder / "steer.rules").write_text(RULES, encoding="utf-8")
    (folder / "top.yaml").write_text(TOP, encoding="utf-8")
    return folder / "top.yaml"


@pytest.fixture(name="compiles")
def compiles_fixture(monkeypatch: pytest.MonkeyPatch) -> list[str]:
    """The rulesets compiled (not taken from the cache) since the test began."""
    compiled: list[str] = []

    def counted(ruleset: Any, backend: str = "numpy") -> Engine:
        compiled.append(ruleset.name)
        return compile_ruleset(ruleset, backend)

    monkeypatch.setattr(table_cache, "compile_ruleset", counted)
    return compiled


def entries(folder: Path) -> list[Path]:
    return sorted(folder.glob(f"*{table_cache.SUFFIX}"))


def leaves(value: object, path: str = "") -> Iterator[tuple[str, Any]]:
    """Every leaf of compiled tables with its path: arrays and plain values."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        for field in dataclasses.fields(value):
            yield from leaves(getattr(value, field.name), f"{path}.{field.name}")
    elif isinstance(value, tuple | list):
        for k, item in enumerate(value):
            yield from leaves(item, f"{path}[{k}]")
    else:
        yield path, value


def assert_same_tables(cached: Engine, fresh: Engine) -> None:
    """The same leaves: arrays of the same dtype, bits and read-only flag; the rest pickle
    alike (NaN is not equal to itself, and an itemgetter has no equality)."""
    assert list(cached.tables) == list(fresh.tables)
    for name in fresh.tables:
        ours, theirs = dict(leaves(cached.tables[name])), dict(leaves(fresh.tables[name]))
        assert ours.keys() == theirs.keys()
        for path, value in theirs.items():
            if isinstance(value, np.ndarray):
                mine = ours[path]
                assert mine.dtype == value.dtype and mine.shape == value.shape, path
                assert mine.tobytes() == value.tobytes(), path
                assert mine.flags.writeable == value.flags.writeable, path
            else:
                assert pickle.dumps(ours[path]) == pickle.dumps(value), path


@pytest.mark.parametrize("name", ["avoidance.yaml", "navigator.yaml"])
def test_a_hit_gives_the_compiled_tables_bit_for_bit(cache: Path, compiles: list[str],
                                                     name: str) -> None:
    first = table_cache.load_engine(NAVIGATOR / name)
    assert len(compiles) == 1 and len(entries(cache)) == 1
    again = table_cache.load_engine(NAVIGATOR / name)
    assert len(compiles) == 1  # read from the entry, not compiled
    fresh = compile_ruleset(load(NAVIGATOR / name))
    assert_same_tables(first, fresh)
    assert_same_tables(again, fresh)
    # every array read-only, as compiling leaves them (an unpickled array is writable)
    assert all(not value.flags.writeable for tables in again.tables.values()
               for _, value in leaves(tables) if isinstance(value, np.ndarray))
    behaviour = next(iter(fresh.tables))
    x = np.random.default_rng(3).uniform(0, 2, (500, len(fresh.behaviour(behaviour).input_names)))
    assert again.infer(x, behaviour).tobytes() == fresh.infer(x, behaviour).tobytes()


def test_a_load_records_every_file_it_read(ruleset: Path) -> None:
    with recorded_reads() as reads:
        load(ruleset)
    assert {Path(read.path) for read in reads} == {ruleset, ruleset.parent / "parts.yaml",
                                                   ruleset.parent / "steer.rules"}
    assert all(read.unchanged() for read in reads)


@pytest.mark.parametrize("changed", ["top.yaml", "parts.yaml", "steer.rules"])
def test_an_edit_to_any_of_its_files_compiles_afresh(cache: Path, ruleset: Path,
                                                     compiles: list[str], changed: str) -> None:
    before = table_cache.load_engine(ruleset).infer({"x": 0.1})["y"]
    file = ruleset.parent / changed
    text = file.read_text(encoding="utf-8")
    edits = {"top.yaml": ("name: cached", "name: renamed"),
             "parts.yaml": ("params: [0, 0.2, 0.4]", "params: [0, 0.3, 0.6]"),
             "steer.rules": ("y is small", "y is large")}
    file.write_text(text.replace(*edits[changed]), encoding="utf-8")
    after = table_cache.load_engine(ruleset)
    assert len(compiles) == 2
    assert_same_tables(after, compile_ruleset(load(ruleset)))
    if changed != "top.yaml":  # the output moved: the old tables were not used
        assert after.infer({"x": 0.1})["y"] != before
    table_cache.load_engine(ruleset)
    assert len(compiles) == 2 and len(entries(cache)) == 1  # the entry was replaced


@pytest.mark.skipif(not hasattr(os, "symlink"), reason="symlinks")
def test_a_re_pointed_symlink_compiles_afresh(cache: Path, ruleset: Path,
                                              compiles: list[str]) -> None:
    folder = ruleset.parent
    (folder / "steer.rules").rename(folder / "small.rules")
    (folder / "large.rules").write_text(RULES.replace("y is small", "y is large"), encoding="utf-8")
    (folder / "steer.rules").symlink_to("small.rules")
    small = table_cache.load_engine(ruleset).infer({"x": 0.1})["y"]
    (folder / "steer.rules").unlink()
    (folder / "steer.rules").symlink_to("large.rules")  # the same path, another file
    large = table_cache.load_engine(ruleset).infer({"x": 0.1})["y"]
    assert len(compiles) == 2 and large > 0.5 > small


@pytest.mark.parametrize("damage", ["torn", "garbage", "empty", "loose"])
def test_a_damaged_or_foreign_entry_is_not_used(cache: Path, ruleset: Path, compiles: list[str],
                                                damage: str) -> None:
    table_cache.load_engine(ruleset)
    (entry,) = entries(cache)
    data = entry.read_bytes()
    if damage == "torn":
        entry.write_bytes(data[:len(data) // 2])
    elif damage == "garbage":  # a whole file, one byte of its pickle changed
        entry.write_bytes(data[:-10] + bytes([data[-10] ^ 1]) + data[-9:])
    elif damage == "empty":
        entry.write_bytes(b"")
    else:  # intact, but others may write it: its pickle could be anyone's
        if not hasattr(os, "getuid"):
            pytest.skip("POSIX permissions")
        entry.chmod(0o666)
    again = table_cache.load_engine(ruleset)
    assert len(compiles) == 2
    assert_same_tables(again, compile_ruleset(load(ruleset)))


def test_an_entry_holding_other_files_tables_is_not_used(cache: Path, ruleset: Path,
                                                         compiles: list[str]) -> None:
    """A whole, well-formed entry is still checked: one whose files do not begin with the
    ruleset asked for (here the tipper's tables and files under this ruleset's name) is not
    used, though the tipper is unchanged."""
    table_cache.load_engine(ruleset)
    (entry,) = entries(cache)
    with recorded_reads() as reads:
        tipper = compile_ruleset(load(ROOT / "rulesets" / "examples" / "tipper.yaml"))
    payload = to_bytes(tipper.tables, [list(read) for read in reads])
    entry.write_bytes(table_cache.FORMAT + hashlib.sha256(payload).digest() + payload)
    assert list(table_cache.load_engine(ruleset).tables) == ["steer"]
    assert len(compiles) == 2  # compiled again: the tipper's tables were refused


def test_a_folder_that_cannot_take_the_entry_leaves_the_command_as_it_was(
        cache: Path, ruleset: Path, compiles: list[str]) -> None:
    """Writing fails (a full disk, here a folder in the entry's place): the tables are still
    returned, nothing half written is left."""
    entry = table_cache._entry(ruleset)
    assert entry is not None and entry.parent == cache
    entry.mkdir()
    for _ in range(2):
        assert table_cache.load_engine(ruleset).infer({"x": 0.9})["y"] > 0.5
    assert len(compiles) == 2
    assert [p.name for p in cache.iterdir()] == [entry.name]


def test_no_cache_folder_no_cache(ruleset: Path, compiles: list[str],
                                  monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv(CACHE_ENV, "")
    for _ in range(2):
        table_cache.load_engine(ruleset)
    assert len(compiles) == 2


def test_the_folder_keeps_the_most_recent_entries(cache: Path, ruleset: Path,
                                                  compiles: list[str],
                                                  monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(table_cache, "MAX_ENTRIES", 2)
    copies = []
    for k in range(3):
        copy = ruleset.parent / f"copy{k}.yaml"
        shutil.copyfile(ruleset, copy)
        copies.append(copy)
        table_cache.load_engine(copy)
        entry = table_cache._entry(copy)
        assert entry is not None
        os.utime(entry, ns=(k * 10**9, k * 10**9))  # written in this order, a second apart
    assert len(entries(cache)) == 2
    table_cache.load_engine(copies[0])  # the oldest was removed: compiled again
    table_cache.load_engine(copies[2])  # kept
    assert len(compiles) == 4


def test_a_bad_ruleset_raises_as_load_does_and_keeps_nothing(cache: Path, ruleset: Path) -> None:
    (ruleset.parent / "steer.rules").write_text("if x is middling then y is small\n",
                                                encoding="utf-8")
    with pytest.raises(ConfigError) as raised:
        table_cache.load_engine(ruleset)
    with pytest.raises(ConfigError) as loaded:
        load(ruleset)
    assert str(raised.value) == str(loaded.value)
    assert entries(cache) == []


def test_infer_prints_the_same_outputs_from_the_cache(cache: Path, ruleset: Path,
                                                      capsys: pytest.CaptureFixture[str]) -> None:
    printed = []
    for _ in range(2):
        assert main(["infer", str(ruleset), "--input", "x=0.35", "--json"]) == 0
        printed.append(capsys.readouterr().out)
    assert len(entries(cache)) == 1 and printed[0] == printed[1]
    expected = compile_ruleset(load(ruleset)).infer({"x": 0.35})["y"]
    assert f'"y": {expected!r}' in printed[1]


DISTINCT = ["rulesets/examples/tipper.yaml", "rulesets/examples/priority_selector.yaml",
            "rulesets/cartpole/cartpole.yaml", "rulesets/navigator/navigator.yaml",
            "tests/fixtures/valid/navigator_grid.yaml", "tests/fixtures/valid/sugeno.yaml",
            "tests/fixtures/valid/swapped.yaml"]
"""Rulesets of every kind shipped (Mamdani, Takagi-Sugeno, a selector, per-rule sets, every
shape they use); the navigator's ablations and variants are these tables changed in values."""


@pytest.mark.parametrize("name", DISTINCT)
def test_compiled_tables_read_back_bit_for_bit(name: str) -> None:
    fresh = compile_ruleset(load(ROOT / name))
    tables, extra = from_bytes(to_bytes(fresh.tables, {"any": ["plain", 1, 2.5]}))
    assert extra == {"any": ["plain", 1, 2.5]}
    assert_same_tables(Engine(MappingProxyType(tables)), fresh)


def test_bytes_it_did_not_write_are_refused_with_its_error(ruleset: Path) -> None:
    data = to_bytes(compile_ruleset(load(ruleset)).tables)
    for bad in (b"", data[:7], data[:len(data) // 2], b"\x10" + bytes(7) + b"[1, 2]" + bytes(10),
                data.replace(b'"d":["BehaviourTables"', b'"d":["Anything"')):
        with pytest.raises(UnreadableTablesError):
            from_bytes(bad)
    tables = compile_ruleset(load(ruleset)).tables
    listed = dataclasses.replace(tables["steer"], input_names=["x"])  # a list: not a table value
    with pytest.raises(UnreadableTablesError, match="cannot write a list"):
        to_bytes({"steer": listed})


def test_an_entry_larger_than_any_entry_may_be_is_neither_read_whole_nor_used(
        cache: Path, ruleset: Path, compiles: list[str]) -> None:
    entry = table_cache._entry(ruleset)
    assert entry is not None
    with entry.open("wb") as handle:  # 1 GiB, sparse: no disk used
        handle.truncate(1 << 30)
    tracemalloc.start()
    try:
        table_cache.load_engine(ruleset)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert len(compiles) == 1  # not used: compiled
    assert peak < table_cache.MAX_ENTRY_BYTES + (16 << 20)  # read no further than an entry may go


def test_a_document_nested_past_the_recursion_limit_is_refused_with_its_error() -> None:
    document = b'{"tables": [["x", ' + b"[" * 100_000 + b"]" * 100_000 + b"]], \"extra\": null}"
    data = len(document).to_bytes(8, "little") + document
    with pytest.raises(UnreadableTablesError):
        from_bytes(data)


def test_the_entry_name_follows_each_file_of_the_package(tmp_path: Path,
                                                         monkeypatch: pytest.MonkeyPatch) -> None:
    """Any file of the package (here a schema, in a folder standing for schema_dir) that gets
    another size or modification time names other entries: the tables of an older version
    are never read by a newer one."""
    schemas = tmp_path / "schemas"
    schemas.mkdir()
    schema = schemas / "ruleset.schema.json"
    schema.write_text("{}", encoding="utf-8")
    monkeypatch.setattr(table_cache, "schema_dir", lambda: schemas)

    def digest() -> bytes:
        table_cache._package_digest.cache_clear()
        return table_cache._package_digest()

    try:
        first = digest()
        assert digest() == first
        os.utime(schema, ns=(10**9, 10**9))
        touched = digest()
        schema.write_text("{} ", encoding="utf-8")
        os.utime(schema, ns=(10**9, 10**9))  # the same time, another size
        assert len({first, touched, digest()}) == 3
    finally:
        table_cache._package_digest.cache_clear()


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="named pipes")
def test_a_pipe_or_a_huge_file_in_a_files_place_is_neither_opened_nor_read(
        cache: Path, ruleset: Path, compiles: list[str], monkeypatch: pytest.MonkeyPatch) -> None:
    """Checking an entry reads each file again: a pipe put in a rules file's place would block
    that read for ever, a huge file be read whole.  Neither is read: the entry is stale, and
    the load reports the pipe as it always does."""
    table_cache.load_engine(ruleset)
    rules = ruleset.parent / "steer.rules"
    rules.unlink()
    os.mkfifo(rules)
    unblocked = threading.Event()

    def unblock() -> None:  # a guard, should the pipe be opened: a writer ends the read
        unblocked.set()
        with open(rules, "wb"):
            pass

    guard = threading.Timer(60.0, unblock)  # the check takes milliseconds
    guard.start()
    try:
        with pytest.raises(ConfigError, match="not a regular file"):
            table_cache.load_engine(ruleset)
    finally:
        guard.cancel()
    assert not unblocked.is_set()
    rules.unlink()
    rules.write_text(RULES, encoding="utf-8")
    table_cache.load_engine(ruleset)
    table_cache.load_engine(ruleset)
    compiled = len(compiles)  # the second was a hit
    monkeypatch.setattr(file_reads, "MAX_FILE_BYTES", len(RULES) - 1)  # the rules now "huge"
    table_cache.load_engine(ruleset)
    assert len(compiles) == compiled + 1  # not taken from the entry: compiled afresh

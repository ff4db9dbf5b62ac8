"""Every code block of README.md and docs/*.md runs, and docs/cli.md matches the argparse parser.

How a block is checked depends on its language (docs/README.md, "How the docs are tested"):

- ``sh``: run by bash (``-e -o pipefail``) in a copy of the repository, one copy per document,
  blocks in order, with ``fuzzyengine`` on PATH; the exit code must be 0.
- ``console``: each ``$ COMMAND`` runs the same way; the lines after it, if any, must equal its
  output (stdout then stderr); a line ``...`` matches any lines, ``...`` inside a line any text.
- ``python``: run as a script in the copy; ``yaml``: parsed, and checked by ``validate`` when it
  is a whole document (a top-level ``kind``, and no ``...`` eliding parts); ``rules``: the rule
  DSL, parsed;
  ``expr``: expressions (one per paragraph), parsed and checked; ``text`` and ``lark`` only
  with a directive saying what they are.

Directives are HTML comments on the lines just above a block:
``<!-- expect: exit N -->`` (the exit code of its commands; on a YAML document, of
``fuzzyengine validate`` on it), ``<!-- file: PATH -->`` (write the
block to PATH in the copy first), ``<!-- excerpt: PATH -->`` (the block is a verbatim excerpt of
the repository file PATH), ``<!-- output -->`` (a ``text`` block: the output of the previous
``sh`` block), ``<!-- reduced: ARGS -->`` (append ARGS to every ``fuzzyengine train`` of the
block: the documented budget, cut so the tests stay fast), ``<!-- vectors: A, B -->`` (names
an ``expr`` block reads as vectors).  Blocks are never skipped.

The README's two set-up commands create virtualenvs, so they are checked apart: each of the
first's fuzzyengine commands must be a command of a tour block (which runs, with a reduced
budget), and the second's test command is CI's (tests/test_packaging.py).

A picture of a document is checked too: ``<!-- picture: NAME -->`` on the line above an image
``![...](PATH)`` says that the image is the file NAME written by the block before it, which must
run its documented budget (no ``reduced``); the test compares that file with PATH pixel by pixel.

``python tests/test_docs.py`` rewrites the generated part of docs/cli.md after a CLI change;
``python tests/test_docs.py --pictures`` runs the documents that show pictures and writes each
picture from what its block writes.
"""

from __future__ import annotations

import argparse
import doctest
import os
import re
import shlex
import shutil
import subprocess
import sys
import tempfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parent.parent
DOCUMENTS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
UNCOPIED = {".git", ".venv", ".venv-conformance", "venv", "fuzzyengine", "runs", "out", "build",
            "dist", "__pycache__", ".mypy_cache", ".pytest_cache", ".ruff_cache", ".hypothesis"}
TIMEOUT = 1200
"""A hang guard for one command, not a speed limit: the slowest, the README's navigator training
on its reduced budget, took 39 s on this 2-core machine shared with other work (load average
about 5) and 53 s with the suite pinned to one core beside a CPU hog; 1200 s is over 20 times
either, so load alone never reaches it."""

FENCE = re.compile(r"^```([\w-]*)[^\n]*\n(.*?)^```[ \t]*$", re.MULTILINE | re.DOTALL)
DIRECTIVE = re.compile(r"<!--\s*([\w-]+)(?::\s*(.*?))?\s*-->")
PICTURE = re.compile(r"^<!--\s*picture:\s*(\S+)\s*-->\n!\[[^\]]*\]\(([^)\s]+)\)", re.MULTILINE)
MAX_CHANGED_PIXELS = 0.01
"""The share of a picture's pixels that may differ from what its block draws: antialiasing and
font hinting move a few edge pixels between matplotlib releases; a changed surface or layout
changes far more (a stale learned surface differed in 37 % of its pixels)."""
GENERATED_ELSEWHERE = {
    "docs/reproduction/e_comparison.png": "fuzzyengine reproduce (tests/test_reproduction.py)",
    "docs/navigator/trajectories.png": "tools/navigator_suite.py (tests/test_navigator_doc.py)",
    "docs/images/performance_growth.png": "tools/performance_page.py "
                                          "(tests/test_performance_doc.py)"}
"""Pictures drawn by a measurement's own command rather than by a block of their document."""
CLI_START = "<!-- cli:start -->"
CLI_END = "<!-- cli:end -->"


@dataclass(frozen=True)
class Block:
    """A fenced code block: its language, text, first line and directives."""

    document: Path
    line: int
    language: str
    text: str
    directives: dict[str, str]

    @property
    def where(self) -> str:
        return f"{self.document.relative_to(ROOT)}:{self.line}"


@dataclass(frozen=True)
class Picture:
    """An image of a document that the block before it draws: ``written`` in the sandbox is
    ``shown`` (relative to the document)."""

    document: Path
    line: int
    written: str
    shown: str

    @property
    def where(self) -> str:
        return f"{self.document.relative_to(ROOT)}:{self.line}"

    @property
    def path(self) -> Path:
        return self.document.parent / self.shown


def pictures_of(document: Path) -> list[Picture]:
    """The images of ``document`` under a ``picture:`` directive."""
    text = document.read_text(encoding="utf-8")
    return [Picture(document, text.count("\n", 0, match.start()) + 2, match.group(1),
                    match.group(2)) for match in PICTURE.finditer(text)]


def blocks_of(document: Path) -> list[Block]:
    """The fenced blocks of ``document`` with the directives on the lines just above each."""
    text = document.read_text(encoding="utf-8")
    found = []
    for match in FENCE.finditer(text):
        before = text[:match.start()].splitlines()
        directives: dict[str, str] = {}
        while before and before[-1].strip().startswith("<!--") and "cli:" not in before[-1]:
            for name, value in DIRECTIVE.findall(before.pop()):
                directives[name] = value
        found.append(Block(document, text.count("\n", 0, match.start()) + 1, match.group(1),
                           match.group(2), directives))
    return found


class Sandbox:
    """A copy of the repository where a document's commands run, in order."""

    def __init__(self, root: Path) -> None:
        self.root = root / "repo"
        shutil.copytree(ROOT, self.root,
                        ignore=lambda _dir, names: [n for n in names if n in UNCOPIED])
        bin_dir = root / "bin"
        bin_dir.mkdir()
        shim = bin_dir / "fuzzyengine"
        shim.write_text(f'#!/bin/sh\nexec "{sys.executable}" -m fuzzyengine.cli "$@"\n')
        shim.chmod(0o755)
        self.env = {**os.environ, "PATH": f"{bin_dir}{os.pathsep}{os.environ['PATH']}",
                    "PYTHONPATH": str(ROOT), "COLUMNS": "100", "MPLBACKEND": "Agg"}
        self.env.pop("FORCE_COLOR", None)
        self.last_output = ""

    def run(self, command: str, where: str, expected: int = 0) -> str:
        """Run ``command`` with bash; fail unless it exits with ``expected``; its output."""
        done = subprocess.run(["bash", "-e", "-o", "pipefail", "-c", command], check=False,
                              cwd=self.root,
                              env=self.env, capture_output=True, text=True, timeout=TIMEOUT,
                              stdin=subprocess.DEVNULL)
        output = done.stdout + done.stderr
        assert done.returncode == expected, (
            f"{where}: `{command}` exited {done.returncode}, expected {expected}\n{output}")
        self.last_output = output
        return output


def reduced(command: str, block: Block) -> str:
    """The command with the block's reduced budget appended to each ``fuzzyengine train``."""
    extra = block.directives.get("reduced")
    if not extra:
        return command
    return re.sub(r"(fuzzyengine train [^&|;\n]*?)(\s*(?:&&|\|\||;|\n|$))",
                  lambda m: f"{m.group(1)} {extra}{m.group(2)}", command)


def matches(expected: str, actual: str) -> bool:
    """Whether ``actual`` is ``expected`` where a line ``...`` is any lines and ``...`` in a line
    any text (trailing spaces and blank lines at the ends ignored)."""
    def tidy(text: str) -> str:
        return "\n".join(line.rstrip() for line in text.strip("\n").splitlines())

    parts = []
    for line in tidy(expected).splitlines():
        if line.strip() == "...":
            parts.append(r"(?:[^\n]*\n?)*?")
        else:
            parts.append(re.escape(line).replace(re.escape("..."), "[^\n]*") + r"\n?")
    return re.fullmatch("".join(parts), tidy(actual) + "\n", re.DOTALL) is not None


def console_commands(text: str) -> list[tuple[str, str]]:
    r"""``(command, expected output)`` pairs of a console block (``\\`` continues a command)."""
    pairs: list[tuple[str, list[str]]] = []
    continued = False
    for line in text.splitlines():
        if continued:
            pairs[-1] = (pairs[-1][0] + "\n" + line, pairs[-1][1])
        elif line.startswith("$ "):
            pairs.append((line[2:], []))
        else:
            assert pairs, f"console output before any command: {line!r}"
            pairs[-1][1].append(line)
        continued = line.endswith("\\")
    return [(command, "\n".join(output)) for command, output in pairs]


def check_sh(block: Block, sandbox: Sandbox) -> None:
    sandbox.run(reduced(block.text, block), block.where, int(_exit(block)))


def check_console(block: Block, sandbox: Sandbox) -> None:
    for command, expected in console_commands(block.text):
        output = sandbox.run(reduced(command, block), block.where, int(_exit(block)))
        if expected.strip():
            assert matches(expected, output), (
                f"{block.where}: `{command}` printed\n{output}\nexpected\n{expected}")


def _exit(block: Block) -> str:
    value = block.directives.get("expect", "exit 0")
    assert value.startswith("exit "), f"{block.where}: expect: must be 'exit N'"
    return value.removeprefix("exit ")


def check_python(block: Block, sandbox: Sandbox) -> None:
    script = sandbox.root.parent / f"block_{block.line}.py"
    script.write_text(block.text, encoding="utf-8")
    sandbox.run(f"{shlex.quote(sys.executable)} {shlex.quote(str(script))}", block.where,
                int(_exit(block)))


def check_yaml(block: Block, sandbox: Sandbox) -> None:
    from fuzzyengine import validate

    data = yaml.safe_load(block.text)
    if not (isinstance(data, dict) and "kind" in data) or "..." in block.text:
        assert "file" not in block.directives, f"{block.where}: a file must be a whole document"
        return
    target = sandbox.root / block.directives.get("file", f"doc_block_{block.line}.yaml")
    if "file" not in block.directives:
        target.write_text(block.text, encoding="utf-8")
    errors = [d.render() for d in validate(target) if d.severity == "error"]
    wanted_failure = _exit(block) != "0"
    assert bool(errors) == wanted_failure, f"{block.where}: validate gave {errors}"


def check_rules(block: Block, sandbox: Sandbox) -> None:
    from fuzzyengine.dsl.parser import parse_rules

    assert parse_rules(block.text), f"{block.where}: no statement"


def check_expr(block: Block, sandbox: Sandbox) -> None:
    from fuzzyengine.expressions.expression import parse_expression

    vectors = [v.strip() for v in block.directives.get("vectors", "").split(",") if v.strip()]
    paragraphs = re.split(r"\n\s*\n", block.text)
    for paragraph in paragraphs:
        lines = [line for line in paragraph.splitlines() if not line.lstrip().startswith("#")]
        if "".join(lines).strip():
            parse_expression("\n".join(lines), vectors=vectors)


def check_text(block: Block, sandbox: Sandbox) -> None:
    if "output" in block.directives:
        assert matches(block.text, sandbox.last_output), (
            f"{block.where}: the previous command printed\n{sandbox.last_output}\n"
            f"expected\n{block.text}")
        return
    assert {"excerpt", "file"} & set(block.directives), (
        f"{block.where}: a {block.language or 'plain'} block needs a directive (output, excerpt "
        "or file) saying how it is checked")


CHECKS = {"sh": check_sh, "console": check_console, "python": check_python, "yaml": check_yaml,
          "rules": check_rules, "expr": check_expr, "text": check_text, "lark": check_text,
          "": check_text}


def check_block(block: Block, sandbox: Sandbox) -> None:
    """Write, compare and run ``block`` as its language and directives say."""
    assert block.language in CHECKS, f"{block.where}: no check for language '{block.language}'"
    if "excerpt" in block.directives:
        source = (ROOT / block.directives["excerpt"]).read_text(encoding="utf-8")
        assert block.text in source, (
            f"{block.where}: not a verbatim excerpt of {block.directives['excerpt']}")
    if "file" in block.directives:
        target = sandbox.root / block.directives["file"]
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_text(block.text, encoding="utf-8")
    CHECKS[block.language](block, sandbox)


def setup_lines() -> list[str]:
    lines = (ROOT / "README.md").read_text(encoding="utf-8").splitlines()[:6]
    return [line for line in lines if line.startswith("python3 -m venv")]


def is_setup(block: Block) -> bool:
    return block.document.name == "README.md" and block.text.splitlines()[0] in setup_lines()


def changed_pixels(drawn: Path, shown: Path) -> float:
    """The share of pixels that differ between two PNG files (1.0 when their sizes differ)."""
    from matplotlib.image import imread

    a, b = imread(drawn), imread(shown)
    if a.shape != b.shape:
        return 1.0
    return float((abs(a - b) > 1 / 255).any(axis=-1).mean())


def run_document(document: Path, root: Path,
                 on_picture: Callable[[Picture, Path], None]) -> None:
    """Check every block of ``document`` in order in a sandbox under ``root``, and give
    ``on_picture`` each picture with the file its block wrote, right after that block ran."""
    blocks = [b for b in blocks_of(document) if not is_setup(b)]
    pictures = pictures_of(document)
    sandbox = Sandbox(root)
    for i, block in enumerate(blocks):
        check_block(block, sandbox)
        end = blocks[i + 1].line if i + 1 < len(blocks) else sys.maxsize
        for picture in (p for p in pictures if block.line < p.line < end):
            assert block.language in ("sh", "console") and "reduced" not in block.directives, (
                f"{picture.where}: a picture is drawn by an sh or console block on its "
                "documented budget")
            drawn = sandbox.root / picture.written
            assert drawn.is_file(), f"{picture.where}: the block before it wrote no {drawn.name}"
            on_picture(picture, drawn)


def check_picture(picture: Picture, drawn: Path) -> None:
    assert picture.path.is_file(), f"{picture.where}: no picture {picture.shown}"
    changed = changed_pixels(drawn, picture.path)
    assert changed <= MAX_CHANGED_PIXELS, (
        f"{picture.where}: {picture.shown} is not what its block draws ({changed:.1%} of the "
        "pixels differ): run `python tests/test_docs.py --pictures`")


@pytest.mark.parametrize("document", DOCUMENTS, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_code_block_runs(document: Path, tmp_path: Path) -> None:
    run_document(document, tmp_path, check_picture)


def test_every_picture_of_the_docs_is_drawn_by_a_block() -> None:
    shown = {(d.parent / m.group(1)).resolve().relative_to(ROOT).as_posix() for d in DOCUMENTS
             for m in re.finditer(r"!\[[^\]]*\]\(([^)\s]+\.(?:png|svg|gif))\)",
                                  d.read_text(encoding="utf-8"))}
    drawn = {p.path.resolve().relative_to(ROOT).as_posix() for d in DOCUMENTS
             for p in pictures_of(d)}
    assert shown - drawn - set(GENERATED_ELSEWHERE) == set(), "pictures no block draws"
    assert set(GENERATED_ELSEWHERE) <= shown


def test_a_stale_picture_is_caught(tmp_path: Path) -> None:
    readme = ROOT / "README.md"
    terms = pictures_of(readme)[0]
    other = next(p for p in pictures_of(readme) if p.path != terms.path)
    assert changed_pixels(terms.path, terms.path) == 0.0
    with pytest.raises(AssertionError, match="pixels differ"):
        check_picture(terms, other.path)


def test_the_readme_setup_commands_are_tour_commands_after_their_venv_part() -> None:
    install, tests = (line.split(" && ") for line in setup_lines())
    assert install[:3] == ["python3 -m venv .venv", ". .venv/bin/activate", "pip install -e ."]
    assert tests[:3] == ["python3 -m venv .venv", ". .venv/bin/activate",
                         "pip install -e '.[test]'"]
    tour = [b for b in blocks_of(ROOT / "README.md") if b.language in ("sh", "console")
            and not is_setup(b)]
    run = {line.removeprefix("$ ").strip() for b in tour for line in b.text.splitlines()}
    commands = install[3:]
    assert commands and all(c.startswith("fuzzyengine ") for c in commands)
    missing = [c for c in commands if c not in run]
    assert not missing, f"README.md: the set-up command's {missing} is run by no tour block"


def test_the_block_checks_catch_what_they_should(tmp_path: Path) -> None:
    readme = ROOT / "README.md"
    sandbox = Sandbox(tmp_path)
    assert matches("a\n...\nd", "a\nb\nc\nd") and matches("tip = ...", "tip = 18.79")
    assert not matches("a\nd", "a\nb\nd") and not matches("tip = 1", "tip = 18")
    bad = [Block(readme, 1, "console", "$ fuzzyengine validate nothing.yaml\n", {}),
           Block(readme, 1, "console", "$ echo hi\nho\n", {}),
           Block(readme, 1, "yaml", "kind: ruleset\nname: x\n", {}),
           Block(readme, 1, "rules", "if x is then y is z\n", {}),
           Block(readme, 1, "text", "unchecked\n", {}),
           Block(readme, 1, "yaml", "a: 1\n", {"excerpt": "README.md"}),
           Block(readme, 1, "sh", "exit 3\n", {})]
    for block in bad:
        with pytest.raises(Exception):  # noqa: B017 - assertion or parse errors alike
            check_block(block, sandbox)
    train = Block(readme, 1, "sh", "fuzzyengine train a --out b && fuzzyengine run c", {
        "reduced": "--steps 5"})
    assert reduced(train.text, train) == (
        "fuzzyengine train a --out b --steps 5 && fuzzyengine run c")


# --- docs/cli.md: generated from the parser, so it cannot drift -------------------------------

def _cell(text: str) -> str:
    return " ".join(text.split()).replace("|", "\\|")


def _argument(action: argparse.Action) -> str:
    metavar = action.metavar or (action.dest.upper() if action.option_strings else action.dest)
    if isinstance(metavar, tuple):
        metavar = " ".join(metavar)
    takes_value = action.nargs != 0
    if not action.option_strings:
        return f"`{metavar}{' ...' if action.nargs in ('+', '*') else ''}`"
    names = ", ".join(action.option_strings)
    if action.choices and takes_value and action.metavar is None:
        metavar = "{" + ",".join(map(str, action.choices)) + "}"
    return f"`{names} {metavar}`" if takes_value else f"`{names}`"


def _meaning(action: argparse.Action) -> str:
    parts = [action.help or ""]
    if action.required and action.option_strings:
        parts.append("(required)")
    if isinstance(action, argparse._AppendAction):
        parts.append("(repeatable)")
    if action.default not in (None, False, [], argparse.SUPPRESS) and action.nargs != 0 \
            and "default" not in (action.help or ""):
        parts.append(f"(default: `{action.default}`)")
    return _cell(" ".join(p for p in parts if p))


def _command_sections(parser: argparse.ArgumentParser, name: str, summary: str) -> list[str]:
    lines = [f"### `{name}`"]
    for text in dict.fromkeys((summary, parser.description or "")):
        lines += ["", _cell(text)] if text else []
    rows = [a for a in parser._actions
            if not isinstance(a, (argparse._HelpAction, argparse._SubParsersAction))]
    if rows:
        lines += ["", "| argument | meaning |", "| --- | --- |"]
        lines += [f"| {_cell(_argument(a))} | {_meaning(a)} |" for a in rows]
    lines.append("")
    for sub in (a for a in parser._actions if isinstance(a, argparse._SubParsersAction)):
        helps = {c.dest: c.help or "" for c in sub._choices_actions}
        for child, child_parser in sub.choices.items():
            lines += _command_sections(child_parser, f"{name} {child}", helps.get(child, ""))
    return lines


def cli_reference() -> str:
    """The reference part of docs/cli.md: every command and option, from the parser."""
    from fuzzyengine.cli import build_parser

    parser = build_parser()
    (sub,) = (a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    helps = {c.dest: c.help or "" for c in sub._choices_actions}
    note = ("<!-- generated from fuzzyengine.cli.build_parser() by `python tests/test_docs.py`; "
            "edit the parser, not this part -->")
    lines = [CLI_START, note, ""]
    for name, child in sub.choices.items():
        lines += _command_sections(child, f"fuzzyengine {name}", helps.get(name, ""))
    return "\n".join([*lines, CLI_END])


def _cli_doc_parts() -> tuple[str, str, str]:
    text = (ROOT / "docs" / "cli.md").read_text(encoding="utf-8")
    head, _, rest = text.partition(CLI_START)
    generated, _, tail = rest.partition(CLI_END)
    return head, CLI_START + generated + CLI_END, tail


def test_cli_reference_matches_the_parser() -> None:
    _, generated, _ = _cli_doc_parts()
    assert generated == cli_reference(), (
        "docs/cli.md is out of date with the CLI: run `python tests/test_docs.py` and review")


def test_every_command_is_in_the_cli_reference() -> None:
    from fuzzyengine.cli import build_parser

    (sub,) = (a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    _, generated, _ = _cli_doc_parts()
    for name in sub.choices:
        assert f"### `fuzzyengine {name}`" in generated


# --- the public API's docstring examples ---------------------------------------------------

@pytest.mark.parametrize("module", ["fuzzyengine", "fuzzyengine.config.validation",
                                    "fuzzyengine.inference.engine"])
def test_docstring_examples_run(module: str, monkeypatch: pytest.MonkeyPatch) -> None:
    import importlib

    monkeypatch.chdir(ROOT)
    result = doctest.testmod(importlib.import_module(module), optionflags=doctest.ELLIPSIS
                             | doctest.NORMALIZE_WHITESPACE)
    assert result.failed == 0 and result.attempted > 0


def write_pictures() -> None:
    """Draw every picture of the docs by running its document's blocks, and put it in place."""
    def keep(picture: Picture, drawn: Path) -> None:
        shutil.copyfile(drawn, picture.path)
        print(f"{picture.path.relative_to(ROOT)}: drawn by the block above {picture.where}")

    with tempfile.TemporaryDirectory() as scratch:
        for i, document in enumerate(d for d in DOCUMENTS if pictures_of(d)):
            (Path(scratch) / str(i)).mkdir()
            run_document(document, Path(scratch) / str(i), keep)


if __name__ == "__main__" and sys.argv[1:] == ["--pictures"]:
    write_pictures()
elif __name__ == "__main__":
    head, _, tail = _cli_doc_parts()
    (ROOT / "docs" / "cli.md").write_text(head + cli_reference() + tail, encoding="utf-8")
    print("docs/cli.md: reference regenerated")

"""The project as shipped: the wheel carries its grammars and schemas; README and CI agree."""

from __future__ import annotations

import re
import subprocess
import sys
import zipfile
from importlib import metadata
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


def test_ci_runs_exactly_the_readme_test_command() -> None:
    readme = (ROOT / "README.md").read_text(encoding="utf-8").splitlines()
    commands = [line for line in readme[:6] if line.startswith("python3 -m venv")]
    assert len(commands) == 2, "the README starts with exactly two set-up commands"
    test_command = commands[1].split(" && ", 2)[2]   # after creating and activating the venv
    assert test_command.endswith("python -m pytest")
    assert test_command in (ROOT / ".ci" / "run").read_text(encoding="utf-8")


def test_the_files_ci_cites_exist() -> None:
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8")
    cited = re.findall(r"tests/[\w/]+\.py", ci)
    assert "tests/test_packaging.py" in cited
    assert [path for path in cited if not (ROOT / path).is_file()] == []


def extras() -> dict[str, list[str]]:
    """The installed fuzzyengine's requirements by extra (from its metadata, so pyproject's)."""
    found: dict[str, list[str]] = {}
    for requirement in metadata.requires("fuzzyengine") or []:
        extra = re.search(r"extra\s*==\s*['\"](\w+)['\"]", requirement)
        found.setdefault(extra.group(1) if extra else "", []).append(requirement)
    return found


def test_the_test_extra_leaves_numpy_2_and_pyfuzzylite_is_conformance_only() -> None:
    """Pyfuzzylite 8.0.6 pins numpy < 2: in the test extra it would make the README's test
    command test numpy 1.26, which a plain install no longer gets."""
    found = extras()
    assert not [r for r in found["test"] if re.match(r"pyfuzzylite|numpy", r)]
    assert [r for r in found["conformance"] if r.startswith("pyfuzzylite==")]
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8")
    assert "pip install --quiet -e '.[test,conformance]'" in ci
    assert "python -m pytest -m conformance" in ci


def test_every_shipped_yaml_names_its_schema_for_editors() -> None:
    shipped = sorted((ROOT / "rulesets").rglob("*.yaml")) + sorted((ROOT / "worlds").rglob("*.yaml"))
    assert shipped
    for path in shipped:
        first = path.read_text(encoding="utf-8").splitlines()[0]
        match = re.fullmatch(r"# yaml-language-server: \$schema=(\S+)", first)
        assert match, f"{path} lacks the yaml-language-server modeline"
        assert (path.parent / match.group(1)).resolve().is_file(), f"{path}: schema not found"


MACHINE_PATH = re.compile(r"(?<![\w.~])/(?:work|home|Users|root|tmp|private|mnt|opt)/[\w.-]")
"""An absolute path of the machine a file was written on (a checkout, a home, a virtualenv in
/tmp): in a shipped file it names nothing on the user's machine."""


def test_shipped_files_name_no_path_of_the_machine_they_were_written_on() -> None:
    shipped = subprocess.run(["git", "ls-files", "README.md", "pyproject.toml", "fuzzyengine",
                              "rulesets", "worlds", "schemas", "docs", "benchmarks", "tools"],
                             cwd=ROOT, capture_output=True, text=True, check=True).stdout.split()
    assert len(shipped) > 100
    found = [f"{name}:{number}: {line.strip()[:80]}" for name in shipped
             if Path(name).suffix not in (".png", ".gif", ".npz", ".parquet")
             for number, line in enumerate((ROOT / name).read_text(encoding="utf-8").splitlines(),
                                           start=1)
             if MACHINE_PATH.search(line)]
    assert found == []
    assert MACHINE_PATH.search('"command": "/tmp/venv-np2/bin/fuzzyengine reproduce"')
    assert not MACHINE_PATH.search("see /proc/self/environ, ../worlds/x.yaml, a/tmp/b")


def test_the_wheel_carries_grammars_and_schemas(tmp_path: Path) -> None:
    pytest.importorskip("hatchling")
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation",
                    "-q", "-w", str(tmp_path), str(ROOT)], check=True, capture_output=True)
    (wheel,) = tmp_path.glob("fuzzyengine-*.whl")
    names = set(zipfile.ZipFile(wheel).namelist())
    schemas = {p.name for p in (ROOT / "schemas").glob("*.json")}
    grammars = {p.name for p in (ROOT / "fuzzyengine" / "grammars").glob("*.lark")}
    assert schemas and grammars
    assert {f"fuzzyengine/schemas/{name}" for name in schemas} <= names
    assert {f"fuzzyengine/grammars/{name}" for name in grammars} <= names
    assert "fuzzyengine/py.typed" in names


def test_the_package_is_marked_typed() -> None:
    assert (ROOT / "fuzzyengine" / "py.typed").is_file()


def test_ruff_finds_nothing() -> None:
    pytest.importorskip("ruff", reason="ruff is in the test extra: pip install -e '.[test]'")
    done = subprocess.run([sys.executable, "-m", "ruff", "check", "--no-cache", "fuzzyengine",
                           "tests", "benchmarks", "tools"], cwd=ROOT, check=False,
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stdout + done.stderr


def test_the_package_is_mypy_strict_clean() -> None:
    pytest.importorskip("mypy", reason="mypy is in the test extra: pip install -e '.[test]'")
    done = subprocess.run([sys.executable, "-m", "mypy", "--strict",
                           "--no-error-summary", "fuzzyengine"], cwd=ROOT, check=False,
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stdout + done.stderr

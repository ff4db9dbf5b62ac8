"""CI integration: the pre-commit hook as declared, and validate's machine formats as documented."""

from __future__ import annotations

import json
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parent.parent
TIPPER = ROOT / "rulesets" / "examples" / "tipper.yaml"
BROKEN = ROOT / "tests" / "fixtures" / "invalid" / "dsl_block_scalar.yaml"
CLI_DOC = ROOT / "docs" / "cli.md"


def hook() -> dict[str, object]:
    (declared,) = yaml.safe_load((ROOT / ".pre-commit-hooks.yaml").read_text(encoding="utf-8"))
    assert isinstance(declared, dict)
    return declared


def run_entry(*args: str | Path, cwd: Path = ROOT) -> subprocess.CompletedProcess[str]:
    """The hook's entry as pre-commit runs it: its words, then the staged files."""
    program, *entry_args = shlex.split(str(hook()["entry"]))
    assert program == "fuzzyengine"   # the console script of pyproject.toml
    command = [sys.executable, "-m", "fuzzyengine.cli", *entry_args, *map(str, args)]
    return subprocess.run(command, check=False, cwd=cwd, capture_output=True, text=True,
                          timeout=120)


def test_the_hook_is_declared_for_pre_commit() -> None:
    declared = hook()
    assert declared["id"] == "fuzzyengine-validate"
    assert declared["language"] == "python"
    assert declared["pass_filenames"] is True
    assert shlex.split(str(declared["entry"])) == ["fuzzyengine", "validate"]
    scripts = (ROOT / "pyproject.toml").read_text(encoding="utf-8")
    assert 'fuzzyengine = "fuzzyengine.cli:main"' in scripts


@pytest.mark.parametrize(("path", "checked"), [
    ("rulesets/navigator/avoidance.yaml", True), ("worlds/robots/paper_robot.yaml", True),
    ("rulesets/examples/tipper.yml", True), ("configs/rulesets/mine.yaml", True),
    (".github/workflows/ci.yaml", False), ("docker-compose.yml", False),
    ("rulesets/navigator/expert_seeds.rules", False), ("myrulesets/a.yaml", False),
])
def test_the_hook_files_pattern_picks_rulesets_and_worlds_only(path: str, checked: bool) -> None:
    assert bool(re.search(str(hook()["files"]), path)) is checked


def test_every_shipped_config_is_picked_by_the_hook() -> None:
    shipped = [*ROOT.glob("rulesets/**/*.yaml"), *ROOT.glob("worlds/**/*.yaml")]
    assert shipped
    pattern = re.compile(str(hook()["files"]))
    assert all(pattern.search(p.relative_to(ROOT).as_posix()) for p in shipped)


def test_the_entry_passes_good_files_and_fails_on_a_bad_one() -> None:
    good = run_entry(TIPPER, ROOT / "rulesets" / "navigator" / "avoidance.yaml")
    assert good.returncode == 0, good.stdout + good.stderr
    bad = run_entry(TIPPER, BROKEN)
    assert bad.returncode == 1
    assert "error[E401]" in bad.stdout and "tipper" not in bad.stdout


def test_staged_files_that_include_each_other_report_each_problem_once(tmp_path: Path) -> None:
    part = tmp_path / "part.yaml"
    part.write_text(BROKEN.read_text(encoding="utf-8"), encoding="utf-8")
    main = tmp_path / "main.yaml"
    main.write_text("kind: ruleset\nname: main\ninclude: [part.yaml]\n", encoding="utf-8")
    done = run_entry(main, part, "--format", "json")
    problems = json.loads(done.stdout)
    assert done.returncode == 1
    assert [(p["line"], p["code"]) for p in problems] == [(21, "E401"), (23, "E401")]


def test_yaml_without_kind_is_skipped_only_when_asked(tmp_path: Path) -> None:
    workflow = tmp_path / "ci.yaml"
    workflow.write_text("on: push\njobs:\n  test: {runs-on: ubuntu-latest}\n", encoding="utf-8")
    tagged = tmp_path / "stack.yaml"   # CloudFormation: tags the safe loader refuses
    tagged.write_text("Resources:\n  B: {Type: 'AWS::S3::Bucket', Name: !Ref N}\n",
                      encoding="utf-8")
    typo = tmp_path / "typo.yaml"
    typo.write_text(TIPPER.read_text(encoding="utf-8").replace("kind: ruleset", "kind: rulset"),
                    encoding="utf-8")
    assert run_entry(workflow).returncode == 1   # E010: no 'kind'
    skipped = run_entry("--skip-without-kind", workflow, tagged, TIPPER)
    assert skipped.returncode == 0, skipped.stdout + skipped.stderr
    flagged = run_entry("--skip-without-kind", "--format", "json", workflow, typo)
    assert [p["code"] for p in json.loads(flagged.stdout)] == ["E012"]
    assert "did you mean 'ruleset'" in flagged.stdout


def documented_json_keys() -> list[str]:
    text = CLI_DOC.read_text(encoding="utf-8")
    table = text.split("<!-- json-keys:start -->")[1].split("<!-- json-keys:end -->")[0]
    return re.findall(r"^\| `(\w+)` \|", table, re.MULTILINE)


def test_json_output_has_exactly_the_documented_keys() -> None:
    keys = documented_json_keys()
    assert keys == ["file", "line", "column", "severity", "code", "message"]
    done = run_entry("--format", "json", BROKEN, TIPPER)
    problems = json.loads(done.stdout)
    assert problems and all(list(p) == keys for p in problems)
    assert all(isinstance(p["line"], int) and isinstance(p["column"], int) for p in problems)
    assert json.loads(run_entry("--format", "json", TIPPER).stdout) == []


def test_github_format_is_one_annotation_per_diagnostic() -> None:
    done = run_entry("--format", "github", BROKEN)
    lines = done.stdout.splitlines()
    assert done.returncode == 1 and len(lines) == 2
    pattern = r"::error file=[^,:]+,line=\d+,col=\d+,title=E\d{3}::.+"
    assert all(re.fullmatch(pattern, line) for line in lines), lines

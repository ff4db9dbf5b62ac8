"""The command line never shows a traceback for bad input: each case gets its own message.

A ruleset that is a folder, unreadable, binary or empty; a batch CSV that is binary, has bad
rows, a field too long, NUL bytes, or is not there.  Exit codes as documented in
:mod:`fuzzyengine.cli`: 1 for invalid input, 2 for unusable paths.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from fuzzyengine.cli import main
from fuzzyengine.commands import inference_cmds

REPO = Path(__file__).resolve().parent.parent
TIPPER = str(REPO / "rulesets" / "examples" / "tipper.yaml")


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


def test_a_folder_given_as_the_ruleset(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code, printed = cli(capsys, "infer", str(tmp_path), "--input", "x=1")
    assert code == 2 and "no ruleset at" in printed and "ruleset.yaml" in printed
    (tmp_path / "ruleset.yaml").mkdir()
    code, printed = cli(capsys, "infer", str(tmp_path), "--input", "x=1")
    assert code == 2 and "no ruleset at" in printed
    code, printed = cli(capsys, "validate", str(tmp_path / "ruleset.yaml"))
    assert (code, printed) == (0, "valid: 0 errors, 0 warnings\n")  # an empty folder


def test_an_unreadable_ruleset(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                               monkeypatch: pytest.MonkeyPatch) -> None:
    secret = tmp_path / "secret.yaml"
    secret.write_text(Path(TIPPER).read_text(encoding="utf-8"), encoding="utf-8")
    secret.chmod(0)
    if os.geteuid() == 0:  # root reads it anyway: make reading fail as it would for a user
        real = Path.read_bytes

        def denied(self: Path) -> bytes:
            if self == secret:
                raise PermissionError(13, "Permission denied", str(self))
            return real(self)
        monkeypatch.setattr(Path, "read_bytes", denied)
    for command in (["validate", str(secret)], ["infer", str(secret), "--input", "s=1"]):
        code, printed = cli(capsys, *command)
        assert code == 1
        assert f"{secret}:1:1: error[E001]: cannot read file: Permission denied" in printed


def test_a_binary_or_empty_ruleset(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    binary = tmp_path / "binary.yaml"
    binary.write_bytes(b"kind: ruleset\nname: \x89PNG\r\n\x1a\n\x00\x00")
    empty = tmp_path / "empty.yaml"
    empty.write_bytes(b"")
    code, printed = cli(capsys, "validate", str(binary))
    assert code == 1 and f"{binary}:2:7: error[E001]: file is not UTF-8 text (byte 20)" in printed
    code, printed = cli(capsys, "infer", str(empty), "--input", "x=1")
    assert code == 1 and "error[E010]: the document is empty" in printed
    nul = tmp_path / "nul.yaml"
    nul.write_bytes(b"kind: ruleset\x00\n")
    code, printed = cli(capsys, "validate", str(nul))
    assert code == 1 and f"{nul}:1:14: error[E001]: invalid YAML: unacceptable character #x0000" \
        in printed


@pytest.mark.parametrize(("content", "message"), [
    (b"service,food\n1,2\n3\n", "{csv}:3: expected 2 numeric columns, found ['3']"),
    (b"service,food\n1,2\n\n\n3,x\n", "{csv}:5: expected 2 numeric columns, found ['3', 'x']"),
    (b"service,food\n1,2\x00\n", "{csv}:2: expected 2 numeric columns, found ['1', '2\\x00']"),
    (b"service,food\n\xff\xfe1,2\n", "{csv} is not UTF-8 text (near line 1)"),
    (b"service,food\n" + b"9" * 200_000 + b",1\n",
     "{csv}:2: not valid CSV (field larger than field limit (131072))"),
    (b"", "{csv} is empty (expected a header row)"),
    (b"food\n1\n", "{csv}: header lacks input column(s) service; found food"),
], ids=["short-row", "bad-number-after-blank-lines", "nul", "binary", "long-field", "empty",
        "header"])
def test_bad_batch_files_name_the_file_and_line(content: bytes, message: str, tmp_path: Path,
                                                capsys: pytest.CaptureFixture[str]) -> None:
    batch = tmp_path / "batch.csv"
    batch.write_bytes(content)
    code, printed = cli(capsys, "infer", TIPPER, "--batch", str(batch))
    assert code == 1
    assert f"fuzzyengine infer: error: {message.format(csv=batch)}" in printed


def test_batch_paths_that_are_missing_a_folder_or_unreadable(
        tmp_path: Path, capsys: pytest.CaptureFixture[str],
        monkeypatch: pytest.MonkeyPatch) -> None:
    code, printed = cli(capsys, "infer", TIPPER, "--batch", str(tmp_path / "missing.csv"))
    assert code == 2 and "No such file or directory" in printed
    code, printed = cli(capsys, "infer", TIPPER, "--batch", str(tmp_path))
    assert code == 2 and f"{tmp_path} is not a regular file" in printed
    batch = tmp_path / "locked.csv"
    batch.write_text("service,food\n1,2\n", encoding="utf-8")

    def denied(*args: object, **kwargs: object) -> None:
        raise PermissionError(13, "Permission denied", str(batch))
    monkeypatch.setattr(inference_cmds, "open", denied, raising=False)
    code, printed = cli(capsys, "infer", TIPPER, "--batch", str(batch))
    assert code == 2 and "Permission denied" in printed


def test_bad_input_values(capsys: pytest.CaptureFixture[str]) -> None:
    code, printed = cli(capsys, "infer", TIPPER, "--input", "service=nan", "--input", "food=1")
    assert code == 1 and "input 'service' is NaN (row 0)" in printed
    code, printed = cli(capsys, "infer", TIPPER, "--input", "service=1e999", "--input", "food=1")
    assert code == 0 and printed.startswith("tip = ")  # inf, clamped to the universe (declared)
    code, printed = cli(capsys, "explain", TIPPER, "--input", "service=ten", "--input", "food=1")
    assert code == 2 and "--input service: expected a number, found 'ten'" in printed


def test_the_installed_command_shows_no_traceback_either(tmp_path: Path) -> None:
    binary = tmp_path / "b.yaml"
    binary.write_bytes(b"\xff\xfe\xfd")
    result = subprocess.run([sys.executable, "-m", "fuzzyengine.cli", "validate", str(binary),
                             str(tmp_path)], capture_output=True, text=True, timeout=60,
                            check=False)
    assert result.returncode == 1 and "Traceback" not in result.stderr
    # Named on its own and found again inside its folder: checked (and reported) once.
    assert result.stdout.count("file is not UTF-8 text (byte 0)") == 1

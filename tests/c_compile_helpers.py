"""Compiling exported C in the tests: the system's compiler, a skip mark without one, and
:func:`compile_c` with the flags the docs promise (``-std=c99 -Wall -Wextra -Werror -O2``)."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest

CC = shutil.which("cc") or shutil.which("gcc") or shutil.which("clang")
needs_cc = pytest.mark.skipif(CC is None, reason="no C compiler (cc, gcc or clang) on PATH")


def compile_c(folder: Path, files: dict[str, str], exe: str = "run") -> Path:
    """``files`` (name: text) written into ``folder`` and their ``.c`` files compiled and
    linked into ``folder/exe``: the executable (the compiler's errors fail the test)."""
    folder.mkdir(parents=True, exist_ok=True)
    for name, text in files.items():
        (folder / name).write_text(text)
    assert CC is not None
    done = subprocess.run([CC, "-std=c99", "-Wall", "-Wextra", "-Werror", "-O2", "-o",
                           str(folder / exe), *(str(folder / n) for n in files if n.endswith(".c")),
                           "-lm"], capture_output=True, text=True, timeout=600)  # a hang guard only
    assert done.returncode == 0, done.stderr
    return folder / exe

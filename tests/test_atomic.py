"""Atomic writes: the old file or the new one, never a torn one, with the umask's permissions."""

from __future__ import annotations

import os
import re
import stat
from pathlib import Path

import pytest

from fuzzyengine.atomic import remove_stale_temporaries, write_atomic, write_text_atomic


def test_a_written_file_has_the_permissions_of_a_plain_open(tmp_path: Path) -> None:
    old = os.umask(0o027)
    try:
        write_text_atomic(tmp_path / "learned.yaml", "a: 1\n")
        (tmp_path / "plain.yaml").write_text("a: 1\n")
    finally:
        os.umask(old)
    mode = stat.S_IMODE((tmp_path / "learned.yaml").stat().st_mode)
    assert mode == stat.S_IMODE((tmp_path / "plain.yaml").stat().st_mode) == 0o640
    assert (tmp_path / "learned.yaml").read_text() == "a: 1\n"


def test_a_writer_that_fails_leaves_the_old_file_and_no_temporary(tmp_path: Path) -> None:
    target = tmp_path / "checkpoint.npz"
    target.write_bytes(b"old")

    def broken(handle: object) -> None:
        raise RuntimeError("disk full")

    with pytest.raises(RuntimeError, match="disk full"):
        write_atomic(target, broken)
    assert target.read_bytes() == b"old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["checkpoint.npz"]


def test_stale_temporaries_of_the_named_files_only_are_removed(tmp_path: Path) -> None:
    for name in (".metrics.csv.abc123.tmp", ".learned.yaml.x1.tmp", ".other.txt.q.tmp"):
        (tmp_path / name).write_text("torn")
    remove_stale_temporaries(tmp_path, ["metrics.csv", "learned.yaml"])
    assert sorted(p.name for p in tmp_path.iterdir()) == [".other.txt.q.tmp"]


def test_the_package_writes_files_only_through_the_atomic_writer() -> None:
    """No module but fuzzyengine.atomic writes a file by itself: no ``write_text``,
    ``write_bytes``, ``open`` for writing, ``shutil`` copies, or ``savefig`` to a path (figures
    are saved into the atomic writer's handle).  The one exception is the append-only metrics log, whose lines
    are each whole (training.resumable)."""
    import re

    package = Path(__file__).resolve().parent.parent / "fuzzyengine"
    writes = re.compile(r"\.write_text\(|\.write_bytes\(|\bopen\([^)]*[\"'][wax]b?[\"']|"
                        r"savefig\((?!handle\b)|shutil\.copy")
    found = {}
    for path in sorted(package.rglob("*.py")):
        if path.name == "atomic.py":
            continue
        for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
            if writes.search(line) and not line.lstrip().startswith(("#", '"', "``")):
                found[f"{path.relative_to(package)}:{number}"] = line.strip()
    assert [(where.split(":")[0], line) for where, line in found.items()] == [
        ("training/resumable.py", 'with self.path.open("a", encoding="utf-8") as handle:')]


def test_a_full_disk_names_the_file_and_keeps_the_old_one(tmp_path: Path) -> None:
    import errno

    target = tmp_path / "out.csv"
    target.write_text("old\n")

    def full(handle: object) -> None:
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
    with pytest.raises(OSError, match=rf"No space left on device: '{re.escape(str(target))}'"):
        write_atomic(target, full)
    assert target.read_text() == "old\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.csv"]

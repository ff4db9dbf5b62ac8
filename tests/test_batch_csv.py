"""``infer --batch`` streams CSV (and Parquet) in chunks: whatever the chunk and block sizes, and
whichever parser reads a chunk (pyarrow or ``np.loadtxt`` for plain lines, the ``csv`` module
otherwise) and whoever prints the outputs (pyarrow or ``repr``), the output file is the same, its
numbers are the in-process API's, and errors name the line."""

from __future__ import annotations

import csv
import io
import sys
from pathlib import Path

import numpy as np
import pytest

from fuzzyengine.cli import main
from fuzzyengine.commands import batch_csv, csv_numbers
from fuzzyengine.config.validation import load
from fuzzyengine.inference.engine import compile_ruleset

ROOT = Path(__file__).resolve().parent.parent
TIPPER = str(ROOT / "rulesets" / "examples" / "tipper.yaml")


def batch_text() -> str:
    """100 rows with what takes each path: plain lines, blank lines, a CRLF stretch, a quoted
    field in the middle (from there on the csv module reads), numbers in several spellings."""
    rng = np.random.default_rng(8)
    spellings = (repr, "{:.3e}".format, " {:.2f}".format, "{:.0f}.".format, "{:+.1f}".format)
    lines = ["service,food,note"]
    for k in range(100):
        service, food = rng.uniform(-1, 11, 2).tolist()
        lines.append(f"{spellings[k % len(spellings)](service)},{food!r},n{k}")
        if k % 17 == 3:
            lines.append("")
    service, food, _ = lines[60].split(",")
    lines[60] = f'"{service}",{food},"a, b"'
    return "\n".join(lines[:40]) + "\n" + "\r\n".join(lines[40:60]) + "\r\n" + \
        "\n".join(lines[60:]) + "\n"


@pytest.fixture(params=["pyarrow", "python"])
def numbers_by(request: pytest.FixtureRequest, monkeypatch: pytest.MonkeyPatch) -> None:
    """A test run twice: its batches' numbers read and printed by pyarrow (every chunk, however
    few its rows), then by Python alone (numpy's loadtxt, ``repr``)."""
    if request.param == "pyarrow":
        try:
            import pyarrow  # noqa: F401
        except ImportError:  # not installed, or built for another numpy
            pytest.skip("pyarrow's numbers need the parquet extra")
        assert csv_numbers._arrow() is not None  # the installed pyarrow agrees on the probes
        monkeypatch.setattr(csv_numbers, "MIN_ROWS", 0)
    else:
        monkeypatch.setattr(csv_numbers, "_arrow", lambda: None)


uses_both = pytest.mark.usefixtures("numbers_by")


def infer(batch: Path, out: Path) -> int:
    return main(["infer", TIPPER, "--batch", str(batch), "-o", str(out)])


@uses_both
@pytest.mark.parametrize(("rows", "block"), [(7, 64), (1, 10), (3, 1 << 22)])
def test_any_chunking_writes_the_same_file_with_the_apis_numbers(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, rows: int, block: int) -> None:
    batch = tmp_path / "in.csv"
    batch.write_bytes(batch_text().encode())
    assert infer(batch, tmp_path / "whole.csv") == 0
    monkeypatch.setattr(batch_csv, "CHUNK_ROWS", rows)
    monkeypatch.setattr(batch_csv, "BLOCK_CHARS", block)
    assert infer(batch, tmp_path / "chunked.csv") == 0
    whole = (tmp_path / "whole.csv").read_text(encoding="utf-8")
    assert (tmp_path / "chunked.csv").read_text(encoding="utf-8") == whole
    rows = list(csv.reader(io.StringIO(whole)))
    assert rows[0] == ["service", "food", "note", "tip"] and len(rows) == 101
    assert sum(row[2] == "a, b" for row in rows) == 1 and '"a, b"' in whole  # requoted
    engine = compile_ruleset(load(TIPPER))
    for service, food, _, tip in rows[1:]:
        assert float(tip) == engine.infer({"service": float(service), "food": float(food)})["tip"]


@uses_both
@pytest.mark.parametrize("spellings", ["odd", "decimals"])
def test_both_parsers_read_every_spelling_alike(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                spellings: str) -> None:
    """Spellings ``float`` takes and ``np.loadtxt`` does not (underscores, other digits) send
    the chunk to the csv path; what both take (500 decimals of 1-30 digits, exponents to
    +-330) they read to the same number."""
    rng = np.random.default_rng(9)
    digits = ["".join(map(str, rng.integers(0, 10, rng.integers(1, 31)))) for _ in range(500)]
    values = {"odd": ["1_0", " 2.5", "3.5 ", "+.5e1", "1e-320", "\u0663", "7.", "-0", "inf"],
              "decimals": [f"{d[:len(d) // 2]}.{d[len(d) // 2:]}e{rng.integers(-330, 330)}"
                           for d in digits]}[spellings]
    batch = tmp_path / "in.csv"
    batch.write_text("service,food\n" + "".join(f"{v},5\n" for v in values), encoding="utf-8")
    plain = batch_csv._plain_chunk
    taken: list[bool] = []
    monkeypatch.setattr(batch_csv, "_plain_chunk",
                        lambda *args: taken.append((c := plain(*args)) is not None) or c)
    assert infer(batch, tmp_path / "first.csv") == 0
    assert taken == [spellings == "decimals"]  # loadtxt read the decimals, refused the odd
    monkeypatch.setattr(batch_csv, "_plain_chunk", lambda *args: None)
    assert infer(batch, tmp_path / "csv.csv") == 0
    first = (tmp_path / "first.csv").read_text(encoding="utf-8")
    assert first == (tmp_path / "csv.csv").read_text(encoding="utf-8")
    assert len(first.splitlines()) == len(values) + 1


@uses_both
@pytest.mark.parametrize("ending", ["\n", "\r\n"])
def test_plain_lines_without_a_last_newline_read_as_the_csv_module_reads_them(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, ending: str) -> None:
    """The plain path splits a chunk's text at its newlines (and drops a carriage return
    before one); a file whose last line has no newline gives the csv module's file."""
    rows = [f"{k % 10}.5,{(3 * k) % 10}" for k in range(30)]
    batch = tmp_path / "in.csv"
    batch.write_bytes(("service,food" + ending + ending.join(rows)).encode())  # no last newline
    monkeypatch.setattr(batch_csv, "CHUNK_ROWS", 8)
    plain = batch_csv._plain_chunk
    taken: list[bool] = []
    monkeypatch.setattr(batch_csv, "_plain_chunk",
                        lambda *args: taken.append((c := plain(*args)) is not None) or c)
    assert infer(batch, tmp_path / "plain.csv") == 0
    assert taken == [True] * 4  # 30 rows in chunks of 8, every one plain
    monkeypatch.setattr(batch_csv, "_plain_chunk", lambda *args: None)
    assert infer(batch, tmp_path / "csv.csv") == 0
    written = (tmp_path / "plain.csv").read_text(encoding="utf-8")
    assert written == (tmp_path / "csv.csv").read_text(encoding="utf-8")
    assert written.splitlines()[-1].startswith("9.5,7,")  # the last row, whole


@uses_both
def test_a_policy_error_in_a_later_chunk_names_its_line_and_row(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    batch = tmp_path / "in.csv"
    rows = [f"{k % 10},5" for k in range(40)]
    rows[29] = "nan,5"
    batch.write_text("service,food\n" + "\n\n".join(rows[:5]) + "\n" + "\n".join(rows[5:]) + "\n",
                     encoding="utf-8")
    monkeypatch.setattr(batch_csv, "CHUNK_ROWS", 7)
    out = tmp_path / "out.csv"
    out.write_text("kept\n", encoding="utf-8")
    assert infer(batch, out) == 1
    # lines: 1 header; rows 0-4 on lines 2, 4, 6, 8, 10 (a blank line after each of 0-3); row k
    # >= 5 on line k + 6: row 29 on line 35
    assert f"{batch}:35: behaviour 'tipping': input 'service' is NaN (row 29)" in \
        capsys.readouterr().err
    assert out.read_text(encoding="utf-8") == "kept\n"  # written atomically: untouched


def test_a_parquet_batch_gives_the_csv_batchs_numbers_in_any_chunking(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    """Parquet in, Parquet out (the input columns kept, a float64 column per output), streamed
    by record batches; the numbers are the CSV path's; nulls are NaN under the policy; a
    column of text, a missing input, a CSV -o and a file that is not Parquet are refused."""
    pa = pytest.importorskip("pyarrow", reason="Parquet batches need the parquet extra (pyarrow)")
    import pyarrow.parquet as pq

    rng = np.random.default_rng(10)
    service, food = rng.uniform(0, 10, 50), rng.integers(0, 11, 50)
    pq.write_table(pa.table({"food": food, "note": [f"n{k}" for k in range(50)],
                             "service": service}), tmp_path / "in.parquet")
    (tmp_path / "in.csv").write_text("service,food\n" + "".join(
        f"{s!r},{f}\n" for s, f in zip(service.tolist(), food.tolist(), strict=True)),
        encoding="utf-8")
    assert infer(tmp_path / "in.csv", tmp_path / "out.csv") == 0
    expected = np.loadtxt(tmp_path / "out.csv", delimiter=",", skiprows=1)[:, 2]
    monkeypatch.setattr(batch_csv, "CHUNK_ROWS", 7)
    assert infer(tmp_path / "in.parquet", tmp_path / "out.parquet") == 0
    out = pq.read_table(tmp_path / "out.parquet")
    assert out.column_names == ["food", "note", "service", "tip"]
    assert out.column("note").to_pylist() == [f"n{k}" for k in range(50)]
    np.testing.assert_array_equal(out.column("tip").to_numpy(), expected)
    capsys.readouterr()

    pq.write_table(pa.table({"service": pa.array([1.0, None]), "food": [1, 2]}), tmp_path / "n.pq")
    assert infer(tmp_path / "n.pq", tmp_path / "n_out.pq") == 1
    assert "n.pq: behaviour 'tipping': input 'service' is NaN (row 1)" in capsys.readouterr().err
    assert not (tmp_path / "n_out.pq").exists()
    pq.write_table(pa.table({"service": ["a"], "food": [1]}), tmp_path / "text.pq")
    assert infer(tmp_path / "text.pq", tmp_path / "t.pq") == 1
    assert "input column 'service' holds string; expected numbers" in capsys.readouterr().err
    pq.write_table(pa.table({"food": [1]}), tmp_path / "lack.pq")
    assert infer(tmp_path / "lack.pq", tmp_path / "t.pq") == 1
    assert "lacks input column(s) service; found food" in capsys.readouterr().err
    assert infer(tmp_path / "in.parquet", tmp_path / "o.csv") == 2
    assert "a Parquet batch writes Parquet and a CSV batch CSV" in capsys.readouterr().err
    (tmp_path / "fake.parquet").write_text("service,food\n1,2\n", encoding="utf-8")
    assert infer(tmp_path / "fake.parquet", tmp_path / "t.pq") == 1
    assert "fake.parquet: not a Parquet file" in capsys.readouterr().err


@pytest.mark.parametrize(("pyarrow", "expected"), [
    (None, "Parquet batches need pyarrow: pip install 'fuzzyengine[parquet]'"),
    ("raise ImportError('pyarrow requires NumPy 2.0 or newer, found 1.26.4')",
     "pyarrow, which is installed but does not import: pyarrow requires NumPy 2.0 or newer")])
def test_a_parquet_batch_without_a_pyarrow_that_imports_is_a_usage_error(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str],
        pyarrow: str | None, expected: str) -> None:
    """Not installed (None), or installed but refusing to import (a pyarrow built for numpy 2
    under numpy 1): exit code 2 and a message that says which."""
    for name in [m for m in sys.modules if m == "pyarrow" or m.startswith("pyarrow.")]:
        monkeypatch.delitem(sys.modules, name)
    if pyarrow is None:
        monkeypatch.setitem(sys.modules, "pyarrow", None)  # import pyarrow: ModuleNotFoundError
    else:
        (tmp_path / "site" / "pyarrow").mkdir(parents=True)
        (tmp_path / "site" / "pyarrow" / "__init__.py").write_text(pyarrow, encoding="utf-8")
        monkeypatch.syspath_prepend(str(tmp_path / "site"))
    (tmp_path / "in.parquet").write_bytes(b"PAR1")
    assert infer(tmp_path / "in.parquet", tmp_path / "out.parquet") == 2
    assert expected in capsys.readouterr().err
    assert not (tmp_path / "out.parquet").exists()


@uses_both
@pytest.mark.parametrize("outputs", [np.array([[0.1, -2.5e-300], [np.nan, 3.0]]),
                                     np.array([[1.0 / 3.0]] * 2), np.empty((2, 0))])
def test_plain_lines_get_each_rows_outputs_as_their_reprs(outputs: np.ndarray) -> None:
    chunk = batch_csv.Chunk(["1,2", "3,4"], None, [2, 3], np.zeros((2, 2)))
    sink = io.StringIO()
    batch_csv.write_chunk(sink, chunk, outputs)
    expected = "".join(",".join([line, *map(repr, row)]) + "\n"
                       for line, row in zip(chunk.lines, outputs.tolist(), strict=True))
    assert sink.getvalue() == expected


def test_outputs_for_fewer_or_more_rows_than_lines_are_refused() -> None:
    chunk = batch_csv.Chunk(["1,2", "3,4", "5,6"], None, [2, 3, 4], np.zeros((3, 2)))
    for rows in (2, 4):
        with pytest.raises(ValueError, match=f"{rows} rows of outputs for 3 lines"):
            batch_csv.write_chunk(io.StringIO(), chunk, np.zeros((rows, 1)))

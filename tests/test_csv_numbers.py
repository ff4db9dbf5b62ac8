"""pyarrow reads a CSV batch's numbers as ``float`` does and prints them as ``repr`` does, or
leaves them to Python: the batch path's output never depends on whether pyarrow is installed."""

from __future__ import annotations

import struct
from collections.abc import Iterator

import numpy as np
import pytest

from fuzzyengine.commands import csv_numbers

try:
    import pyarrow as pa
except ImportError:  # not installed, or built for another numpy (pyarrow >= 22 needs numpy 2)
    pytest.skip("pyarrow's numbers need the parquet extra", allow_module_level=True)


@pytest.fixture
def arrow() -> object:
    found = csv_numbers._arrow()
    assert found is not None  # the installed pyarrow agrees with Python on the probes
    return found


def _bits(x: float) -> bytes:
    return struct.pack("<d", x)


def test_a_field_is_read_as_float_reads_it_or_left_to_python(arrow: object) -> None:
    """What pyarrow reads, ``float`` reads to the same bits; it refuses what ``float`` refuses
    but ``nan(1)``, which it reads and the module leaves to Python with every NaN."""
    rng = np.random.default_rng(21)
    digits = ["".join(map(str, rng.integers(0, 10, rng.integers(1, 40)))) for _ in range(300)]
    decimals = [f"{d[:len(d) // 3]}.{d[len(d) // 3:]}e{rng.integers(-340, 320)}" for d in digits]
    odd = ["1_0", " 2.5", "3.5 ", "+.5e1", "\u0663", "7.", "-0", "inf", "-Infinity", "nan",
           "nan(1)", "-nan", "1e", "e1", ".", "0x10", "1e999", "4.9e-324",
           "2.4703282292062328e-324", "1.7976931348623159e308", "9007199254740993", "TRUE", "NA"]
    read = 0
    for text in decimals + odd:
        got = csv_numbers._read(arrow, text, 1, [0], 1)
        if got is None:
            continue
        read += 1
        assert _bits(float(got[0, 0])) == _bits(float(text)), text
    assert read >= len(decimals)  # every decimal read, none of them left
    assert csv_numbers._read(arrow, "nan(1)", 1, [0], 1) is None
    assert csv_numbers._read(arrow, "1.5", 1, [0], 1) is not None


def test_lines_are_read_whole_or_not_at_all(arrow: object) -> None:
    """Only the columns asked for, each line with the header's fields: a short or long line,
    an empty line or a quoted number leaves the chunk to Python (a quote is no quote here: the
    caller hands over lines without any)."""
    got = csv_numbers._read(arrow, "1.5,a,2\n-3,b,4e2", 3, [2, 0], 2)
    assert got is not None and got.tolist() == [[2.0, 1.5], [400.0, -3.0]]
    for text in ("1,a,2\n3,b", "1,a,2\n3,b,4,5", "1,a,2\n\n3,b,4", '"1",a,2\n3,b,4', "1,a,x\n3,b,4"):
        assert csv_numbers._read(arrow, text, 3, [0, 2], len(text.split("\n"))) is None, text


def _magnitudes(rng: np.random.Generator) -> Iterator[np.ndarray]:
    sign = rng.choice([-1.0, 1.0], 20_000)
    with np.errstate(over="ignore"):
        yield sign * 10.0 ** rng.uniform(-330, 310, 20_000)  # every exponent
    wide = sign * 10.0 ** rng.uniform(-12, 18, 20_000)
    yield wide
    yield np.array([float(f"{x:.{d}g}") for x, d in  # short decimals
                    zip(wide[:5000].tolist(), rng.integers(1, 18, 5000).tolist(), strict=True)])
    yield rng.integers(0, 2**64, 20_000, dtype=np.uint64).view(np.float64)  # any bits, NaNs too
    for edge in (1e-4, 1e-9, 1e10, 1e16, 1e-5, 1e-7):  # where the layouts change
        yield edge * (1 + rng.uniform(-1e-12, 1e-12, 2000))
    yield np.concatenate([np.arange(-1000.0, 1000.0), np.arange(1000.0) * 1e13,
                          np.arange(1000.0) + 0.5, [0.0, -0.0, np.inf, -np.inf, np.nan, 5e-324]])


def test_every_float_is_printed_as_its_repr(arrow: object) -> None:
    for values in _magnitudes(np.random.default_rng(22)):
        lines = [f"n{k}" for k in range(len(values))]
        outputs = np.column_stack([values, values[::-1]])
        assert csv_numbers._rows_text(arrow, lines, outputs) == "".join(
            f"{line},{a!r},{b!r}\n" for line, (a, b) in zip(lines, outputs.tolist(), strict=True))


def test_lines_of_any_text_and_no_outputs_are_joined_as_they_are(arrow: object) -> None:
    lines = ["1,été,\u00a0x", "", "2,\U0001f600,y"]
    assert csv_numbers._rows_text(arrow, lines, np.empty((3, 0))) == "".join(
        line + "\n" for line in lines)
    assert csv_numbers._rows_text(arrow, [], np.empty((0, 2))) == ""


def test_a_pyarrow_that_reads_or_prints_otherwise_is_not_used(monkeypatch: pytest.MonkeyPatch
                                                              ) -> None:
    many = csv_numbers.MIN_ROWS
    try:
        for name, wrong in (("_read", lambda *args: None),
                            ("_repr_texts", lambda pa, v: pa.array([f"{x:.17g}" for x in v],
                                                                   pa.large_string()))):
            with monkeypatch.context() as patch:
                patch.setattr(csv_numbers, name, wrong)
                csv_numbers._arrow.cache_clear()
                assert csv_numbers._arrow() is None, name
                assert csv_numbers.parsed("1\n" * many, 1, [0], many) is None
                assert csv_numbers.rows_text(["a"] * many, np.ones((many, 1))) is None
    finally:
        csv_numbers._arrow.cache_clear()
    assert csv_numbers._arrow() is not None


def test_a_pyarrow_failing_on_a_chunk_leaves_it_to_python(arrow: object,
                                                          monkeypatch: pytest.MonkeyPatch) -> None:
    def fails(*args: object) -> str:
        raise pa.ArrowInvalid("out of memory in a kernel")

    monkeypatch.setattr(csv_numbers, "_rows_text", fails)
    many = csv_numbers.MIN_ROWS
    assert csv_numbers.rows_text(["a"] * many, np.ones((many, 1))) is None
    assert csv_numbers.parsed("1,x\n" * many, 1, [0], many) is None  # two fields, not one

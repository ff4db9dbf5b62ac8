"""Parquet batches for ``fuzzyengine infer --batch`` (pyarrow, the ``parquet`` extra).

The file is read a record batch of :data:`~.batch_csv.CHUNK_ROWS` rows at a time, evaluated,
and written as a row group of the output file (the input columns as they were, then one
float64 column per output), so memory stays bounded whatever the file's size.  Input columns
may be of any numeric type; a null reads as NaN, which the behaviour's ``out_of_range`` policy
then judges, as a NaN in a CSV would be.
"""

from __future__ import annotations

from typing import IO, TYPE_CHECKING, Any

import numpy as np

from ..errors import InputError
from ._common import UsageError
from .batch_csv import CHUNK_ROWS
from .batch_scoring import PolicyError, scored

if TYPE_CHECKING:
    from ..arrays import Array
    from ..compiler.tables import BehaviourTables

__all__ = ["PARQUET_SUFFIXES", "infer_parquet"]

PARQUET_SUFFIXES = (".parquet", ".pq")
"""Batch files read as Parquet (any other is CSV)."""


def _pyarrow() -> tuple[Any, Any]:
    """The pyarrow module and its Parquet module; a usage error says how to install it, or, if
    installed but unimportable (a pyarrow built for numpy 2 under numpy 1), why it fails."""
    try:
        import pyarrow  # type: ignore[import-untyped,import-not-found,unused-ignore]
        import pyarrow.parquet  # type: ignore[import-untyped,import-not-found,unused-ignore]
    except ModuleNotFoundError:
        raise UsageError("Parquet batches need pyarrow: pip install 'fuzzyengine[parquet]'") from None
    except ImportError as exc:
        raise UsageError(f"Parquet batches need pyarrow, which is installed but does not import: "
                         f"{exc}") from None
    return pyarrow, pyarrow.parquet


def _check_columns(pa: Any, tables: BehaviourTables, file: str, schema: Any) -> None:
    """Every input a numeric column; no output's name taken."""
    missing = [n for n in tables.input_names if n not in schema.names]
    if missing:
        raise InputError(f"{file}: lacks input column(s) {', '.join(missing)}; "
                         f"found {', '.join(schema.names)}")
    for name in tables.input_names:
        kind = schema.field(name).type
        if not (pa.types.is_integer(kind) or pa.types.is_floating(kind)):
            raise InputError(f"{file}: input column '{name}' holds {kind}; expected numbers")
    taken = [n for n in tables.output_names if n in schema.names]
    if taken:
        raise InputError(f"{file}: already has column(s) {', '.join(taken)}, which the outputs "
                         "would write")


def infer_parquet(tables: BehaviourTables, file: str, sink: IO[bytes], how: tuple[str, Any]
                  ) -> None:
    """Stream the Parquet ``file`` through the behaviour into ``sink`` as Parquet (``how``:
    the backend and the cluster's client, or None, :func:`.batch_scoring.scored`)."""
    pa, pq = _pyarrow()
    try:
        # pre_buffer keeps every row group read so far until the end: memory grew with the file
        source = pq.ParquetFile(file, pre_buffer=False)
    except (pa.ArrowException, OSError) as exc:
        raise InputError(f"{file}: not a Parquet file ({exc})") from None
    schema = source.schema_arrow
    _check_columns(pa, tables, file, schema)
    out_schema = schema
    for name in tables.output_names:
        out_schema = out_schema.append(pa.field(name, pa.float64()))
    writer = pq.ParquetWriter(sink, out_schema)
    done = 0

    def inputs_of(batch: Any) -> Array:
        if not batch.num_rows:
            return np.empty((0, len(tables.input_names)))
        return np.column_stack([batch.column(n).to_numpy(zero_copy_only=False).astype(float)
                                for n in tables.input_names])

    def located(_batch: Any, _first_row: int, exc: PolicyError) -> Exception:
        return type(exc)(f"{file}: {exc}", exc.row)

    try:
        batches = source.iter_batches(batch_size=CHUNK_ROWS)
        for batch, outputs in scored(tables, batches, inputs_of, how, located):
            for o, name in enumerate(tables.output_names):
                batch = batch.append_column(name, pa.array(outputs[:, o], pa.float64()))
            writer.write_batch(batch)
            done += batch.num_rows
    except pa.ArrowException as exc:
        raise InputError(f"{file}: cannot read row group after row {done} ({exc})") from None
    finally:
        writer.close()

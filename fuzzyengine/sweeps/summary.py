"""A sweep's summary: per variant and world, each metric's median [min, max] over seeds.

:func:`summary_rows` reads the finished tasks' results; :func:`summary_csv` writes a column per
metric and statistic (``METRIC median``, ``METRIC min``, ``METRIC max``) and the seeds counted,
:func:`summary_markdown` the same as a table of ``median [min, max]`` cells with the failed
tasks listed under it, and :func:`write_figures` a figure per metric: each variant's median
with its range over seeds, a marker per world.  A metric a task did not measure (a path ratio
where no episode reached the goal) is left out of that cell's statistics; a cell with none is
empty.
"""

from __future__ import annotations

import csv
import io
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..atomic import write_text_atomic


@dataclass(frozen=True)
class Row:
    """One variant in one world: the seeds finished and each metric's values over them."""

    variant: str
    world: str
    seeds: tuple[int, ...]
    values: dict[str, list[float]]

    def stats(self, metric: str) -> tuple[float, float, float] | None:
        """(median, min, max) of ``metric`` over the seeds that measured it (None: none)."""
        values = self.values.get(metric, [])
        if not values:
            return None
        return float(np.median(values)), min(values), max(values)


def summary_rows(results: Sequence[Mapping[str, Any]], metrics: Sequence[str]) -> list[Row]:
    """A row per (variant, world) in the order tasks were declared, of ``metrics``."""
    grouped: dict[tuple[str, str], list[Mapping[str, Any]]] = {}
    for result in results:
        grouped.setdefault((result["task"]["variant"], result["task"]["world"]), []).append(result)
    return [Row(variant, world, tuple(r["task"]["seed"] for r in group),
                {m: [float(r["metrics"][m]) for r in group if r["metrics"].get(m) is not None]
                 for m in metrics})
            for (variant, world), group in grouped.items()]


def _number(value: float) -> str:
    """A value as the tables show it: whole numbers whole, others to 4 significant digits."""
    return f"{value:.0f}" if float(value).is_integer() else f"{value:.4g}"


def summary_csv(rows: Sequence[Row], metrics: Sequence[str]) -> str:
    """The summary as CSV: variant, world, seeds, then median, min and max of each metric."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(["variant", "world", "seeds",
                     *(f"{m} {s}" for m in metrics for s in ("median", "min", "max"))])
    for row in rows:
        cells: list[str] = []
        for metric in metrics:
            stats = row.stats(metric)
            cells += ["", "", ""] if stats is None else [repr(v) for v in stats]
        writer.writerow([row.variant, row.world, len(row.seeds), *cells])
    return buffer.getvalue()


def summary_markdown(name: str, description: str, rows: Sequence[Row],
                     metrics: Sequence[str], failed: Sequence[Mapping[str, Any]],
                     figures: Sequence[str], skipped: str | None) -> str:
    """The summary as Markdown: the table of median [min, max] over seeds, the figures, and
    every failed task with its parameters and error."""
    lines = [f"# {name}", ""]
    if description:
        lines += [description, ""]
    lines += ["Each cell: the median [min, max] over the seeds finished (a metric a task did "
              "not measure is left out of its cell).", "",
              "| variant | world | seeds | " + " | ".join(f"`{m}`" for m in metrics) + " |",
              "|---|---|---:|" + "---:|" * len(metrics)]
    for row in rows:
        cells = []
        for metric in metrics:
            stats = row.stats(metric)
            cells.append("" if stats is None else
                         f"{_number(stats[0])} [{_number(stats[1])}, {_number(stats[2])}]")
        lines.append(f"| {row.variant} | {row.world} | {len(row.seeds)} | "
                     + " | ".join(cells) + " |")
    if figures:
        lines += ["", *(f"![{Path(f).stem}]({f})" for f in figures)]
    if skipped:
        lines += ["", f"Figures not drawn: {skipped}."]
    if failed:
        lines += ["", f"## Failed tasks ({len(failed)})", ""]
        for failure in failed:
            task = failure["task"]
            lines.append(f"- `{task['variant']}/{task['world']}/seed-{task['seed']}`: "
                         f"{failure['error']}")
    return "\n".join(lines) + "\n"


def write_figures(rows: Sequence[Row], metrics: Sequence[str], folder: Path
                  ) -> tuple[list[str], str | None]:
    """A PNG per metric under ``folder/figures`` (names relative to ``folder``), or why none
    were drawn."""
    from ..plots.style import PlottingUnavailableError, new_figure, save_figure

    variants = list(dict.fromkeys(row.variant for row in rows))
    worlds = list(dict.fromkeys(row.world for row in rows))
    names = []
    for metric in metrics:
        try:
            figure = new_figure(1.2 + 1.1 * len(variants), 3.2)
        except PlottingUnavailableError as error:
            return [], str(error)
        axes = figure.add_subplot()
        for offset, world in enumerate(worlds):
            for row in (r for r in rows if r.world == world):
                stats = row.stats(metric)
                if stats is None:
                    continue
                x = variants.index(row.variant) + 0.12 * (offset - (len(worlds) - 1) / 2)
                axes.errorbar([x], [stats[0]], yerr=[[stats[0] - stats[1]], [stats[2] - stats[0]]],
                              fmt="os^dv"[offset % 5], color=f"C{offset % 10}", capsize=3,
                              label=world if row.variant == variants[0] else None)
        axes.set_xticks(range(len(variants)), variants, rotation=20)
        axes.set_title(metric, fontsize=9)
        axes.set_ylabel("median, range over seeds", fontsize=8)
        if len(worlds) > 1:
            axes.legend(fontsize=7, title="training world", title_fontsize=7)
        name = f"figures/{metric.replace('/', '-')}.png"
        (folder / "figures").mkdir(parents=True, exist_ok=True)
        save_figure(figure, folder / name)
        names.append(name)
    return names, None


def write_summary(folder: Path, text_csv: str, text_md: str) -> tuple[Path, Path]:
    """summary.csv and summary.md, atomically."""
    write_text_atomic(folder / "summary.csv", text_csv)
    write_text_atomic(folder / "summary.md", text_md)
    return folder / "summary.csv", folder / "summary.md"

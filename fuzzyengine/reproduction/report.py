"""report.md: the claims table, the protocol, and every experiment's numbers, from results.json.

Everything here is computed from the results document (:mod:`.results`); nothing is typed in.
The claims table sits between :data:`TABLE_START` and :data:`TABLE_END`, names its seeds in
its header and is followed there by the line saying what measured it (numpy, Python, wall
time: :func:`measured_with`), so it can be pasted elsewhere (e.g. a README) as it is.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

TABLE_START = "<!-- reproduction-claims:start -->"
TABLE_END = "<!-- reproduction-claims:end -->"
BAR_WORDS = {"at_most": "≤ {}", "at_least": "≥ {}", "equals": "= {}"}
OVER_WORDS = {"every": "every seed", "median": "median", "any": "any seed"}


def number(value: float | None) -> str:
    """A value in 4 significant digits ('—' if missing)."""
    if value is None:
        return "—"
    return f"{value:.4g}" if abs(value) < 1e6 else f"{value:.3e}"


def spread(values: Sequence[float | None] | None) -> str:
    """'median [min, max]' of per-seed values (one seed: the value)."""
    known = sorted(v for v in values or () if v is not None)
    if not known:
        return "not measured"
    if len(known) == 1:
        return number(known[0])
    middle = len(known) // 2
    median = known[middle] if len(known) % 2 else (known[middle - 1] + known[middle]) / 2
    return f"{number(median)} [{number(known[0])}, {number(known[-1])}]"


def cell(text: str) -> str:
    """``text`` safe inside a Markdown table cell."""
    return text.replace("|", "\\|").replace("\n", " ")


def bar_text(bar: Mapping[str, Any], over: str) -> str:
    """'≤ 2.5 (every seed)', '13–20 (median)'..."""
    kind, value = next(iter(bar.items()))
    shown = f"{number(value[0])}–{number(value[1])}" if kind == "between" else \
        BAR_WORDS[kind].format(number(value))
    return f"{shown} ({OVER_WORDS[over]})"


def measured_with(document: Mapping[str, Any]) -> str:
    """'Measured with numpy 2.1.0 and Python 3.11.7 (Linux x86_64): 502 s ...', from ``run``."""
    run = document["run"]
    return (f"Measured with numpy {run['numpy']} and Python {run['python']} ({run['platform']}): "
            f"{run['wall_seconds']:.0f} s wall time with {run['jobs']} worker"
            f"{'s' if run['jobs'] != 1 else ''} on {run['cpus']} CPU"
            f"{'s' if run['cpus'] != 1 else ''}.")


def claims_table(document: Mapping[str, Any]) -> str:
    """The claims as a Markdown table, then :func:`measured_with`, between the markers."""
    seeds = document["seeds"]
    head = (f"| claim | measured: median [min, max] over {len(seeds)} seed"
            f"{'s' if len(seeds) != 1 else ''} | bar | result |")
    lines = [TABLE_START, head, "| --- | --- | --- | --- |"]
    section = None
    for claim in document["claims"]:
        if claim["section"] and claim["section"] != section:
            section = claim["section"]
            lines.append(f"| **{section}** | | | |")
        result = {True: "met", False: "**not met**", None: "not measured"}[claim["met"]]
        lines.append(f"| {cell(claim['claim'])} | {spread(claim['values'])} | "
                     f"{bar_text(claim['bar'], claim['over'])} | {result} |")
    lines += ["", measured_with(document), TABLE_END]
    return "\n".join(lines)


def experiment_table(groups: Mapping[str, Mapping[str, Sequence[float | None]]]) -> str:
    """One row per (group, metric) with its spread and per-seed values."""
    lines = ["| group | metric | median [min, max] | per seed |", "| --- | --- | --- | --- |"]
    for group, metrics in groups.items():
        for metric, values in metrics.items():
            lines.append(f"| {group} | {metric} | {spread(values)} | "
                         f"{', '.join(number(v) for v in values)} |")
    return "\n".join(lines)


def protocol_lines(document: Mapping[str, Any]) -> list[str]:
    """The variants, seeds, versions and timings."""
    run = document["run"]
    lines = ["## Protocol", "", document["description"].strip() or "(no description)", "",
             f"- spec: `{document['spec']}`{' (quick: its `quick:` budgets)' * document['quick']}",
             f"- seeds: {', '.join(map(str, document['seeds']))}",
             f"- numpy {run['numpy']}, Python {run['python']}, {run['platform']}",
             (f"- wall time: {run['wall_seconds']:.0f} s with {run['jobs']} worker"
              f"{'s' if run['jobs'] != 1 else ''} on {run['cpus']} CPU"
              f"{'s' if run['cpus'] != 1 else ''} (training {run['training_cpu_seconds']:.0f} "
              f"CPU-s in all; load average {run['load_average']} at the start)"), "",
             "| variant | ruleset | behaviours | step budget | trials per start | what it is |",
             "| --- | --- | --- | --- | --- | --- |"]
    for name, v in document["variants"].items():
        lines.append(f"| {name} | `{v['ruleset']}` | {', '.join(v['behaviours']) or 'all'} | "
                     f"{v['steps'] or 'as declared'} | {v['trials'] or 'as declared'} | "
                     f"{v['description']} |")
    return lines


def report_markdown(document: Mapping[str, Any], figures: Sequence[str],
                    skipped: str | None) -> str:
    """The whole report."""
    lines = [f"# Reproduction: {document['name']}", "",
             ("Generated by `fuzzyengine reproduce` from results.json; every number below is "
              "measured, every verdict computed from the bars declared in the spec."), "",
             "## Claims", "", claims_table(document), "", *protocol_lines(document), ""]
    if skipped:
        lines += [f"Figures skipped ({', '.join(figures)}): {skipped}", ""]
    for name, experiment in document["experiments"].items():
        lines += [f"## {experiment['title']} (`{name}`, {experiment['kind']})", ""]
        if name in figures and not skipped:
            lines += [f"![{experiment['title']}]({name}.png)", ""]
        lines += [experiment_table(experiment["groups"]), ""]
    return "\n".join(lines)

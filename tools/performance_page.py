"""Render docs/performance.md's tables from the benchmarks' committed measurements.

The figures come from the benchmarks' ``--json`` output, kept in ``docs/performance/``:

    python benchmarks/bench_small_systems.py --json docs/performance/small_systems.json
    python benchmarks/bench_learning_loop.py --json docs/performance/learning_loop.json
    python benchmarks/bench_inference.py --json docs/performance/inference.json
    python benchmarks/bench_growth.py --json docs/performance/growth.json
    python benchmarks/bench_startup.py --json docs/performance/startup.json
    python benchmarks/bench_scaling.py --json docs/performance/scaling.json
    python benchmarks/bench_sweep_scaling.py --json docs/performance/sweep_scaling.json
    python benchmarks/bench_export_c.py --json docs/performance/export_c.json
    python benchmarks/bench_csv_batch.py --json docs/performance/csv_batch.json
    python tools/performance_page.py render            # rewrite the page's tables
    python tools/performance_page.py render --check    # 1 if the page is out of date
    python tools/performance_page.py plot              # redraw docs/images/performance_growth.png

Each table sits between ``<!-- perf:NAME -->`` and ``<!-- /perf:NAME -->`` in the page, with a
line saying what it was measured on and by which command; the prose around them quotes no
figure, so a new measurement never leaves it stale.  The growth picture is drawn from
growth.json with matplotlib (the ``plot`` extra) at a fixed size, without the version stamp,
so that one matplotlib version draws the same bytes from the same figures.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))
from page_blocks import render_blocks  # the tools folder, as a script sees it

ROOT = Path(__file__).resolve().parent.parent
PAGE = ROOT / "docs" / "performance.md"
DATA = ROOT / "docs" / "performance"
PICTURE = ROOT / "docs" / "images" / "performance_growth.png"
PICTURE_SIZE, PICTURE_DPI = (12.0, 4.0), 100  # inches, dots per inch: 1200 x 400 pixels
SINGLE, BATCHES = ("dict", "row"), ("10k", "100k")
PEER_LABEL = "pyfuzzylite (dotted)"
# Not measured here: the native C++ fuzzylite 7.0 on the 243-rule avoidance system, as issue 2
# (the paper-era benchmark) quotes it.
QUOTED = {"system": "avoidance", "engine": "fuzzylite C++ 7.0", "single_us": 48.0}


def ratio(entry: dict[str, float], key: str, ours: str = "ours") -> float:
    """Pyfuzzylite's cost over ours (> 1: we are faster), by the numpy backend (``ours``) or
    numba's (``"numba"``): times for single calls, rates for batches."""
    mine, theirs = entry[ours], entry["pyfuzzylite"]
    return theirs / mine if key in SINGLE else mine / theirs


def measured_on(data: dict[str, Any], peers: tuple[str, ...] = ("pyfuzzylite",)) -> str:
    """The line under a table: machine, versions (numpy's and the ``peers``' it ran beside),
    date and command."""
    env = data["environment"]
    versions = ", ".join(f"{name} {env[name]}" for name in ("numpy", *peers) if name in env)
    return (f"Measured {env['date']} at commit {env['commit']} on {env['cpu']} ({env['cores']} "
            f"cores), Python {env['python']}, {versions}, by `{data['command']}`.\n")


def small_systems(data: dict[str, Any]) -> str:
    """One row per system (times in µs, rates in rows/s, ratios; the numba backend's ratio
    beside the numpy one's where it was measured), then the medians."""
    backends = ("ours", "numba") if "numba" in data["systems"][0]["dict"] else ("ours",)
    extra = " numba × |" if len(backends) > 1 else ""
    lines = [f"| system | dict µs | pyfuzzylite µs | × |{extra} row µs | × |{extra} 10k rows/s | "
             f"pyfuzzylite | × |{extra} 100k rows/s | pyfuzzylite | × |{extra}",
             "|---" * (12 + 4 * (len(backends) - 1)) + "|"]
    for s in data["systems"]:
        cells = [s["system"]]
        for key in ("dict", "row", "10k", "100k"):
            ours, theirs = s[key]["ours"], s[key]["pyfuzzylite"]
            if key in SINGLE:
                cells += [f"{ours * 1e6:,.1f}"] + ([f"{theirs * 1e6:,.1f}"] if key == "dict" else [])
            else:
                cells += [f"{ours:,.0f}", f"{theirs:,.0f}"]
            cells += [f"{ratio(s[key], key, b):,.1f}" for b in backends]
        lines.append("| " + " | ".join(cells) + " |")
    lines += ["", "| call | backend | median × | slowest × | systems slower than pyfuzzylite |",
              "|---|---|---|---|---|"]
    for key in ("dict", "row", "10k", "100k"):
        for b in backends:
            ratios = [ratio(s[key], key, b) for s in data["systems"]]
            slower = sum(r < 1 for r in ratios)
            lines.append(f"| {key} | {'numpy' if b == 'ours' else b} | "
                         f"{statistics.median(ratios):.1f} | {min(ratios):.2f} | "
                         f"{slower} of {len(ratios)} |")
    return "\n".join(lines) + "\n\n" + measured_on(data)


def learning_loop(data: dict[str, Any]) -> str:
    """One row per case, CPU µs per agent-step and its target, then the batched ratio."""
    lines = ["| case | µs per agent-step | target |", "|---|---|---|"]
    figures = {c["case"]: c["us"] for c in data["cases"]}
    for c in data["cases"]:
        target = f"≤ {c['target']:.0f}" if c["target"] is not None else ""
        lines.append(f"| {c['case']} | {c['us']:,.1f} | {target} |")
    batched = figures["cart-pole, 10 agents batched"] / figures["hand-written cart-pole, 10 agents"]
    lines.append(f"\nTen batched cart-poles cost {batched:.2f}× the hand-written loop "
                 "(target ≤ 1.5×).")
    return "\n".join(lines) + "\n\n" + measured_on(data)


def inference(data: dict[str, Any]) -> str:
    """Per system, one row per engine (and the quoted C++ figure), then the dense and scaling
    cases beside their targets."""
    lines = ["| system | engine | single µs | × | batched rows/s | × |", "|---" * 6 + "|"]
    for s in data["systems"]:
        label = f"{s['system']} ({s['rules']:,} rules, {s['fired']:.1f} fire per row)"
        for row in s["engines"]:
            name = row["engine"] + ("" if row["batch_api"] else " †")
            lines.append(f"| {label} | {name} | {row['single'] * 1e6:,.1f} | {row['single_x']:,.1f} | "
                         f"{rate(row['batched'])} | {row['batched_x']:,.1f} |")
            label = ""
        if s["system"] == QUOTED["system"]:
            lines.append(f"| | {QUOTED['engine']} ‡ | {QUOTED['single_us']:.0f} (quoted) | — | — | — |")
    lines += ["", "† No batch API: the batched rate is a loop of single calls.",
              f"‡ Quoted, not measured here: the figure issue 2 gives for the native C++ fuzzylite "
              f"on the {QUOTED['system']} system in the paper-era benchmark; no ratio, since it "
              "was not run beside the others.", "",
              "| case | rules | fire per row | compile s | single µs | batched rows/s | target |",
              "|---" * 7 + "|"]
    for c in data["cases"]:
        compiled = f"{c['compile']:.2f}" if c["compile"] is not None else ""
        lines.append(f"| {c['case']} | {c['rules']:,} | {c['fired']:.1f} | {compiled} | "
                     f"{c['single'] * 1e6:,.1f} | {rate(c['batched'])} | {target(c['target'])} |")
    return "\n".join(lines) + "\n\n" + measured_on(data, ("pyfuzzylite", "simpful", "scikit-fuzzy"))


def rate(value: float) -> str:
    """Rows per second in whole rows, or two significant figures below ten (a peer's loop of
    single calls on a large system does less than one a second)."""
    return f"{value:,.0f}" if value >= 10 else f"{value:.2g}"


def target(goal: dict[str, float]) -> str:
    """A case's targets as the issue states them."""
    parts = {"compile": lambda v: f"compile < {v:g} s", "single": lambda v: f"single ≤ {v * 1e6:g} µs",
             "batched": lambda v: f"batched ≥ {v:,.0f} rows/s"}
    return ", ".join(parts[key](value) for key, value in goal.items())


def growth(data: dict[str, Any]) -> str:
    """The grid of rule bases, then rows/s by batch size, beside pyfuzzylite where it ran."""
    lines = ["| inputs | terms | rules | fire per row | compile ms | single µs | batched rows/s "
             "| pyfuzzylite rows/s | × |", "|---" * 9 + "|"]
    for p in data["grid"]:
        theirs = p["pyfuzzylite"]
        peer = f"{rate(theirs['batched'])} | {theirs['batched_x']:,.1f}" if theirs else " | "
        lines.append(f"| {p['inputs']} | {p['terms']} | {p['rules']:,} | {p['fired']:.1f} | "
                     f"{p['compile'] * 1e3:,.1f} | {p['single'] * 1e6:,.1f} | {rate(p['batched'])} | "
                     f"{peer} |")
    batches = data["batch_sizes"]
    header = " | ".join(f"{b['system']} rows/s | pyfuzzylite | ×" for b in batches)
    lines += ["", f"| rows per call | {header} |", "|---" * (1 + 3 * len(batches)) + "|"]
    for k, size in enumerate(batches[0]["sizes"]):
        cells = [f"{size['rows']:,}"]
        for b in batches:
            s = b["sizes"][k]
            cells += [rate(s["fuzzyengine"])] + ([rate(s["pyfuzzylite"]), f"{s['batched_x']:,.1f}"]
                                                 if s["pyfuzzylite"] else ["", ""])
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n\n" + measured_on(data)


def startup(data: dict[str, Any]) -> str:
    """One row per command: median wall and CPU seconds, and the target."""
    lines = ["| command | wall s | CPU s | target (wall, quiet machine) |", "|---|---|---|---|"]
    for c in data["commands"]:
        goal = f"≤ {c['target']:g} s" if c["target"] is not None else ""
        lines.append(f"| `{c['command']}` | {c['wall']:.2f} | {c['cpu']:.2f} | {goal} |")
    return ("\n".join(lines) + f"\n\nLoad average {data['load_average']:.1f} when measured.\n\n"
            + measured_on(data))


def scaling(data: dict[str, Any]) -> str:
    """One row per configuration: the whole process's wall seconds and rows per second."""
    lines = ["| where the chunks ran | wall s | rows/s | × this process |", "|---|---|---|---|"]
    here = data["configurations"][0]["seconds"]
    for c in data["configurations"]:
        lines.append(f"| {c['configuration']} | {c['seconds']:.1f} | {c['rows_per_second']:,.0f} | "
                     f"{here / c['seconds']:.2f} |")
    return (f"{data['rows']:,} rows, median of {data['runs']} runs; load average "
            f"{data['load_average']:.1f} when measured.\n\n" + "\n".join(lines) + "\n\n"
            + measured_on(data))


def sweep_scaling(data: dict[str, Any]) -> str:
    """One row per configuration: the whole sweep's wall seconds and its speed-up."""
    lines = ["| where the tasks ran | wall s | × this process |", "|---|---|---|"]
    lines += [f"| {c['configuration']} | {c['seconds']:.1f} | {c['speedup']:.2f} |"
              for c in data["configurations"]]
    return (f"`{data['spec']}`: {data['tasks']} tasks, median of {data['runs']} run(s); load "
            f"average {data['load_average']:.1f} before, {data['load_average_after']:.1f} after."
            "\n\n" + "\n".join(lines) + "\n\n" + measured_on(data))


def export_c(data: dict[str, Any]) -> str:
    """One row per path: CPU microseconds per evaluation, and fuzzylite C++'s over it."""
    cpp = data["fuzzylite_cpp_us"]
    lines = ["| path | µs per evaluation | × fuzzylite C++ |", "|---|---|---|"]
    lines += [f"| {p['path']} | {p['microseconds']:.3f} | {cpp / p['microseconds']:.1f} |"
              for p in data["paths"]]
    lines.append(f"| fuzzylite C++ (issue 16's figure, not measured here) | {cpp:.0f} | 1.0 |")
    return (f"{data['rows']:,} uniform inputs, median of {data['runs']} runs, CPU time; target "
            f"≤ {data['target_us']:g} µs per evaluation; load average {data['load_average']:.1f}."
            "\n\n" + "\n".join(lines) + "\n\n" + measured_on(data))


def csv_batch(data: dict[str, Any]) -> str:
    """One row per size, file kind, reader of the numbers and backend: the whole process's
    seconds and rows per second, and pyfuzzylite's in-process seconds on the same rows with its
    time over ours."""
    lines = ["| rows | file | numbers by | backend | fuzzyengine infer --batch, s | rows/s | "
             "pyfuzzylite in-process, s | × pyfuzzylite |", "|---|---|---|---|---|---|---|---|"]
    for r in data["results"]:
        theirs = r["pyfuzzylite_seconds"]
        lines.append(f"| {r['rows']:,} | {r['file']} | {r['numbers']} | {r['backend']} | "
                     f"{r['seconds']:.2f} | "
                     f"{r['rows_per_second']:,.0f} | "
                     + (f"{theirs:.2f} | {theirs / r['seconds']:.1f} |" if theirs else "| |"))
    return (f"Medians of {data['runs']} runs; load average {data['load_average']:.1f}.\n\n"
            + "\n".join(lines) + "\n\n" + measured_on(data, ("pyfuzzylite", "pyarrow", "numba")))


TABLES = {"small_systems": small_systems, "learning_loop": learning_loop, "inference": inference,
          "growth": growth, "startup": startup, "scaling": scaling,
          "sweep_scaling": sweep_scaling, "export_c": export_c, "csv_batch": csv_batch}


def load(name: str) -> dict[str, Any]:
    """The committed measurement ``docs/performance/NAME.json``."""
    data: dict[str, Any] = json.loads((DATA / f"{name}.json").read_text(encoding="utf-8"))
    return data


def render(check: bool) -> int:
    """Rewrite (or, ``check``, compare) the page's tables; 1 if a check fails."""
    tables = {name: table(load(name)) for name, table in TABLES.items()}
    return render_blocks(PAGE, tables, "perf", "python tools/performance_page.py render", check)


def plot(data: dict[str, Any], path: Path) -> Path:
    """Draw growth.json's figures as ``path`` (PNG): cost per row by rules, single calls by
    inputs, rows/s by batch size, with pyfuzzylite where it ran."""
    from matplotlib import style

    from fuzzyengine.plots.style import new_figure

    with style.context("default"):  # not the caller's matplotlibrc: the same picture anywhere
        figure = new_figure(*PICTURE_SIZE)
        by_rules, by_inputs, by_batch = figure.subplots(1, 3)
        grid = data["grid"]
        for k, inputs in enumerate(sorted({p["inputs"] for p in grid})):
            points = [p for p in grid if p["inputs"] == inputs]
            by_rules.plot([p["rules"] for p in points], [1e6 / p["batched"] for p in points], "o-",
                          color=f"C{k}", label=f"{inputs} inputs")
            peer = [p for p in points if p["pyfuzzylite"]]
            by_rules.plot([p["rules"] for p in peer], [1e6 / p["pyfuzzylite"]["batched"] for p in peer],
                          "x:", color=f"C{k}", label=PEER_LABEL if k == 0 else None)
        for k, terms in enumerate(sorted({p["terms"] for p in grid})):
            points = [p for p in grid if p["terms"] == terms]
            by_inputs.plot([p["inputs"] for p in points], [p["single"] * 1e6 for p in points], "o-",
                           color=f"C{k}", label=f"{terms} terms")
        for k, b in enumerate(data["batch_sizes"]):
            sizes = b["sizes"]
            by_batch.plot([s["rows"] for s in sizes], [s["fuzzyengine"] for s in sizes], "o-",
                          color=f"C{k}", label=f"{b['system']} ({b['rules']:,} rules)")
            peer = [s for s in sizes if s["pyfuzzylite"]]
            by_batch.plot([s["rows"] for s in peer], [s["pyfuzzylite"] for s in peer], "x:",
                          color=f"C{k}", label=PEER_LABEL if k == 0 else None)
        for axes, title, xlabel, ylabel, corner, columns in (
                (by_rules, f"Batches of {data['batch']:,}: cost per row", "rules (full grid)",
                 "µs per row", "upper right", 2),
                (by_inputs, "One call: cost by inputs", "inputs", "µs per call", "lower right", 1),
                (by_batch, "Throughput by batch size", "rows per call", "rows/s", "lower right", 1)):
            axes.set(title=title, xlabel=xlabel, ylabel=ylabel)
            axes.grid(True, which="major", alpha=0.3)
            axes.legend(loc=corner, ncols=columns, fontsize="small")
        for axes in (by_rules, by_batch):
            axes.set(xscale="log", yscale="log")
        by_rules.set_ylim(top=by_rules.get_ylim()[1] * 20)  # room for the legend above the lines
        by_inputs.set_ylim(bottom=0)
        by_inputs.set_xticks(sorted({p["inputs"] for p in grid}))
        figure.savefig(path, dpi=PICTURE_DPI, format="png", metadata={"Software": None})
    return path


def main() -> int:
    """Parse the command line and do it."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    commands = parser.add_subparsers(dest="command", required=True)
    page = commands.add_parser("render", help="write docs/performance.md's tables")
    page.add_argument("--check", action="store_true")
    picture = commands.add_parser("plot", help="draw the growth picture from growth.json")
    picture.add_argument("--output", type=Path, default=PICTURE)
    args = parser.parse_args()
    if args.command == "plot":
        plot(load("growth"), args.output)
        return 0
    return render(args.check)


if __name__ == "__main__":
    sys.exit(main())

"""Reading what runs wrote, for figures: trajectory files and training folders (no matplotlib).

- :func:`read_trajectory`: a file written by ``fuzzyengine run --trajectory`` (the document of
  :func:`fuzzyengine.runs.episodes.trajectory_document`), checked episode by episode;
- :func:`trained_behaviours`, :func:`curve_counts`, :func:`trial_steps`: a folder written by
  ``fuzzyengine train`` (:mod:`fuzzyengine.training.train`: ``metrics.csv`` and
  ``curve-BEHAVIOUR-W.csv``), one series per (folder, agent), e.g. one per seed.

Problems in a file are diagnostics: E620 a trajectory file that is not JSON, E621 not a
trajectory document, E622 a malformed episode; E530 a training CSV without the expected
columns, E531 a value that is not a whole number.  A folder that is not a training run is
FileNotFoundError; asking for a behaviour or window the runs do not have is InputError.
"""

from __future__ import annotations

import csv
import json
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..config.validation import CONFIG_SUFFIXES
from ..errors import ConfigError, Diagnostic, InputError, Location, found_value
from ..runs.episodes import TRAJECTORY_FORMAT
from ..training.resumable import METRICS

Counts = NDArray[np.int64]
CURVE_COLUMNS = ("agent", "window", "first_step", "last_step", "failures")
METRIC_COLUMNS = ("behaviour", "agent", "start", "steps")


def _fail(file: str | Path, code: str, message: str, line: int = 1, column: int = 1) -> ConfigError:
    return ConfigError([Diagnostic(Location(str(file), line, column), code, message)])


def read_trajectory(path: str | Path) -> dict[str, Any]:
    """The trajectory document in ``path``, every episode checked (module docstring)."""
    text = Path(path).read_text(encoding="utf-8")
    try:
        document = json.loads(text)
    except json.JSONDecodeError as exc:
        raise _fail(path, "E620", f"a trajectory file must be JSON; {exc.msg}", exc.lineno,
                    exc.colno) from None
    if not isinstance(document, dict) or document.get("format") != TRAJECTORY_FORMAT:
        found = document.get("format") if isinstance(document, dict) else type(document).__name__
        raise _fail(path, "E621", f"'format' must be '{TRAJECTORY_FORMAT}' (a file written by "
                                  f"fuzzyengine run --trajectory); found {found!r}")
    if document.get("version") != 1:
        raise _fail(path, "E621", f"'version' must be 1; found {document.get('version')!r}")
    world = document.get("world")
    if world is not None and not (isinstance(world, str) and world.endswith(CONFIG_SUFFIXES)):
        raise _fail(path, "E621", "'world' must name a world file (.yaml or .yml); found "
                                  f"{found_value(world)}")
    declared = document.get("declared_behaviours", [])
    if not isinstance(declared, list) or not all(isinstance(name, str) for name in declared):
        raise _fail(path, "E621", "'declared_behaviours' must be a list of behaviour names; "
                                  f"found {found_value(declared)}")
    episodes = document.get("episodes")
    if not isinstance(episodes, list) or not episodes:
        raise _fail(path, "E622", "'episodes' must be a non-empty list; found "
                                  f"{_kind(episodes)}")
    problems = [f"'episodes[{i}].{p}" for i, e in enumerate(episodes) for p in _episode(e)]
    if problems:
        raise ConfigError([Diagnostic(Location(str(path), 1, 1), "E622", p) for p in problems])
    return document


def _kind(value: Any) -> str:
    return "nothing" if value is None else f"a {type(value).__name__}"


def _episode(episode: Any) -> list[str]:
    """What is wrong with one episode (messages after the episode's path)."""
    if not isinstance(episode, dict):
        return [f"' must be a mapping; found {_kind(episode)}"]
    poses = episode.get("poses")
    if not isinstance(poses, list) or not poses or not all(
            isinstance(p, list) and len(p) in (2, 3) and all(_finite(v) for v in p)
            for p in poses):
        return ["poses' must be a non-empty list of [x, y] or [x, y, heading] finite numbers"]
    active, collisions = episode.get("active", []), episode.get("collisions", [])
    problems = []
    if not isinstance(active, list) or not all(isinstance(a, str) for a in active) or \
            len(active) not in (0, len(poses) - 1):
        problems.append(f"active' must be one behaviour name per step ({len(poses) - 1})")
    if not isinstance(collisions, list) or not all(
            isinstance(c, int) and 0 <= c < len(poses) for c in collisions):
        problems.append(f"collisions' must be pose indices in [0, {len(poses) - 1}]")
    return problems


def _finite(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)


def _rows(path: Path, required: Sequence[str]) -> list[tuple[int, dict[str, str]]]:
    """The CSV's rows with their line numbers; E530 unless it has the ``required`` columns."""
    with path.open(encoding="utf-8", newline="") as handle:
        reader = csv.DictReader(handle)
        missing = [c for c in required if c not in (reader.fieldnames or ())]
        if missing:
            raise _fail(path, "E530", f"a training CSV with columns {', '.join(required)} was "
                                      f"expected; {', '.join(missing)} missing")
        return [(reader.line_num, row) for row in reader]


def _whole(path: Path, line: int, row: Mapping[str, str], column: str) -> int:
    text = row[column] or ""
    try:
        return int(text)
    except ValueError:
        header = list(row)
        raise _fail(path, "E531", f"'{column}' must be a whole number; found {text!r}", line,
                    header.index(column) + 1) from None


def _metrics(run_dir: Path) -> Path:
    path = run_dir / METRICS
    if not run_dir.is_dir() or not path.is_file():
        raise FileNotFoundError(f"no training run at '{run_dir}' (expected a folder written by "
                                f"fuzzyengine train, with {METRICS})")
    return path


def curve_windows(run_dir: Path, behaviour: str) -> list[int]:
    """The windows of the curve files ``run_dir`` has for ``behaviour``, smallest first."""
    prefix = f"curve-{behaviour}-"
    return sorted(int(p.stem[len(prefix):]) for p in run_dir.glob(f"{prefix}*.csv")
                  if p.stem[len(prefix):].isdigit())


def trained_behaviours(run_dirs: Sequence[str | Path]) -> dict[str, str]:
    """Each behaviour trained in any of ``run_dirs``, in order of first appearance, and its
    figure: ``curve`` (it has curve files), else ``trials`` (steps per trial: to the goal from
    each start of an episodic protocol, or until each trial ended, e.g. the cart-pole's)."""
    found: dict[str, str] = {}
    for run_dir in map(Path, run_dirs):
        rows = [row for _, row in _rows(_metrics(run_dir), METRIC_COLUMNS)]
        curves = {name: bool(curve_windows(run_dir, name))  # one glob per behaviour, not row
                  for name in {row["behaviour"] for row in rows}}
        for row in rows:
            name = row["behaviour"]
            if curves[name]:
                found[name] = "curve"
            found.setdefault(name, "trials")
    return found


def curve_counts(run_dirs: Sequence[str | Path], behaviour: str, window: int | None = None
                 ) -> tuple[int, Counts, list[str]]:
    """The window (``window``, or the smallest the runs share) and the failures per full
    window (series x windows), one series per folder and agent, cut to the windows all series
    have; and notes on what was cut."""
    dirs = [Path(d) for d in run_dirs]
    for run_dir in dirs:
        _metrics(run_dir)
    shared = set.intersection(*(set(curve_windows(d, behaviour)) for d in dirs))
    if window is None and shared:
        window = min(shared)
    if window is None or window not in shared:
        offered = ", ".join(map(str, sorted(shared))) or "none"
        size = f" in windows of {window} steps" if window is not None else ""
        raise InputError(f"the runs have no learning curve of '{behaviour}'{size}; they share "
                         f"windows: {offered}")
    series: list[list[int]] = []
    notes: list[str] = []
    longest = 0
    for run_dir in dirs:
        path = run_dir / f"curve-{behaviour}-{window}.csv"
        by_agent: dict[int, list[int]] = {}
        for line, row in _rows(path, CURVE_COLUMNS):
            first, last = (_whole(path, line, row, c) for c in ("first_step", "last_step"))
            longest = max(longest, last)
            if last - first + 1 == window:
                by_agent.setdefault(_whole(path, line, row, "agent"), []).append(
                    _whole(path, line, row, "failures"))
            else:
                notes.append(f"{path}:{line}: left out a partial window of {last - first + 1} "
                             "steps")
        if not by_agent:
            notes.append(f"{run_dir}: left out, it has no full window of {window} steps")
        series += list(by_agent.values())
    if not series:
        raise InputError(f"the curve files of '{behaviour}' have no full window of {window} "
                         f"steps (the longest run has {longest} steps); train longer or choose "
                         "a smaller --window")
    return window, _common(series, "windows", notes), notes


def _common(series: list[list[int]], what: str, notes: list[str]) -> Counts:
    """The series as one array, each cut to the shortest (noted)."""
    shortest = min(len(s) for s in series)
    if any(len(s) > shortest for s in series):
        notes.append(f"every series cut to as many {what} as the shortest has: {shortest}")
    return np.array([s[:shortest] for s in series], dtype=np.int64)


def trial_steps(run_dirs: Sequence[str | Path], behaviour: str
                ) -> tuple[dict[str, Counts], list[str]]:
    """Steps of each trial of ``behaviour``, per start: start -> (series x trials), one series
    per folder and agent, in the order of metrics.csv (trial order); trials without a start
    (a continuing protocol's, a plant's) under ``""``; and notes on what was cut."""
    per_start: dict[str, dict[tuple[int, int], list[int]]] = {}
    for number, run_dir in enumerate(map(Path, run_dirs)):
        path = _metrics(run_dir)
        for line, row in _rows(path, METRIC_COLUMNS):
            if row["behaviour"] == behaviour:
                key = (number, _whole(path, line, row, "agent"))
                per_start.setdefault(row["start"], {}).setdefault(key, []).append(
                    _whole(path, line, row, "steps"))
    if not per_start:
        raise InputError(f"the runs have no trials of '{behaviour}' in {METRICS}")
    notes: list[str] = []
    steps = {start: _common(list(runs.values()), f"trials from {start}" if start else "trials",
                            notes)
             for start, runs in per_start.items()}
    return steps, notes

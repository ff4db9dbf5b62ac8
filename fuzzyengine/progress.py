"""Progress of a long task (training, a reproduction): a bar on a terminal, lines in a log.

:class:`Progress` shows how far a task is, as an absolute position out of a total (or of no
known total), with fields such as ``failures=3`` after it.  On a terminal (``stream.isatty()``)
it is a tqdm bar with the rate and the time left; elsewhere (a CI log, a file, a pipe) a plain
line every :data:`LINE_SECONDS` and one at the end, e.g.::

    train avoidance: 12,000/100,000 steps (12%), 1,850 steps/s, ETA 48 s, failures=31

``quiet`` shows nothing.  The rate is measured from the first update, so a task resumed half
way does not claim the resumed half as speed.  It writes to ``stream`` (default: stderr) only:
the command line is the only layer that creates one.
"""

from __future__ import annotations

import sys
import time
from types import TracebackType
from typing import Any, TextIO, final

LINE_SECONDS = 3.0
"""Seconds between two plain lines (not on a terminal)."""
clock = time.monotonic
"""The clock of rates and line intervals (tests replace it)."""


@final
class Progress:
    """The progress of one task (module docstring); a context manager that closes itself.

    ``description`` starts every line (e.g. ``train avoidance``); ``total`` is the position
    at the end, in ``unit`` (e.g. ``steps``), or None if unknown.
    """

    def __init__(self, description: str, total: float | None, unit: str, *,
                 quiet: bool = False, stream: TextIO | None = None) -> None:
        self.description, self.total, self.unit, self.quiet = description, total, unit, quiet
        self.stream = stream if stream is not None else sys.stderr
        self.terminal = not quiet and _isatty(self.stream)
        self.done = 0.0
        self.fields: dict[str, Any] = {}
        self.first: tuple[float, float] | None = None
        """(time, position) of the first update: where the rate is measured from."""
        self.printed = 0.0
        self.unprinted = False
        """Whether an update came after the last plain line (close then prints one)."""
        self.bar: Any = None
        """The tqdm bar (on a terminal, from the first update)."""
        self.closed = False

    def update(self, done: float, **fields: Any) -> None:
        """Move to position ``done`` (absolute, not an increment), showing ``fields``."""
        now = clock()
        self.done, self.fields = done, fields
        if self.first is None:
            self.first, self.printed = (now, done), now
        if self.quiet:
            return
        if self.terminal:
            bar = self._bar(done)
            bar.set_postfix(fields, refresh=False)
            bar.update(done - bar.n)
        elif now - self.printed >= LINE_SECONDS:
            self._line(now)
        else:
            self.unprinted = True

    def close(self) -> None:
        """End the task: close the bar, or print the last line if the last update has not
        been shown (once; never when quiet)."""
        if self.closed:
            return
        self.closed = True
        if self.bar is not None:
            self.bar.close()
        elif not self.quiet and not self.terminal and self.unprinted:
            self._line(clock())

    def __enter__(self) -> Progress:
        return self

    def __exit__(self, kind: type[BaseException] | None, error: BaseException | None,
                 trace: TracebackType | None) -> None:
        self.close()

    def _bar(self, done: float) -> Any:
        """The tqdm bar, made at the first update so that it starts at ``done``."""
        if self.bar is None:
            from tqdm import tqdm  # only on a terminal: logs, pipes and --quiet never load it

            self.bar = tqdm(total=self.total, initial=done, desc=self.description,
                            unit=f" {self.unit}", file=self.stream, dynamic_ncols=True,
                            leave=True)
        return self.bar

    def _line(self, now: float) -> None:
        """Print the plain progress line (module docstring)."""
        print(self.line(now), file=self.stream, flush=True)
        self.printed, self.unprinted = now, False

    def line(self, now: float) -> str:
        """The plain progress line at time ``now`` (a :data:`clock` reading)."""
        since, start = self.first if self.first is not None else (now, self.done)
        rate = (self.done - start) / (now - since) if now > since else None
        parts = [f"{_number(self.done)} {self.unit}" if self.total is None else
                 f"{_number(self.done)}/{_number(self.total)} {self.unit}"
                 + (f" ({100 * self.done / self.total:.0f}%)" if self.total > 0 else "")]
        if rate is not None:
            parts.append(f"{rate:,.0f} {self.unit}/s" if rate >= 1 or rate == 0
                         else f"{rate * 60:,.1f} {self.unit}/min")
            if self.total is not None and rate > 0:
                parts.append(f"ETA {max(self.total - self.done, 0) / rate:.0f} s")
        parts += [f"{name}={_number(value)}" for name, value in self.fields.items()]
        return f"{self.description}: " + ", ".join(parts)


def _isatty(stream: TextIO) -> bool:
    """Whether ``stream`` is a terminal (a stream without ``isatty`` is not)."""
    isatty = getattr(stream, "isatty", None)
    return bool(isatty()) if callable(isatty) else False


def _number(value: Any) -> str:
    """A position or field for a line: whole numbers with thousands separators."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return str(value)
    return f"{value:,.0f}" if float(value).is_integer() else f"{value:,.3g}"

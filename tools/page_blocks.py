"""Tables rendered into a Markdown page between marker comments, or checked against it.

A page keeps each generated table between ``<!-- MARKER:NAME -->`` and ``<!-- /MARKER:NAME -->``;
the prose around the blocks is the author's.  Used by the tools that render measurements into
docs (navigator_suite.py, performance_page.py); their tests call ``render(check=True)``.
"""

from __future__ import annotations

import re
import sys
from collections.abc import Mapping
from pathlib import Path


def render_blocks(page: Path, tables: Mapping[str, str], marker: str, command: str,
                  check: bool) -> int:
    """Rewrite ``page``'s blocks with ``tables`` (or, ``check``, compare them and say which
    ``command`` refreshes the page); 1 if a check fails."""
    text = page.read_text(encoding="utf-8")
    new = text
    for name, table in tables.items():
        pattern = re.compile(rf"(<!-- {marker}:{name} -->\n).*?(<!-- /{marker}:{name} -->)", re.S)
        if not pattern.search(new):
            sys.exit(f"{page}: no <!-- {marker}:{name} --> ... <!-- /{marker}:{name} --> block")
        new = pattern.sub(lambda m, t=table: m.group(1) + t + m.group(2), new)
    if check:
        if new != text:
            print(f"{page} is out of date: run {command}", file=sys.stderr)
            return 1
        return 0
    page.write_text(new, encoding="utf-8")
    return 0

"""The limits on what a user's input may ask for, in one place.

Every stage that refuses an oversized input (a file, a document, a rule base, a table, a batch)
reads its bound here, so the validator never has to import a later stage to know it, and a
reader sees every bound at once.  Each is far beyond any real config and well below what would
exhaust memory or the stack.
"""

from __future__ import annotations

MAX_FILE_BYTES = 16 * 1024 * 1024
"""Refuse larger config files outright: no ruleset or world needs more, and a huge file must
give a clear message rather than exhaust memory."""

MAX_NODES = 100_000
"""Refuse documents of more nodes (scalars, lists, mappings), each alias counted as the size of
what it repeats: aliases let a small file expand exponentially ("billion laughs"), and the
largest shipped config has a few hundred nodes."""

MAX_DEPTH = 64
"""Refuse lists and mappings nested deeper: composing a document recurses once per level."""

MAX_RULES = 100_000
"""The most rules a behaviour may have (each rule of an expanded grid counted); a text with
more statements is refused while it is lexed, a grid with more cells before it is expanded."""

MAX_NESTING = 64
"""The deepest a premise may nest ``not`` and parentheses (an atom is depth 1); also the
deepest an expression (:mod:`fuzzyengine.expressions.expression`) may nest.  Every later stage walks
premises recursively, so deeper ones are refused at the parser."""

MAX_MAGNITUDE = 1e150
"""The largest magnitude of a finite number in a ruleset's universes, parameters,
coefficients and per-rule set widths: the product of two such numbers (a coefficient times an
input) and sums of many (a centroid's moments) stay finite, so no step of inference
overflows."""

MAX_POINTS = 1_000_000
"""The most points a grid method may sample (the semantic pass refuses more)."""

MAX_TABLE_ENTRIES = 25_000_000
"""The most entries ``rules x grid points`` (summed over a behaviour's grid outputs) the
compiled set tables may hold, about 200 MB each (the semantic pass refuses more)."""

MAX_BATCH_LINE_CHARS = 1 << 20
"""The longest line of a ``--batch`` file: batches stream in chunks of rows, so a line is
the only thing read whole (a file of one endless line is refused after this many)."""

MAX_FAMILY_WORLDS = 1000
"""The most worlds a world family may generate, summed over its kinds (each is generated,
checked reachable and run: a thousand is hours of episodes, far beyond a generalisation suite)."""

MAX_STARTS_PER_WORLD = 100
"""The most start poses a generated world may have (each gets its own shortest path)."""

MAX_FAMILY_RETRIES = 100
"""The most times a family may ask for one world to be generated again before it gives up."""

MAX_CLUTTER_DISCS = 500
"""The most discs a clutter world may hold (each placed by rejection against the others)."""

MAX_GRID_CELLS = 400_000
"""The most cells of the occupancy grid of the shortest-path search (cell side <= R / 2 over
the bounds): a pure-Python Dijkstra over that many cells takes a few seconds."""

MAX_SURFACE_POINTS = 1001
"""The most grid points per axis of ``plot surface`` (1001^2 evaluations; 100,000 asked numpy
for 74.5 GiB)."""

MAX_EPISODES = 10_000
"""The most episodes one ``run --episodes`` steps at once (each keeps its trajectory)."""

MAX_SEEDS = 1000
"""The most seeds one ``train --seeds`` may train in one batch (each a folder held open, and
its agents' state in memory)."""

MAX_NO_FIRE_WORK = 1_000_000_000
"""The most work the search for input regions where no rule can fire may do, counted in
64-bit words of the clause sets it combines (one operation on the sets of 90,000 rules is
1,407 words; a billion is about a second): past it the search stops and says so (W425),
listing the regions found so far.  A grid of 200 x 200 x 2 terms would otherwise search for
13 s, and a rule base over more pieces for minutes; every shipped ruleset needs less than
1/100,000 of it."""

MAX_POLYGON_PAIRS = 10_000_000
"""The most pairs of a polygon's edges with overlapping bounding boxes that its check for
self-intersection may test (about a second); a polygon with more is refused (E612).  Only
such pairs are tested, and an ordinary polygon has a few per edge (a circle of 33,000
vertices: 82,496); a star of 8,000 long spikes has 13.8 million."""

"""docs/performance.md's tables are what tools/performance_page.py renders from the committed
measurements (docs/performance/*.json), and those measurements cover what the page claims."""

from __future__ import annotations

import json
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / "docs" / "performance"


def test_the_page_holds_the_tables_rendered_from_the_measurements(load_tool) -> None:
    assert load_tool("performance_page").render(check=True) == 0


def test_the_small_systems_cover_the_shipped_rulesets_and_fuzzylites_corpus() -> None:
    """Every call of the issue (a dict, one row, 10,000 and 100,000 rows), both engines, on
    the README's tipper, the cart-pole, the navigator's behaviours and 40+ corpus engines."""
    data = json.loads((DATA / "small_systems.json").read_text(encoding="utf-8"))
    names = [s["system"] for s in data["systems"]]
    assert len(names) == len(set(names))
    assert {"examples/tipper/tipping", "cartpole/cartpole/balance"} <= set(names)
    assert any(n.startswith("navigator/") and n.endswith("/avoidance") for n in names)
    assert sum(n.startswith("fl:") for n in names) >= 40
    for s in data["systems"]:
        assert set(s) == {"system", "dict", "row", "10k", "100k"}
        assert all(s[k]["ours"] > 0 and s[k]["pyfuzzylite"] > 0 for k in ("dict", "row", "10k", "100k"))


def test_the_learning_loop_has_every_case_and_its_target() -> None:
    data = json.loads((DATA / "learning_loop.json").read_text(encoding="utf-8"))
    cases = {c["case"]: c["target"] for c in data["cases"]}
    assert cases == {"avoidance, 1 agent": 150.0, "cart-pole, 1 agent": 60.0,
                     "cart-pole, 10 agents batched": None,
                     "hand-written cart-pole, 10 agents": None}

"""docs/navigator.md's tables are what tools/navigator_suite.py renders from the committed
measurement (docs/navigator/results.json), and that measurement covers what the page claims."""

from __future__ import annotations

import json
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def test_the_page_holds_the_tables_rendered_from_the_results(load_tool) -> None:
    assert load_tool("navigator_suite").render(check=True) == 0


def test_the_results_cover_every_kind_of_the_shipped_family_and_200_episodes(load_tool) -> None:
    """Every controller of the tool, seeds 0-4 (issue 13's), the whole family."""
    results = json.loads((ROOT / "docs" / "navigator" / "results.json").read_text())
    from fuzzyengine.world.family import load_family

    family = load_family(ROOT / results["family"])
    kinds = [k.name for k in family.kinds]
    episodes = sum(k.worlds for k in family.kinds) * family.starts_per_world
    assert episodes >= 200
    measured = load_tool("navigator_suite")
    assert [int(seed) for seed in results["seeds"]] == [0, 1, 2, 3, 4]
    assert all(list(entry) == list(measured.CONTROLLERS) for entry in results["seeds"].values())
    assert results["rulesets"] == {name: str(path.relative_to(ROOT))
                                   for name, path in measured.CONTROLLERS.items()}
    for entry in [results["force_field"],
                  *(e for seed in results["seeds"].values() for e in seed.values())]:
        assert list(entry["suite"]) == [*kinds, "all"]
        assert entry["suite"]["all"]["episodes"] == episodes
        assert sum(entry["suite"]["all"][o] for o in measured.OUTCOMES) == episodes


def test_the_page_shows_the_trajectory_figure_the_tool_draws(load_tool) -> None:
    page = (ROOT / "docs" / "navigator.md").read_text(encoding="utf-8")
    figure = load_tool("navigator_suite").FIGURE
    assert f"]({figure.relative_to(ROOT / 'docs').as_posix()})" in page
    assert figure.read_bytes().startswith(b"\x89PNG\r\n\x1a\n")

"""docs/performance.md's tables are what tools/performance_page.py renders from the committed
measurements (docs/performance/*.json), and those measurements cover what the page claims."""

from __future__ import annotations

import json
import math
import struct
from pathlib import Path

import pytest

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
        # the numba backend, beside numpy, on every call of every system (item 7)
        assert all(s[k]["numba"] > 0 for k in ("dict", "row", "10k", "100k"))


def test_the_learning_loop_has_every_case_and_its_target() -> None:
    data = json.loads((DATA / "learning_loop.json").read_text(encoding="utf-8"))
    cases = {c["case"]: c["target"] for c in data["cases"]}
    assert cases == {"avoidance, 1 agent": 150.0, "cart-pole, 1 agent": 60.0,
                     "cart-pole, 10 agents batched": None,
                     "hand-written cart-pole, 10 agents": None}


def ratios_agree(row: dict, ours: dict, rate: str = "batched") -> bool:
    """Whether ``row``'s stored ratios are its figures' over ``ours`` (times per call: theirs
    over ours; rates: ours over theirs)."""
    single = "single_x" not in row or math.isclose(row["single_x"], row["single"] / ours["single"])
    return single and math.isclose(row["batched_x"], ours[rate] / row["batched"])


def test_the_inference_benchmark_has_the_four_engines_on_both_systems() -> None:
    """fuzzyengine, pyfuzzylite, simpful and scikit-fuzzy on the avoidance and goal systems, each
    agreeing with fuzzyengine, each figure positive and each ratio its figures' ratio; the dense
    and scaling cases with their targets."""
    data = json.loads((DATA / "inference.json").read_text(encoding="utf-8"))
    assert {"python", "numpy", "pyfuzzylite", "cpu", "cores", "commit"} <= set(data["environment"])
    assert [s["system"] for s in data["systems"]] == ["avoidance", "goal"]
    for s in data["systems"]:
        engines = s["engines"]
        assert [e["engine"] for e in engines] == ["fuzzyengine", "pyfuzzylite", "simpful", "scikit-fuzzy"]
        assert s["rules"] > 0 and s["fired"] > 0
        for e in engines:
            assert e["agrees"] and e["single"] > 0 and e["batched"] > 0
            assert ratios_agree(e, engines[0])
        assert engines[0]["single_x"] == engines[0]["batched_x"] == 1.0
        assert [e["batch_api"] for e in engines] == [True, True, False, False]
    cases = {c["case"]: c for c in data["cases"]}
    assert set(cases) == {"avoidance, every input in an overlap", "scaling: 6 inputs x 5 terms"}
    for c in cases.values():
        assert c["single"] > 0 and c["batched"] > 0 and c["target"]
    assert cases["scaling: 6 inputs x 5 terms"]["compile"] > 0


def test_the_growth_benchmark_covers_rules_inputs_and_batch_sizes() -> None:
    """Every inputs x terms grid rule base (rules = terms^inputs), batches from one row to
    100,000 of both systems, figures positive, pyfuzzylite's ratios its figures' ratio."""
    data = json.loads((DATA / "growth.json").read_text(encoding="utf-8"))
    grid = data["grid"]
    assert {(p["inputs"], p["terms"]) for p in grid} == {(i, t) for i in range(2, 7) for t in range(3, 6)}
    for p in grid:
        assert p["rules"] == p["terms"] ** p["inputs"]
        assert 0 < p["fired"] <= 2 ** p["inputs"]
        assert p["compile"] > 0 and p["single"] > 0 and p["batched"] > 0
        if p["pyfuzzylite"]:
            assert ratios_agree(p["pyfuzzylite"], p)
    assert any(p["pyfuzzylite"] for p in grid)
    assert [b["system"] for b in data["batch_sizes"]] == ["avoidance", "goal"]
    for b in data["batch_sizes"]:
        assert [s["rows"] for s in b["sizes"]] == [10 ** k for k in range(6)]
        for s in b["sizes"]:
            assert s["fuzzyengine"] > 0
            if s["pyfuzzylite"]:
                assert math.isclose(s["batched_x"], s["fuzzyengine"] / s["pyfuzzylite"])


def png_size(path: Path) -> tuple[int, int]:
    """A PNG's width and height in pixels, from its header."""
    header = path.read_bytes()[:24]
    assert header[:8] == b"\x89PNG\r\n\x1a\n" and header[12:16] == b"IHDR"
    width, height = struct.unpack(">II", header[16:24])
    return width, height


def test_the_growth_picture_is_drawn_the_same_each_time_at_its_size(load_tool, tmp_path: Path) -> None:
    """The committed picture has the drawing's size, and drawing it twice from growth.json gives
    the same bytes (the committed file is not compared: another matplotlib draws other bytes)."""
    pytest.importorskip("matplotlib")
    tool = load_tool("performance_page")
    pixels = tuple(round(inches * tool.PICTURE_DPI) for inches in tool.PICTURE_SIZE)
    assert png_size(tool.PICTURE) == pixels
    first, second = (tool.plot(tool.load("growth"), tmp_path / f"{k}.png") for k in (1, 2))
    assert png_size(first) == pixels
    assert first.read_bytes() == second.read_bytes()


def test_the_startup_figures_cover_the_three_commands_and_their_targets() -> None:
    data = json.loads((DATA / "startup.json").read_text(encoding="utf-8"))
    targets = {c["command"]: c["target"] for c in data["commands"]}
    assert {"fuzzyengine --help": 0.3, "fuzzyengine validate rulesets/examples/tipper.yaml": 0.5,
            "fuzzyengine validate rulesets worlds": 2.0}.items() <= targets.items()
    assert all(c["wall"] > 0 and c["cpu"] > 0 and c["runs"] > 0 for c in data["commands"])
    assert data["load_average"] >= 0


def test_the_csv_figures_cover_the_issues_two_sizes_with_pyfuzzylite_at_the_smaller() -> None:
    """Issue 14 item 3's sizes: 100,000 rows beside pyfuzzylite, 10^6 rows alone, each with
    both backends (item 7: the benchmark shows both) and the numbers read and printed by
    pyarrow and by Python alone; each rate is its rows over its seconds."""
    data = json.loads((DATA / "csv_batch.json").read_text(encoding="utf-8"))
    by_rows = {(r["rows"], r["file"], r["numbers"], r["backend"]): r for r in data["results"]}
    runs = {(rows, "csv", by, backend) for rows in (100_000, 1_000_000)
            for by in ("pyarrow", "python") for backend in ("numpy", "numba")}
    assert runs <= set(by_rows)
    assert all(by_rows[r]["pyfuzzylite_seconds"] > 0 for r in runs if r[0] == 100_000)
    assert all(r["rows_per_second"] == pytest.approx(r["rows"] / r["seconds"])
               for r in data["results"])
    assert data["environment"]["pyfuzzylite"]


def test_the_scaling_figures_cover_this_process_and_one_and_two_workers() -> None:
    data = json.loads((DATA / "scaling.json").read_text(encoding="utf-8"))
    runs = {c["configuration"]: c for c in data["configurations"]}
    assert list(runs) == ["this process", "LocalCluster, 1 worker", "LocalCluster, 2 workers"]
    for c in runs.values():
        assert c["seconds"] > 0 and math.isclose(c["rows_per_second"], data["rows"] / c["seconds"])


def test_the_sweep_figures_cover_one_and_two_workers_each_against_one_process() -> None:
    data = json.loads((DATA / "sweep_scaling.json").read_text(encoding="utf-8"))
    runs = {c["configuration"]: c for c in data["configurations"]}
    assert list(runs) == ["this process", "2 local processes (--jobs 2)",
                          "LocalCluster, 1 worker", "LocalCluster, 2 workers"]
    here = runs["this process"]["seconds"]
    for c in runs.values():  # the speed-up is one process's time over this one's
        assert c["seconds"] > 0 and math.isclose(c["speedup"], here / c["seconds"])
    assert data["tasks"] == 20  # 4 variants x 5 seeds x 1 world, as the spec declares


def test_the_exported_c_figures_are_beside_the_engines() -> None:
    data = json.loads((DATA / "export_c.json").read_text(encoding="utf-8"))
    paths = {p["path"]: p["microseconds"] for p in data["paths"]}
    assert "exported C (cc -O2)" in paths and "Engine.infer, one row (numpy)" in paths
    assert all(us > 0 for us in paths.values())
    assert data["target_us"] == 5.0 and data["fuzzylite_cpp_us"] == 48.0  # issue 16's figures

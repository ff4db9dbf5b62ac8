"""Checkpoints: atomic, pickle-free, bit-for-bit, and a resumed run equals an uninterrupted one."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from fuzzyengine.errors import CheckpointError
from fuzzyengine.learning.checkpoint import fingerprint, load_checkpoint, save_checkpoint
from fuzzyengine.learning.loop import prepare, run
from fuzzyengine.learning.plant import TrainingWorld
from fuzzyengine.learning.session import Session
from fuzzyengine.training.resumable import restore_session, save_session
from fuzzyengine.training.train import train
from fuzzyengine.training.worlds import load_training_world

ROOT = Path(__file__).resolve().parent.parent
RULESET = ROOT / "rulesets" / "cartpole" / "cartpole.yaml"


@pytest.fixture(scope="module")
def world() -> TrainingWorld:
    """The cart-pole with trials cut at 300 steps, so runs are short."""
    return replace(load_training_world(ROOT / "worlds" / "cartpole.yaml"), max_steps=300,
                   stop_at_max_steps=False)


def same_arrays(a: dict[str, np.ndarray], b: dict[str, np.ndarray]) -> bool:
    """Same names, dtypes, shapes and bytes."""
    return a.keys() == b.keys() and all(
        a[k].dtype == b[k].dtype and a[k].shape == b[k].shape and a[k].tobytes() == b[k].tobytes()
        for k in a)


def test_save_and_load_are_bit_for_bit(tmp_path: Path) -> None:
    arrays = {"w": np.array([0.1, -1e-300, np.nan, 1 / 3]), "n": np.arange(3, dtype=np.int64)}
    save_checkpoint(tmp_path / "c.npz", arrays, {"ruleset": "r", "big": 2 ** 127 + 1})
    loaded, metadata = load_checkpoint(tmp_path / "c.npz")
    assert same_arrays(loaded, arrays)
    assert metadata["big"] == 2 ** 127 + 1 and metadata["ruleset"] == "r"
    assert [p.name for p in tmp_path.iterdir()] == ["c.npz"]  # no temporary file left


def test_a_failed_save_keeps_the_old_checkpoint(tmp_path: Path) -> None:
    path = tmp_path / "c.npz"
    save_checkpoint(path, {"w": np.ones(2)}, {})
    with pytest.raises(ValueError, match="must be numeric"):
        save_checkpoint(path, {"w": np.array([object()])}, {})
    assert load_checkpoint(path)[0]["w"].tolist() == [1.0, 1.0]
    assert [p.name for p in tmp_path.iterdir()] == ["c.npz"]


def test_unreadable_checkpoints(tmp_path: Path) -> None:
    (tmp_path / "junk.npz").write_bytes(b"not a zip")
    with pytest.raises(CheckpointError, match="cannot read checkpoint"):
        load_checkpoint(tmp_path / "junk.npz")
    np.savez(tmp_path / "plain.npz", w=np.ones(1))
    with pytest.raises(CheckpointError, match="is not a fuzzyengine checkpoint"):
        load_checkpoint(tmp_path / "plain.npz")


def test_session_round_trip_continues_identically(tmp_path: Path, world: TrainingWorld) -> None:
    context = prepare(RULESET, world, seed=5)
    session = Session.start(context, range(3))
    records = run(context, session, trials=4)
    save_session(tmp_path / "c.npz", context, session, records)
    restored, restored_records = restore_session(tmp_path / "c.npz", context, 3)
    assert restored_records == sorted(records, key=lambda r: (r.agent, r.trial))
    assert same_arrays(restored.arrays(), session.arrays())
    assert restored.metadata() == session.metadata()
    more, more_restored = run(context, session, 7), run(context, restored, 7)
    assert more == more_restored
    assert same_arrays(restored.arrays(), session.arrays())


def test_resumed_training_equals_uninterrupted(tmp_path: Path, world: TrainingWorld) -> None:
    train(RULESET, tmp_path / "a", 3, world=world, trials=4, agents=2)
    resumed = train(RULESET, tmp_path / "a", 3, world=world, trials=9, agents=2)
    train(RULESET, tmp_path / "b", 3, world=world, trials=9, agents=2, checkpoint_every=37)
    assert [r.trial for r in resumed.trained[0].records if r.agent == 0] == list(range(1, 10))
    a, meta_a = load_checkpoint(tmp_path / "a" / "checkpoint-balance.npz")
    b, meta_b = load_checkpoint(tmp_path / "b" / "checkpoint-balance.npz")
    assert same_arrays(a, b) and meta_a == meta_b
    for name in ("metrics.csv", "learned-agent0.yaml", "learned-agent1.yaml"):
        assert (tmp_path / "a" / name).read_text() == (tmp_path / "b" / name).read_text()


def folder_bytes(folder: Path) -> dict[str, bytes]:
    """Every file of ``folder`` by name, as bytes."""
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


def test_seeds_in_one_batch_resume_seed_by_seed_as_their_own_runs(
        tmp_path: Path, world: TrainingWorld) -> None:
    """Seeds trained in one batch keep a checkpoint each: a batch resumes seeds saved at
    different points (seed 3 alone for 4 trials, as if killed between two seeds' saves; seed
    4 not at all) and then extends its budget; every folder ends as its seed's run alone,
    byte for byte (one agent per seed: with several, metrics.jsonl's restored rows come by
    agent, not in the order their trials ended, as in a resumed run of one seed)."""
    train(RULESET, tmp_path / "a" / "seed-3", 3, world=world, trials=4)
    train(RULESET, tmp_path / "a", seeds=[3, 4], world=world, trials=6)
    resumed = train(RULESET, tmp_path / "a", seeds=[3, 4], world=world, trials=9)
    assert [(t.context.seed, t.training.behaviour) for t in resumed.trained] == [
        (3, "balance"), (4, "balance")]
    for seed in (3, 4):
        alone = train(RULESET, tmp_path / f"alone-{seed}", seed, world=world, trials=9,
                      checkpoint_every=37)
        assert folder_bytes(tmp_path / "a" / f"seed-{seed}") == folder_bytes(
            tmp_path / f"alone-{seed}")
        assert resumed.trained[seed - 3].records == alone.trained[0].records
    assert [p.name for p in (tmp_path / "a").iterdir()] == ["seed-3", "seed-4"]


def test_one_seed_or_several_not_both_and_each_once(tmp_path: Path,
                                                    world: TrainingWorld) -> None:
    with pytest.raises(ValueError, match=r"not both; found seed 1 and seeds \[1, 2\]"):
        train(RULESET, tmp_path, 1, seeds=[1, 2], world=world, trials=1)
    with pytest.raises(ValueError, match=r"each seed once, at least one; found \[1, 1\]"):
        train(RULESET, tmp_path, seeds=[1, 1], world=world, trials=1)
    with pytest.raises(ValueError, match="found none"):
        train(RULESET, tmp_path, seeds=[], world=world, trials=1)
    assert not list(tmp_path.iterdir())


def test_a_checkpoint_holds_the_agents_of_one_seed(tmp_path: Path, world: TrainingWorld) -> None:
    contexts = [prepare(RULESET, world, seed=seed) for seed in (2, 7)]
    batch = Session.joined([Session.start(context, [0]) for context in contexts])
    assert batch.seeds.tolist() == [2, 7]
    run(contexts[0], batch, trials=2)
    with pytest.raises(ValueError, match=r"agents of seed 2 only; found seeds \[2, 7\]"):
        save_session(tmp_path / "c.npz", contexts[0], batch, [])
    save_session(tmp_path / "c.npz", contexts[1], batch.of_seed(7), [])
    _, metadata = load_checkpoint(tmp_path / "c.npz")
    assert metadata["seed"] == 7 and metadata["agents"] == [0]


def test_two_runs_with_one_seed_learn_the_same_weights(tmp_path: Path, world: TrainingWorld) -> None:
    one = train(RULESET, tmp_path / "one", 11, world=world, trials=5)
    two = train(RULESET, tmp_path / "two", 11, world=world, trials=5)
    other = train(RULESET, tmp_path / "other", 12, world=world, trials=5)
    assert one.trained[0].session.learner.actor.tobytes() == two.trained[0].session.learner.actor.tobytes()
    assert one.trained[0].session.learner.critic.tobytes() == two.trained[0].session.learner.critic.tobytes()
    assert one.trained[0].session.learner.actor.tobytes() != other.trained[0].session.learner.actor.tobytes()


def test_a_checkpoint_of_another_run_is_refused(tmp_path: Path, world: TrainingWorld) -> None:
    train(RULESET, tmp_path, 3, world=world, trials=2)
    with pytest.raises(CheckpointError, match="seed is 3 in the checkpoint but 4 here"):
        train(RULESET, tmp_path, 4, world=world, trials=2)
    changed = tmp_path / "changed.yaml"
    changed.write_text(RULESET.read_text().replace("alpha: 1000", "alpha: 900"))
    with pytest.raises(CheckpointError, match=r"tables_sha256 is '[0-9a-f]{64}' in the checkpoint "
                                              r"but '[0-9a-f]{64}' here"):
        train(changed, tmp_path, 3, world=world, trials=2)
    with pytest.raises(CheckpointError, match=r"agents is \[0\] in the checkpoint but \[0, 1\]"):
        train(RULESET, tmp_path, 3, world=world, trials=2, agents=2)


def test_fingerprint_ignores_source_locations_but_not_numbers(world: TrainingWorld) -> None:
    context = prepare(RULESET, world, seed=0)
    assert fingerprint(context.tables) == fingerprint(prepare(RULESET, world, seed=1).tables)
    assert fingerprint(world) != fingerprint(replace(world, max_steps=301))


def test_fingerprint_is_the_same_in_every_process() -> None:
    code = ("from fuzzyengine.model.build import build_ruleset\n"
            "from fuzzyengine.compiler.behaviour import compile_behaviour\n"
            "from fuzzyengine.learning.checkpoint import fingerprint\n"
            "from fuzzyengine.config.source import load_document\n"
            f"ruleset = build_ruleset(load_document({str(RULESET)!r}))[0]\n"
            "print(fingerprint(compile_behaviour(ruleset.behaviours[0])))\n")
    found = {subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            check=True, env={**os.environ, "PYTHONHASHSEED": seed}).stdout
             for seed in ("1", "2")}
    assert len(found) == 1 and len(found.pop().strip()) == 64


def _npy(shape: tuple[int, ...], descr: str, data: bytes) -> bytes:
    """A .npy member whose header declares ``shape`` of ``descr``, followed by ``data``."""
    import io

    out = io.BytesIO()
    np.lib.format.write_array_header_1_0(out, {"descr": descr, "fortran_order": False,
                                               "shape": shape})
    assert out.getvalue().startswith(b"\x93NUMPY\x01\x00")  # the magic is written too
    return out.getvalue() + data


def _zip(path: Path, members: dict[str, bytes]) -> Path:
    import zipfile

    with zipfile.ZipFile(path, "w", zipfile.ZIP_STORED) as archive:
        for name, content in members.items():
            archive.writestr(f"{name}.npy", content)
    return path


def test_hostile_checkpoints_are_refused_before_allocating(tmp_path: Path) -> None:
    """Empty, truncated, compressed, a header declaring 10^11 elements, object arrays, deep
    JSON, a FIFO: each a CheckpointError naming the file, none a traceback, a hang or an
    allocation of what the header claims."""
    good = tmp_path / "good.npz"
    save_checkpoint(good, {"w": np.ones(3)}, {"ruleset": "r"})
    (tmp_path / "empty.npz").write_bytes(b"")
    (tmp_path / "truncated.npz").write_bytes(good.read_bytes()[:200])
    np.savez_compressed(tmp_path / "compressed.npz", w=np.ones(3))
    cases = {
        "empty.npz": "cannot read checkpoint",
        "truncated.npz": "cannot read checkpoint",
        "compressed.npz": "array 'w' is compressed",
        "huge.npz": "array 'w' declares shape (100000000000,) (800,000,000,000 bytes)",
        "object.npz": "array 'w' holds object, not numbers",
        "deep.npz": "is not a fuzzyengine checkpoint",
    }
    _zip(tmp_path / "huge.npz", {"w": _npy((10 ** 11,), "<f8", b"\0" * 16)})
    _zip(tmp_path / "object.npz", {"w": _npy((1,), "|O", b"\0" * 8)})
    deep = ("[" * 100_000).encode()
    _zip(tmp_path / "deep.npz", {"metadata": _npy((len(deep),), "|u1", deep)})
    if hasattr(os, "mkfifo"):
        os.mkfifo(tmp_path / "fifo.npz")
        cases["fifo.npz"] = "not a regular file"
    for name, message in cases.items():
        with pytest.raises(CheckpointError, match=re.escape(message)) as raised:
            load_checkpoint(tmp_path / name)
        assert str(tmp_path / name) in str(raised.value)


def test_a_checkpoint_with_missing_or_reshaped_arrays_is_refused(tmp_path: Path,
                                                                 world: TrainingWorld) -> None:
    train(RULESET, tmp_path, 3, world=world, trials=2)
    path = tmp_path / "checkpoint-balance.npz"
    arrays, metadata = load_checkpoint(path)
    metadata.pop("format")
    critic = arrays.pop("learner.critic")
    save_checkpoint(path, arrays, metadata)
    with pytest.raises(CheckpointError, match=re.escape("'learner.critic' is missing")):
        train(RULESET, tmp_path, 3, world=world, trials=3)
    save_checkpoint(path, {**arrays, "learner.critic": critic[..., :5]}, metadata)
    with pytest.raises(CheckpointError, match=r"'learner.critic' is float64 \(1, 1, 5\), expected"):
        train(RULESET, tmp_path, 3, world=world, trials=3)
    save_checkpoint(path, {**arrays, "learner.critic": critic, "records.cause": np.array([99])},
                    metadata)
    with pytest.raises(CheckpointError, match="is damaged"):
        train(RULESET, tmp_path, 3, world=world, trials=3)

"""`ega bench learning` (paper §7 closed loop): gather on training scenes, learn, compare the
verticality and learned rankers on held-out scenes; too little data is reported, not raised."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from click.testing import CliRunner

from ega.bench import learning
from ega.bench.learning import learn, plan_held_out, plan_training
from ega.cli import cli
from ega.cli.bench_cmd import learning_table
from ega.learning.rbf import RBFNetwork

EMBODIMENT = "rx60_parallel"


def test_training_and_held_out_scenes_are_disjoint(tmp_path):
    common = {"attempts": 2, "seed": 3, "embodiment": EMBODIMENT, "backend": "oracle",
              "out": tmp_path}
    train = plan_training(rounds=12, **common)
    held = plan_held_out("verticality", "verticality", first_index=12, rounds=12, **common)
    other = plan_held_out("learned", "learned:m.npz", first_index=24, rounds=12, **common)
    assert not {(j.scene, j.seed) for j in train} & {(j.scene, j.seed) for j in held}
    assert not {j.seed for j in train} & {j.seed for j in held}
    assert [(j.scene, j.seed) for j in held] == [(j.scene, j.seed) for j in other]
    assert [j.ranker for j in train].count("random") == 3  # every fourth round explores
    assert {j.grasp_source for j in train + held} == {"ega"} and other[0].ranker == "learned:m.npz"
    assert {j.scene.split(":")[0] for j in train} == {"packed", "pile", "clutter"}
    assert len({j.memory for j in train + held + other}) == 36
    assert [j.index for j in train + held + other] == list(range(36))


def test_too_little_data_is_reported_not_raised(tmp_path):
    result = learn([tmp_path / "missing.db"], tmp_path / "model.npz")
    assert result["model"] is None and "0 trainable attempts" in result["skipped"]
    assert "skipped" in result["evaluation"]
    assert not (tmp_path / "model.npz").exists()


def test_one_outcome_class_is_reported_not_raised(tmp_path):
    from tests.learning.test_learning import filled_memory

    filled_memory(tmp_path / "m.db", 60, only="unsuccessful")
    result = learn([tmp_path / "m.db"], tmp_path / "model.npz")
    assert result["model"] is None and result["trainable"] == 60
    assert result["skipped"] == ("all 60 trainable attempts are failures; learning needs both "
                                 "outcomes")
    assert "unsuccessful or collision" in result["evaluation"]["skipped"]


SEEDED = 3
"""The tiny bench's learner gets this many synthetic successful and as many unsuccessful
attempts besides the bench's own."""


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    """A tiny bench: 3 training rounds, 1 held-out round per ranker, 2 attempts each.

    Whether the bench's own 6 training attempts hold both outcomes (learning needs both) says
    nothing about the pipeline: it depends on how well the robot grasps, which every physics
    version and every better filter changes (all 6 failed with MuJoCo 4.1.0 while float noise
    ordered tied grasps; all 6 succeeded with 4.0.1 once the planning world held the seen
    surfaces). So the learner trains on the bench's memories plus fixed ones of SEEDED
    successful and SEEDED unsuccessful synthetic attempts: the learned leg always runs, and
    on the bench's own attempts too.
    """
    from tests.learning.test_learning import filled_memory

    out = tmp_path_factory.mktemp("learning")
    seeded = [out / "seeded-successful.db", out / "seeded-unsuccessful.db"]
    for path, label in zip(seeded, ("successful", "unsuccessful"), strict=True):
        filled_memory(path, SEEDED, only=label)
    bench_learn = learning.learn

    def learn_with_seeded(memories, model, seed=0):
        assert len(memories) == 3 and all("/train/" in str(m) for m in memories)
        return bench_learn([*memories, *seeded], model, seed)

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(learning, "MIN_TRAINABLE", 2)
        mp.setattr(learning, "learn", learn_with_seeded)
        result = CliRunner().invoke(cli, ["bench", "learning", "--embodiment", EMBODIMENT,
                                          "--rounds", "3", "--attempts", "2", "--workers", "2",
                                          "--ucb", "0.5", "--out", str(out), "--backend", "oracle",
                                          "--json"])
    assert result.exit_code == 0, result.output
    return out, json.loads(result.stdout)


def test_tiny_learning_bench_runs_end_to_end(tiny):
    out, doc = tiny
    sec = doc["learning"]
    assert doc["format"] == "ega.bench/1" and doc["protocol"] == "learning"
    assert sec["skipped"] is None, sec["skipped"]
    assert list(doc["variants"]) == ["verticality", "learned", "learned+ucb"]
    for name, m in doc["variants"].items():
        assert m["rounds"] == 1 and m["errors"] == 0, name
        assert sum(m["outcomes"].values()) == m["attempts"] <= 2
        assert sec["held_out"]["rankers"][name]["attempts"] == m["attempts"]
    assert sec["held_out"]["rankers"]["learned+ucb"]["ranker"].endswith(",ucb=0.5")
    outcomes = sec["training"]["outcomes"]
    own = outcomes["successful"] + outcomes["unsuccessful"] + outcomes["collision"]
    assert sec["training"]["rounds"] == 3 and sec["training"]["errors"] == 0
    assert 0 < own <= sec["training"]["attempts"] <= 6
    assert sec["training"]["trainable"] == own + 2 * SEEDED  # the bench's attempts are used
    net = RBFNetwork.load(sec["model"])
    assert Path(sec["model"]).is_file() and net.metadata["training_size"] == \
        sec["training"]["trainable"]
    train = {(s, k) for s, k in sec["training"]["scenes"]}
    assert not train & {(s, k) for s, k in sec["held_out"]["scenes"]}
    assert json.loads((out / "learning" / "bench.json").read_text())["learning"] == sec
    text = learning_table(doc)
    for name in ("verticality", "learned", "learned+ucb", "evaluation (paper §7) skipped"):
        assert name in text


def test_learned_rounds_use_the_model(tiny):
    _, doc = tiny
    rankers = {r["variant"]: r["ranker"] for r in doc["rounds"]}
    assert rankers["learned"] == f"learned:{doc['learning']['model']}"
    # three training rounds: the fourth would be the first to rank at random
    assert {r["ranker"] for r in doc["rounds"] if r["phase"] == "train"} == {"verticality"}
    assert all(r["phase"] == "held-out" for r in doc["rounds"] if r["variant"] != "train")

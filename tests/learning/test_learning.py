"""The RBF network, the paper's evaluation protocol, `ega learn` and the learned ranker."""

from __future__ import annotations

import json

import numpy as np
import pytest
from click.testing import CliRunner

from ega.behaviour.memory import EpisodicMemory
from ega.cli import cli
from ega.errors import EgaError
from ega.geometry.oppositions import CLOSE, Oppositions
from ega.learning.evaluation import Dataset, NotEnoughData, evaluate
from ega.learning.features import grasp_features
from ega.learning.ranker import parse
from ega.learning.rbf import RBFNetwork, train
from ega.specs import RankingContext

CAMERA = np.array([1.0, 0.0, 1.0])
AXIS = np.array([-0.7071, 0.0, -0.7071])


def random_grasps(n: int, rng: np.random.Generator) -> Oppositions:
    tcp = np.tile(np.eye(4), (n, 1, 1))
    tcp[:, :3, 3] = rng.uniform([0.3, -0.2, 0.0], [0.6, 0.2, 0.2], size=(n, 3))
    tilt = rng.uniform(0, 1.2, n)
    normal = np.column_stack([np.sin(tilt), np.zeros(n), np.cos(tilt)])
    return Oppositions(tcp=tcp, aperture=np.full(n, 0.05), sense=np.full(n, CLOSE, np.int8),
                       ega=rng.integers(1, 5, n).astype(np.int8),
                       parents=np.zeros((n, 2), np.int64), contours=np.zeros((n, 2), np.int64),
                       normal=normal, parent_distance=rng.uniform(0.01, 0.07, n),
                       source=np.arange(n))


def truth(grasps: Oppositions, F: np.ndarray) -> np.ndarray:
    """A hidden rule the network must find: near-horizontal planes, EGA 1 or 3, not too high."""
    return (F[:, 1] < 0.5) & np.isin(grasps.ega, [1, 3]) & (F[:, 0] < 0.15)


def filled_memory(path, n: int, seed: int = 0, only: str | None = None) -> None:
    rng = np.random.default_rng(seed)
    grasps = random_grasps(n, rng)
    F = grasp_features(grasps, CAMERA, AXIS)
    ok = truth(grasps, F)
    with EpisodicMemory(path) as memory:
        run = memory.start_run(embodiment="bot", backend="oracle", ranker="random",
                               scene="synthetic", seed=seed, attempt_budget=n, config={},
                               versions={})
        _, ids = memory.add_capture(run, camera={"position": CAMERA}, counts={},
                                    filter_counts={}, timings={}, grasps=grasps,
                                    scores=np.zeros(n), features=F,
                                    verdicts=["accepted"] * n)
        for k in range(n):
            label = only or ("successful" if ok[k] else
                             ("unstable" if rng.random() < 0.1 else "unsuccessful"))
            memory.record_attempt(run, ids[k], label=label, reason="", truth={}, sensing={},
                                  timings={})


def test_network_learns_a_rule_and_round_trips(tmp_path):
    rng = np.random.default_rng(1)
    grasps = random_grasps(400, rng)
    F = grasp_features(grasps, CAMERA, AXIS)
    y = truth(grasps, F)
    net = train(F[:300], grasps.ega[:300], y[:300])
    p = net.predict(F[300:], grasps.ega[300:])
    assert ((p > 0.5) == y[300:]).mean() > 0.85
    net.save(tmp_path / "m.npz")
    again = RBFNetwork.load(tmp_path / "m.npz")
    np.testing.assert_allclose(again.predict(F, grasps.ega), net.predict(F, grasps.ega))
    assert again.metadata["training_size"] == 300 and again.metadata["format"] == "ega.rbf/1"


def test_protocol_learned_beats_random(tmp_path):
    filled_memory(tmp_path / "m.db", 300)
    with EpisodicMemory(tmp_path / "m.db") as memory:
        data = Dataset.from_attempts(memory.attempts())
    result = evaluate(data, repeats=10, top=10, test_fraction=0.15, seed=0)
    assert result["test_size"] == 45 and result["repeats"] == 10
    assert result["learned_success"]["mean"] > result["random_success"]["mean"] + 0.2


def test_learn_cli_json_and_model(tmp_path):
    filled_memory(tmp_path / "m.db", 200)
    out = tmp_path / "model.npz"
    result = CliRunner().invoke(cli, ["learn", str(tmp_path / "m.db"), "--repeats", "5",
                                      "--out", str(out), "--json", "--seed", "2"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert data["format"] == "ega.learn/1" and data["attempts"] == 200
    assert set(data) >= {"train_size", "test_size", "repeats", "top", "random_success",
                         "learned_success"}
    assert RBFNetwork.load(out).metadata["training_size"] < 200  # unstable ones left out


@pytest.mark.parametrize("n, only, message", [(30, None, "need at least 67"),
                                              (200, "unsuccessful", "both successes")])
def test_learn_refuses_what_it_cannot_learn(tmp_path, n, only, message):
    filled_memory(tmp_path / "m.db", n, only=only)
    result = CliRunner().invoke(cli, ["learn", str(tmp_path / "m.db"),
                                      "--out", str(tmp_path / "x.npz")])
    assert result.exit_code == 2 and message in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1


def test_learned_ranker_scores_and_explores(tmp_path):
    rng = np.random.default_rng(3)
    grasps = random_grasps(300, rng)
    F = grasp_features(grasps, CAMERA, AXIS)
    train(F, grasps.ega, truth(grasps, F)).save(tmp_path / "m.npz")
    ranker = parse(f"{tmp_path / 'm.npz'}")
    context = RankingContext(CAMERA, AXIS, np.random.default_rng(0))
    scores = ranker.score(grasps, context)
    best = np.argsort(-scores)[:20]
    assert truth(grasps, F)[best].mean() > 0.8
    greedy = parse(f"{tmp_path / 'm.npz'},epsilon=1.0").score(grasps, context)
    assert np.corrcoef(greedy, scores)[0, 1] < 0.5  # all random
    with pytest.raises(EgaError, match="valid: epsilon, ucb"):
        parse(f"{tmp_path / 'm.npz'},temperature=2")
    with pytest.raises(EgaError, match="does not exist"):
        parse(str(tmp_path / "none.npz"))


def test_learned_ranker_is_a_registered_plugin():
    from ega.plugins.manager import get_plugin_manager

    assert get_plugin_manager().rankers.provider_of("learned") == "learned"


def test_one_class_split_is_an_error_not_a_crash():
    data = Dataset(np.zeros((3, 5)), np.ones(3, np.int64), np.array(["successful"] * 3))
    with pytest.raises(NotEnoughData):
        evaluate(data, top=1, test_fraction=0.34)

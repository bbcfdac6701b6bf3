"""armar3 end to end, part 2: ``ega run --embodiment armar3 --backend oracle --attempts 2``
makes real attempts and stores them (< 30 s)."""

from __future__ import annotations

import json

from click.testing import CliRunner

from ega.behaviour.memory import EpisodicMemory
from ega.cli import cli


def test_run_with_the_oracle_makes_and_stores_attempts(tmp_path):
    memory = tmp_path / "armar3.db"
    res = CliRunner().invoke(cli, ["run", "--embodiment", "armar3", "--backend", "oracle",
                                   "--attempts", "2", "--memory", str(memory), "--json"])
    assert res.exit_code == 0, res.output
    doc = json.loads(res.output[res.output.index("{"):])
    assert doc["embodiment"] == "armar3" and doc["attempts"] == 2, doc
    assert doc["outcomes"]["aborted"] < 2, doc
    with EpisodicMemory(memory) as mem:
        rows = mem.attempts()
        assert len(rows) == 2
        assert {r["label"] for r in rows} <= {"successful", "unstable", "unsuccessful",
                                              "collision", "aborted"}
        assert mem.runs()[0].embodiment == "armar3"

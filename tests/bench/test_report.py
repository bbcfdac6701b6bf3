"""`ega report` on a small memory made by two short runs: the tables add up."""

from __future__ import annotations

import json

import pytest
from click.testing import CliRunner

from ega.behaviour.exploration import Exploration, RunConfig
from ega.behaviour.memory import EpisodicMemory
from ega.cli import cli
from ega.report.tables import FUNNEL, LABELS, build_report
from ega.report.text import render


@pytest.fixture(scope="module")
def memory(tmp_path_factory):
    path = tmp_path_factory.mktemp("report") / "m.db"
    for ranker, attempts in (("verticality", 2), ("random", 1)):
        Exploration(RunConfig(embodiment="rx60_parallel", backend="oracle", attempts=attempts,
                              seed=2, ranker=ranker, memory=str(path))).run()
    return path


def test_tables_add_up(memory):
    rep = build_report([memory])
    with EpisodicMemory(memory) as mem:
        stored = mem.attempts()
        n_caps = mem.db.execute("SELECT COUNT(*) FROM captures").fetchone()[0]
        n_hyp = mem.db.execute("SELECT COUNT(*) FROM hypotheses").fetchone()[0]
    cols = rep["columns"]
    assert cols == ["rx60_parallel/ega+verticality", "rx60_parallel/ega+random"]
    assert sum(rep["totals"][c]["attempts"] for c in cols) == len(stored)
    assert sum(rep["funnel"][c]["captures"] for c in cols) == n_caps
    assert sum(rep["funnel"][c]["hypotheses"] for c in cols) == n_hyp
    for c in cols:
        total = rep["totals"][c]
        assert sum(total[k] for k in LABELS) == total["attempts"]
        f = rep["funnel"][c]
        assert sum(f[k] for k in FUNNEL[1:]) == f["hypotheses"]  # every verdict counted once
        assert f["accepted"] >= total["attempts"] - 0  # only accepted grasps are executed
        for table in ("outcomes_by_object", "outcomes_by_scene", "outcomes_by_ega"):
            rows = rep[table][c].values()
            for k in ("attempts", *LABELS):
                assert sum(r[k] for r in rows) == total[k], (table, k)
        assert sum(sum(r.values()) for r in rep["confusion"][c].values()) == total["attempts"]
        for lab, row in rep["confusion"][c].items():
            assert sum(row.values()) == total[lab]
        t5 = rep["successful_ega_types"][c]
        assert sum(v["count"] for v in t5.values()) == total["successful"]
        if t5:
            assert abs(sum(v["percent"] for v in t5.values()) - 100.0) < 1e-9
        h = rep["hypothesis_counts"][c]
        assert {"primitives", "contours", "contour_pairs", "similar_pairs", "hypotheses"} <= set(h)
        assert all(v["min"] <= v["mean"] <= v["max"] for v in h.values())
        assert "(unknown)" not in rep["outcomes_by_object"][c]  # nearest object recorded
    text = render(rep)
    for title in ("Table 1", "Table 2", "Table 3", "Table 4", "Table 5", "ground truth"):
        assert title in text


def test_cli_json_and_plots(memory, tmp_path):
    result = CliRunner().invoke(cli, ["report", str(memory), "--plots", str(tmp_path / "p"),
                                      "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert data["format"] == "ega.report/1" and len(data["plots"]) == 6
    for p in data["plots"]:
        with open(p, "rb") as fh:
            assert fh.read(8) == b"\x89PNG\r\n\x1a\n"
    text = CliRunner().invoke(cli, ["report", str(memory.parent)])  # a directory of memories
    assert text.exit_code == 0 and "Table 1 - filter funnel" in text.stdout


def test_missing_file_is_one_line(tmp_path):
    result = CliRunner().invoke(cli, ["report", str(tmp_path / "none.db")])
    assert result.exit_code == 2
    assert result.stderr.strip() == f"ega: error: {tmp_path / 'none.db'}: file: no such memory " \
                                    "file or directory"

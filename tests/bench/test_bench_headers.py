"""The `ega bench` text tables head every outcome column with its whole name, right above its
numbers (a user saw `succe unsta unsuc`)."""

from __future__ import annotations

from ega.cli.bench_cmd import learning_table, table
from ega.outcome import LABELS

OUTCOMES = {"successful": 11, "unstable": 2, "unsuccessful": 3, "collision": 4, "aborted": 5}


def metrics(**extra):
    return {"rounds": 2, "attempts": 25, "outcomes": dict(OUTCOMES), "gsr": 0.44,
            "gsr_ci": [0.2, 0.6], "gsr_sensed": 0.44, "dr": 0.5, "dr_ci": [0.3, 0.7],
            "lifted": 11, "errors": 0, "attempts_per_min": 3.0, **extra}


def _ends(line: str, words: list[str]) -> list[int]:
    """Where each word ends in ``line``, searching left to right."""
    out, at = [], 0
    for w in words:
        at = line.index(w, at) + len(w)
        out.append(at)
    return out


def _check(text: str, header_start: str, row_start: str) -> None:
    lines = text.splitlines()
    head = next(line for line in lines if line.startswith(header_start))
    row = next(line for line in lines if line.startswith(row_start))
    for label in LABELS:
        assert f" {label}" in head, label
    # each count ends where its header ends (right-aligned under it)
    for label, end in zip(LABELS, _ends(head, list(LABELS)), strict=True):
        n = str(OUTCOMES[label])
        assert row[end - len(n) - 1:end] == f" {n}", (label, head, row)


def test_bench_table_headers_are_whole():
    doc = {"protocol": "pile", "embodiment": "rx60_parallel", "backend": "oracle",
           "wall": 10.0, "workers": 1, "file": "d/bench.json",
           "variants": {"ega+verticality": metrics()}}
    _check(table(doc), "variant", "ega+verticality")


def test_learning_table_headers_are_whole():
    doc = {"embodiment": "rx60_parallel", "backend": "oracle", "wall": 10.0, "workers": 1,
           "file": "d/bench.json", "variants": {"verticality": metrics()},
           "learning": {"training": {"rounds": 3, "rankers": {"verticality": 3, "random": 0},
                                     "scenes": [["pile", 1], ["pile", 2]], "attempts": 6,
                                     "evaluated": 6, "trainable": 5, "successful": 3,
                                     "unstable": 1},
                        "evaluation": {"skipped": "too few"}, "skipped": "too few",
                        "held_out": {"scenes": [["pile", 9]], "rankers": {}}}}
    _check(learning_table(doc), "held-out ranker", "verticality")

"""Benchmark protocols: which rounds a bench runs (scene, budget, seed, stop rule, variant).

- ``single`` — the paper's single-object experiments (§5.3.1): every library object (or
  ``objects``) in ``rounds`` poses (``single:<object>@K``, K = 0 … rounds − 1), a few attempts
  each (default 3).
- ``complex`` — the paper's complex scenes (§5.3.2): ``complex-1`` … ``complex-5``, 30
  attempts each (``attempts`` shortens), ``rounds`` repetitions of each with different seeds;
  round r's scenes lay the same objects out anew (``complex-k:<seed>``; round 0 of seed 0 is
  the fixed scenes): with the same layout every time, a deterministic backend ran the same
  five rounds again (20 "rounds" were 5 rounds, each counted four times).
- ``pile`` / ``packed`` — VGN's clutter-removal protocol (Breyer et al. 2020): ``rounds``
  rounds of 5 objects each; a round ends after two sensed failures in a row, when nothing is
  left to try (the workspace is clear) or after ``attempts`` (default 15) attempts.

Round r of a bench with seed s runs with seed ``1000·s + r``; for ``pile``/``packed`` that seed
also draws the round's objects (scene ``pile:<seed>``), so every variant of a ``--compare`` bench
meets the same scenes.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import Any, ClassVar

from ega.errors import EgaError, UnknownNameError

PROTOCOLS = {
    "single": "each library object in several poses, a few attempts each (paper §5.3.1)",
    "complex": "the five complex scenes, 30 attempts each (paper §5.3.2)",
    "pile": "VGN clutter removal: 5 objects dropped in a heap per round",
    "packed": "VGN clutter removal: 5 upright objects side by side per round",
}
DEFAULT_ATTEMPTS = {"single": 3, "complex": 30, "pile": 15, "packed": 15}
DEFAULT_ROUNDS = {"single": 2, "complex": 1, "pile": 5, "packed": 5}
MAX_FAILURES = {"single": 0, "complex": 0, "pile": 2, "packed": 2}
VARIANTS: dict[str, tuple[str, str, str]] = {
    "ega+verticality": ("ega", "verticality", "surfaces"),
    "ega+random": ("ega", "random", "surfaces"),
    "antipodal": ("antipodal", "proposed", "surfaces"),
    "paper": ("ega:middle,rgb,upright,deep,unrolled", "verticality", "edges"),
}
"""Variant name → (grasp source, ranker, planning world). ``paper`` is the paper's method as
published: EGAs of the contours' middle primitives, co-colour by RGB distance, EGA 1 only
along −n_p, ranked by verticality, in a planning world of the reconstructed edges only.
``--compare`` runs them all."""
ROUND_SEED_STRIDE = 1000


@dataclass(frozen=True)
class Round:
    """One round: one run of the behaviour in a fresh process, into its own memory file.

    Attributes:
        index: position in the bench (rounds of all variants, in order).
        protocol, variant: what it belongs to.
        number: the round's number within its variant (0, 1, ...).
        scene: the scene preset.
        seed: the run's seed (1000·bench seed + number).
        attempts: attempt budget.
        max_failures: stop after this many sensed failures in a row (0: never).
        memory: the round's episodic-memory file.
        free_gripper: the embodiment's hand floats without its arm (``--free-gripper``).
        look: how the simulated surfaces look (``--look``, :data:`ega.sim.textures.LOOKS`).
    """

    index: int
    protocol: str
    variant: str
    number: int
    scene: str
    seed: int
    attempts: int
    max_failures: int
    embodiment: str
    backend: str
    memory: str
    free_gripper: bool = False
    look: str = "textured"
    KIND: ClassVar[str] = "round"
    """The round's type in :meth:`to_spec` (:func:`round_from_spec` maps it back)."""

    def to_spec(self) -> dict[str, Any]:
        """The round as plain JSON data: what an executor ships to the process that runs it."""
        return {"kind": self.KIND, **dataclasses.asdict(self)}

    @property
    def grasp_source(self) -> str:
        """The variant's grasp source."""
        return VARIANTS[self.variant][0]

    @property
    def ranker(self) -> str:
        """The variant's ranker."""
        return VARIANTS[self.variant][1]

    @property
    def planning_world(self) -> str:
        """The variant's planning world (:data:`ega.behaviour.exploration.PLANNING_WORLDS`)."""
        return VARIANTS[self.variant][2]


def round_from_spec(spec: dict[str, Any]) -> Round:
    """The round of a :meth:`Round.to_spec` document."""
    from ega.bench.learning import LearningRound

    kinds: dict[str, type[Round]] = {c.KIND: c for c in (Round, LearningRound)}
    fields = dict(spec)
    kind = fields.pop("kind", None)
    if kind not in kinds:
        raise EgaError(f"round spec: kind: {kind!r} is not one of {', '.join(kinds)}")
    return kinds[kind](**fields)


def round_seed(seed: int, number: int) -> int:
    """The seed of round ``number`` of a bench seeded ``seed``."""
    return ROUND_SEED_STRIDE * seed + number


def scenes(protocol: str, rounds: int, seed: int, objects: list[str] | None = None
           ) -> list[str]:
    """The scene of every round of one variant, in order."""
    if protocol == "single":
        from ega.sim import library

        names = objects or library.names()
        for n in names:
            library.get(n)  # an unknown name lists the valid ones
        return [f"single:{n}@{k}" for n in names for k in range(rounds)]
    if protocol == "complex":
        # round 0 of seed 0 is the fixed scenes; every other round lays their objects out
        # anew (a deterministic backend would otherwise repeat the same five rounds)
        return [f"complex-{k}:{round_seed(seed, r)}" if round_seed(seed, r) else f"complex-{k}"
                for r in range(rounds) for k in range(1, 6)]
    if protocol in ("pile", "packed"):
        return [f"{protocol}:{round_seed(seed, r)}" for r in range(rounds)]
    raise UnknownNameError("bench protocol", protocol, PROTOCOLS)


def plan_rounds(protocol: str, *, embodiment: str, rounds: int | None = None, seed: int = 0,
                attempts: int | None = None, variants: list[str] | None = None,
                backend: str = "oracle", out: str | Path = "ega-bench",
                objects: list[str] | None = None, free_gripper: bool = False,
                look: str = "textured") -> list[Round]:
    """Every round of a bench, variant after variant (see the module docstring)."""
    if protocol not in PROTOCOLS:
        raise UnknownNameError("bench protocol", protocol, PROTOCOLS)
    variants = variants or ["ega+verticality"]
    for v in variants:
        if v not in VARIANTS:
            raise UnknownNameError("bench variant", v, VARIANTS)
    rounds = DEFAULT_ROUNDS[protocol] if rounds is None else rounds
    attempts = DEFAULT_ATTEMPTS[protocol] if attempts is None else attempts
    if rounds < 1 or attempts < 1:
        raise EgaError(f"a bench needs at least one round and one attempt, got rounds={rounds}, "
                       f"attempts={attempts}")
    out_dir = Path(out) / protocol
    plan: list[Round] = []
    for v in variants:
        for number, scene in enumerate(scenes(protocol, rounds, seed, objects)):
            name = scene.replace(":", "-").replace("@", "-")
            plan.append(Round(len(plan), protocol, v, number, scene, round_seed(seed, number),
                              attempts, MAX_FAILURES[protocol], embodiment, backend,
                              str(out_dir / v / f"round-{number:03d}-{name}.db"),
                              free_gripper, look))
    return plan

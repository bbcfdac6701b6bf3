"""Which objects a run left behind, and how far their hypotheses got (ground truth, diagnosis).

A declutter rate below 100 % means some objects were never removed. For each object still
outside the drop zone when a run stops, :func:`why_left` names the furthest filter stage that
any hypothesis aimed at it reached in the last capture (the object its TCP is nearest to, from
the simulator: this is diagnosis, never used to choose a grasp):

``no hypotheses`` < ``outside roi`` < ``no room`` < ``tool collision`` < ``unreachable`` <
``no path`` < ``not evaluated`` (the filter stopped at its quota first) < ``accepted`` (it had
a grasp; the run stopped for another reason: budget, failures in a row).

:func:`coverage` pools those over bench rounds: per library object, how often it was placed,
removed, left, and why it was left.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ega.robot.filters import (
    ACCEPTED,
    NO_PATH,
    NO_ROOM,
    NOT_EVALUATED,
    OUTSIDE_ROI,
    TOOL_COLLISION,
    UNREACHABLE,
)
from ega.sim.embodiment import in_drop_zone

NO_HYPOTHESES = "no_hypotheses"
FURTHEST = (NO_HYPOTHESES, OUTSIDE_ROI, NO_ROOM, TOOL_COLLISION, UNREACHABLE, NO_PATH,
            NOT_EVALUATED, ACCEPTED)
"""Why an object was left, from the least to the most promising."""


def instance_names(names: Sequence[str]) -> list[str]:
    """Scene object names made unique: a second ``cup`` becomes ``cup#2``."""
    seen: Counter[str] = Counter()
    out = []
    for n in names:
        seen[n] += 1
        out.append(n if seen[n] == 1 else f"{n}#{seen[n]}")
    return out


def library_name(instance: str) -> str:
    """``cup#2`` → ``cup``."""
    return instance.partition("#")[0]


def why_left(names: Sequence[str], centres: NDArray, drop_zone: NDArray,
             aimed_at: NDArray, verdicts: Sequence[str]) -> dict[str, str]:
    """Objects outside the drop zone → the furthest stage of their hypotheses (see module).

    Args:
        names: the scene's object names (in scene order; repeats allowed).
        centres: (K, 3) their centres now [m].
        drop_zone: (2, 3) world box [min, max] [m].
        aimed_at: (N,) for each hypothesis of the last capture, the index of the object its
            TCP is nearest to (−1: none).
        verdicts: (N,) the filter verdict of each hypothesis.
    """
    zone = np.asarray(drop_zone, float)
    rank = {v: i for i, v in enumerate(FURTHEST)}
    best = np.zeros(len(names), dtype=np.int64)
    for k, verdict in zip(np.asarray(aimed_at, np.int64), verdicts, strict=True):
        if 0 <= k < len(names):
            best[k] = max(best[k], rank.get(verdict, 0))
    inside = in_drop_zone(np.asarray(centres, float).reshape(-1, 3), zone)
    return {name: FURTHEST[int(best[k])] for k, name in enumerate(instance_names(names))
            if not inside[k]}


def coverage(rounds: Sequence[dict[str, Any]]) -> dict[str, dict[str, Any]]:
    """Per library object over ``rounds`` (``ega.run/1`` documents with ``left`` and
    ``placed``): ``placed``, ``left`` and ``why`` (reason → count), most often left first."""
    placed: Counter[str] = Counter()
    left: Counter[str] = Counter()
    why: dict[str, Counter[str]] = {}
    for r in rounds:
        placed.update(library_name(n) for n in r.get("placed", []))
        for name, reason in r.get("left", {}).items():
            lib = library_name(name)
            left[lib] += 1
            why.setdefault(lib, Counter())[reason] += 1
    return {name: {"placed": placed[name], "left": left[name],
                   "why": dict(why.get(name, Counter()).most_common())}
            for name in sorted(placed, key=lambda n: (-left[n], n))}


def coverage_lines(cover: dict[str, dict[str, Any]]) -> list[str]:
    """One line per object that was ever left: ``cup  left 9 of 12: no room 7, unreachable 2``."""
    width = max((len(n) for n in cover), default=0)
    return [f"  {name:<{width}}  left {c['left']:>2} of {c['placed']:>2}: " + ", ".join(
        f"{why.replace('_', ' ')} {n}" for why, n in c["why"].items())
        for name, c in cover.items() if c["left"]]

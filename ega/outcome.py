"""The sensed label of a grasp attempt (the paper's §5.2 words): one enum for every layer.

The executor senses it (:mod:`ega.execution.outcome`), the loop, the memory, the reports,
the benchmarks and the learner read it; a label is a :class:`str` too (``StrEnum``), so it
is stored, compared and printed as its word.
"""

from __future__ import annotations

from enum import StrEnum


class Outcome(StrEnum):
    """Sensed label of a grasp attempt (value = the paper's word)."""

    SUCCESSFUL = "successful"
    UNSTABLE = "unstable"
    UNSUCCESSFUL = "unsuccessful"
    COLLISION = "collision"
    ABORTED = "aborted"


LABELS: tuple[str, ...] = tuple(o.value for o in Outcome)
"""Every label's word, in the order tables and summaries list them."""
PAPER_LABELS = (Outcome.SUCCESSFUL, Outcome.UNSTABLE, Outcome.UNSUCCESSFUL, Outcome.COLLISION)
"""The paper's four (an *aborted* attempt never reached the object: no IK, a diverging
simulation)."""
SCENE_CHANGING = (Outcome.SUCCESSFUL, Outcome.UNSTABLE, Outcome.COLLISION)
"""Outcomes after which the scene is looked at again (the object moved or left)."""

"""The viewer's colour code (RGB in [0, 1]): EGA types, filter verdicts, attempt outcomes."""

from __future__ import annotations

EGA_COLORS: dict[int, tuple[float, float, float]] = {
    1: (0.15, 0.45, 1.00),   # encompass: blue
    2: (0.00, 0.80, 0.80),   # inside-out: teal
    3: (1.00, 0.55, 0.00),   # pinch from above: orange
    4: (0.80, 0.30, 0.95),   # pinch from the side: violet
}
"""Hypotheses before filtering (and those the filters never reached), by EGA type."""

EGA_NAMES: dict[int, str] = {1: "encompass", 2: "inside-out", 3: "pinch from above",
                             4: "pinch from the side"}
"""What the legend calls each EGA type."""

VERDICT_COLORS: dict[str, tuple[float, float, float]] = {
    "accepted": (0.10, 0.90, 0.10),         # green
    "outside_roi": (0.55, 0.55, 0.55),      # grey
    "no_room": (0.95, 0.50, 0.10),          # orange
    "unreachable": (1.00, 0.90, 0.00),      # yellow
    "tool_collision": (0.95, 0.10, 0.10),   # red
    "no_path": (0.55, 0.30, 0.10),          # brown
}
"""Filtered hypotheses, by verdict (``not_evaluated`` ones keep their EGA colour)."""

OUTCOME_COLORS: dict[str, tuple[float, float, float]] = {
    "successful": (0.10, 0.90, 0.10),       # green
    "unstable": (1.00, 0.65, 0.00),         # orange
    "unsuccessful": (0.20, 0.40, 1.00),     # blue
    "collision": (0.95, 0.10, 0.10),        # red
    "aborted": (0.30, 0.30, 0.30),          # dark grey
}
"""Sensed outcome of an executed attempt (the marker at the grasp)."""

UNKNOWN_COLOR = (1.0, 1.0, 1.0)
"""Anything not in the tables above (an unknown EGA type, verdict or label)."""

TRAJECTORY_COLOR = (1.0, 1.0, 1.0)
"""The executed TCP path."""
CAMERA_COLOR = (0.1, 0.1, 0.1)
"""The stereo cameras' view frustums."""

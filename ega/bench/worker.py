"""Run one round in this fresh interpreter: ``python -m ega.bench.worker SPEC.json SUMMARY.json``.

SPEC.json holds a :meth:`~ega.bench.protocols.Round.to_spec` document; the round's ``ega.run/1``
summary (or the failed-round summary, see :func:`ega.bench.runner.run_round_guarded`) is written
to SUMMARY.json. The Ray executor starts this in a subprocess of each task, so every round gets
its own interpreter as with the local executor (Ray reuses its worker processes).
"""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path


def die_with_parent() -> None:
    """Linux: end this process when the Ray worker that started it dies (its node lost), so a
    lost round does not go on running beside its retry. ``EGA_PARENT_PID`` names that parent."""
    parent = os.environ.get("EGA_PARENT_PID")
    if not parent or not sys.platform.startswith("linux"):
        return
    import ctypes
    import signal

    try:
        ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        return
    if os.getppid() != int(parent):  # the parent died before prctl took effect
        os._exit(1)


def main(argv: list[str]) -> int:
    """Read the spec, run the round, write the summary; 0 unless the arguments are wrong."""
    if len(argv) != 2:
        print("usage: python -m ega.bench.worker SPEC.json SUMMARY.json", file=sys.stderr)
        return 2
    die_with_parent()
    from ega.bench.protocols import round_from_spec
    from ega.bench.runner import run_round_guarded

    job = round_from_spec(json.loads(Path(argv[0]).read_text(encoding="utf-8")))
    summary = run_round_guarded(job)
    Path(argv[1]).write_text(json.dumps(summary), encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

"""The ``ega`` command line (click): one module per command, imported only when it runs.

click was chosen over typer and argparse: it is small, mature and fast to import (``ega --help``
must stay well under a second), supports lazily loaded subcommands, and gives consistent usage
errors (exit status 2) for free.
"""

from __future__ import annotations

import logging
import os
import sys

import click

from ega._version import __version__
from ega.cli.base import EgaGroup
from ega.logs import show_logs

COMMANDS: dict[str, tuple[str, str]] = {
    # name: (module, one-line help shown by `ega --help` without importing the module)
    "plugins": ("ega.cli.plugins_cmd", "List the plugins, what each registered, broken ones."),
    "embodiments": ("ega.cli.plugins_cmd", "List the registered embodiments."),
    "backends": ("ega.cli.plugins_cmd", "List the registered vision backends."),
    "rankers": ("ega.cli.plugins_cmd", "List the registered grasp rankers."),
    "grasp-test": ("ega.cli.grasp_test_cmd", "Grasp one known object from its geometry "
                   "(embodiment smoke test)."),
    "hypotheses": ("ega.cli.hypotheses_cmd", "Grasp hypotheses of a primitives file, best first."),
    "learn": ("ega.cli.learn_cmd", "Train the grasp ranker on an episodic memory; evaluate it."),
    "run": ("ega.cli.run_cmd", "Run the grasping behaviour on a scene; every attempt remembered."),
    "rerun": ("ega.cli.rerun_cmd", "Run a recorded run again from its memory; or write its "
              "settings as a config file."),
    "memory": ("ega.cli.memory_cmd", "Inspect an episodic-memory file (stats, CSV export)."),
    "report": ("ega.cli.report_cmd", "The paper's tables (1-5) and plots from episodic memories."),
    "bench": ("ega.cli.bench_cmd", "Benchmarks: single, complex, pile, packed, learning."),
    "campaign": ("ega.cli.campaign_cmd", "Run a campaign file: a grid of benches and learning "
                 "curves, resumable."),
    "calibrate": ("ega.cli.calibrate_cmd", "Stereo calibration from chessboard image pairs."),
    "perceive": ("ega.cli.perceive_cmd", "3D edge primitives of a scene, to a primitives file."),
    "objects": ("ega.cli.objects_cmd", "List the built-in simulated objects; check user meshes "
                "(objects import)."),
    "scene": ("ega.cli.scene_cmd", "Show or render a simulated scene (file or preset)."),
    "view": ("ega.cli.view_cmd", "Scene, primitives and hypotheses in meshcat (HTML or live)."),
    "new": ("ega.cli.new_cmd", "Write a new plugin package: ega new embodiment NAME --urdf ARM."),
}
"""Every subcommand: the module holds a click command of the same name (``-`` → ``_``)."""


@click.group(cls=EgaGroup, commands_table=COMMANDS,
             context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, "--version", prog_name="ega")
@click.option("-v", "--verbose", count=True,
              help="Show what the library logs: -v its steps (each capture, each attempt, "
                   "each bench round), -vv everything.")
@click.option("-q", "--quiet", is_flag=True,
              help="Show errors only: no warnings (e.g. a scene that did not settle cleanly).")
def cli(verbose: int, quiet: bool) -> None:
    """ega: grasp unknown objects from co-planar, co-coloured 3D edges."""
    show_logs(logging.ERROR if quiet else
              (logging.WARNING, logging.INFO, logging.DEBUG)[min(verbose, 2)])


def main(argv: list[str] | None = None) -> None:
    """Console-script entry point. Sets ``MUJOCO_GL=egl`` when unset (offscreen rendering on
    the CPU; the command runs headless): the application's choice, which the library never
    makes for its users."""
    os.environ.setdefault("MUJOCO_GL", "egl")
    cli.main(args=argv if argv is not None else sys.argv[1:], prog_name="ega")

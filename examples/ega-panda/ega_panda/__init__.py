"""``ega-panda``: a third-party ``ega`` embodiment, the Franka Emika Panda with its hand.

Registered through the ``ega`` entry-point group as ``panda`` (``pyproject.toml``)::

    [project.entry-points.ega]
    panda = "ega_panda"

The robot model is the one the ``example-robot-data`` package installs; nothing is copied.
Importing this module is cheap (no Pinocchio, no MuJoCo, no file access).
"""

from __future__ import annotations

from ega.api import EmbodimentSpec, Registry, hookimpl

from ega_panda.robot import CAPABILITIES, NAME, SUMMARY, Panda

__all__ = ["Panda", "ega_register_embodiments"]
__version__ = "0.1.0"


def _factory() -> Panda:
    return Panda()


@hookimpl
def ega_register_embodiments(register: Registry[EmbodimentSpec]) -> None:
    """Register ``panda``."""
    register.add(EmbodimentSpec(NAME, SUMMARY, _factory, metadata={
        **CAPABILITIES.as_metadata(),
        "dof": 7,
        "hand": "Franka Hand (2 fingers, 0–40 mm each)",
        "model": "example-robot-data: panda_description/urdf/panda.urdf",
    }))

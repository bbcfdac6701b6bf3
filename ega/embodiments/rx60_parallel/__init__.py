"""Built-in embodiment ``rx60_parallel``: Stäubli RX60 + F/T sensor + Schunk PowerCube PG70.

Registered through the ``ega`` entry-point group like any third-party plugin. Importing this
module is cheap (no pinocchio, no MuJoCo); the model files live in ``model/``.
"""

from __future__ import annotations

from ega.api import EmbodimentSpec, Registry, hookimpl
from ega.embodiments.rx60_parallel.robot import CAPABILITIES, NAME, SUMMARY, Rx60Parallel

__all__ = ["Rx60Parallel", "ega_register_embodiments"]


def _factory() -> Rx60Parallel:
    return Rx60Parallel()


@hookimpl
def ega_register_embodiments(register: Registry[EmbodimentSpec]) -> None:
    """Register ``rx60_parallel``."""
    register.add(EmbodimentSpec(NAME, SUMMARY, _factory, metadata={
        **CAPABILITIES.as_metadata(),
        "dof": 6,
        "hand": "Schunk PowerCube PG70 (2 jaws, 0–34 mm each)",
    }))

"""Built-in embodiment ``armar3``: ARMAR-III's right arm and five-finger pneumatic hand.

Registered through the ``ega`` entry-point group like any third-party plugin. Importing this
module is cheap (numpy only: no pinocchio, no MuJoCo); the model files live in ``model/``.
"""

from __future__ import annotations

from ega.api import EmbodimentSpec, Registry, hookimpl
from ega.embodiments.armar3_hand.robot import CAPABILITIES, NAME, SUMMARY, Armar3Hand

__all__ = ["Armar3Hand", "ega_register_embodiments"]


def _factory() -> Armar3Hand:
    return Armar3Hand()


@hookimpl
def ega_register_embodiments(register: Registry[EmbodimentSpec]) -> None:
    """Register ``armar3``."""
    register.add(EmbodimentSpec(NAME, SUMMARY, _factory, metadata={
        **CAPABILITIES.as_metadata(),
        "dof": 7,
        "hand": "ARMAR-III five-finger hand (11 joints, 6 pneumatic actuators)",
    }))

"""The ``oracle`` vision backend: 3D edge primitives straight from the simulator's geometry.

A built-in plugin registered through the ``ega`` entry-point group like any third-party one.
Importing this package is cheap; MuJoCo is imported only when the factory builds the backend.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ega.api import Registry, VisionBackendSpec, hookimpl
from ega.vision_backends.oracle.params import NoiseParams, OracleParams

if TYPE_CHECKING:
    from ega.vision_backends.oracle.backend import OracleBackend

__all__ = ["NoiseParams", "OracleBackend", "OracleParams", "ega_register_vision_backends",
           "make_backend"]

SUMMARY = ("simulator ground truth: visible sharp edges and silhouettes of the MuJoCo geometry, "
           "colours from the rendered image, optional noise (an upper bound for stereo)")


def make_backend(params: OracleParams | None = None) -> OracleBackend:
    """An :class:`OracleBackend` with ``params`` (defaults: :class:`OracleParams`)."""
    from ega.vision_backends.oracle.backend import OracleBackend

    return OracleBackend(params or OracleParams())


def __getattr__(name: str) -> object:
    if name == "OracleBackend":
        from ega.vision_backends.oracle.backend import OracleBackend

        return OracleBackend
    raise AttributeError(name)


@hookimpl
def ega_register_vision_backends(register: Registry[VisionBackendSpec]) -> None:
    """Register the ``oracle`` backend."""
    register.add(VisionBackendSpec("oracle", SUMMARY, make_backend))

"""The ``stereo`` vision backend: the early-cognitive-vision front end (DESIGN §9).

Rectification → monogenic filter → intrinsic dimensionality → sparse 2D primitives → stereo
correspondence → 3D primitives by plane intersection → contours. Importing this package is cheap;
the pipeline (numpy, scipy, OpenCV) is imported when the backend is built.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ega.api import Registry, VisionBackendSpec, hookimpl

if TYPE_CHECKING:
    from ega.vision_backends.stereo.pipeline import StereoBackend

SUMMARY = ("early-cognitive-vision stereo: monogenic edge primitives, multi-modal matching, "
           "3D by plane intersection, contours")


def make_backend() -> StereoBackend:
    """The ``stereo`` backend with default parameters."""
    from ega.vision_backends.stereo.pipeline import StereoBackend

    return StereoBackend()


@hookimpl
def ega_register_vision_backends(register: Registry[VisionBackendSpec]) -> None:
    """Register the ``stereo`` backend."""
    register.add(VisionBackendSpec("stereo", SUMMARY, make_backend))

"""ega: grasp unknown objects from co-planar, co-coloured 3D edges.

Plugins import :data:`hookimpl` from here::

    from ega import hookimpl
"""

from ega._version import __version__
from ega.plugins.hookspecs import hookimpl

__all__ = ["__version__", "hookimpl"]

"""The plugin hooks of ``ega``: every hook is a ``register`` hook that adds to a typed registry.

A plugin is a module (or object) with functions marked ``@ega.hookimpl``, published through the
``ega`` entry-point group::

    [project.entry-points.ega]
    mybot = "ega_mybot.plugin"

The built-in embodiments, backends, rankers and grasp sources are plugins of exactly this
kind.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import pluggy

if TYPE_CHECKING:
    from ega.plugins.registry import Registry
    from ega.specs import EmbodimentSpec, GraspSourceSpec, RankerSpec, VisionBackendSpec

PROJECT = "ega"
hookspec = pluggy.HookspecMarker(PROJECT)
hookimpl = pluggy.HookimplMarker(PROJECT)


@hookspec
def ega_register_embodiments(register: Registry[EmbodimentSpec]) -> None:
    """Register embodiments: call ``register.add(EmbodimentSpec(name, summary, factory))``.

    :param register: the embodiment registry; a duplicate name is an error naming both plugins.
    """


@hookspec
def ega_register_vision_backends(register: Registry[VisionBackendSpec]) -> None:
    """Register vision backends: call ``register.add(VisionBackendSpec(name, summary, factory))``.

    :param register: the vision-backend registry.
    """


@hookspec
def ega_register_rankers(register: Registry[RankerSpec]) -> None:
    """Register grasp rankers: call ``register.add(RankerSpec(name, summary, factory))``.

    :param register: the ranker registry.
    """


@hookspec
def ega_register_grasp_sources(register: Registry[GraspSourceSpec]) -> None:
    """Register grasp sources: call ``register.add(GraspSourceSpec(name, summary, factory))``.

    :param register: the grasp-source registry (``ega run --grasp-source NAME[:ARGUMENT]``).
    """

"""Plugins: the hook specifications, the typed registries and the plugin manager.

``ega.api`` is what plugin authors import. This package may import the core types
(``ega.specs``, ``ega.errors``) and nothing above them: plugins are found through entry
points, never imported by name here.
"""

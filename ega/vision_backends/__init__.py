"""Built-in vision backends (each a plugin registered through the ``ega`` entry-point group)."""

"""Built-in embodiments (each a plugin registered through the ``ega`` entry-point group)."""

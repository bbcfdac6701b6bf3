"""``python -m ega.cli``: the same as the ``ega`` command."""

from ega.cli import main

main()

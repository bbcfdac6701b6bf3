"""The per-user cache of generated files: convex decompositions, free-hand models.

One directory, ``$EGA_CACHE_DIR`` when set, else the platform's user cache directory
(``platformdirs.user_cache_dir("ega")``: ``~/.cache/ega`` on Linux). Entries are named by a
hash of their content or inputs, so two users, two versions or two parallel bench workers
never read each other's files, and a stale entry is never reused.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

import platformdirs


def cache_dir() -> Path:
    """The cache directory (not created here)."""
    env = os.environ.get("EGA_CACHE_DIR")
    return Path(env) if env else Path(platformdirs.user_cache_dir("ega"))


def write_cached(text: str, kind: str, stem: str, suffix: str) -> Path:
    """Write ``text`` once to ``CACHE/kind/<stem>-<sha1 of text>suffix`` (atomically, so
    parallel workers can share it) and return its path."""
    digest = hashlib.sha1(text.encode()).hexdigest()[:12]
    folder = cache_dir() / kind
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{stem.replace('+', '_')}-{digest}{suffix}"
    if not path.is_file():
        tmp = path.with_suffix(f".{os.getpid()}.tmp")
        tmp.write_text(text, encoding="utf-8")
        os.replace(tmp, path)
    return path

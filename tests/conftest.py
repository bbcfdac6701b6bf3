"""Shared test set-up: offscreen MuJoCo, and a fresh plugin manager per test that wants one."""

from __future__ import annotations

import os
import tempfile

os.environ.setdefault("MUJOCO_GL", "egl")
# mesh decompositions are cached here, not in the user's cache directory
os.environ.setdefault("EGA_CACHE_DIR", tempfile.mkdtemp(prefix="ega-test-cache-"))

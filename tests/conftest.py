"""Shared test set-up: offscreen MuJoCo, and a fresh plugin manager per test that wants one."""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")

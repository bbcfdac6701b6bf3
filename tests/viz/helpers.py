"""Decoding recorded meshcat objects in tests."""

from __future__ import annotations

import numpy as np

from ega.viz import SceneRecording


def attribute(rec: SceneRecording, path: str, name: str) -> np.ndarray:
    """(V, 3) float32 attribute (``position``, ``color``) of the geometry at ``path``."""
    obj = rec.object_at(path)
    assert obj is not None, f"no object at {path}"
    arr = obj["object"]["geometries"][0]["data"]["attributes"][name]["array"]
    return np.frombuffer(arr.data, dtype=np.float32).reshape(-1, 3)


def material_color(rec: SceneRecording, path: str) -> int:
    """The 0xRRGGBB colour of the material at ``path``."""
    obj = rec.object_at(path)
    assert obj is not None, f"no object at {path}"
    return int(obj["object"]["materials"][0]["color"])


def object_type(rec: SceneRecording, path: str) -> str:
    """three.js type of the object at ``path`` (``Mesh``, ``LineSegments``)."""
    obj = rec.object_at(path)
    assert obj is not None, f"no object at {path}"
    return str(obj["object"]["object"]["type"])

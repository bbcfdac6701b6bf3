"""The colour sides of the output follow ega.primitives' definition: ``color_left`` is the
colour on the side s = normalize((C − X) × Θ), C the left camera centre."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from ega.specs import Capture
from ega.vision_backends.stereo.pipeline import StereoBackend

from .synthetic import Polygon, quad, render, rig, tilted_quad

RED = (0.85, 0.15, 0.1)
GREEN = (0.1, 0.7, 0.2)


def _scene(kind: str):
    if kind == "rectified":
        calib = rig()
        T = np.eye(4)
    else:
        T = np.eye(4)
        T[:3, :3] = cv2.Rodrigues(np.array([1.2, -0.4, 0.3]))[0]
        T[:3, 3] = (0.5, 0.1, 0.8)
        calib = rig(T, cv2.Rodrigues(np.radians([1.0, 2.0, -0.5]))[0],
                    np.array([-0.12, 0.003, -0.002]))
    # a red quad in front of a larger green one: edges red|green and green|grey
    back = quad((0.0, 0.0, 1.3), (0.3, 0.05, 0.0), (-0.05, 0.22, 0.05), GREEN)
    front = tilted_quad(1.0, RED)
    polys = [Polygon(p.corners @ T[:3, :3].T + T[:3, 3], p.color) for p in (back, front)]
    return calib, polys


def _colour_at(calib, polys, points):
    """Colour of the topmost polygon seen at the left pixels of ``points`` (painter's order)."""
    uv = calib.left.project(points)
    out = np.tile(np.array([0.5, 0.5, 0.5]), (len(points), 1))
    for poly in polys:
        corners = calib.left.project(poly.corners).astype(np.float32)
        inside = np.array([cv2.pointPolygonTest(corners, (float(u), float(v)), True) > 1.5
                           for u, v in uv])
        out[inside] = poly.color
    return out


@pytest.mark.parametrize("kind", ["rectified", "unrectified"])
def test_colour_left_is_on_side_s(kind: str) -> None:
    calib, polys = _scene(kind)
    res = StereoBackend().run(Capture(render(calib.left, polys), render(calib.right, polys),
                                      calib))
    prims = res.primitives
    assert len(prims) > 80
    s = prims.side_normals()
    depth = np.linalg.norm(prims.position - prims.camera_position, axis=1)
    step = (4.0 * depth / 540.0)[:, None]  # about 4 px in the image
    on_s = _colour_at(calib, polys, prims.position + step * s)
    on_minus_s = _colour_at(calib, polys, prims.position - step * s)
    differ = np.linalg.norm(on_s - on_minus_s, axis=1) > 0.2
    assert differ.sum() > 60
    err_left = np.linalg.norm(prims.color_left - on_s, axis=1)[differ]
    err_right = np.linalg.norm(prims.color_right - on_minus_s, axis=1)[differ]
    assert np.mean(err_left < 0.15) > 0.95 and np.mean(err_right < 0.15) > 0.95
    # flipping Θ swaps the sides: the definition, not an accident of the sign
    swapped = np.linalg.norm(prims.color_left - on_minus_s, axis=1)[differ]
    assert np.mean(swapped < 0.15) < 0.05

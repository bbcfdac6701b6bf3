"""EGA 1 rolled on a round body: a bar lying on the floor, seen obliquely, gives two silhouettes
whose plane faces the camera; the rolled EGA 1 closes level across the bar from above."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from ega.camera import CameraModel
from ega.geometry.hypotheses import generate
from ega.geometry.params import EgaParams
from ega.geometry.synthetic import EdgeSceneBuilder
from ega.surfaces import SeenSurface

R = 0.015  # bar radius [m]; the axis along world y at height R
HALF = 0.05  # half the bar's length [m]
C = np.array([-0.5, 0.0, 0.6])  # the camera, looking at the bar from the side and above
W, H, F = 320, 240, 400.0
ORANGE = (0.9, 0.47, 0.09)
PARAMS = EgaParams(grasp_depth=0.02, encompass_tilts=(), parents_per_pair=1)


def camera() -> CameraModel:
    z = -C / np.linalg.norm(C)  # optical axis towards the origin
    x = np.cross(z, [0.0, 0.0, 1.0])
    x /= np.linalg.norm(x)
    T = np.eye(4)
    T[:3, :3] = np.column_stack([x, np.cross(z, x), z])
    T[:3, 3] = C
    return CameraModel(np.array([[F, 0, W / 2 - 0.5], [0, F, H / 2 - 0.5], [0, 0, 1]]), W, H, T)


def depth_of_bar(cam: CameraModel, flat: bool = False) -> np.ndarray:
    """Depth along the optical axis of the floor and the bar (``flat``: a plank through its
    silhouettes instead, whose face is the silhouettes' plane)."""
    u, v = np.meshgrid(np.arange(W), np.arange(H))
    d = cam.rays(np.column_stack([u.ravel(), v.ravel()]))
    t = np.where(d[:, 2] < 0, -C[2] / d[:, 2], np.inf)  # the floor
    if flat:
        a, b = silhouettes()
        n = np.cross(b - a, [0.0, 1.0, 0.0])
        s = ((a - C) @ n) / (d @ n)
        p = C + s[:, None] * d
        on = (s > 0) & (np.abs(p[:, 1]) <= HALF) & ((p - a) @ (b - a) >= 0) & (
            (p - b) @ (a - b) >= 0)
    else:  # the cylinder (x)^2 + (z - R)^2 = R^2
        oc = C - np.array([0.0, 0.0, R])
        qa = d[:, 0] ** 2 + d[:, 2] ** 2
        qb = 2 * (oc[0] * d[:, 0] + oc[2] * d[:, 2])
        qc = oc[0] ** 2 + oc[2] ** 2 - R * R
        disc = qb * qb - 4 * qa * qc
        s = np.where(disc >= 0, (-qb - np.sqrt(np.maximum(disc, 0))) / (2 * qa), np.inf)
        on = (disc >= 0) & (s > 0) & (np.abs(C[1] + s * d[:, 1]) <= HALF)
    t = np.where(on & (s < t), s, t)
    axis = cam.T_world_camera[:3, 2]
    return (t * (d @ axis)).reshape(H, W).astype(np.float32)


def silhouettes() -> tuple[np.ndarray, np.ndarray]:
    """The two points of the bar's cross-section (y = 0) where the camera's rays touch it."""
    centre = np.array([0.0, R])
    c = np.array([C[0], C[2]]) - centre
    dist = np.linalg.norm(c)
    base, spread = np.arctan2(c[1], c[0]), np.arccos(R / dist)
    pts = [centre + R * np.array([np.cos(base + s), np.sin(base + s)]) for s in (-spread, spread)]
    return tuple(np.array([p[0], 0.0, p[1]]) for p in pts)  # type: ignore[return-value]


def bar_primitives(flat: bool = False):
    a, b = silhouettes()
    builder = EdgeSceneBuilder(C, 0.005)
    along = np.array([0.0, 0.03, 0.0])
    centre = (a + b) / 2
    builder.edge(a - along, a + along, centre, ORANGE)
    builder.edge(b - along, b + along, centre, ORANGE)
    cam = camera()
    return builder.build().with_surface(SeenSurface(depth_of_bar(cam, flat), cam, "test"))


def ega1(prims, params=PARAMS):
    o = generate(prims, ega_params=params).oppositions
    return o.take(o.ega == 1)


def test_the_silhouettes_plane_faces_the_camera_and_its_ega1_leans():
    plain = ega1(bar_primitives(), replace(PARAMS, roll_round=False))
    assert len(plain) == 3  # one pair, at the full depth and drawn back twice
    assert np.all(plain.tcp[:, 2, 2] > -0.9)  # leaning more than 25° from straight down


def test_a_round_body_also_gets_the_rolled_ega1_closing_level_from_above():
    plain = ega1(bar_primitives(), replace(PARAMS, roll_round=False))
    grasps = ega1(bar_primitives())
    assert len(grasps) == 2 * len(plain)
    rolled = grasps.take(np.arange(len(plain), len(grasps)))
    np.testing.assert_allclose(rolled.tcp[:, :3, 2], [[0, 0, -1]] * 3, atol=1e-9)
    np.testing.assert_allclose(np.abs(rolled.tcp[:, 0, 0]), 1.0, atol=1e-9)  # across the bar
    np.testing.assert_allclose(rolled.aperture, plain.aperture)
    centre = plain.tcp[0, :3, 3]  # the silhouettes' middle: near the bar's axis
    assert np.linalg.norm(centre - [0.0, centre[1], R]) < 0.1 * R
    lifts = [0.0, *(f * PARAMS.grasp_depth for f in PARAMS.encompass_lifts)]
    np.testing.assert_allclose(rolled.tcp[:, 2, 3], centre[2] + np.array(lifts), atol=1e-9)


@pytest.mark.parametrize("case", ["flat", "unseen"])
def test_a_flat_face_or_an_unseen_middle_is_not_rolled(case):
    prims = bar_primitives(flat=case == "flat")
    if case == "unseen":
        depth = np.full((H, W), np.nan, np.float32)
        prims = prims.with_surface(SeenSurface(depth, prims.surface.camera))
    assert len(ega1(prims)) == 3

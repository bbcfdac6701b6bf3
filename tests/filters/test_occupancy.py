"""The planning world's occupancy map and the virtual-finger room check, on a synthetic view:
a camera 1 m above the floor looking straight down at a solid box and a hollow cup."""

from __future__ import annotations

import numpy as np
import pytest

from ega.camera import CameraModel
from ega.geometry.oppositions import CLOSE, OPEN, Oppositions
from ega.primitives import PrimitiveSet
from ega.robot.clearance import has_room
from ega.robot.occupancy import (
    EDGE,
    FREE,
    HIDDEN,
    SUPPORT,
    SURFACE,
    UNKNOWN,
    OccupancyParams,
    Support,
    build_occupancy,
)
from ega.surfaces import SeenSurface, decode_depth, encode_depth

W, H, F = 320, 240, 300.0
BOX = (0.0, 0.0, 0.05, 0.10)  # centre x, y, half-size, height [m]
CUP = (0.2, 0.0, 0.04, 0.08, 0.004)  # centre x, y, radius, height, wall [m]
REGION = np.array([[-0.15, -0.15, 0.0], [0.3, 0.15, 0.2]])
FLOOR = Support((-1.0, -1.0, -0.1), (1.0, 1.0, 0.0))


def camera() -> CameraModel:
    T = np.eye(4)
    T[:3, :3] = np.diag([1.0, -1.0, -1.0])  # x right, y down = −y world, z forward = down
    T[:3, 3] = (0.1, 0.0, 1.0)
    K = np.array([[F, 0, W / 2 - 0.5], [0, F, H / 2 - 0.5], [0, 0, 1]])
    return CameraModel(K, W, H, T)


def scene_depth(cam: CameraModel) -> np.ndarray:
    """Exact depth of floor, box and cup along each pixel's ray (ray casting)."""
    u, v = np.meshgrid(np.arange(W), np.arange(H))
    rays = cam.rays(np.column_stack([u.ravel(), v.ravel()]))
    C = cam.position
    best = np.full(len(rays), np.inf)

    def hit_plane(z0: float, inside) -> None:
        t = (z0 - C[2]) / rays[:, 2]
        p = C + t[:, None] * rays
        ok = (t > 0) & inside(p) & (t < best)
        best[ok] = t[ok]

    bx, by, bh, bz = BOX
    hit_plane(0.0, lambda p: np.ones(len(p), bool))
    hit_plane(bz, lambda p: (abs(p[:, 0] - bx) <= bh) & (abs(p[:, 1] - by) <= bh))
    cx, cy, r, ch, wall = CUP
    rho = lambda p: np.hypot(p[:, 0] - cx, p[:, 1] - cy)  # noqa: E731
    hit_plane(ch, lambda p: (rho(p) <= r) & (rho(p) >= r - wall))  # the rim
    hit_plane(0.005, lambda p: rho(p) < r - wall)  # the cup's bottom, seen through the opening
    depth = best * rays[:, 2] * -1.0  # distance along the optical axis (world −z)
    return depth.reshape(H, W).astype(np.float32)


@pytest.fixture(scope="module")
def surface() -> SeenSurface:
    cam = camera()
    return SeenSurface(scene_depth(cam), cam, "synthetic")


@pytest.fixture(scope="module")
def grid(surface):
    return build_occupancy(surface, REGION, None, [FLOOR], OccupancyParams(hidden_depth=0.01))


def test_surfaces_hidden_band_free_and_unknown(grid):
    bx, by, _, bz = BOX
    state = grid.state_at(np.array([
        [bx, by, bz + 0.001],    # the box top
        [bx, by, bz - 0.007],    # just behind it: the hidden band
        [bx, by, bz - 0.05],     # deep inside the box: unknown
        [bx, by, bz + 0.05],     # above it: seen free
        [0.0, 0.12, 0.05],       # beside the box, in front of the floor: free
    ]))
    assert list(state) == [SURFACE, HIDDEN, UNKNOWN, FREE, FREE]


def test_the_floor_is_left_to_its_support_box(grid):
    assert grid.state_at(np.array([[0.0, 0.12, 0.002]]))[0] == SUPPORT
    assert grid.counts()["surface"] > 100
    assert np.all(grid.occupied_centres()[:, 2] >= 0.005)  # the box stands for the floor


def test_fingers_that_reach_into_the_support_have_no_room(grid):
    # EGA 2 on the cup's inner bottom circle: the closed fingers would go into the table
    cx, cy, r, _, wall = CUP
    cup = _edges((cx - r + wall, cy, 0.005), (cx + r - wall, cy, 0.005))
    bottom = _grasp((cx, cy, 0.005), (1, 0, 0), (0, 0, -1), 0.0, 2 * (r - wall), 2, OPEN)
    assert not has_room(bottom, grid, cup, grasp_depth=0.02)[0]


def test_edges_are_kept_where_no_depth_was_measured(surface):
    nan = SeenSurface(np.full((H, W), np.nan, np.float32), surface.camera)
    g = build_occupancy(nan, REGION, np.array([[0.05, 0.05, 0.1]]), [FLOOR])
    assert g.state_at(np.array([[0.05, 0.05, 0.1]]))[0] == EDGE
    assert g.counts().get("surface", 0) == 0


def test_a_too_large_region_is_refused_with_its_size(surface):
    with pytest.raises(ValueError, match="max_voxels"):
        build_occupancy(surface, np.array([[-5, -5, 0], [5, 5, 2]]), None, [],
                        OccupancyParams(resolution=0.001))


def test_depth_round_trips_through_the_memory_encoding(surface):
    back = decode_depth(encode_depth(surface.depth))
    assert back.shape == surface.depth.shape
    assert np.nanmax(np.abs(back - surface.depth)) <= 0.0005 + 1e-6


def _grasp(P, X, Z, aperture, parent_distance, ega, sense=CLOSE) -> Oppositions:
    X, Z = np.asarray(X, float), np.asarray(Z, float)
    T = np.eye(4)
    T[:3, 0], T[:3, 2], T[:3, 1] = X, Z, np.cross(Z, X)
    T[:3, 3] = P
    return Oppositions(tcp=T[None], aperture=np.array([aperture]),
                       sense=np.array([sense], np.int8), ega=np.array([ega], np.int8),
                       parents=np.array([[0, 1]]), contours=np.array([[0, 1]]),
                       normal=np.array([[0.0, 0.0, 1.0]]),
                       parent_distance=np.array([parent_distance]), source=np.array([0]))


def _edges(a, b) -> PrimitiveSet:
    """Two straight contours along y through the points a and b."""
    ys = np.linspace(-0.04, 0.04, 9)
    pa = np.column_stack([np.full(9, a[0]), a[1] + ys, np.full(9, a[2])])
    pb = np.column_stack([np.full(9, b[0]), b[1] + ys, np.full(9, b[2])])
    return PrimitiveSet.from_arrays(np.vstack([pa, pb]), np.tile([0.0, 1.0, 0.0], (18, 1)),
                                    [np.arange(9), np.arange(9, 18)], np.array([0.1, 0, 1]))


def test_ega2_needs_an_empty_inside(grid):
    down = (0.0, 0.0, -1.0)
    bx, by, bh, bz = BOX
    box = _edges((bx - bh, by, bz), (bx + bh, by, bz))
    on_box = _grasp((bx, by, bz), (1, 0, 0), down, 0.0, 2 * bh, 2, OPEN)
    assert not has_room(on_box, grid, box, grasp_depth=0.02)[0]
    cx, cy, r, ch, _ = CUP
    cup = _edges((cx - r, cy, ch), (cx + r, cy, ch))
    in_cup = _grasp((cx, cy, ch), (1, 0, 0), down, 0.0, 2 * r, 2, OPEN)
    assert has_room(in_cup, grid, cup, grasp_depth=0.02)[0]
    # a narrow pair on the solid top (2 cm apart, a bar's two silhouettes): the cells around
    # its own contours do not let the opening through, as they do the fingertips
    narrow = _edges((bx - 0.01, by, bz), (bx + 0.01, by, bz))
    between = _grasp((bx, by, bz), (1, 0, 0), down, 0.0, 0.02, 2, OPEN)
    assert not has_room(between, grid, narrow, grasp_depth=0.02)[0]


def test_ega1_beside_a_box_has_room_and_not_when_too_tight(grid):
    bx, by, bh, bz = BOX
    box = _edges((bx - bh, by, bz), (bx + bh, by, bz))
    down = (0.0, 0.0, -1.0)
    around = _grasp((bx, by, bz), (1, 0, 0), down, 2 * bh + 0.02, 2 * bh, 1)
    assert has_room(around, grid, box, grasp_depth=0.02)[0]
    # fingers inside the box's outline go into its top face
    inside = _grasp((bx, by, bz), (1, 0, 0), down, 2 * bh - 0.04, 2 * bh, 1)
    assert not has_room(inside, grid, box, grasp_depth=0.02)[0]


def test_ega3_pinch_fits_a_thin_rim_not_a_solid_edge(grid):
    down = (0.0, 0.0, -1.0)
    bx, by, bh, bz = BOX
    box = _edges((bx + bh, by, bz), (bx - bh, by, bz))
    on_box_edge = _grasp((bx + bh, by, bz), (-1, 0, 0), down, 0.03, 2 * bh, 3)
    assert not has_room(on_box_edge, grid, box, grasp_depth=0.02)[0]
    cx, cy, r, ch, wall = CUP
    cup = _edges((cx + r - wall / 2, cy, ch), (cx - r, cy, ch))
    on_rim = _grasp((cx + r - wall / 2, cy, ch), (-1, 0, 0), down, 0.03, 2 * r, 3)
    assert has_room(on_rim, grid, cup, grasp_depth=0.02)[0]


def test_ega4_lower_finger_needs_space_seen_free(grid):
    bx, by, bh, bz = BOX
    box = _edges((bx + bh, by, bz), (bx - bh, by, bz))
    # fingers above and below the top face, approaching its +x edge from outside (−x into it)
    side = _grasp((bx + bh, by, bz), (0, 0, 1), (-1, 0, 0), 0.03, 2 * bh, 4)
    assert not has_room(side, grid, box, grasp_depth=0.02)[0]
    # the same grasp with its lower finger in the open, above the floor beside the box
    outside = _grasp((bx + bh + 0.05, by, 0.06), (0, 0, 1), (1, 0, 0), 0.03, 2 * bh, 4)
    assert has_room(outside, grid, box, grasp_depth=0.02)[0]


def test_the_funnel_names_every_rejecting_filter_in_order():
    from ega.robot.filters import FilterResult
    from ega.timing import StageTimer

    verdict = np.array(["outside_roi"] * 3 + ["no_room"] * 2 + ["accepted"])
    r = FilterResult(verdict, np.zeros((6, 1)), np.zeros((6, 1)), {}, [5], StageTimer())
    assert r.funnel() == "6 hypotheses, 3 outside roi, 2 no room, 1 accepted"


def _rim_arcs(cx: float, cy: float, z: float, r: float, ends: list[float]) -> PrimitiveSet:
    """Two contours along a circle of radius r (the rim), ±20° around the azimuths ``ends``."""
    arcs = [a + np.radians(np.linspace(-20, 20, 9)) for a in ends]
    pos = np.vstack([np.column_stack([cx + r * np.cos(t), cy + r * np.sin(t), np.full(9, z)])
                     for t in arcs])
    tangent = np.vstack([np.column_stack([-np.sin(t), np.cos(t), np.zeros(9)]) for t in arcs])
    return PrimitiveSet.from_arrays(pos, tangent, [np.arange(9), np.arange(9, 18)],
                                    np.array([0.1, 0, 1]))


def test_ega1_across_a_rims_chord_puts_its_jaws_on_the_rim(grid):
    """A 62 mm chord of the 80 mm cup's rim in a 68 mm opening: beside the chord's ends the
    rim reaches 37 mm out, into the jaws. The voxels there lie within the contact exemption of
    the rim's own contour; the measured surface points at full resolution do not."""
    from ega.robot.clearance import jaws_clear
    from ega.robot.occupancy import OccupancyMap

    cx, cy, r, ch, _ = CUP
    d_p = 0.062
    c = float(np.sqrt(r * r - (d_p / 2) ** 2))  # the chord's distance from the axis
    ends = [float(np.arctan2(c, d_p / 2)), float(np.arctan2(c, -d_p / 2))]
    rim = _rim_arcs(cx, cy, ch, r, ends)
    down = (0.0, 0.0, -1.0)
    chord = _grasp((cx, cy + c, ch + 0.002), (1, 0, 0), down, d_p + 0.006, d_p, 1)
    assert len(grid.surface_points) > 1000
    assert not jaws_clear(chord, grid.surface_points, 0.02)[0]
    assert not has_room(chord, grid, rim, grasp_depth=0.02)[0]
    voxels_only = OccupancyMap(grid.lower, grid.resolution, grid.state)
    assert has_room(chord, voxels_only, rim, grasp_depth=0.02)[0]
    # across the rim's diameter the jaws pass outside it
    across = _grasp((cx, cy, ch + 0.002), (1, 0, 0), down, 2 * r + 0.012, 2 * r, 1)
    assert jaws_clear(across, grid.surface_points, 0.02)[0]
    bx, by, bh, bz = BOX
    around = _grasp((bx, by, bz), (1, 0, 0), down, 2 * bh + 0.02, 2 * bh, 1)
    assert jaws_clear(around, grid.surface_points, 0.02)[0]

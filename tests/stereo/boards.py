"""Synthetic chessboard stereo pairs: a planar board projected with known K, R, T (supersampled
``cv2.warpPerspective``, area-averaged down)."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

W, H = 640, 480
K_LEFT = np.array([[540.0, 0, 319.5], [0, 540.0, 239.5], [0, 0, 1]])
K_RIGHT = np.array([[548.0, 0, 324.0], [0, 546.0, 236.0], [0, 0, 1]])
R_LR = cv2.Rodrigues(np.radians([0.8, -1.5, 0.4]))[0]
T_LR = np.array([-0.12, 0.002, 0.001])
COLS, ROWS, SQUARE = 9, 6, 0.03  # inner corners, square [m]
SS = 4
PPM = 2000.0  # texture pixels per metre


def board_texture() -> tuple[np.ndarray, np.ndarray]:
    """The board image (white margin of one square) and the 3×3 map board metres → texture."""
    nx, ny = COLS + 1, ROWS + 1  # squares
    margin = SQUARE
    sq = int(round(SQUARE * PPM))
    tex = np.full((int((ny * SQUARE + 2 * margin) * PPM), int((nx * SQUARE + 2 * margin) * PPM)),
                  235, np.uint8)
    m = int(round(margin * PPM))
    for j in range(ny):
        for i in range(nx):
            if (i + j) % 2 == 0:
                tex[m + j * sq:m + (j + 1) * sq, m + i * sq:m + (i + 1) * sq] = 20
    # inner corner (0, 0) sits one square in from the board's outer corner
    A = np.array([[PPM, 0, (margin + SQUARE) * PPM - 0.5], [0, PPM, (margin + SQUARE) * PPM - 0.5],
                  [0, 0, 1]])
    return tex, A


def render_board(K: np.ndarray, R: np.ndarray, t: np.ndarray, tex: np.ndarray,
                 A: np.ndarray) -> np.ndarray:
    """(H, W) uint8 view of the board with pose (R, t) (board → camera)."""
    H_img = K @ np.column_stack([R[:, 0], R[:, 1], t]) @ np.linalg.inv(A)
    S = np.array([[SS, 0, (SS - 1) / 2], [0, SS, (SS - 1) / 2], [0, 0, 1]])
    big = cv2.warpPerspective(tex, S @ H_img, (W * SS, H * SS), flags=cv2.INTER_LINEAR,
                              borderMode=cv2.BORDER_CONSTANT, borderValue=128)
    return cv2.resize(big, (W, H), interpolation=cv2.INTER_AREA)


def board_poses(n: int = 10, seed: int = 3) -> list[tuple[np.ndarray, np.ndarray]]:
    """Board poses (R, t) in the left camera frame, all fully visible in both cameras."""
    rng = np.random.default_rng(seed)
    poses = []
    centre = np.array([COLS - 1, ROWS - 1, 0]) * SQUARE / 2
    while len(poses) < n:
        R = cv2.Rodrigues(np.radians(rng.uniform(-30, 30, 3) * [1, 1, 0.5]))[0]
        c = np.array([rng.uniform(-0.08, 0.02), rng.uniform(-0.06, 0.06), rng.uniform(0.55, 0.9)])
        t = c - R @ centre
        ok = True
        for K, Rc, tc in ((K_LEFT, np.eye(3), np.zeros(3)), (K_RIGHT, R_LR, T_LR)):
            corners = np.array([[-2, -2, 0], [COLS + 1, -2, 0], [-2, ROWS + 1, 0],
                                [COLS + 1, ROWS + 1, 0]]) * SQUARE
            pc = (corners @ R.T + t) @ Rc.T + tc
            uv = pc @ K.T
            uv = uv[:, :2] / uv[:, 2:]
            ok &= bool(np.all((uv > 5) & (uv < [W - 5, H - 5])))
        if ok:
            poses.append((R, t))
    return poses


def write_board_pairs(folder: Path, n: int = 10, out_of_view: bool = True) -> None:
    """``left_XX.png`` / ``right_XX.png`` for ``n`` poses, plus one pair without the board."""
    tex, A = board_texture()
    poses = board_poses(n)
    if out_of_view:
        poses.append((np.eye(3), np.array([2.0, 0.0, 0.7])))  # far off to the side
    for k, (R, t) in enumerate(poses):
        left = render_board(K_LEFT, R, t, tex, A)
        right = render_board(K_RIGHT, R_LR @ R, R_LR @ t + T_LR, tex, A)
        cv2.imwrite(str(folder / f"left_{k:02d}.png"), left)
        cv2.imwrite(str(folder / f"right_{k:02d}.png"), right)

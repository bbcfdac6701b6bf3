"""The primitives file ``ega.primitives/1`` (schema: ``docs/schemas/ega.primitives-1.json``).

Positions in metres in the world frame; ``direction`` any non-zero vector (normalised on read);
colours RGB in [0, 1]; ``pixel`` the optional (u, v) of the left-image source. ``color_left`` is
the colour on the side s = normalize((C − X) × direction), C = ``camera.position``. The optional
``direction_sigma`` [rad] and ``position_sigma`` [m] are a backend's 1-σ uncertainties; a file
gives them for every primitive or for none (then the set has ``None``).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from ega.errors import InputError
from ega.io.jsonio import load_json, number, vectors, write_json
from ega.primitives import PrimitiveSet

FORMAT = "ega.primitives/1"


def read_primitives(path: str | Path) -> PrimitiveSet:
    """Read and validate a primitives file; bad input raises :class:`InputError`."""
    return primitives_from_dict(load_json(path, FORMAT), str(path))


def primitives_from_dict(data: dict[str, Any], source: str = "<primitives>") -> PrimitiveSet:
    """Validate the parsed JSON of a primitives file and build the set."""
    camera = data.get("camera")
    if not isinstance(camera, dict):
        raise InputError(source, "camera", "missing; expected {\"position\": [x, y, z]}")
    camera_position = vectors(source, [camera], "position", "camera", 3)[0]
    items = data.get("primitives")
    if not isinstance(items, list):
        raise InputError(source, "primitives", "missing; expected a list of primitives")
    n = len(items)
    position = vectors(source, items, "position", "primitives", 3)
    direction = vectors(source, items, "direction", "primitives", 3)
    lengths = np.linalg.norm(direction, axis=1)
    bad = np.flatnonzero(lengths < 1e-12)
    if len(bad):
        raise InputError(source, f"primitives[{bad[0]}].direction", "expected a non-zero vector")
    colours = {}
    for side in ("color_left", "color_right"):
        colours[side] = vectors(source, items, side, "primitives", 3)
    has_middle = [isinstance(p, dict) and "color_middle" in p for p in items]
    middle = 0.5 * (colours["color_left"] + colours["color_right"])
    if any(has_middle):
        given = [k for k, h in enumerate(has_middle) if h]
        middle[given] = vectors(source, [items[k] for k in given], "color_middle", "primitives", 3)
    for name, values in (*colours.items(), ("color_middle", middle)):
        outside = np.flatnonzero(np.any((values < 0) | (values > 1), axis=1))
        if len(outside):
            raise InputError(source, f"primitives[{outside[0]}].{name}",
                             f"expected RGB in [0, 1], got {values[outside[0]].tolist()}")
    phase = np.array([
        number(source, p.get("phase", 0.0), f"primitives[{k}].phase") for k, p in enumerate(items)
    ])
    pixel = np.full((n, 2), np.nan)
    with_pixel = [k for k, p in enumerate(items) if p.get("pixel") is not None]
    if with_pixel:
        pixel[with_pixel] = vectors(source, [items[k] for k in with_pixel], "pixel", "primitives",
                                    2)
    direction_sigma = _optional_sigma(source, items, "direction_sigma")
    position_sigma = _optional_sigma(source, items, "position_sigma")
    contours = data.get("contours", [])
    if not isinstance(contours, list):
        raise InputError(source, "contours", "expected a list of lists of primitive indices")
    checked = []
    for k, c in enumerate(contours):
        if not isinstance(c, list) or not all(
            isinstance(i, int) and not isinstance(i, bool) for i in c
        ):
            raise InputError(source, f"contours[{k}]", "expected a list of primitive indices")
        out_of_range = [i for i in c if not 0 <= i < n]
        if out_of_range:
            raise InputError(source, f"contours[{k}]",
                             f"index {out_of_range[0]} out of range 0..{n - 1}")
        checked.append(np.asarray(c, dtype=np.int64))
    return PrimitiveSet(
        position=position,
        direction=direction / lengths[:, None],
        phase=phase,
        color_left=colours["color_left"],
        color_middle=middle,
        color_right=colours["color_right"],
        contours=tuple(checked),
        camera_position=camera_position,
        pixel=pixel,
        direction_sigma=direction_sigma,
        position_sigma=position_sigma,
    )


def _optional_sigma(source: str, items: list[Any], name: str) -> np.ndarray | None:
    """The per-primitive non-negative number ``name``: on every primitive or on none."""
    given = [isinstance(p, dict) and name in p for p in items]
    if not any(given):
        return None
    if not all(given):
        k = given.index(False)
        raise InputError(source, f"primitives[{k}].{name}",
                         "missing; give it for every primitive or for none")
    out = np.array([number(source, p[name], f"primitives[{k}].{name}")
                    for k, p in enumerate(items)], dtype=float)
    bad = np.flatnonzero(out < 0)
    if len(bad):
        raise InputError(source, f"primitives[{bad[0]}].{name}",
                         f"expected a non-negative number, got {out[bad[0]]}")
    return out


def primitives_to_dict(prims: PrimitiveSet) -> dict[str, Any]:
    """The JSON object of a primitives file."""
    assert prims.pixel is not None  # PrimitiveSet.__post_init__ fills it
    items = []
    for k in range(len(prims)):
        item: dict[str, Any] = {
            "position": prims.position[k].tolist(),
            "direction": prims.direction[k].tolist(),
            "phase": float(prims.phase[k]),
            "color_left": prims.color_left[k].tolist(),
            "color_middle": prims.color_middle[k].tolist(),
            "color_right": prims.color_right[k].tolist(),
        }
        if np.all(np.isfinite(prims.pixel[k])):
            item["pixel"] = prims.pixel[k].tolist()
        if prims.direction_sigma is not None:
            item["direction_sigma"] = float(prims.direction_sigma[k])
        if prims.position_sigma is not None:
            item["position_sigma"] = float(prims.position_sigma[k])
        items.append(item)
    return {
        "format": FORMAT,
        "camera": {"position": prims.camera_position.tolist()},
        "primitives": items,
        "contours": [c.tolist() for c in prims.contours],
    }


def write_primitives(path: str | Path, prims: PrimitiveSet) -> None:
    """Write a primitives file."""
    write_json(path, primitives_to_dict(prims))

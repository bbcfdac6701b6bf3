"""Surface texture for the simulated objects, table and floor: grain, as real surfaces have.

Flat-coloured objects leave a stereo matcher nothing to match inside their faces (the depth
there can only be filled from the edges); real cardboard, plastic, wood and ceramics have grain.
:func:`grain` makes a multiplicative luminance texture — smooth noise summed over three scales
(``GRAIN_SCALES``, in metres on the surface) — that MuJoCo maps onto any geom as a cube texture
with ``texuniform`` (``texrepeat`` repetitions per metre), so a box, a cylinder and a mesh are all
covered at the same physical scale. The rendered colour is the geom's RGB times the texture, so
an object keeps its colour on average (× :data:`MEAN`, which the oracle's colours account for).

``Scene.look`` chooses: ``textured`` (the default) or ``flat`` (the colours alone, as before).
"""

from __future__ import annotations

from functools import lru_cache
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    import mujoco

LOOKS = {"textured": "objects, table and floor with grain (stereo can match inside faces)",
         "flat": "flat colours only (the faces are textureless)"}
"""``Scene.look`` values."""
SIDE = 256
"""Texels per side of each cube face (a plane's texture has ``PLANE_TILES``² times as many)."""
TILE = 0.256
"""Surface length one texture repetition spans [m] (1 mm per texel): longer than the
library's objects, so a face shows no repeated pattern for a matcher to confuse."""
PLANE_TILES = 4
"""A plane (the floor) repeats only every ``PLANE_TILES`` × :data:`TILE`."""
GRAIN_SCALES = ((0.024, 0.45), (0.008, 0.35), (0.003, 0.20))
"""(feature size [m], relative amplitude) of the summed noise octaves: blotches, grain, fibre."""
MEAN = 0.82
"""Mean of the texture (rendered colour = geom colour × texture; ≤ 1 leaves room to brighten)."""
CONTRAST = 0.10
"""Standard deviation of the texture around :data:`MEAN`."""


def _band_noise(rng: np.random.Generator, side: int, size: float) -> NDArray[np.float64]:
    """(side, side) smooth noise with features about ``size`` texels across, unit standard
    deviation, periodic in both axes (white noise low-passed in the Fourier domain, so the
    texture tiles without seams)."""
    white = np.fft.fft2(rng.standard_normal((side, side)))
    f = np.fft.fftfreq(side)
    f2 = f[:, None] ** 2 + f[None, :] ** 2
    sigma = max(size, 1.0) / 2.0
    v = np.fft.ifft2(white * np.exp(-2.0 * (np.pi * sigma) ** 2 * f2)).real
    return v / max(float(v.std()), 1e-12)


@lru_cache(maxsize=64)
def grain(seed: int, side: int = SIDE, faces_count: int = 6) -> bytes:
    """``faces_count`` ``side``² RGB faces (six: a MuJoCo cube texture, faces stacked
    vertically) of grain with mean :data:`MEAN` and standard deviation :data:`CONTRAST`, one
    texel = :data:`TILE` / :data:`SIDE`, drawn from ``seed``."""
    rng = np.random.default_rng(seed)
    texel = TILE / SIDE
    faces = []
    for _ in range(faces_count):
        v = np.zeros((side, side))
        for size, amplitude in GRAIN_SCALES:
            v += amplitude * _band_noise(rng, side, size / texel)
        faces.append(v)
    v = np.vstack(faces)
    v = (v - v.mean()) / max(v.std(), 1e-9)
    lum = np.clip(MEAN + CONTRAST * v, 0.0, 1.0)
    return (np.repeat(lum[:, :, None], 3, axis=2) * 255.0 + 0.5).astype(np.uint8).tobytes()


def add_grain_material(spec: mujoco.MjSpec, name: str, seed: int, *, plane: bool = False
                       ) -> str:
    """Add a texture of :func:`grain` and a material using it; return the material's name
    (give it to a geom together with the geom's own ``rgba``). A cube texture, or for a
    ``plane`` geom (which MuJoCo maps 2-D textures onto) one face of it."""
    import mujoco

    kind = mujoco.mjtTexture.mjTEXTURE_2D if plane else mujoco.mjtTexture.mjTEXTURE_CUBE
    side = SIDE * PLANE_TILES if plane else SIDE
    tex = spec.add_texture(name=f"{name}_tex", type=kind, width=side,
                           height=side if plane else 6 * side, nchannel=3)
    tex.data = grain(seed, side, 1 if plane else 6)
    repeat = 1.0 / (TILE * (PLANE_TILES if plane else 1))
    mat = spec.add_material(name=f"{name}_mat", texuniform=True, texrepeat=[repeat, repeat])
    mat.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = tex.name
    return mat.name


def texture_mean(model: mujoco.MjModel, geom: int) -> NDArray[np.float64]:
    """(3,) mean RGB factor [0, 1] the texture of ``geom``'s material multiplies its colour by
    (ones when it has no texture)."""
    import mujoco

    mat = int(model.geom_matid[geom])
    if mat < 0:
        return np.ones(3)
    tex = int(model.mat_texid[mat, int(mujoco.mjtTextureRole.mjTEXROLE_RGB)])
    if tex < 0:
        return np.ones(3)
    adr, nch = int(model.tex_adr[tex]), int(model.tex_nchannel[tex])
    size = int(model.tex_width[tex]) * int(model.tex_height[tex]) * nch
    data = np.asarray(model.tex_data[adr:adr + size], dtype=np.float64).reshape(-1, nch)
    return data[:, :3].mean(axis=0) / 255.0 if nch >= 3 else np.full(3, data.mean() / 255.0)

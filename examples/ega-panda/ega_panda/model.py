"""The Franka Panda model, taken from the installed ``example-robot-data`` package.

Nothing is copied into this repository. At run time this module

1. finds the package's data directory (``<site-packages>/cmeel.prefix/share``, the root of its
   ``package://example-robot-data/...`` mesh URIs) through :mod:`importlib.metadata`;
2. writes a *derived* URDF into a cache directory: the original text plus one fixed link,
   ``tcp``, on ``panda_hand`` (DESIGN §4: Z_TCP along the fingers, X_TCP from VF1 to VF2, origin
   between the pads). Its meshes keep their ``package://`` URIs, which Pinocchio resolves with
   ``package_dirs = [share]``;
3. reads the SRDF's ``disable_collisions`` pairs (links that touch by design or never can).

:mod:`ega_panda.mjcf` builds the MuJoCo model from the same derived URDF, so the TCP frame is
the same in both models by construction.
"""

from __future__ import annotations

import hashlib
import importlib.metadata
import os
import tempfile
import xml.etree.ElementTree as ET
from functools import lru_cache
from pathlib import Path

from ega.api import EgaError

from ega_panda import params as P

DISTRIBUTION = "example-robot-data"
PACKAGE_PREFIX = "package://"
URDF_IN_SHARE = "example-robot-data/robots/panda_description/urdf/panda.urdf"
SRDF_IN_SHARE = "example-robot-data/robots/panda_description/srdf/panda.srdf"
TCP_LINK = "tcp"
"""The TCP frame's name in both models (a fixed link in the URDF, a site in the MJCF)."""
HAND_LINK = "panda_hand"
"""The hand body: its origin is the hand's mounting face on the flange."""

TCP_XML = (f'  <link name="{TCP_LINK}"/>\n'
           f'  <joint name="{TCP_LINK}_joint" type="fixed">\n'
           f'    <parent link="{HAND_LINK}"/>\n    <child link="{TCP_LINK}"/>\n'
           f'    <origin xyz="0 0 {P.TCP_IN_HAND!r}" rpy="0 0 1.5707963267948966"/>\n'
           f'  </joint>\n')
"""The ``tcp`` link: rotated +90° about the hand's z axis, so X_TCP = y_hand (the direction in
which ``panda_leftfinger`` opens) and Y_TCP = Z × X = −x_hand."""


@lru_cache(maxsize=1)
def share_dir() -> Path:
    """``<site-packages>/cmeel.prefix/share`` of the installed ``example-robot-data``."""
    try:
        dist = importlib.metadata.distribution(DISTRIBUTION)
    except importlib.metadata.PackageNotFoundError:
        raise EgaError(f"the panda embodiment needs the {DISTRIBUTION!r} package: "
                       f"pip install {DISTRIBUTION}") from None
    share = Path(str(dist.locate_file("cmeel.prefix/share")))
    if not (share / URDF_IN_SHARE).is_file():
        raise EgaError(f"{DISTRIBUTION} {dist.version} has no {URDF_IN_SHARE} under {share}")
    return share


def source_urdf() -> Path:
    """The Panda URDF as installed by ``example-robot-data`` (read only)."""
    return share_dir() / URDF_IN_SHARE


def srdf_path() -> Path:
    """The Panda SRDF as installed by ``example-robot-data``."""
    return share_dir() / SRDF_IN_SHARE


def cache_dir() -> Path:
    """Where derived model files go: ``$EGA_PANDA_CACHE``, else ``$XDG_CACHE_HOME/ega-panda``
    (default ``~/.cache/ega-panda``), else a temporary directory if that is not writable."""
    env = os.environ.get("EGA_PANDA_CACHE")
    base = Path(env) if env else \
        Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "ega-panda"
    try:
        base.mkdir(parents=True, exist_ok=True)
        probe = base / ".probe"
        probe.touch()
        probe.unlink()
        return base
    except OSError:
        fallback = Path(tempfile.gettempdir()) / f"ega-panda-{os.getuid()}"
        fallback.mkdir(parents=True, exist_ok=True)
        return fallback


def derived_urdf_text() -> str:
    """The installed Panda URDF with the ``tcp`` link added before ``</robot>``."""
    text = source_urdf().read_text()
    end = text.rfind("</robot>")
    if end < 0 or f'name="{HAND_LINK}"' not in text:
        raise EgaError(f"{source_urdf()}: not the expected Panda URDF (no {HAND_LINK!r} link)")
    return text[:end] + TCP_XML + text[end:]


@lru_cache(maxsize=1)
def urdf_path() -> Path:
    """The derived URDF (written once per content into :func:`cache_dir`, atomically)."""
    text = derived_urdf_text()
    digest = hashlib.sha256(text.encode()).hexdigest()[:12]
    path = cache_dir() / f"panda_tcp-{digest}.urdf"
    if not path.is_file():
        tmp = path.with_suffix(f".{os.getpid()}.tmp")
        tmp.write_text(text)
        os.replace(tmp, path)
    return path


@lru_cache(maxsize=1)
def disabled_collision_pairs() -> tuple[tuple[str, str], ...]:
    """The SRDF's ``disable_collisions`` link pairs (adjacent links, and links that cannot or
    always do touch)."""
    root = ET.parse(srdf_path()).getroot()
    return tuple((e.attrib["link1"], e.attrib["link2"]) for e in root.iter("disable_collisions"))


def mesh_file(uri: str) -> str:
    """An absolute path for a ``package://`` mesh URI (other paths are returned unchanged)."""
    if uri.startswith(PACKAGE_PREFIX):
        return str(share_dir() / uri[len(PACKAGE_PREFIX):])
    return uri

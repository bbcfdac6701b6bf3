"""The five-finger hand as two virtual fingers: aperture, preshapes and pneumatic commands.

VF1 is the thumb, VF2 the index and middle fingers together; ring and pinky stay tucked (fully
flexed, as in Simox's "Precision" preshape) so that the opposition is exactly thumb against
index + middle and the two outer fingers neither touch the object nor widen the hand. The
aperture is the distance between the thumb's fingertip and the mean of the index and middle
fingertips [m], computed from the hand's own joint positions with :func:`ega.api.frame_poses`
(numpy only). The six actuators take a pressure, a fraction 0…1 of the supply pressure:
torque = gain · pressure on each joint of the digit, against a return spring, with no position
loop.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ega.api import EgaError, Link, frame_poses
from ega.embodiments.armar3_hand import params as P
from ega.embodiments.armar3_hand.tree import (
    COUPLINGS,
    HAND_JOINTS,
    TIP_SITES,
    closed_configuration,
    hand,
)

VF_DIGITS = ("thumb", "index", "middle")
"""The digits of the two virtual fingers; they share one closing angle in a preshape."""
TUCKED = ("ring", "pinky")


@dataclass(frozen=True, eq=False)
class HandModel:
    """The ARMAR-III hand's virtual-finger view (one shared instance: :data:`HAND`).

    Attributes:
        joints: the 11 hand joints, in the order :meth:`aperture` reads them.
        actuators: the six actuators, in the order of the control tuples.
    """

    joints: tuple[str, ...] = HAND_JOINTS
    actuators: tuple[str, ...] = tuple(COUPLINGS)

    @cached_property
    def _tree(self) -> Link:
        return hand()

    # --- configurations --------------------------------------------------------------------

    def open_configuration(self) -> dict[str, float]:
        """Fully open: thumb, index and middle extended, ring and pinky tucked [rad]."""
        q = {j: 0.0 for j in self.joints}
        q.update({j: P.TUCKED_ANGLE for j in self.joints if j.split("_")[0] in TUCKED})
        return q

    def closed_configuration(self) -> dict[str, float]:
        """Fully closed on nothing: thumb, index and middle at their pinch stop [rad]."""
        return closed_configuration()

    def configuration(self, aperture: float) -> dict[str, float]:
        """The preshape with ``aperture`` [m] (clipped to the hand's range): thumb, index and
        middle at one shared angle (the hand is symmetric about Z_TCP) [rad]."""
        angle = self.angle(aperture)
        q = self.open_configuration()
        q.update({j: angle for j in self.joints if j.split("_")[0] in VF_DIGITS})
        return q

    def angle(self, aperture: float) -> float:
        """The shared digit angle [rad] that gives ``aperture`` [m] (bisection)."""
        a = float(np.clip(aperture, self.closed_aperture, self.open_aperture))
        lo, hi = 0.0, P.PINCH_CLOSED  # aperture falls monotonically from lo to hi
        for _ in range(40):
            mid = 0.5 * (lo + hi)
            if self._aperture_at(mid) > a:
                lo = mid
            else:
                hi = mid
        return 0.5 * (lo + hi)

    def _aperture_at(self, angle: float) -> float:
        q = self.open_configuration()
        q.update({j: angle for j in self.joints if j.split("_")[0] in VF_DIGITS})
        return self.aperture_of(q)

    # --- the aperture ----------------------------------------------------------------------

    def aperture_of(self, q: Mapping[str, float]) -> float:
        """Aperture [m] of the joint positions ``q`` (name -> [rad])."""
        T = frame_poses(self._tree, q)
        p = {f: T[s][:3, 3] for f, s in TIP_SITES.items()}
        return float(np.linalg.norm(p["thumb"] - 0.5 * (p["index"] + p["middle"])))

    def aperture(self, joint_positions: ArrayLike) -> float:
        """Aperture [m] from the 11 hand joint positions [rad], in :attr:`joints` order."""
        q = np.asarray(joint_positions, dtype=float).reshape(-1)
        if q.shape != (len(self.joints),):
            raise EgaError(f"expected {len(self.joints)} hand joint positions "
                           f"{list(self.joints)}, got {q.shape[0]}")
        return self.aperture_of(dict(zip(self.joints, q, strict=True)))

    @cached_property
    def closed_aperture(self) -> float:
        """Aperture when fully closed on nothing [m] (the fingertips ≈2 mm apart)."""
        return self.aperture_of(self.closed_configuration())

    @cached_property
    def open_aperture(self) -> float:
        """Aperture when fully open [m] (thumb, index and middle extended)."""
        return self.aperture_of(self.open_configuration())

    # --- pneumatic commands ----------------------------------------------------------------

    def pressures(self, digit_pressure: float) -> tuple[float, ...]:
        """Controls (actuator order): ``digit_pressure`` on thumb, index and middle, full
        pressure on ring and pinky (tucked), none on the palm (flat)."""
        p = float(np.clip(digit_pressure, 0.0, 1.0))
        out = {"palm": 0.0, "thumb": p, "index": p, "middle": p, "ring": 1.0, "pinky": 1.0}
        return tuple(out[a] for a in self.actuators)

    @property
    def close_ctrl(self) -> tuple[float, ...]:
        """Close with the constant, full pressure."""
        return self.pressures(1.0)

    @property
    def open_ctrl(self) -> tuple[float, ...]:
        """Open: no pressure, the return springs open the digits onto their stops."""
        return self.pressures(0.0)

    def pressure_for(self, angle: float) -> float:
        """Pressure whose free-space equilibrium against the return spring is ``angle`` [rad]
        (open loop: gain · p = k · (angle − spring rest))."""
        return float(np.clip(P.SPRING_STIFFNESS * (angle - P.SPRING_REF) / P.FINGER_GAIN,
                             0.0, 1.0))

    def preshape_ctrl(self, aperture: float) -> tuple[float, ...]:
        """Controls that bring the virtual fingers to ``aperture`` [m] in free space (the fully
        open preshape needs no pressure at all)."""
        if aperture >= self.open_aperture - 1e-9:
            return self.open_ctrl
        return self.pressures(self.pressure_for(self.angle(aperture)))

    def joint_vector(self, q: Mapping[str, float]) -> NDArray[np.float64]:
        """The 11 joint positions of ``q`` in :attr:`joints` order [rad]."""
        return np.array([q[j] for j in self.joints], dtype=float)


HAND = HandModel()
"""The hand model (stateless; its apertures are computed once)."""

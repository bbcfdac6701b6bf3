"""The robot: kinematics and IK (Pinocchio), the planning world's collision checks (coal),
joint-space planning (OMPL), the hypothesis filters and the trajectories between them.

Knows nothing of a simulator: it may import the core types, ``ega.geometry`` and
``ega.plugins`` below it, never ``ega.sim``, ``ega.execution`` or anything above.
"""

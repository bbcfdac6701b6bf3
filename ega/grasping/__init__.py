"""Grasps from geometry: the rankers, the grasp sources (the paper's EGAs, the antipodal
baseline) and the virtual fingers of a gripper's capabilities.

May import the core types, ``ega.geometry`` and ``ega.plugins``; no robot, no simulator.
"""

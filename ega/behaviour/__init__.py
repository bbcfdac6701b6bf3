"""The grasping behaviour: the exploration loop, the episodic memory it writes and the
diagnosis of what a run left behind.

The top of the library below the command line and the benchmarks: it may import every layer
below it (execution, sim, robot, grasping, learning, geometry, plugins, calibration, io).
"""

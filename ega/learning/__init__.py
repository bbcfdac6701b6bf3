"""Learning from the episodic memory (paper §7): an RBF network that ranks grasps."""

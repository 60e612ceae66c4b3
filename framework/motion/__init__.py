"""Motion synthesis (thesis section 4.5): reach-to-grasp trajectories, DMPs, RRT-Connect."""

from mantra.motion.dmp import DMP
from mantra.motion.reach import reach_trajectory, trajectory_arrays
from mantra.motion.rrt import rrt_connect, shortcut_path

__all__ = ["DMP", "reach_trajectory", "rrt_connect", "shortcut_path", "trajectory_arrays"]

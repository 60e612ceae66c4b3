"""Motion synthesis (thesis section 4.5): reach-to-grasp trajectories, DMPs, RRT-Connect."""

from mantra.motion.dmp import DMP
from mantra.motion.reach import WAYPOINTS, reach_trajectory, reach_waypoints, trajectory_arrays
from mantra.motion.rrt import rrt_connect, shortcut_path

__all__ = [
    "DMP", "WAYPOINTS", "reach_trajectory", "reach_waypoints", "rrt_connect", "shortcut_path",
    "trajectory_arrays",
]

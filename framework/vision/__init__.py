"""Active vision for grasping (thesis chapter 6): cameras and views, sensing and fusion,
occupancy map, view planning (Alg. 9-13)."""

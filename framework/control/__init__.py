"""Control (thesis chapters 3 and 7): pushing, MPPI (Alg. 14) and the uncertainty-averse
trajectory optimiser (Alg. 15)."""

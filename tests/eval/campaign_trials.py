"""Trial functions for testing the campaign engine (deterministic in the seed)."""

import time

import numpy as np

from mantra.errors import BackendError


def coin_trial(task):
    """Succeeds with probability ``method.p``; ``condition.crash_object`` raises."""
    if task.key.object == task.condition.get("crash_object"):
        raise BackendError(f"simulation exploded on {task.key.object}")
    time.sleep(task.settings.get("sleep", 0.0))
    rng = np.random.default_rng(task.seed)
    u = rng.uniform()
    return {"success": bool(u < task.method.get("p", 0.5)),
            "metrics": {"u": float(u), "time_query_density_s": 0.005,
                        "time_sampling_ranking_s": 0.01, "time_optimisation_s": 0.03,
                        "time_execution_s": 0.02}}

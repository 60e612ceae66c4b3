"""Random view selection, the baseline of the thesis' experiment (section 6.2.1).

Every candidate view gets an independent uniform score, so the arg-max is a uniform
random choice among the views not yet taken. The generator is seeded by ``seed`` and
advances with every call: the same seed gives the same sequence of choices.
"""

from __future__ import annotations

from typing import ClassVar

import numpy as np

from mantra import Params, hookimpl
from mantra.interfaces.view_utility import BaseViewUtility, ViewContext


class RandomView(BaseViewUtility):
    """Uniform random utilities in [0, 1) (the random baseline).

    Parameters
    ----------
    seed : int, default 0
        Seed of the generator (created at the first call).
    """

    name: ClassVar[str] = "random"

    class Params(Params):
        seed: int = 0

    def _score(self, views: np.ndarray, context: ViewContext) -> np.ndarray:
        rng = getattr(self, "_rng", None)
        if rng is None:
            rng = self._rng = np.random.default_rng(self.params.seed)
        return rng.random(len(views))


@hookimpl
def mantra_register(registry):
    registry.add("view_utility", RandomView)

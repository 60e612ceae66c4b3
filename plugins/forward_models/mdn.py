"""``mdn``: a mixture density network (Bishop 1994; thesis eq. 3.31-3.37).

One MLP maps ``h = [x, u]`` to the parameters of a K-component Gaussian mixture over the
state change: softmax weights (eq. 3.34), means (eq. 3.36) and positive per-dimension
variances (softplus with a floor, in place of eq. 3.35's exp, see
:mod:`mantra.forward_models.mixture_network`), trained by minimising the negative
log-likelihood with Adam. Its prediction is the mixture's mean and total variance (law of
total variance). It models aleatoric, input-dependent noise but not meta-uncertainty:
away from the data it stays as confident as it was nearby (thesis Fig. 3.9).
"""

from __future__ import annotations

from typing import Any, ClassVar

from pydantic import Field

from mantra import hookimpl
from mantra.forward_models.mixture_network import MixtureNetworkModel


class MDNForwardModel(MixtureNetworkModel):
    """Mixture density network forward model (state change ~ Gaussian mixture).

    Parameters
    ----------
    n_components : int, default 3
        Gaussian components K.
    adversarial_eps : float, default 0.0
        Adversarial-training epsilon (Alg. 3, line 5); 0 trains on the NLL alone.

    The other parameters (network, training, randomised priors, next-state targets,
    device, seed) are those of
    :class:`~mantra.forward_models.mixture_network.MixtureNetworkModel`.
    """

    name: ClassVar[str] = "mdn"

    check_params: ClassVar[dict[str, Any]] = {"hidden": [16], "epochs": 3}

    class Params(MixtureNetworkModel.Params):
        n_components: int = Field(3, ge=1, description="mixture components K")
        adversarial_eps: float = Field(0.0, ge=0, description="Alg. 3 epsilon (0: off)")


@hookimpl
def mantra_register(registry):
    registry.add("forward_model", MDNForwardModel)

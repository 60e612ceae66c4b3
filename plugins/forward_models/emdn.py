"""``emdn``: an ensemble of M mixture density networks (thesis eq. 3.48-3.50, 7.4-7.6).

Trained as Alg. 3 (Lakshminarayanan et al. 2017): every member starts from its own random
(uniform) weights and sees its own mini-batch order; each step adds adversarial inputs
``h' = h + eps * sign(dL/dh)`` and minimises ``L(h) + L(h')``. The members are trained
batched, all M in one network with stacked weights (``batched=True``, the default);
``batched=False`` trains them one after the other from the same initial weights, the
reference the ``forward_models`` benchmark compares against.

The prediction is the Gaussian approximation of the uniform mixture of members: mean
eq. 3.49 and variance eq. 3.50, which holds both the members' own (aleatoric,
heteroscedastic) variances and their disagreement (meta-uncertainty away from the data).

Alg. 3 alone leaves the members nearly identical inside gaps of the data (the toy study of
section 3.3 measures their spread at ~5 % of the aleatoric sd there); ``prior_scale > 0``
adds a fixed random prior function to each member (randomised priors, Osband et al. 2018),
which keeps them apart where no data constrain them (see
:mod:`mantra.forward_models.mixture_network`).
"""

from __future__ import annotations

from typing import Any, ClassVar

from pydantic import Field

from mantra import hookimpl
from mantra.forward_models.mixture_network import MixtureNetworkModel


class EMDNForwardModel(MixtureNetworkModel):
    """Ensemble of MDNs trained with adversarial examples (Alg. 3); state-change model.

    Parameters
    ----------
    n_members : int, default 5
        Ensemble size M (the thesis used 10).
    n_components : int, default 1
        Gaussian components K per member (the thesis used 1 for pushing).
    adversarial_eps : float, default 0.01
        Alg. 3's epsilon, in standardised input units (inputs have unit variance).
    batched : bool, default True
        Train all members at once (vectorised over the ensemble) or one by one.

    The other parameters (network, training, randomised priors, next-state targets,
    device, seed) are those of
    :class:`~mantra.forward_models.mixture_network.MixtureNetworkModel`.
    """

    name: ClassVar[str] = "emdn"

    check_params: ClassVar[dict[str, Any]] = {"n_members": 3, "hidden": [16], "epochs": 3}

    class Params(MixtureNetworkModel.Params):
        n_members: int = Field(5, ge=1, le=100, description="ensemble size M")
        adversarial_eps: float = Field(0.005, ge=0, description="Alg. 3 epsilon, "
                                       "standardised input units (the thesis' 0.005)")
        batched: bool = Field(True, description="train members batched (else one by one)")


@hookimpl
def mantra_register(registry):
    registry.add("forward_model", EMDNForwardModel)

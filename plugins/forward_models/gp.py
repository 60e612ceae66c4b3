"""``gp``: exact Gaussian-process forward model (thesis section 3.2, Alg. 2), on gpytorch.

One independent GP per state dimension (a gpytorch batch GP with batch shape ``(dx,)``:
its own constant mean, squared-exponential kernel (eq. 3.39, one lengthscale per input
with ``ard=True``), output scale and noise level). Hyperparameters maximise the exact
log marginal likelihood (Alg. 2 line 7, summed over outputs) with L-BFGS (or Adam).
Prediction is Alg. 2's Cholesky solve (gpytorch's exact inference; the Cholesky size limit
is raised so that no iterative solver approximates it).

Inputs ``h = [x, u]`` and targets (state changes) are standardised with the training
statistics. The predictive variance is that of an observed state change: the posterior
variance of the latent function (eq. 3.46) plus the noise variance, so that the GP, MDN and
E-MDN predictive distributions are comparable (NLL of new observations). GPs are
homoscedastic: the noise term is the same everywhere; only the posterior term grows away
from the data (thesis Fig. 3.7, 3.9).
"""

from __future__ import annotations

from typing import Any, ClassVar, Literal

import numpy as np
from pydantic import Field

from mantra import Params, hookimpl
from mantra.interfaces.forward_model import BaseForwardModel, TransitionDataset, param_error
from mantra.plugins.forward_models.mixture_network import resolve_device, safe_std


def _gpytorch() -> Any:
    """gpytorch, imported lazily; its import-time torch.jit deprecation warning is not ours."""
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        import gpytorch
    return gpytorch


def _batch_gp_class() -> type:
    import torch

    gpytorch = _gpytorch()

    class BatchIndependentGP(gpytorch.models.ExactGP):
        """``d_out`` independent exact GPs evaluated as one batch."""

        def __init__(self, train_x: Any, train_y: Any, likelihood: Any, d_in: int,
                     d_out: int, kernel: str, ard: bool) -> None:
            super().__init__(train_x, train_y, likelihood)
            bs = torch.Size([d_out])
            self.mean_module = gpytorch.means.ConstantMean(batch_shape=bs)
            ard_dims = d_in if ard else None
            if kernel == "rbf":  # eq. 3.39
                base = gpytorch.kernels.RBFKernel(ard_num_dims=ard_dims, batch_shape=bs)
            else:
                base = gpytorch.kernels.MaternKernel(nu=2.5, ard_num_dims=ard_dims,
                                                     batch_shape=bs)
            self.covar_module = gpytorch.kernels.ScaleKernel(base, batch_shape=bs)

        def forward(self, x: Any) -> Any:
            return gpytorch.distributions.MultivariateNormal(self.mean_module(x),
                                                             self.covar_module(x))

    return BatchIndependentGP


_CACHE: dict[str, type] = {}


def _new_gp(train_x: Any, train_y: Any, d_in: int, d_out: int, kernel: str, ard: bool,
            noise_floor: float) -> tuple[Any, Any]:
    import torch

    gpytorch = _gpytorch()
    if "cls" not in _CACHE:
        _CACHE["cls"] = _batch_gp_class()
    lik = gpytorch.likelihoods.GaussianLikelihood(
        batch_shape=torch.Size([d_out]),
        noise_constraint=gpytorch.constraints.GreaterThan(noise_floor))
    model = _CACHE["cls"](train_x, train_y, lik, d_in, d_out, kernel, ard)
    return model.to(train_x), lik.to(train_x)


class GPForwardModel(BaseForwardModel):
    """Exact GP regression of the state change, one GP per state dimension (Alg. 2).

    Parameters
    ----------
    kernel : {"rbf", "matern52"}, default "rbf"
        Covariance function; ``rbf`` is the squared exponential of eq. 3.39.
    ard : bool, default True
        One lengthscale per input dimension (else one shared lengthscale).
    optimizer : {"lbfgs", "adam"}, default "lbfgs"
        Marginal-likelihood optimiser.
    max_iter : int, default 100
        L-BFGS iterations (or Adam steps).
    learning_rate : float, default 0.1
        Adam step size (L-BFGS uses a strong-Wolfe line search).
    noise_floor : float, default 1e-6
        Lower bound of each noise variance (standardised units).
    max_cholesky_size : int, default 10000
        Training-set size up to which inference is an exact Cholesky solve.
    device : str, default "auto"
        CUDA when present, else CPU.
    """

    name: ClassVar[str] = "gp"
    check_params: ClassVar[dict[str, Any]] = {"max_iter": 15}

    class Params(Params):
        kernel: Literal["rbf", "matern52"] = "rbf"
        ard: bool = True
        optimizer: Literal["lbfgs", "adam"] = "lbfgs"
        max_iter: int = Field(100, ge=1)
        learning_rate: float = Field(0.1, gt=0)
        noise_floor: float = Field(1e-6, gt=0)
        max_cholesky_size: int = Field(10000, ge=1)
        device: str = "auto"

    # -- fitting ----------------------------------------------------------------------

    def _fit(self, dataset: TransitionDataset) -> None:
        import torch

        gpytorch = _gpytorch()
        p = self.params
        try:
            device = resolve_device(p.device)
        except RuntimeError as exc:
            raise param_error(self.name, "device", "'auto', 'cpu' or a torch device",
                              p.device) from exc
        H, Y = dataset.inputs, dataset.delta
        self.h_mean_, self.h_std_ = H.mean(0), safe_std(H)
        self.y_mean_, self.y_std_ = Y.mean(0), safe_std(Y)
        f = dict(dtype=torch.float64, device=device)
        tx = torch.as_tensor((H - self.h_mean_) / self.h_std_, **f)
        ty = torch.as_tensor(((Y - self.y_mean_) / self.y_std_).T.copy(), **f)  # (dx, n)
        d_in, d_out = tx.shape[1], ty.shape[0]
        tx_b = tx.expand(d_out, *tx.shape)
        model, lik = _new_gp(tx_b, ty, d_in, d_out, p.kernel, p.ard, p.noise_floor)
        model.train()
        lik.train()
        mll = gpytorch.mlls.ExactMarginalLogLikelihood(lik, model)

        def neg_mll() -> Any:
            # the sum over outputs of each GP's mean log marginal likelihood (Alg. 2 l. 7)
            return -mll(model(tx_b), ty).sum()

        with gpytorch.settings.max_cholesky_size(p.max_cholesky_size):
            if p.optimizer == "lbfgs":
                opt = torch.optim.LBFGS(model.parameters(), lr=1.0, max_iter=p.max_iter,
                                        line_search_fn="strong_wolfe")

                def closure() -> Any:
                    opt.zero_grad()
                    loss = neg_mll()
                    loss.backward()
                    return loss

                opt.step(closure)
            else:
                opt = torch.optim.Adam(model.parameters(), lr=p.learning_rate)
                for _ in range(p.max_iter):
                    opt.zero_grad()
                    loss = neg_mll()
                    loss.backward()
                    opt.step()
            with torch.no_grad():
                self.log_marginal_likelihood_ = float(-neg_mll()) * ty.shape[1]
        model.eval()
        lik.eval()
        self.model_, self.likelihood_ = model, lik
        self.train_x_, self.train_y_ = tx, ty

    # -- prediction -------------------------------------------------------------------

    def _predict_torch(self, x: Any, u: Any) -> tuple[Any, Any]:
        import torch

        gpytorch = _gpytorch()
        dev = self.train_x_.device
        hm = torch.as_tensor(self.h_mean_, dtype=torch.float64, device=dev)
        hs = torch.as_tensor(self.h_std_, dtype=torch.float64, device=dev)
        ym = torch.as_tensor(self.y_mean_, dtype=torch.float64, device=dev)
        ys = torch.as_tensor(self.y_std_, dtype=torch.float64, device=dev)
        h = (torch.cat([x, u], dim=-1).to(device=dev, dtype=torch.float64) - hm) / hs
        if h.shape[0] == 0:
            z = torch.zeros(0, self.dx_, dtype=torch.float64, device=x.device)
            return z, z.clone()
        with torch.no_grad(), gpytorch.settings.max_cholesky_size(
                self.params.max_cholesky_size):
            post = self.likelihood_(self.model_(h.expand(self.dx_, *h.shape)))  # eq. 3.45-3.46
            mean, var = post.mean.T, post.variance.T  # (B, dx)
        return (mean * ys + ym).to(x.device), (var * ys * ys).to(x.device)

    def hyperparameters(self) -> dict[str, list[Any]]:
        """Fitted hyperparameters per output, in standardised units."""
        self._check_fitted()
        k = self.model_.covar_module
        return {
            "lengthscale": k.base_kernel.lengthscale.detach().cpu().numpy()[:, 0].tolist(),
            "outputscale": k.outputscale.detach().cpu().numpy().tolist(),
            "noise": self.likelihood_.noise.detach().cpu().numpy()[:, 0].tolist(),
        }

    # -- files ------------------------------------------------------------------------

    def _get_state(self) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        arrays = {"h_mean": self.h_mean_, "h_std": self.h_std_, "y_mean": self.y_mean_,
                  "y_std": self.y_std_, "train_x": self.train_x_.cpu().numpy(),
                  "train_y": self.train_y_.cpu().numpy()}
        for prefix, mod in (("model.", self.model_), ("lik.", self.likelihood_)):
            for k, v in mod.state_dict().items():
                if not k.startswith("likelihood."):  # the model holds the likelihood too
                    arrays[prefix + k] = v.detach().cpu().numpy()
        return arrays, {"log_marginal_likelihood": self.log_marginal_likelihood_}

    def _set_state(self, arrays: dict[str, np.ndarray], meta: dict[str, Any]) -> None:
        import torch

        p = self.params
        self.h_mean_, self.h_std_ = arrays["h_mean"], arrays["h_std"]
        self.y_mean_, self.y_std_ = arrays["y_mean"], arrays["y_std"]
        device = resolve_device(p.device)
        tx = torch.as_tensor(arrays["train_x"], dtype=torch.float64, device=device)
        ty = torch.as_tensor(arrays["train_y"], dtype=torch.float64, device=device)
        model, lik = _new_gp(tx.expand(ty.shape[0], *tx.shape), ty, tx.shape[1], ty.shape[0],
                             p.kernel, p.ard, p.noise_floor)
        lik.load_state_dict({k[4:]: torch.from_numpy(np.array(v)) for k, v in arrays.items()
                             if k.startswith("lik.")})
        state = {k[6:]: torch.from_numpy(np.array(v)) for k, v in arrays.items()
                 if k.startswith("model.")}
        state.update({f"likelihood.{k}": v for k, v in lik.state_dict().items()})
        model.load_state_dict(state)
        model.eval()
        lik.eval()
        self.model_, self.likelihood_ = model, lik
        self.train_x_, self.train_y_ = tx, ty
        self.log_marginal_likelihood_ = float(meta["log_marginal_likelihood"])


@hookimpl
def mantra_register(registry):
    registry.add("forward_model", GPForwardModel)

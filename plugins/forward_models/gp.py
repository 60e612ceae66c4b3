"""``gp``: exact Gaussian-process forward model (thesis section 3.2, Alg. 2), on gpytorch.

One independent GP per state dimension (a gpytorch batch GP with batch shape ``(dx,)``:
its own constant mean, squared-exponential kernel (eq. 3.39, one lengthscale per input
with ``ard=True``), output scale and noise level). Hyperparameters maximise the exact
log marginal likelihood (Alg. 2 line 7) of each output, with scipy's L-BFGS-B on gpytorch's
raw parameters (gradients by autograd; or Adam).
Prediction is Alg. 2: the Cholesky factor of ``K + sigma_n^2 I`` and ``alpha`` are computed
once per fitted model from gpytorch's kernel and hyperparameters, then every query costs
one kernel evaluation and one triangular solve (the tests check it against gpytorch's own
exact posterior; the Cholesky size limit is raised so that training is exact too).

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
from mantra.forward_models.mixture_network import resolve_device, safe_std
from mantra.interfaces.forward_model import BaseForwardModel, TransitionDataset, param_error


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


def _lbfgsb(model: Any, loss_fn: Any, max_iter: int) -> None:
    """Minimise ``loss_fn()`` over the model's raw parameters with scipy's L-BFGS-B
    (as scikit-learn does), raw values bounded to ``[-20, 1e4]`` except the mean, and a
    failed Cholesky treated as a very bad point (torch's L-BFGS line search can step
    into NaN parameters instead)."""
    import torch
    from scipy.optimize import minimize

    params = [q for q in model.parameters() if q.requires_grad]
    names = [n for n, q in model.named_parameters() if q.requires_grad]
    sizes = [q.numel() for q in params]
    bounds = []
    for n, k in zip(names, sizes, strict=True):
        bounds += [(None, None) if "mean_module" in n else (-20.0, 1e4)] * k

    def assign(theta: np.ndarray) -> None:
        with torch.no_grad():
            i = 0
            for q, k in zip(params, sizes, strict=True):
                q.copy_(torch.as_tensor(theta[i:i + k], dtype=q.dtype).view_as(q))
                i += k

    def fg(theta: np.ndarray) -> tuple[float, np.ndarray]:
        assign(theta)
        for q in params:
            q.grad = None
        try:
            loss = loss_fn()
            loss.backward()
        except Exception:  # noqa: BLE001 - NaN/not-PD Cholesky: reject this point
            return 1e10, np.zeros_like(theta)
        g = np.concatenate([(q.grad if q.grad is not None else torch.zeros_like(q))
                            .detach().cpu().numpy().ravel() for q in params])
        val = float(loss.detach())
        if not np.isfinite(val) or not np.all(np.isfinite(g)):
            return 1e10, np.zeros_like(theta)
        return val, g

    x0 = np.concatenate([q.detach().cpu().numpy().ravel() for q in params])
    res = minimize(fg, x0, jac=True, method="L-BFGS-B", bounds=bounds,
                   options={"maxiter": max_iter})
    assign(res.x)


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
    initial_noise : float, default 0.01
        Noise variance the optimisation starts from (standardised units).
    max_cholesky_size : int, default 10000
        Training-set size up to which inference is an exact Cholesky solve.
    device : str, default "auto"
        CUDA when present, else CPU.
    """

    requires_packages: ClassVar[tuple[str, ...]] = ("torch", "gpytorch", "linear_operator")

    name: ClassVar[str] = "gp"
    check_params: ClassVar[dict[str, Any]] = {"max_iter": 15}

    class Params(Params):
        kernel: Literal["rbf", "matern52"] = "rbf"
        ard: bool = True
        optimizer: Literal["lbfgs", "adam"] = "lbfgs"
        max_iter: int = Field(100, ge=1)
        learning_rate: float = Field(0.1, gt=0)
        noise_floor: float = Field(1e-6, gt=0)
        initial_noise: float = Field(0.01, gt=0, description="starting noise variance, "
                                     "standardised units")
        max_cholesky_size: int = Field(10000, ge=1)
        max_points: int = Field(10_000, ge=2, description="refuse larger training sets: an "
                                "exact GP holds n x n kernel matrices per output (O(n^2) "
                                "memory, O(n^3) time; 7 GB at 10,000 points and 3 outputs)")
        device: str = Field("cpu", description="'cpu', 'auto' (CUDA if present), 'cuda:0'")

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
        if len(H) > p.max_points:
            raise param_error(
                self.name, "max_points", f"at least the training set's size; an exact GP on "
                f"{len(H):,} points needs about "
                f"{3 * Y.shape[1] * len(H) ** 2 * 8 / 1e9:.0f} GB for its kernel matrices: "
                "subsample the data, or raise max_points if the machine has the memory",
                p.max_points)
        self.h_mean_, self.h_std_ = H.mean(0), safe_std(H)
        self.y_mean_, self.y_std_ = Y.mean(0), safe_std(Y)
        f = dict(dtype=torch.float64, device=device)
        tx = torch.as_tensor((H - self.h_mean_) / self.h_std_, **f)
        ty = torch.as_tensor(((Y - self.y_mean_) / self.y_std_).T.copy(), **f)  # (dx, n)
        d_in, d_out = tx.shape[1], ty.shape[0]
        tx_b = tx.expand(d_out, *tx.shape)
        model, lik = _new_gp(tx_b, ty, d_in, d_out, p.kernel, p.ard, p.noise_floor)
        # each output's hyperparameters are optimised on their own (as independent GPs
        # are): one L-BFGS over all outputs couples their line searches, and on small data
        # one output then stalls in a zero-noise optimum. The fitted values are copied
        # into the batch model, which predicts all outputs at once.
        lml = 0.0
        with gpytorch.settings.max_cholesky_size(p.max_cholesky_size):
            for j in range(d_out):
                one, one_lik = _new_gp(tx[None], ty[j:j + 1], d_in, 1, p.kernel, p.ard,
                                       p.noise_floor)
                lml += self._optimise(one, one_lik, tx[None], ty[j:j + 1])
                with torch.no_grad():
                    src = dict(one.named_parameters())
                    for name, par in model.named_parameters():
                        par[j:j + 1].copy_(src[name])
        self.log_marginal_likelihood_ = lml
        model.eval()
        lik.eval()
        self.model_, self.likelihood_ = model, lik
        self._chol = None
        self.train_x_, self.train_y_ = tx, ty

    def _optimise(self, model: Any, lik: Any, tx: Any, ty: Any) -> float:
        """Maximise the exact log marginal likelihood (Alg. 2 line 7) of a one-output
        batch GP in place; returns it (summed over the n points)."""
        import torch

        gpytorch = _gpytorch()
        p = self.params
        # start from unit lengthscales and output scale (the data are standardised) and a
        # noise of initial_noise, not gpytorch's defaults (0.69 each)
        model.covar_module.base_kernel.lengthscale = torch.ones_like(
            model.covar_module.base_kernel.lengthscale)
        model.covar_module.outputscale = torch.ones_like(model.covar_module.outputscale)
        lik.noise = torch.full_like(lik.noise, max(p.initial_noise, 2 * p.noise_floor))
        model.train()
        lik.train()
        mll = gpytorch.mlls.ExactMarginalLogLikelihood(lik, model)

        def neg_mll() -> Any:
            return -mll(model(tx), ty).sum()

        if p.optimizer == "lbfgs":
            _lbfgsb(model, neg_mll, p.max_iter)
        else:
            opt = torch.optim.Adam(model.parameters(), lr=p.learning_rate)
            for _ in range(p.max_iter):
                opt.zero_grad()
                loss = neg_mll()
                loss.backward()
                opt.step()
        with torch.no_grad():
            return float(-neg_mll()) * ty.shape[-1]

    # -- prediction -------------------------------------------------------------------

    def _factorise(self) -> None:
        """Alg. 2 lines 2-3, once per fitted model: ``L = cholesky(K + sigma_n^2 I)`` and
        ``alpha = L^T \\ (L \\ (y - m))`` for every output, with gpytorch's kernel and
        fitted hyperparameters (gpytorch's own exact prediction re-factorises on every
        call, ~40 ms for n = 1000; a controller calls predict hundreds of times)."""
        import torch

        with torch.no_grad():
            tx = self.train_x_.expand(self.dx_, *self.train_x_.shape)
            K = self.model_.covar_module(tx).to_dense()  # (dx, n, n)
            noise = self.likelihood_.noise  # (dx, 1)
            K = K + noise[:, :, None] * torch.eye(K.shape[-1], dtype=K.dtype, device=K.device)
            L, info = torch.linalg.cholesky_ex(K)
            if bool((info > 0).any()):  # not PD in float64: the same jitter gpytorch adds
                K = K + 1e-8 * torch.eye(K.shape[-1], dtype=K.dtype, device=K.device)
                L = torch.linalg.cholesky(K)
            mean0 = self.model_.mean_module(tx)  # (dx, n)
            alpha = torch.cholesky_solve((self.train_y_ - mean0)[..., None], L)  # (dx, n, 1)
        self._chol, self._alpha = L, alpha

    def _predict_torch(self, x: Any, u: Any) -> tuple[Any, Any]:
        import torch

        dev = self.train_x_.device
        hm = torch.as_tensor(self.h_mean_, dtype=torch.float64, device=dev)
        hs = torch.as_tensor(self.h_std_, dtype=torch.float64, device=dev)
        ym = torch.as_tensor(self.y_mean_, dtype=torch.float64, device=dev)
        ys = torch.as_tensor(self.y_std_, dtype=torch.float64, device=dev)
        h = (torch.cat([x, u], dim=-1).to(device=dev, dtype=torch.float64) - hm) / hs
        if h.shape[0] == 0:
            z = torch.zeros(0, self.dx_, dtype=torch.float64, device=x.device)
            return z, z.clone()
        if getattr(self, "_chol", None) is None:
            self._factorise()
        with torch.no_grad():
            hb = h.expand(self.dx_, *h.shape)
            tx = self.train_x_.expand(self.dx_, *self.train_x_.shape)
            Ks = self.model_.covar_module(hb, tx).to_dense()  # (dx, B, n): k_*
            mean = self.model_.mean_module(hb) + (Ks @ self._alpha)[..., 0]  # eq. 3.45
            v = torch.linalg.solve_triangular(self._chol, Ks.transpose(-1, -2), upper=False)
            kss = self.model_.covar_module(hb, diag=True)  # (dx, B): k(x_*, x_*)
            latent = torch.clamp(kss - (v * v).sum(-2), min=0.0)  # eq. 3.46 (Alg. 2 l. 6)
            var = latent + self.likelihood_.noise  # + sigma_n^2: an observed change
        return (mean.T * ys + ym).to(x.device), (var.T * ys * ys).to(x.device)

    def predict_gpytorch(self, x: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The same prediction through gpytorch's own exact posterior (the reference the
        tests compare :meth:`predict` with); numpy ``(B, dx)`` in and out."""
        import torch

        gpytorch = _gpytorch()
        self._check_fitted()
        dev = self.train_x_.device
        H = (np.concatenate([np.atleast_2d(x), np.atleast_2d(u)], 1) - self.h_mean_) / self.h_std_
        h = torch.as_tensor(H, dtype=torch.float64, device=dev)
        with torch.no_grad(), gpytorch.settings.max_cholesky_size(
                self.params.max_cholesky_size):
            post = self.likelihood_(self.model_(h.expand(self.dx_, *h.shape)))
            mean, var = post.mean.T.cpu().numpy(), post.variance.T.cpu().numpy()
        return mean * self.y_std_ + self.y_mean_, var * self.y_std_**2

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
        self._chol = None
        self.train_x_, self.train_y_ = tx, ty
        self.log_marginal_likelihood_ = float(meta["log_marginal_likelihood"])


@hookimpl
def mantra_register(registry):
    registry.add("forward_model", GPForwardModel)

"""Mixture density networks, batched over ensemble members (thesis eq. 3.31-3.37, Alg. 3).

Shared by the ``mdn`` (one member) and ``emdn`` (M members) plugins; not a plugin itself.

:class:`EnsembleMDN` holds the weights of M independent MLPs stacked along a leading
member axis, ``W_l`` of shape ``(M, n_in, n_out)``, and evaluates all members in one
``torch.baddbmm`` per layer. The loss is the sum of the members' mean NLLs, so each
member's gradient is exactly its own, and Adam (element-wise) then updates every member as
if it were trained alone: batched training equals M independent trainings, done at once.
Each member also draws its own mini-batch order.

Optionally (``prior_scale > 0``) every member also carries a fixed, untrained random
function added to its component means, a *randomised prior* (Osband, Aslanides and
Cassirer 2018, "Randomized prior functions for deep reinforcement learning"). Training
makes each member fit the data as ``trained + prior``; where there are data the trained
part cancels the prior, where there are none the members keep their different priors
and disagree. Alg. 3 alone (random initialisation, own mini-batch order, adversarial
examples) leaves the members agreeing almost everywhere: trained to convergence from
small initial weights, M smooth networks interpolate a gap in the data the same way (the
toy study measures the members' spread at about 5 % of the aleatoric standard deviation,
inside a lesioned gap as outside it), so eq. 3.50 shows no meta-uncertainty there.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any, ClassVar, Literal, cast

import numpy as np
from pydantic import Field, field_validator

from mantra import Params as ComponentParams
from mantra.interfaces.forward_model import BaseForwardModel, TransitionDataset, param_error

_LOG_2PI = math.log(2.0 * math.pi)


def resolve_device(spec: str) -> Any:
    """``"auto"`` -> CUDA when available, else CPU; anything else -> ``torch.device(spec)``."""
    import torch

    if spec == "auto":
        return torch.device("cuda" if torch.cuda.is_available() else "cpu")
    return torch.device(spec)


def _ensemble_mdn_class() -> type:
    """Build the torch module class on first use (torch is imported lazily)."""
    import torch
    from torch import nn

    class EnsembleMDN(nn.Module):
        """M Gaussian-mixture MLPs ``h (d_in) -> {pi_k, mu_k, var_k}`` (eq. 3.31-3.36).

        Parameters
        ----------
        n_members, d_in, d_out : int
            Ensemble size M, input width and output dimension d.
        hidden : tuple of int
            Hidden layer widths (tanh units, section 7.2.1).
        n_components : int
            Mixture components K per member.
        min_variance : float
            Floor added to every component variance (numerical safety of the NLL).
        generator : torch.Generator
            Source of the random (uniform, Alg. 3 line 2) initial weights of every member.
        prior_scale : float
            Amplitude of each member's fixed random prior function on the means
            (standardised target units; 0: none).
        prior_sharpness : float
            Bound of the uniform first-layer weights and biases of the prior functions
            (standardised input units): larger varies faster with the input.
        prior_width : int
            Hidden tanh units of each prior function.
        prior_inputs : tuple of int, optional
            Input columns the prior functions depend on (all when None).
        """

        def __init__(self, n_members: int, d_in: int, d_out: int, hidden: tuple[int, ...],
                     n_components: int, min_variance: float, generator: Any,
                     init_scale: float = 1.0, activation: str = "tanh",
                     prior_scale: float = 0.0, prior_sharpness: float = 6.0,
                     prior_width: int = 64, prior_inputs: tuple[int, ...] | None = None
                     ) -> None:
            super().__init__()
            self.act = torch.tanh if activation == "tanh" else torch.relu
            self.M, self.d, self.K, self.min_variance = n_members, d_out, n_components, \
                min_variance
            widths = [d_in, *hidden, n_components * (1 + 2 * d_out)]
            self.weights = nn.ParameterList()
            self.biases = nn.ParameterList()
            for i, (a, b) in enumerate(zip(widths[:-1], widths[1:], strict=True)):
                # uniform init as torch.nn.Linear; init_scale widens the first layer, which
                # places and sharpens the tanh features (more diverse members)
                bound = (init_scale if i == 0 else 1.0) / math.sqrt(a)
                w = (torch.rand(n_members, a, b, generator=generator) * 2 - 1) * bound
                c = (torch.rand(n_members, 1, b, generator=generator) * 2 - 1) * bound
                self.weights.append(nn.Parameter(w))
                self.biases.append(nn.Parameter(c))
            self.prior_scale = float(prior_scale)
            if self.prior_scale > 0:  # buffers: saved with the weights, never trained
                P, sharp = prior_width, prior_sharpness
                w1 = (torch.rand(n_members, d_in, P, generator=generator) * 2 - 1) * sharp
                if prior_inputs is not None:
                    keep = torch.zeros(d_in, 1)
                    keep[list(prior_inputs)] = 1.0
                    w1 = w1 * keep
                self.register_buffer("prior_w1", w1)
                self.register_buffer("prior_b1", (torch.rand(
                    n_members, 1, P, generator=generator) * 2 - 1) * sharp)
                self.register_buffer("prior_w2", torch.randn(
                    n_members, P, n_components * d_out, generator=generator) / math.sqrt(P))

        def prior(self, h: Any) -> Any:
            """Each member's random prior function ``(M, B, K * d)`` at ``h``."""
            hm = h if h.dim() == 3 else h.expand(self.M, *h.shape)
            b1: Any = self.prior_b1
            w1: Any = self.prior_w1
            w2: Any = self.prior_w2
            z = torch.tanh(torch.baddbmm(b1, hm, w1))
            return self.prior_scale * torch.bmm(z, w2)

        def forward(self, h: Any) -> tuple[Any, Any, Any]:
            """``h (M, B, d_in)`` or ``(B, d_in)`` -> log-weights ``(M, B, K)``, means and
            variances ``(M, B, K, d)``."""
            z = h
            # the (weight, bias) pairs, once: iterating the ParameterLists costs ~16 us a
            # call, 5% of a prediction. The Parameter objects stay the same through
            # .to(), load_state_dict and in-place training; a deepcopy copies the tuple
            layers = self.__dict__.get("_layers")
            if layers is None:
                layers = self._layers = tuple(zip(self.weights, self.biases, strict=True))
            last = len(layers) - 1
            for i, (w, b) in enumerate(layers):
                z = torch.matmul(z, w) + b if z.dim() == 2 else torch.baddbmm(b, z, w)
                if i < last:
                    z = self.act(z)
            M, B = z.shape[0], z.shape[1]
            K, d = self.K, self.d
            # eq. 3.34 (one component: log 1 = 0, and no gradient either way)
            log_pi = z.new_zeros(M, B, 1) if K == 1 else \
                torch.log_softmax(z[..., :K].contiguous(), dim=-1)
            mu = z[..., K:K + K * d]  # eq. 3.36
            if self.prior_scale > 0:  # randomised prior (module docstring)
                mu = mu + self.prior(h)
            mu = mu.reshape(M, B, K, d)
            # softplus + floor instead of exp (eq. 3.35): also positive, but does not
            # overflow for large activations, which exp does under adversarial inputs
            # (contiguous first: softplus on the strided slice is ~7x slower on CPU)
            var = nn.functional.softplus(z[..., K + K * d:].contiguous()).reshape(
                M, B, K, d) + self.min_variance
            return log_pi, mu, var

        def nll(self, h: Any, y: Any) -> Any:
            """Mean negative log-likelihood of ``y (M, B, d)`` per member ``(M,)``.

            eq. 3.37 as printed sums the likelihoods; the MLE objective it names is the
            negative log of the mixture likelihood, which is what this computes.
            """
            log_pi, mu, var = self(h)
            ll = -0.5 * (((y[:, :, None, :] - mu) ** 2) / var + torch.log(var)
                         + _LOG_2PI).sum(-1)
            return -torch.logsumexp(log_pi + ll, dim=-1).mean(-1)

        def moments(self, h: Any) -> tuple[Any, Any]:
            """Per-member mixture mean and variance ``(M, B, d)`` (law of total variance)."""
            log_pi, mu, var = self(h)
            if self.K == 1:  # the component's own moments (pi = 1)
                return mu[:, :, 0], var[:, :, 0]
            pi = log_pi.exp()[..., None]
            mean = (pi * mu).sum(2)
            second = (pi * (var + mu * mu)).sum(2)
            return mean, torch.clamp(second - mean * mean, min=0.0)

    return EnsembleMDN


_CLASS_CACHE: dict[str, type] = {}


def ensemble_mdn(**kw: Any) -> Any:
    """An ``EnsembleMDN`` module (see :func:`_ensemble_mdn_class`)."""
    if "cls" not in _CLASS_CACHE:
        _CLASS_CACHE["cls"] = _ensemble_mdn_class()
    return _CLASS_CACHE["cls"](**kw)


def train_members(net: Any, H: Any, Y: Any, *, epochs: int, batch_size: int, lr: float,
                  eps: float, generator: Any,
                  on_epoch: Callable[[int], None] | None = None) -> list[float]:
    """Alg. 3 for all members of ``net`` at once; returns the mean loss of each epoch.

    Each step draws, for every member, a mini-batch (its own permutation of the data),
    makes adversarial inputs ``h' = h + eps * sign(dL/dh)`` (line 5) and minimises
    ``L(h) + L(h')`` (line 6). With ``eps = 0`` it is plain NLL training (an MDN).

    Parameters
    ----------
    H : tensor of shape (n, d_in)
    Y : tensor of shape (n, d)
        Standardised inputs and targets, on the network's device.
    """
    import torch

    n, M = H.shape[0], net.M
    bs = min(batch_size, n)
    steps = max(1, math.ceil(n / bs))
    opt = torch.optim.Adam(net.parameters(), lr=lr)
    history = []
    for _ in range(epochs):
        perm = torch.stack([torch.randperm(n, generator=generator) for _ in range(M)])
        perm = perm.to(H.device)
        total = 0.0
        for s in range(steps):
            idx = perm[:, s * bs:(s + 1) * bs]  # (M, b)
            h, y = H[idx], Y[idx]  # (M, b, d_in), (M, b, d)
            if eps > 0:
                h_req = h.detach().requires_grad_(True)
                g, = torch.autograd.grad(net.nll(h_req, y).sum(), h_req)
                h_adv = (h + eps * g.sign()).detach()  # Alg. 3 line 5
                loss = (net.nll(h, y) + net.nll(h_adv, y)).sum()  # Alg. 3 line 6
            else:
                loss = net.nll(h, y).sum()
            opt.zero_grad(set_to_none=True)
            loss.backward()
            opt.step()
            total += float(loss.detach()) / M
        history.append(total / steps)
        if on_epoch is not None:
            on_epoch(len(history))
    return history


class MixtureNetworkModel(BaseForwardModel):
    """Common implementation of ``mdn`` and ``emdn`` (an MDN is a one-member ensemble).

    Inputs ``h = [x, u]`` and targets (state changes) are standardised with the training
    mean and standard deviation; predictions are mapped back. The prediction of the
    ensemble is the Gaussian approximation of the uniform mixture of members
    (eq. 3.49-3.50 / 7.5-7.6), each member's moments given by the law of total variance
    over its own K components.

    Parameters shared by ``mdn`` and ``emdn`` (each documents its own and its defaults)
    ---------------------------------------------------------------------------------
    hidden : list of int, default [50, 50]
        Hidden tanh layer widths (of every member).
    epochs, batch_size, learning_rate : training schedule (Adam).
    min_variance : float, default 1e-4
        Floor of component variances, in standardised target units.
    activation : {"tanh", "relu"}, default "tanh"
        Hidden units (tanh as in section 7.2.1).
    init_scale : float, default 1.0
        Bound of the uniform initial first-layer weights, times ``1/sqrt(fan_in)``.
    prior_scale : float, default 0.0
        Amplitude (standardised target units) of a fixed random prior function added to
        each member's means (randomised priors, Osband et al. 2018; 0: none, plain
        Alg. 3). Gives the members different functions where there are no data.
    prior_sharpness : float, default 6.0
        Bound of the prior functions' uniform first-layer weights (standardised inputs).
    prior_width : int, default 64
        Hidden tanh units of each prior function.
    prior_inputs : list of int, optional
        Input columns of ``h = [x, u]`` the prior functions depend on (default: all).
    next_state_dims : list of int, default []
        State columns whose next value x_{t+1} the networks fit (eq. 7.3) instead of its
        change; predictions are state changes either way. Angle columns are refused.
    device : str, default "auto"
        Training device: CUDA when present, else CPU.
    random_state : int or None, default 0
        Seed of initial weights and mini-batch orders.
    """

    requires_packages: ClassVar[tuple[str, ...]] = ("torch",)

    schema_version: ClassVar[int] = 1

    class Params(ComponentParams):
        n_components: int = Field(1, ge=1, description="mixture components K per member")
        # defaults sized for a few hundred pushes on one core (the push pipeline's); the
        # thesis' E-MDN: 3 x 20 units, 3000 epochs, batch 5
        hidden: list[int] = Field(default_factory=lambda: [20, 20, 20])
        # an epoch over 1,000 pushes takes about 0.1 s: 10^5 epochs are hours
        epochs: int = Field(300, ge=1, le=100_000)
        batch_size: int = Field(16, ge=1)
        learning_rate: float = Field(1e-3, gt=0)
        adversarial_eps: float = Field(0.01, ge=0, description="Alg. 3 epsilon, standardised "
                                       "input units")
        min_variance: float = Field(1e-4, gt=0, description="variance floor, standardised "
                                    "target units")
        activation: Literal["tanh", "relu"] = Field("tanh", description="hidden units")
        init_scale: float = Field(1.0, gt=0, description="bound of the uniform initial "
                                  "first-layer weights, times 1/sqrt(fan_in)")
        prior_scale: float = Field(0.0, ge=0, description="amplitude of each member's fixed "
                                   "random prior function on the means, standardised "
                                   "target units (0: none)")
        prior_sharpness: float = Field(6.0, gt=0, description="bound of the prior "
                                       "functions' uniform first-layer weights, "
                                       "standardised input units")
        prior_width: int = Field(64, ge=1, description="hidden tanh units of each prior "
                                 "function")
        prior_inputs: list[int] | None = Field(None, description="input columns of h = [x, u] "
                                               "the prior functions depend on (None: all)")
        next_state_dims: list[int] = Field(
            default_factory=list, description="state columns whose next value x_{t+1} the "
            "networks predict (eq. 7.3) instead of its change (angle columns: never)")
        device: str = Field("cpu", description="'cpu', 'auto' (CUDA if present), 'cuda:0'; "
                            "a few hundred pushes train faster on one CPU core")
        random_state: int | None = 0

        @field_validator("hidden")
        @classmethod
        def _positive(cls, v: list[int]) -> list[int]:
            if not v or any(int(w) < 1 for w in v):
                raise ValueError("hidden must list at least one layer width, each >= 1")
            return [int(w) for w in v]

    # -- fitting ----------------------------------------------------------------------

    def _n_members(self) -> int:
        return int(getattr(self.params, "n_members", 1))

    def _batched(self) -> bool:
        return bool(getattr(self.params, "batched", True))

    def _new_net(self, generator: Any, n_members: int | None = None) -> Any:
        p = self.params
        return ensemble_mdn(
            n_members=self._n_members() if n_members is None else n_members,
            d_in=self.dx_ + self.du_, d_out=self.dx_, hidden=tuple(p.hidden),  # type: ignore[attr-defined]
            n_components=p.n_components, min_variance=p.min_variance,  # type: ignore[attr-defined]
            generator=generator, init_scale=p.init_scale,  # type: ignore[attr-defined]
            activation=p.activation, prior_scale=p.prior_scale,  # type: ignore[attr-defined]
            prior_sharpness=p.prior_sharpness, prior_width=p.prior_width,  # type: ignore[attr-defined]
            prior_inputs=None if p.prior_inputs is None else tuple(p.prior_inputs))  # type: ignore[attr-defined]

    def _fit(self, dataset: TransitionDataset) -> None:
        import torch

        p: Any = self.params  # type: ignore[has-type]
        try:
            device = resolve_device(p.device)
        except RuntimeError as exc:
            raise param_error(self.name, "device", "'auto', 'cpu' or a torch device", p.device) \
                from exc
        seed = p.random_state if p.random_state is not None else \
            int(cast(int, np.random.SeedSequence().entropy) % (2**63))
        gen = torch.Generator().manual_seed(int(seed))
        H, Y = dataset.inputs, self._targets(dataset)
        if p.prior_inputs is not None and any(not 0 <= i < H.shape[1] for i in p.prior_inputs):
            raise param_error(self.name, "prior_inputs",
                              f"column indices of h = [x, u] in [0, {H.shape[1]})", p.prior_inputs)
        self.h_mean_, self.h_std_ = H.mean(0), safe_std(H)
        self.y_mean_, self.y_std_ = Y.mean(0), safe_std(Y)
        Hs = torch.as_tensor((H - self.h_mean_) / self.h_std_, dtype=torch.float32, device=device)
        Ys = torch.as_tensor((Y - self.y_mean_) / self.y_std_, dtype=torch.float32, device=device)
        net = self._new_net(gen).to(device)
        kw = dict(epochs=p.epochs, batch_size=p.batch_size, lr=p.learning_rate,
                  eps=p.adversarial_eps, generator=gen)
        if self._batched() or net.M == 1:
            self.loss_curve_ = train_members(
                net, Hs, Ys, **kw, on_epoch=lambda e: self.report_progress(e, p.epochs))
        else:  # one member after the other (the benchmark's reference)
            curves = []
            for m in range(net.M):
                one = self._new_net(gen, n_members=1).to(device)
                with torch.no_grad():
                    for dst, src in zip(one.parameters(), net.parameters(), strict=True):
                        dst.copy_(src[m:m + 1])  # same initial weights as batched
                    for dst, src in zip(one.buffers(), net.buffers(), strict=True):
                        dst.copy_(src[m:m + 1])  # and the same prior function
                def on_epoch(e: int, m: int = m) -> None:
                    self.report_progress(m * p.epochs + e, net.M * p.epochs)

                curves.append(train_members(one, Hs, Ys, **kw, on_epoch=on_epoch))
                with torch.no_grad():
                    for dst, src in zip(net.parameters(), one.parameters(), strict=True):
                        dst[m:m + 1].copy_(src)
            self.loss_curve_ = list(np.mean(curves, axis=0))
        net.eval()
        self.net_ = net
        self._device_nets: dict[Any, Any] = {}

    def _targets(self, dataset: TransitionDataset) -> np.ndarray:
        """What the networks fit, ``(n, dx)``: the state change, or for the columns of
        ``next_state_dims`` the next state itself.

        Eq. 7.3 writes the E-MDN as a density of x_{t+1}; the default (the change) fits
        the same transition with the current state subtracted, which a push world that
        behaves the same everywhere makes independent of (x, y). With the next state as
        target the networks must also carry the position through, so where the data
        have a hole in (x, y) the members disagree about it (Fig. 7.4's lesion)."""
        dims = list(self.params.next_state_dims)  # type: ignore[attr-defined]
        bad = [d for d in dims if not 0 <= d < dataset.dx or d in dataset.angle_dims]
        if bad:
            raise param_error(self.name, "next_state_dims",
                              f"non-angle state columns in [0, {dataset.dx}) (angles "
                              f"{list(dataset.angle_dims)} wrap: their change is fitted)", dims)
        Y = dataset.delta
        if dims:
            Y = Y.copy()
            Y[:, dims] = dataset.X_next[:, dims]
        return Y

    def _to_change(self, mean: Any, x: Any) -> Any:
        """Predicted means ``(..., dx)`` of the fitted targets as state changes (subtract
        the current state ``x`` from the ``next_state_dims`` columns)."""
        dims = list(self.params.next_state_dims)  # type: ignore[attr-defined]
        if not dims:
            return mean
        if hasattr(mean, "clone"):  # a torch tensor
            out = mean.clone()
            out[..., dims] -= x[..., dims].to(out.dtype)
            return out
        out = np.array(mean, copy=True)
        out[..., dims] -= np.asarray(x)[..., dims]
        return out

    # -- prediction -------------------------------------------------------------------

    def _net_on(self, device: Any) -> tuple[Any, Any, Any, Any, Any]:
        """The network and standardisation tensors on ``device`` (cached per device)."""
        import torch

        cache = getattr(self, "_device_nets", None)
        if cache is None:
            cache = self._device_nets = {}
        if device not in cache:
            net = self.net_ if next(self.net_.parameters()).device == device else \
                self._copy_net_to(device)
            f = dict(dtype=torch.float32, device=device)
            cache[device] = (net, torch.as_tensor(self.h_mean_, **f),
                             torch.as_tensor(self.h_std_, **f),
                             torch.as_tensor(self.y_mean_, **f), torch.as_tensor(self.y_std_, **f))
        return cache[device]

    def _copy_net_to(self, device: Any) -> Any:
        import copy

        return copy.deepcopy(self.net_).to(device)

    def _predict_torch(self, x: Any, u: Any) -> tuple[Any, Any]:
        import torch

        net, hm, hs, ym, ys = self._net_on(x.device)
        with torch.no_grad():
            h = (torch.cat([x, u], dim=-1).to(torch.float32) - hm) / hs
            mu_m, var_m = net.moments(h)  # (M, B, d)
            mean = mu_m.mean(0)  # eq. 3.49 / 7.5
            var = (var_m + mu_m * mu_m).mean(0) - mean * mean  # eq. 3.50 / 7.6
            # every component variance is >= min_variance, so is the exact eq. 3.50; the
            # clamp only undoes float32 cancellation
            var = torch.clamp(var, min=self.params.min_variance)  # type: ignore[attr-defined]
            return self._to_change(mean * ys + ym, x), var * ys * ys

    def score_samples(self, dataset: Any) -> np.ndarray:
        """Log-density ``(n,)`` of each observed state change under the full predictive
        mixture (uniform over members, eq. 3.48, each a K-component mixture, eq. 3.31)."""
        import torch

        from mantra.interfaces.forward_model import as_dataset

        self._check_fitted()
        ds = as_dataset(dataset)
        self._check_shapes(ds.X.shape, ds.U.shape)
        net, hm, hs, ym, ys = self._net_on(next(self.net_.parameters()).device)
        with torch.no_grad():
            h = (torch.as_tensor(ds.inputs, dtype=torch.float32, device=hm.device) - hm) / hs
            # the density of the change equals that of the next state: a shift by x_t
            y = (torch.as_tensor(self._targets(ds), dtype=torch.float32,
                                 device=hm.device) - ym) / ys
            log_pi, mu, var = net(h)  # (M, B, K), (M, B, K, d)
            ll = -0.5 * (((y[None, :, None, :] - mu) ** 2) / var + torch.log(var)
                         + _LOG_2PI).sum(-1)
            per_member = torch.logsumexp(log_pi + ll, dim=-1)  # (M, B)
            out = torch.logsumexp(per_member, dim=0) - math.log(net.M)
        # change of variables from standardised to original target units
        return out.double().cpu().numpy() - float(np.sum(np.log(self.y_std_)))

    def member_moments(self, x: Any, u: Any) -> tuple[np.ndarray, np.ndarray]:
        """Each member's predictive mean and variance ``(M, B, dx)`` (numpy, for plots)."""
        import torch

        self._check_fitted()
        X = np.atleast_2d(np.asarray(x, dtype=np.float64))
        U = np.atleast_2d(np.asarray(u, dtype=np.float64))
        self._check_shapes(X.shape, U.shape)
        net, hm, hs, _, _ = self._net_on(next(self.net_.parameters()).device)
        with torch.no_grad():
            h = torch.as_tensor(np.concatenate([X, U], 1), dtype=torch.float32,
                                device=hm.device)
            mu, var = net.moments((h - hm) / hs)
        mu_n, var_n = mu.cpu().double().numpy(), var.cpu().double().numpy()
        return self._to_change(mu_n * self.y_std_ + self.y_mean_, X), var_n * self.y_std_**2

    # -- files ------------------------------------------------------------------------

    def _get_state(self) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        arrays = {"h_mean": self.h_mean_, "h_std": self.h_std_, "y_mean": self.y_mean_,
                  "y_std": self.y_std_}
        for k, v in self.net_.state_dict().items():
            arrays[f"net.{k}"] = v.detach().cpu().numpy()
        return arrays, {"n_members": int(self.net_.M), "prior_scale": self.net_.prior_scale,
                        "loss_curve": [float(v) for v in self.loss_curve_]}

    def _set_state(self, arrays: dict[str, np.ndarray], meta: dict[str, Any]) -> None:
        import torch

        self.h_mean_, self.h_std_ = arrays["h_mean"], arrays["h_std"]
        self.y_mean_, self.y_std_ = arrays["y_mean"], arrays["y_std"]
        if "prior_scale" not in meta:  # a file from before randomised priors: it has none
            self.params = self.params.model_copy(update={"prior_scale": 0.0})  # type: ignore[has-type]
        net = self._new_net(torch.Generator().manual_seed(0), n_members=int(meta["n_members"]))
        state = {k[4:]: torch.from_numpy(np.array(v)) for k, v in arrays.items()
                 if k.startswith("net.")}
        net.load_state_dict(state, strict=True)
        net.eval()
        self.net_ = net.to(resolve_device(self.params.device))  # type: ignore[attr-defined]
        self.loss_curve_ = list(meta.get("loss_curve", []))
        self._device_nets = {}


def safe_std(a: np.ndarray) -> np.ndarray:
    """Column standard deviations, 1 where a column is constant (nothing to scale)."""
    s = a.std(0)
    return np.where(s > 1e-12, s, 1.0)

"""The toy study of thesis section 3.3: GP vs MDN vs E-MDN on heteroscedastic data.

Data (eq. 3.47): ``y = h + eps(h)``, ``h ~ U(-7.5, 7.5)``, ``N = 200``, with
input-dependent Gaussian noise ``eps(h) ~ N(0, sigma(h))``, ``sigma(h) = h^2``. We read
the second argument of ``N`` as the variance (the usual ``N(mu, sigma^2)``), so the noise
standard deviation is ``|h|``. The lesioned set ``D_m`` (Fig. 3.8) removes every sample
with ``h`` inside ``gap``.

Each model is a registered ``forward_model`` fitted on the regression as a transition:
state ``x = h``, a constant action ``u = 0`` and ``x_next = h + y``, so that the predicted
state change is ``y`` given ``h``.

Metrics per data set (full, lesioned) and model:

* ``rmse``: root-mean-squared error of the predicted mean against the ground truth
  ``y = h`` on a grid over the domain (as the thesis compares, section 3.3.1);
* ``nll``: mean Gaussian negative log-likelihood of ``n_test`` fresh samples from the
  whole domain (gap included) under the predicted mean and variance;
* ``sd_gap``, ``sd_flanks``, ``sd_ratio_gap``: mean predicted standard deviation inside
  the gap, in the two flanking intervals of the same width (clipped to the domain; the
  noise grows with ``|h|``, so a local comparison), and their ratio. A model that knows
  it has no data in the gap (meta-uncertainty) has a ratio > 1 on the lesioned set; the
  full set is the reference of the same model with no gap in its data.

For the E-MDN also the meta-uncertainty alone, the standard deviation of the members'
means: ``epistemic_sd_ratio_gap`` (gap / flanks) and ``epistemic_sd_ratio_beyond``
(``h`` in ``(h_max, h_max + 2.5)``, outside the data, / flanks), and the aleatoric part
alone, the root of the members' mean variance, ``aleatoric_sd_ratio_gap``; for the GP the
posterior sd of the latent function (its meta-uncertainty, the predictive variance minus
the noise variance) as ``epistemic_sd_gap``, ``epistemic_sd_flanks`` and
``epistemic_sd_ratio_gap``; and for every model on the lesioned set
``sd_gap_lesion_inflation``, its sd in the gap over the sd the same model predicts there
when trained on the full set.

The E-MDN's members carry randomised prior functions (``prior_scale``, see
:mod:`mantra.forward_models.mixture_network`) and sharper first layers
(``init_scale = 8``, so that the trained part can cancel the prior where there are data).
With Alg. 3 alone the members' spread is ~5 % of the aleatoric sd, inside the gap as in
the flanks (gap/flanks ~0.8-1.2), so the total sd in the gap follows the variance head's
interpolation: ~0.83 of the flanks' (seeds 0-4: 0.80-0.94), and lower than the same model
trained with the gap's data (x 0.81-0.92). With the priors the spread in the gap is ~3x
that in the flanks and the total ratio is 1.05-1.30 (seeds 0-4; trained on the full set
0.90-1.27: the priors are not cancelled evenly, so part of the rise is not the lesion's),
the lesion raises the sd in the gap by x 1.02-1.32, and test NLL and RMSE stay close to
the MDN's. Part of the ratio is still the variance head's interpolation
(``aleatoric_sd_ratio_gap``, ~1.1 with these sharper layers). Even the GP, the Bayesian reference, shows a total ratio of ~1.0 here:
its marginal-likelihood noise sd (~4) swamps its latent sd (~0.5), which is no larger in
the gap than in the flanks (its lengthscale, ~10 in ``h``, spans the gap).

The default gap ``(2.5, 5)`` with flanks ``(0, 2.5)`` and ``(5, 7.5)`` is placed so that
the true noise sd, ``|h|``, has the same mean inside and in the flanks: a model that knows
the noise exactly has ``sd_ratio_gap = 1``, and a ratio above 1 is uncertainty added by
the missing data. (The thesis does not give the interval of Fig. 3.8.)

Where this differs from the thesis' setup: the GP's hyperparameters maximise the marginal
likelihood (the thesis fixed the bandwidth s = 30 and noise 1.0), the networks train for
150 epochs of batch 32 (the thesis: 40 epochs, batch size not given), and the bands are
+- 2 sd (the thesis drew +- 3 sd).

Figures (mean +- 2 sd over the data, per model, like Fig. 3.7, 3.9 and 3.11):
``toy_full_data_mean_2sd.png`` and ``toy_lesioned_mean_2sd.png``.
"""

from __future__ import annotations

import json
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

import mantra
from mantra.errors import ValidationError
from mantra.figures import save_figure
from mantra.interfaces.forward_model import TransitionDataset
from mantra.provenance import code_provenance

MODELS = ("gp", "mdn", "emdn")
_LABELS = {"gp": "GP", "mdn": "MDN", "emdn": "E-MDN"}


@dataclass(frozen=True)
class ToyConfig:
    """Settings of the toy study (defaults: thesis section 3.3 where it gives them).

    ``model_params`` overrides the parameters of each model by name; the defaults are a
    small budget (one hidden layer of 100 tanh units as in the thesis, seeded) that runs
    in seconds on one CPU thread.
    """

    n: int = 200
    h_max: float = 7.5
    gap: tuple[float, float] = (2.5, 5.0)
    n_test: int = 2000
    n_grid: int = 301
    seed: int = 0
    model_params: dict[str, dict[str, Any]] = field(default_factory=lambda: {
        "gp": {},
        "mdn": {"hidden": [100], "n_components": 1, "epochs": 150, "batch_size": 32,
                "learning_rate": 3e-3},
        "emdn": {"hidden": [100], "n_components": 1, "epochs": 150, "batch_size": 32,
                 "learning_rate": 3e-3, "n_members": 5, "adversarial_eps": 0.05,
                 "prior_scale": 4.0, "prior_sharpness": 6.0, "init_scale": 8.0},
    })

    def __post_init__(self) -> None:
        lo, hi = self.gap
        if not (-self.h_max < lo < hi < self.h_max):
            raise ValidationError(
                f"toy study gap must satisfy -{self.h_max} < lo < hi < {self.h_max}; "
                f"got {list(self.gap)}"
            )
        if self.n < 10 or self.n_test < 10:
            raise ValidationError(f"toy study needs n, n_test >= 10; got {self.n}, {self.n_test}")


def heteroscedastic_data(n: int, rng: np.random.Generator, h_max: float = 7.5
                         ) -> tuple[np.ndarray, np.ndarray]:
    """``h (n,)`` uniform on ``(-h_max, h_max)`` and ``y = h + eps`` with sd ``|h|``
    (eq. 3.47)."""
    h = rng.uniform(-h_max, h_max, n)
    return h, h + np.abs(h) * rng.standard_normal(n)


def as_transitions(h: np.ndarray, y: np.ndarray) -> TransitionDataset:
    """The regression ``y(h)`` as transitions ``(x=h, u=0, x_next=h+y)``."""
    X = h[:, None]
    return TransitionDataset(X, np.zeros_like(X), X + y[:, None])


def predict_curve(model: Any, h: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Predicted mean and standard deviation of ``y`` at ``h (m,)``."""
    X = h[:, None]
    mean, var = model.predict(X, np.zeros_like(X))
    return mean[:, 0], np.sqrt(var[:, 0])


def _gaussian_nll(y: np.ndarray, mean: np.ndarray, sd: np.ndarray) -> float:
    return float(np.mean(0.5 * ((y - mean) / sd) ** 2 + np.log(sd) + 0.5 * np.log(2 * np.pi)))


def _intervals(cfg: ToyConfig, grid: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    lo, hi = cfg.gap
    w = hi - lo
    inside = (grid > lo) & (grid < hi)
    flanks = ((grid >= lo - w) & (grid <= lo)) | ((grid >= hi) & (grid <= hi + w))
    return inside, flanks


def run_toy_study(cfg: ToyConfig | None = None, out_dir: str | Path | None = None,
                  progress: Any = None) -> dict[str, Any]:
    """Fit GP, MDN and E-MDN on the full and lesioned data; metrics (and figures).

    Parameters
    ----------
    cfg : ToyConfig, optional
    out_dir : path, optional
        Where ``toy_uncertainty.json`` and the two figures are written (nothing written
        when ``None``).
    progress : callable ``(done, total)``, optional
        Called as the six fits advance (in fits; fractions within a fit that reports).

    Returns
    -------
    dict
        ``{"config", "metrics": {"full"|"lesioned": {model: {...}}}, "seconds",
        "provenance", "files"}``.
    """
    cfg = cfg or ToyConfig()
    rng = np.random.default_rng(cfg.seed)
    h, y = heteroscedastic_data(cfg.n, rng, cfg.h_max)
    h_test, y_test = heteroscedastic_data(cfg.n_test, rng, cfg.h_max)
    keep = ~((h > cfg.gap[0]) & (h < cfg.gap[1]))
    sets = {"full": (h, y), "lesioned": (h[keep], y[keep])}
    grid = np.linspace(-cfg.h_max, cfg.h_max, cfg.n_grid)
    inside, flanks = _intervals(cfg, grid)
    beyond = np.linspace(cfg.h_max, cfg.h_max + 2.5, 26)
    plot_grid = np.linspace(-cfg.h_max - 2.5, cfg.h_max + 2.5, cfg.n_grid)
    metrics: dict[str, dict[str, dict[str, float]]] = {}
    curves: dict[str, dict[str, tuple[np.ndarray, np.ndarray]]] = {}
    t0 = time.perf_counter()
    n_fits, i_fit = len(sets) * len(MODELS), 0
    for set_name, (hs, ys) in sets.items():
        ds = as_transitions(hs, ys)
        metrics[set_name], curves[set_name] = {}, {}
        for name in MODELS:
            params = dict(cfg.model_params.get(name, {}))
            if "random_state" in mantra.registry.get("forward_model", name).Params.model_fields:
                params.setdefault("random_state", cfg.seed)
            t = time.perf_counter()
            within = None if progress is None else (
                lambda d, tot, i=i_fit: progress(i + d / max(tot, 1), n_fits))
            model = mantra.registry.get("forward_model", name)(**params).fit(ds, within)
            i_fit += 1
            if progress is not None:
                progress(i_fit, n_fits)
            fit_s = time.perf_counter() - t
            mean, sd = predict_curve(model, grid)
            mt, st = predict_curve(model, h_test)
            sd_gap, sd_fl = float(sd[inside].mean()), float(sd[flanks].mean())
            row = {
                "rmse": float(np.sqrt(np.mean((mean - grid) ** 2))),
                "nll": _gaussian_nll(y_test, mt, st),
                "sd_gap": sd_gap, "sd_flanks": sd_fl, "sd_ratio_gap": sd_gap / sd_fl,
                "fit_s": fit_s,
            }
            if hasattr(model, "member_moments") and getattr(model.net_, "M", 1) > 1:
                # meta-uncertainty alone: the sd of the members' means (eq. 3.50 minus the
                # mean of the members' own variances)
                mu_m, var_m = model.member_moments(grid[:, None], np.zeros((grid.size, 1)))
                epi = mu_m[:, :, 0].std(0)
                ale = np.sqrt(var_m[:, :, 0].mean(0))
                row["aleatoric_sd_ratio_gap"] = float(ale[inside].mean() / ale[flanks].mean())
                row["epistemic_sd_gap"] = float(epi[inside].mean())
                row["epistemic_sd_flanks"] = float(epi[flanks].mean())
                row["epistemic_sd_ratio_gap"] = row["epistemic_sd_gap"] / max(
                    row["epistemic_sd_flanks"], 1e-12)
                # and beyond the data (h in (h_max, h_max + 2.5)), against the flanks
                mu_b, _ = model.member_moments(beyond[:, None], np.zeros((beyond.size, 1)))
                row["epistemic_sd_ratio_beyond"] = float(mu_b[:, :, 0].std(0).mean()) / max(
                    row["epistemic_sd_flanks"], 1e-12)
            if hasattr(model, "hyperparameters") and hasattr(model, "y_std_"):
                # GP: latent posterior sd = sqrt(predictive var - noise var) (eq. 3.46)
                noise = float(model.hyperparameters()["noise"][0]) * float(model.y_std_[0]) ** 2
                lat = np.sqrt(np.maximum(sd**2 - noise, 0.0))
                row["epistemic_sd_gap"] = float(lat[inside].mean())
                row["epistemic_sd_flanks"] = float(lat[flanks].mean())
                row["epistemic_sd_ratio_gap"] = row["epistemic_sd_gap"] / max(
                    row["epistemic_sd_flanks"], 1e-12)
            metrics[set_name][name] = row
            curves[set_name][name] = predict_curve(model, plot_grid)
    for name in MODELS:  # the lesion's effect: same model, same region, with/without data
        metrics["lesioned"][name]["sd_gap_lesion_inflation"] = (
            metrics["lesioned"][name]["sd_gap"] / metrics["full"][name]["sd_gap"])
    result: dict[str, Any] = {
        "config": {k: (list(v) if isinstance(v, tuple) else v) for k, v in asdict(cfg).items()},
        "metrics": metrics,
        "n_train": {k: int(len(v[0])) for k, v in sets.items()},
        "seconds": time.perf_counter() - t0,
        "provenance": code_provenance().record(),
        "files": [],
    }
    if out_dir is not None:
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        files = [plot_set(out / "toy_full_data_mean_2sd.png", f"full data D (N = {cfg.n})",
                          h, y, plot_grid, curves["full"], metrics["full"], None, cfg.h_max),
                 plot_set(out / "toy_lesioned_mean_2sd.png",
                          f"lesioned data D_m (h in ({cfg.gap[0]:g}, {cfg.gap[1]:g}) removed)",
                          h[keep], y[keep], plot_grid, curves["lesioned"],
                          metrics["lesioned"], cfg.gap, cfg.h_max)]
        result["files"] = [str(f) for f in files]
        path = out / "toy_uncertainty.json"
        result["files"].append(str(path))
        path.write_text(json.dumps(result, indent=2))
    return result


def plot_set(path: Path, title: str, h: np.ndarray, y: np.ndarray, grid: np.ndarray,
             curves: dict[str, tuple[np.ndarray, np.ndarray]],
             metrics: dict[str, dict[str, float]], gap: tuple[float, float] | None,
             h_max: float) -> Path:
    """One panel per model: data, ground truth, predicted mean and mean +- 2 sd (the
    plot extends beyond the data domain ``|h| < h_max``, marked by dotted lines)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(curves), 1, figsize=(7, 2.6 * len(curves)), sharex=True)
    for ax, (name, (mean, sd)) in zip(np.atleast_1d(axes), curves.items(), strict=True):
        if gap is not None:
            ax.axvspan(*gap, color="tab:red", alpha=0.08, lw=0, label="lesioned gap")
        ax.fill_between(grid, mean - 2 * sd, mean + 2 * sd, color="0.6", alpha=0.45,
                        lw=0, label="mean $\\pm$ 2 sd")
        ax.plot(h, y, ".", ms=3, color="tab:blue", alpha=0.7, label="data")
        for edge in (-h_max, h_max):
            ax.axvline(edge, color="0.3", lw=0.8, ls=":")
        ax.plot(grid, grid, "--", color="k", lw=1, label="ground truth $y = h$")
        ax.plot(grid, mean, color="tab:orange", lw=1.6, label="predicted mean")
        m = metrics[name]
        ax.set_title(f"{_LABELS.get(name, name)}: RMSE {m['rmse']:.2f}, NLL {m['nll']:.2f}, "
                     f"sd gap/flanks {m['sd_ratio_gap']:.2f}", fontsize=9)
        ax.set_ylabel("y")
        ax.set_ylim(-35, 35)
    np.atleast_1d(axes)[0].legend(fontsize=7, loc="upper left", ncol=3)
    np.atleast_1d(axes)[-1].set_xlabel("h")
    fig.suptitle(f"Toy problem (eq. 3.47), {title}", fontsize=10)
    fig.tight_layout()
    save_figure(fig, path)
    return path

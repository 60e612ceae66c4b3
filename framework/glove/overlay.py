"""Hand-state feedback picture (thesis Fig. 5.8): the SoftHand driven by the glove.

The SoftHand URDF is loaded in simulation (pybullet, DIRECT mode, imported lazily) and
rendered with the TINY software renderer twice per frame: at the ground-truth
configuration (grey) and at the glove-estimated configuration (orange). The estimate is
blended over the truth (where its segmentation mask covers the image), so agreement shows
as a uniform tint and disagreement as orange and grey fringes. Frames run from the open to
the closed hand, like Fig. 5.8.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from mantra.errors import BackendError
from mantra.figures import save_figure
from mantra.kinematics.pybullet_oracle import load_fixed_urdf

_GREY = [0.62, 0.62, 0.66, 1.0]
_ORANGE = [0.95, 0.45, 0.05, 1.0]
_GREY_RGB = (0.62, 0.62, 0.66)
_ORANGE_RGB = (0.95, 0.45, 0.05)


class HandRenderer:
    """A URDF in a private DIRECT pybullet client, rendered with ``ER_TINY_RENDERER``.

    Parameters
    ----------
    urdf_path : str
    joint_names : sequence of str
        Column order of the configurations given to :meth:`render`.
    width, height : int, default 360, 360
    eye, target : 3 floats
        Camera position and look-at point in the hand's wrist frame (m).
    """

    def __init__(self, urdf_path: str, joint_names: Sequence[str], width: int = 360,
                 height: int = 360, eye: Sequence[float] = (0.17, -0.13, 0.19),
                 target: Sequence[float] = (0.0, 0.07, 0.02)) -> None:
        pb, self.client, self.body, idx, _ = load_fixed_urdf(urdf_path,
                                                              "the hand-feedback picture")
        self._pb = pb
        self.n_links = pb.getNumJoints(self.body, physicsClientId=self.client)
        missing = [n for n in joint_names if n not in idx]
        if missing:
            self.close()
            raise BackendError(f"pybullet's model of {urdf_path} lacks joints {missing}")
        self.joint_ids = [idx[n] for n in joint_names]
        self.width, self.height = int(width), int(height)
        self.view = pb.computeViewMatrix(list(eye), list(target), [0, 0, 1])
        self.proj = pb.computeProjectionMatrixFOV(40.0, self.width / self.height, 0.01, 2.0)

    def _colour(self, rgba: list[float]) -> None:
        pb = self._pb
        for link in range(-1, self.n_links):
            pb.changeVisualShape(self.body, link, rgbaColor=rgba, physicsClientId=self.client)

    def render(self, q: np.ndarray, rgba: list[float]) -> tuple[np.ndarray, np.ndarray]:
        """RGB image ``(h, w, 3)`` in [0, 1] and hand mask ``(h, w)`` at configuration ``q``."""
        pb = self._pb
        for j, v in zip(self.joint_ids, np.asarray(q, dtype=float), strict=True):
            pb.resetJointState(self.body, j, float(v), physicsClientId=self.client)
        self._colour(rgba)
        img = pb.getCameraImage(self.width, self.height, viewMatrix=self.view,
                                projectionMatrix=self.proj, renderer=pb.ER_TINY_RENDERER,
                                lightDirection=[0.4, -0.6, 1.0],
                                physicsClientId=self.client)
        rgb = np.reshape(np.asarray(img[2], dtype=np.uint8), (self.height, self.width, 4))
        seg = np.reshape(np.asarray(img[4]), (self.height, self.width))
        return rgb[..., :3] / 255.0, seg == self.body

    def overlay(self, q_true: np.ndarray, q_est: np.ndarray, alpha: float = 0.55) -> np.ndarray:
        """Estimate (orange) blended over the truth (grey): RGB ``(h, w, 3)``."""
        base, _ = self.render(q_true, _GREY)
        est, mask = self.render(q_est, _ORANGE)
        out = base.copy()
        out[mask] = (1 - alpha) * base[mask] + alpha * est[mask]
        return out

    def close(self) -> None:
        try:
            self._pb.disconnect(self.client)
        except Exception:  # already disconnected
            pass

    def __enter__(self) -> HandRenderer:
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()


def plot_hand_feedback(path: str | Path, hand: Any, q_true: np.ndarray, q_est: np.ndarray,
                       labels: Sequence[str] | None = None, dpi: int = 110,
                       estimate_label: str = "glove-estimated (eq. 5.22-5.23)") -> Path:
    """Write Fig. 5.8's overlay: one column per frame, truth / estimate / overlay rows.

    Parameters
    ----------
    path : path of the PNG
    hand : BaseHand
        The SoftHand (``urdf_path``, ``joint_names``).
    q_true, q_est : array of shape (k, n_joints)
        Ground-truth and glove-estimated configurations of the ``k`` frames.
    labels : list of k str, optional
        Column titles.
    estimate_label : str
        Legend entry of the estimate.
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch

    qt, qe = np.atleast_2d(q_true), np.atleast_2d(q_est)
    k = len(qt)
    with HandRenderer(hand.urdf_path, hand.joint_names) as r:
        rows = [[r.render(q, _GREY)[0] for q in qt], [r.render(q, _ORANGE)[0] for q in qe],
                [r.overlay(a, b) for a, b in zip(qt, qe, strict=True)]]
    names = ["ground truth", "glove estimate", "overlay"]
    fig, axes = plt.subplots(3, k, figsize=(2.6 * k, 8.2), squeeze=False)
    for i in range(3):
        for j in range(k):
            ax = axes[i, j]
            ax.imshow(rows[i][j])
            ax.set_xticks([])
            ax.set_yticks([])
            if i == 0 and labels is not None:
                ax.set_title(labels[j], fontsize=9)
            if j == 0:
                ax.set_ylabel(names[i], fontsize=10)
    err = np.degrees(np.abs(qe - qt)).max(1)
    for j in range(k):
        axes[2, j].set_xlabel(f"max joint error {err[j]:.1f} deg", fontsize=8)
    handles = [Patch(color=_GREY_RGB, label="ground truth (simulation)"),
               Patch(color=_ORANGE_RGB, label=estimate_label)]
    fig.legend(handles=handles, loc="lower center", ncol=2, fontsize=9, frameon=False)
    fig.suptitle("SoftHand state from the data-glove, open to closed (cf. thesis Fig. 5.8)",
                 fontsize=11)
    fig.tight_layout(rect=(0, 0.04, 1, 0.96))
    return save_figure(fig, path, dpi)


def hand_feedback(path: str | Path, seed: int | None = 0, targets: str = "limits",
                  n_frames: int = 5, r_flat_spread: float = 0.3) -> dict[str, Any]:
    """Drive the SoftHand with the simulated glove and write the Fig. 5.8 picture.

    The glove's five sensor units are drawn within the datasheet tolerance, calibrated
    with the two poses, then stream 4 s of open -> closed -> open through the
    ``softhand_glove`` sensor; ``n_frames`` frames of the closing half are drawn.

    Returns
    -------
    dict
        ``{"n", "targets", "rmse_deg", "max_abs_deg", "worst_joint", "picture"}``.
    """
    from mantra import registry

    sensor = registry.get("sensor", "softhand_glove")(targets=targets)
    src = sensor.simulated_source(seed, r_flat_spread=r_flat_spread)
    sensor.calibrate(src.open_readings, src.closed_readings)
    obs = [sensor.observe(src) for _ in range(len(src))]
    q_est = np.stack([o.q for o in obs])
    q_true = np.stack([o.truth for o in obs])
    err = np.degrees(q_est - q_true)
    # frames on the closing half, at evenly spaced true closure
    closing = np.arange(int(np.argmax(q_true.sum(1))) + 1)
    level = q_true[closing].sum(1) / q_true[closing].sum(1).max()
    pick = [int(closing[np.argmin(np.abs(level - s))]) for s in np.linspace(0, 1, n_frames)]
    labels = [f"t = {obs[i].t:.2f} s, closure {abs(100 * level[i]):.0f}%" for i in pick]
    what = ("eq. 5.22-5.23, joint limits" if targets == "limits"
            else "eq. 5.22-5.23 form, synergy open/closed targets")
    p = plot_hand_feedback(path, sensor.hand, q_true[pick], q_est[pick], labels,
                           estimate_label=f"glove-estimated ({what})")
    worst = int(np.argmax(np.abs(err).max(0)))
    return {"n": len(obs), "targets": targets, "rmse_deg": float(np.sqrt((err ** 2).mean())),
            "max_abs_deg": float(np.abs(err).max()),
            "worst_joint": sensor.hand.joint_names[worst], "picture": p.name}

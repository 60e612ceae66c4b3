"""Fit the Allegro plugin's open tripod and its two closing synergies (issue 24).

    python scripts/allegro_tripod_synergy.py

The published Allegro has no grasp pre-shape: the plugin declares one
(``plugins/hands/allegro.py``: ``open_configuration`` and ``synergies``). The first one we
declared (half-flexed fingers, a straight opposed thumb) had the thumb's tip 3.2 cm further
along the fingers than the index and middle tips, so the wrist could descend only until
the thumb met the table, with the other tips above the top of any object under 4 cm, and
closing swept the tips up over the object ("never touched", 177 of 336 failures in
``results/fig5_9_published_hands``). This searches the pre-shape (index and middle
flexions, shared; thumb rotation and flexions; joint 12, the opposition, stays at its
upper limit) and the linear synergies (joint 0.0 and 12.0 do not move) for, with the tips'
collision-surface centroids from forward kinematics and actuation ``a`` of both DoA in
[0, 1]:

- level tips: fingers' and thumb's tips at the same reach along the fingers, at every a;
- flat closing: the tips' reach changes little until they meet (a <= 0.8), so the tips
  close across an object rather than sweeping up over it;
- opposition: the thumb's tip between the index and middle tips (across the fingers);
- an open aperture of 11 cm, closed to contact at a = 0.8 (beyond it, the squeeze);
- both sides travel alike (the meeting point midway across the open aperture);
- every configuration within the joint limits.

Cross-entropy search (seed 0), printed as the plugin's numbers. The result is what the
plugin declares, rounded to 3 decimals.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from mantra import registry
from mantra.grasp.recording import _link_surfaces

TIPS = ("link_15.0_tip", "link_3.0_tip", "link_7.0_tip")  # thumb, index, middle
A = np.linspace(0.0, 1.0, 6)
LO = np.array([-0.1, -0.1, -0.2, 0, 0, 0, -0.1, -0.1, -0.1, 0, 0])
HI = np.array([1.4, 1.2, 1.2, 0.8, 0.8, 0.8, 1.1, 1.2, 1.2, 1.0, 1.0])
NAMES = ("open j1", "open j2", "open j3", "close j1", "close j2", "close j3",
         "open j13", "open j14", "open j15", "close j14", "close j15")


def main() -> None:
    h = registry.create("hand", "allegro", {})
    J = {n: i for i, n in enumerate(h.joint_names)}
    links = list(h.link_names)
    idx = [links.index(t) for t in TIPS]
    lim = np.asarray(h.joint_limits)
    p0 = np.asarray(h.forward_kinematics(h.actuation_to_joints(np.zeros((1, 2)))))[0]
    surf = _link_surfaces(h, [0.0, 0.0], list(TIPS), 256)
    offsets = [Rotation.from_quat(p0[i, 3:7]).inv().apply(surf[t].mean(0) - p0[i, :3])
               for i, t in zip(idx, TIPS, strict=True)]

    def build(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        base, d = np.zeros(16), np.zeros(16)
        base[J["joint_12.0"]] = 1.396
        for i in (0, 4):
            for k in (1, 2, 3):
                base[J[f"joint_{i + k}.0"]], d[J[f"joint_{i + k}.0"]] = x[k - 1], x[k + 2]
        base[J["joint_13.0"]], base[J["joint_14.0"]], base[J["joint_15.0"]] = x[6:9]
        d[J["joint_14.0"]], d[J["joint_15.0"]] = x[9:11]
        return base, d

    def cost(X: np.ndarray) -> np.ndarray:
        Q = np.concatenate([b[None] + A[:, None] * d[None] for b, d in map(build, X)])
        bad = np.any((Q < lim[:, 0]) | (Q > lim[:, 1]), axis=1).reshape(len(X), len(A)).any(1)
        P = np.asarray(h.forward_kinematics(np.clip(Q, lim[:, 0], lim[:, 1])))
        P = P.reshape(len(X), len(A), len(links), 7)
        T, index, middle = (P[:, :, i, :3] + Rotation.from_quat(P[:, :, i, 3:7].reshape(-1, 4))
                            .apply(o).reshape(len(X), len(A), 3)
                            for i, o in zip(idx, offsets, strict=True))
        F = 0.5 * (index + middle)
        gap = F[:, :, 1] - T[:, :, 1]
        level = np.mean((F[:, :, 2] - T[:, :, 2]) ** 2, axis=1)
        flat = np.mean((F[:, :5, 2] - F[:, :1, 2]) ** 2 + (T[:, :5, 2] - T[:, :1, 2]) ** 2, axis=1)
        across = np.mean((F[:, :, 0] - T[:, :, 0]) ** 2, axis=1)
        sym = 0.5 * (F[:, 0, 1] + T[:, 0, 1]) - 0.5 * (F[:, 4, 1] + T[:, 4, 1])
        return (400 * flat + 400 * across + 100 * (gap[:, 0] - 0.11) ** 2 + 400 * level
                + 100 * gap[:, 4] ** 2 + 100 * sym ** 2 + 1e3 * bad
                + 1e3 * np.maximum(0.085 - F[:, -1, 2], 0) ** 2)

    rng = np.random.default_rng(0)
    X = rng.uniform(LO, HI, (8000, len(LO)))
    c = cost(X)
    for it in range(40):
        elite = X[np.argsort(c)[:40]]
        X = np.clip(np.concatenate([elite, elite[rng.integers(0, 40, 2000)]
                                    + rng.normal(0, 0.05 * 0.9 ** it, (2000, len(LO)))]), LO, HI)
        c = cost(X)
    best = X[np.argmin(c)]
    for n, v in zip(NAMES, best, strict=True):
        print(f"{n}: {v:.3f}")
    print(f"cost {c.min():.4f}")


if __name__ == "__main__":
    main()

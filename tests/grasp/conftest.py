import numpy as np
import pytest

import mantra
from mantra.geometry.primitives import box_cloud
from mantra.grasp import bundled_demo, learn


@pytest.fixture(scope="session")
def wsg50():
    return mantra.registry.create("hand", "wsg50", {})


@pytest.fixture(scope="session")
def wsg_model_gmm():
    return learn(bundled_demo("wsg50_box"), "gmm")


@pytest.fixture(scope="session")
def wsg_model_kde():
    return learn(bundled_demo("wsg50_box"), "kde")


@pytest.fixture
def min_distances():
    return _min_distances


def _min_distances(hand, grasp, points, links):
    """Closest distance (m) of each link's surface to the cloud at a grasp."""
    from scipy.spatial import cKDTree

    from mantra.geometry.hand_surface import world_link_surfaces

    tree = cKDTree(points)
    surf = world_link_surfaces(hand, grasp.wrist_pose, grasp.joints, links=links)
    return {ln: float(tree.query(p)[0].min()) for ln, p in surf.items()}


@pytest.fixture(scope="session")
def box():
    """A box cloud whose points are > 1.8 mm apart: 1 mm voxels keep every point, so
    the processed count is the raw count."""
    from scipy.spatial import cKDTree

    from mantra.grasp.online import CloudProcessing, process_cloud

    P, _ = box_cloud((0.05, 0.05, 0.08), n=3000, rng=1, bottom=False)
    keep = np.ones(len(P), bool)
    for i, j in sorted(cKDTree(P).query_pairs(1.8e-3)):
        if keep[i] and keep[j]:
            keep[j] = False
    P = P[keep & (P[:, 2] >= 0.006)]  # above the table-removal margin
    assert len(process_cloud(P, CloudProcessing())) == len(P)
    return P

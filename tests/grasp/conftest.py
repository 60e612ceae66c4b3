import pytest

import mantra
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

"""Fixtures of the ROS tests: a small learnt model and config, a box on a table seen by a
camera, PointCloud2 layouts, and an isolated ROS 2 context per test."""

from __future__ import annotations

import os
import uuid

import numpy as np
import pytest
import yaml
from ros_fixtures import CAMERA_POSE

from mantra.geometry import se3
from mantra.geometry.primitives import box_cloud

#: a quick synthesis (20 candidates, 5 annealed for 5 iterations) of the WSG 50 box grasp
SMALL_CONFIG = {
    "pipeline": "grasp", "hand": {"name": "wsg50"},
    "density": {"name": "gmm", "params": {"n_components": 2, "random_state": 0}},
    "synthesis": {"n_candidates": 20, "n_iterations": 5, "n_query_samples": 60,
                  "n_results": 5, "keep_fraction": 0.25},
}

@pytest.fixture(scope="session")
def model_file(tmp_path_factory):
    from mantra.grasp import bundled_demo, learn

    path = tmp_path_factory.mktemp("ros_model") / "wsg50_box.npz"
    learn(bundled_demo("wsg50_box"), "gmm", density_params={"n_components": 2,
                                                            "random_state": 0}).save(path)
    return str(path)


@pytest.fixture(scope="session")
def config_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("ros_config") / "small.yaml"
    path.write_text(yaml.safe_dump(SMALL_CONFIG))
    return str(path)


@pytest.fixture(scope="session")
def box_on_table():
    """A 5 x 6 x 9 cm box standing on the table z = 0 (world frame), and the scene a camera
    at CAMERA_POSE sees, in the camera's frame: the box and a patch of the table around
    it, rounded to float32 as a PointCloud2 carries them. CROP_BOX keeps the box alone."""
    P, _ = box_cloud((0.05, 0.06, 0.09), n=1500, rng=4)
    world = P + [0.0, 0.0, 0.045]
    g = np.random.default_rng(5)
    table = np.c_[g.uniform(-0.3, 0.3, size=(800, 2)), np.zeros(800)]
    scene = np.vstack([world, table])
    camera = se3.transform_points(se3.inverse(CAMERA_POSE), scene)
    return world, camera.astype(np.float32).astype(np.float64)


@pytest.fixture
def ros_context(tmp_path, monkeypatch):
    """An rclpy context of its own, on a domain and namespace no other test process uses
    (tests run with pytest -n 2), discovering only this machine; logs under tmp_path.
    Skipped, with the reason, only where the ROS 2 wheels cannot load."""
    try:
        import rclpy
        from rclpy.context import Context

        from mantra.ros import grasp_server  # noqa: F401  (the node loads too)
    except ImportError as exc:
        pytest.skip(f"the ROS 2 wheels (mantra[ros]) cannot load here: {exc}")
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    monkeypatch.setenv("ROS_LOG_DIR", str(tmp_path / "ros_log"))
    domain = 1 + os.getpid() % 100
    monkeypatch.setenv("ROS_DOMAIN_ID", str(domain))
    ctx = Context()
    rclpy.init(context=ctx, domain_id=domain)
    try:
        yield ctx, f"/mantra_test_{uuid.uuid4().hex[:12]}"
    finally:
        if ctx.ok():
            rclpy.shutdown(context=ctx)

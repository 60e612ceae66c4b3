"""sensor_msgs/PointCloud2 -> (n, 3): every layout a camera or lidar driver sends, and the
faults named (numpy only: no ROS needed)."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
from ros_fixtures import FLOAT32, LAYOUTS, UINT8, Layout, pack_cloud

from mantra.errors import ValidationError
from mantra.ros.pointcloud2 import pointcloud2_xyz


def message(packed: dict) -> SimpleNamespace:
    """A PointCloud2-shaped object (the converter reads attributes only)."""
    fields = [SimpleNamespace(name=n, offset=o, datatype=d, count=1)
              for n, o, d in packed["fields"]]
    return SimpleNamespace(**{k: v for k, v in packed.items() if k not in ("fields", "points")},
                           fields=fields)


@pytest.mark.parametrize("layout", LAYOUTS, ids=lambda lay: lay.name)
def test_every_layout_gives_the_points_back_without_the_invalid_ones(layout):
    P = np.random.default_rng(1).normal(size=(203, 3))
    packed = pack_cloud(P, layout, n_nan=17)
    out = pointcloud2_xyz(message(packed))
    assert out.shape == (203, 3) and out.dtype == np.float64
    np.testing.assert_array_equal(out, packed["points"])


def test_data_as_rclpy_and_rosbags_hold_it():
    """rclpy's uint8[] is an array.array('B'), rosbags' a numpy uint8 array."""
    import array

    P = np.random.default_rng(2).normal(size=(50, 3))
    packed = pack_cloud(P, LAYOUTS[1])
    for data in (array.array("B", packed["data"]), np.frombuffer(packed["data"], np.uint8),
                 memoryview(packed["data"])):
        np.testing.assert_array_equal(pointcloud2_xyz(message({**packed, "data": data})),
                                      packed["points"])


def test_infinite_coordinates_are_invalid_points_too():
    packed = pack_cloud(np.ones((4, 3)), LAYOUTS[0])
    data = bytearray(packed["data"])
    data[0:4] = np.float32(np.inf).tobytes()
    out = pointcloud2_xyz(message({**packed, "data": bytes(data)}))
    assert out.shape == (3, 3)


@pytest.mark.parametrize("change, expect", [
    (lambda p: {**p, "fields": [f for f in p["fields"] if f[0] != "z"]}, "no z field"),
    (lambda p: {**p, "fields": [(n, o, UINT8 if n == "y" else d) for n, o, d in p["fields"]]},
     "field 'y' is UINT8; the coordinates must be FLOAT32"),
    (lambda p: {**p, "fields": [(n, 14 if n == "z" else o, d) for n, o, d in p["fields"]]},
     "field 'z' at offset 14 does not fit in point_step 16"),
    (lambda p: {**p, "data": p["data"][:-1]}, "truncated"),
    (lambda p: {**p, "width": 0}, "empty cloud"),
], ids=["no z", "integer y", "z past the point", "truncated data", "no points"])
def test_a_bad_message_is_named(change, expect):
    packed = change(pack_cloud(np.ones((8, 3)), LAYOUTS[0]))
    with pytest.raises(ValidationError, match=expect) as err:
        pointcloud2_xyz(message(packed), what="message 3 of topic '/pts'")
    assert "message 3 of topic '/pts'" in str(err.value)


def test_a_cloud_of_invalid_points_only_is_refused():
    packed = pack_cloud(np.zeros((0, 3)), Layout("nan", (("x", 0, FLOAT32), ("y", 4, FLOAT32),
                                                         ("z", 8, FLOAT32)), 12), n_nan=30)
    with pytest.raises(ValidationError, match="no finite point: all 30 are NaN"):
        pointcloud2_xyz(message(packed))

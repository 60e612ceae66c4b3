"""PointCloud2 layouts and a packer for the ROS tests (the messages a camera or lidar
driver sends), and the scene they show."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

#: the camera: 0.6 m above the table and 0.3 m back, looking down at the box 30 degrees
#: from the vertical (its optical frame: z forward, x right, y down)
CAMERA_POSE = np.r_[0.0, -0.3, 0.6, Rotation.from_euler("x", -150, degrees=True).as_quat()]
#: [xmin, ymin, zmin, xmax, ymax, zmax] around the box, above the table (world frame)
CROP_BOX = [-0.2, -0.2, 0.005, 0.2, 0.2, 0.4]


@dataclass
class Layout:
    """A PointCloud2 layout: the fields (name, offset, datatype) within point_step bytes."""

    name: str
    fields: tuple[tuple[str, int, int], ...]
    point_step: int
    bigendian: bool = False
    height: int = 1
    row_padding: int = 0


FLOAT32, FLOAT64, UINT8 = 7, 8, 2
LAYOUTS = [
    Layout("xyz_point_step_16", (("x", 0, FLOAT32), ("y", 4, FLOAT32), ("z", 8, FLOAT32)), 16),
    # a RealSense-style cloud with colour: x y z, rgb at 16, 20 bytes a point
    Layout("xyz_rgb_20", (("x", 0, FLOAT32), ("y", 4, FLOAT32), ("z", 8, FLOAT32),
                          ("rgb", 16, FLOAT32)), 20),
    Layout("shuffled_offsets", (("intensity", 0, FLOAT32), ("z", 4, FLOAT32),
                                ("x", 8, FLOAT32), ("y", 12, FLOAT32), ("ring", 16, UINT8)),
           20),
    Layout("big_endian", (("x", 0, FLOAT32), ("y", 4, FLOAT32), ("z", 8, FLOAT32)), 12,
           bigendian=True),
    Layout("float64", (("x", 0, FLOAT64), ("y", 8, FLOAT64), ("z", 16, FLOAT64)), 24),
    # organised (a depth image's grid) with padded rows
    Layout("organised_padded_rows", (("x", 0, FLOAT32), ("y", 4, FLOAT32), ("z", 8, FLOAT32)),
           16, height=5, row_padding=12),
]


def pack_cloud(points: np.ndarray, layout: Layout = LAYOUTS[0], n_nan: int = 0,
               rng: int = 0) -> dict:
    """The PointCloud2 fields of ``points`` (n, 3) in ``layout``, with ``n_nan`` invalid
    points (NaN coordinates, as a depth camera's missing pixels) inserted at random rows.
    Returns ``height, width, fields [(name, offset, datatype)], is_bigendian, point_step,
    row_step, data (bytes)`` and ``points``: the finite points in the order packed."""
    g = np.random.default_rng(rng)
    P = np.asarray(points, dtype=np.float64)
    rows = np.full((len(P) + n_nan, 3), np.nan)
    keep = np.sort(g.choice(len(rows), size=len(P), replace=False))
    rows[keep] = P
    h = layout.height
    n = len(rows) + (-len(rows)) % h  # pad to a full grid with NaN points
    rows = np.vstack([rows, np.full((n - len(rows), 3), np.nan)])
    w = n // h
    order = ">" if layout.bigendian else "<"
    row_step = w * layout.point_step + layout.row_padding
    buf = bytearray(g.integers(0, 256, size=h * row_step, dtype=np.uint8).tobytes())
    grid = rows.reshape(h, w, 3)
    for name, offset, dtype in layout.fields:
        code = order + {FLOAT32: "f4", FLOAT64: "f8", UINT8: "u1"}[dtype]
        for r in range(h):
            view = np.ndarray((w,), dtype=code, buffer=buf, offset=r * row_step + offset,
                              strides=(layout.point_step,))
            view[:] = grid[r, :, "xyz".index(name)] if name in "xyz" else g.random(w) * 200
    return {"height": h, "width": w, "fields": list(layout.fields),
            "is_bigendian": layout.bigendian, "point_step": layout.point_step,
            "row_step": row_step, "data": bytes(buf),
            "points": P.astype(np.float32 if dict((f[0], f[2]) for f in layout.fields)["x"]
                               == FLOAT32 else np.float64).astype(np.float64)}


#: where the bag tests' camera publishes, and its frame
TOPIC, FRAME = "/camera/depth/points", "camera_depth_optical_frame"


def write_bag(path, kind: str, clouds: list[dict], *, start_ns: int = 10**18,
              period_ns: int = 500_000_000) -> str:
    """A bag of ``kind`` (``ros1``: a .bag file; ``sqlite3``/``mcap``: a ROS 2 bag folder)
    written by rosbags: ``clouds`` (packed by :func:`pack_cloud`) on :data:`TOPIC` one
    ``period_ns`` apart, header stamps ``100 + i`` s, and one std_msgs/String on /chatter.
    Returns the path to give ``--bag``."""
    from pathlib import Path

    from rosbags.typesys import Stores, get_typestore

    ros1 = kind == "ros1"
    ts = get_typestore(Stores.ROS1_NOETIC if ros1 else Stores.ROS2_KILTED)
    T = ts.types
    PC, PF = T["sensor_msgs/msg/PointCloud2"], T["sensor_msgs/msg/PointField"]
    Header, Time = T["std_msgs/msg/Header"], T["builtin_interfaces/msg/Time"]
    String = T["std_msgs/msg/String"]

    def header(i: int):
        extra = {"seq": i} if ros1 else {}
        return Header(stamp=Time(sec=100 + i, nanosec=0), frame_id=FRAME, **extra)

    def cloud_msg(i: int, c: dict):
        return PC(header=header(i), height=c["height"], width=c["width"],
                  fields=[PF(name=n, offset=o, datatype=d, count=1) for n, o, d in c["fields"]],
                  is_bigendian=c["is_bigendian"], point_step=c["point_step"],
                  row_step=c["row_step"], data=np.frombuffer(c["data"], np.uint8),
                  is_dense=False)

    p = Path(path)
    if ros1:
        from rosbags.rosbag1 import Writer as Writer1

        writer, serialize = Writer1(p), ts.serialize_ros1
    else:
        from rosbags.rosbag2 import StoragePlugin
        from rosbags.rosbag2 import Writer as Writer2

        plugin = {"sqlite3": StoragePlugin.SQLITE3, "mcap": StoragePlugin.MCAP}[kind]
        writer, serialize = Writer2(p, version=9, storage_plugin=plugin), ts.serialize_cdr
    with writer as w:
        conn = w.add_connection(TOPIC, PC.__msgtype__, typestore=ts)
        chat = w.add_connection("/chatter", String.__msgtype__, typestore=ts)
        for i, c in enumerate(clouds):
            w.write(conn, start_ns + i * period_ns, serialize(cloud_msg(i, c), PC.__msgtype__))
        w.write(chat, start_ns, serialize(String(data="hello"), String.__msgtype__))
    return str(p)

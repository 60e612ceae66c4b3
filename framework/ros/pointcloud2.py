"""``sensor_msgs/PointCloud2`` to an ``(n, 3)`` array, with numpy only.

The message is read through its fields (``height``, ``width``, ``fields``,
``is_bigendian``, ``point_step``, ``row_step``, ``data``), so the same function takes a
message deserialised by ``rosbags`` (``data`` a numpy ``uint8`` array), one received by
rclpy (``data`` an ``array.array('B')``) or any object with those attributes.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from mantra.errors import ValidationError

#: ``sensor_msgs/PointField`` datatypes the coordinates may have (FLOAT32, FLOAT64)
COORDINATE_TYPES = {7: "f4", 8: "f8"}
#: every PointField datatype by number, for the messages
DATATYPE_NAMES = {1: "INT8", 2: "UINT8", 3: "INT16", 4: "UINT16", 5: "INT32", 6: "UINT32",
                  7: "FLOAT32", 8: "FLOAT64"}


def pointcloud2_xyz(msg: Any, what: str = "the PointCloud2 message") -> np.ndarray:
    """The finite points of a PointCloud2, in the message's frame (``header.frame_id``).

    Parameters
    ----------
    msg : sensor_msgs/PointCloud2
        Organised (``height > 1``, rows of ``row_step`` bytes, possibly padded) or not;
        fields ``x``, ``y``, ``z`` of type FLOAT32 (or FLOAT64) at any offsets within
        ``point_step`` bytes, little- or big-endian; other fields (rgb, intensity, ...)
        are ignored.
    what : str
        How the message is named in errors (e.g. the bag, topic and index).

    Returns
    -------
    points : array of shape (n, 3), float64
        Points with a NaN or infinite coordinate (a depth camera's invalid pixels) are
        removed; the rest keep their order (row-major for an organised cloud).

    Raises
    ------
    ValidationError
        No ``x``/``y``/``z`` field, coordinates that are not floating point, a layout that
        does not fit in ``data``, or no finite point at all.
    """
    height, width = int(msg.height), int(msg.width)
    step, row_step = int(msg.point_step), int(msg.row_step)
    fields = {f.name: f for f in msg.fields}
    missing = [c for c in "xyz" if c not in fields]
    if missing:
        raise ValidationError(
            f"{what} has no {'/'.join(missing)} field (fields: "
            f"{', '.join(fields) or 'none'}); mantra needs the x, y, z coordinates of a "
            "depth camera's or lidar's cloud")
    order = ">" if msg.is_bigendian else "<"
    formats = []
    for c in "xyz":
        f = fields[c]
        code = COORDINATE_TYPES.get(int(f.datatype))
        if code is None:
            raise ValidationError(
                f"{what}: field {c!r} is {DATATYPE_NAMES.get(int(f.datatype), f.datatype)}; "
                "the coordinates must be FLOAT32 (or FLOAT64)")
        size = int(code[1])
        if not 0 <= int(f.offset) <= step - size:
            raise ValidationError(
                f"{what}: field {c!r} at offset {f.offset} does not fit in point_step {step}")
        formats.append(order + code)
    if height * width == 0:
        raise ValidationError(f"{what} is an empty cloud (height {height}, width {width})")
    data = np.frombuffer(memoryview(msg.data).cast("B"), dtype=np.uint8)
    if row_step < width * step or data.size < (height - 1) * row_step + width * step:
        raise ValidationError(
            f"{what}: {data.size} bytes of data do not hold {height} rows of {width} points "
            f"(point_step {step}, row_step {row_step}); the message is truncated or its "
            "layout is wrong")
    dtype = np.dtype({"names": list("xyz"), "formats": formats,
                      "offsets": [int(fields[c].offset) for c in "xyz"], "itemsize": step})
    # a strided view of the rows: padding at the end of each row is skipped
    grid = np.ndarray((height, width), dtype=dtype, buffer=data, strides=(row_step, step))
    P = np.stack([grid[c].astype(np.float64).ravel() for c in "xyz"], axis=1)
    P = P[np.isfinite(P).all(axis=1)]
    if P.shape[0] == 0:
        raise ValidationError(
            f"{what} has no finite point: all {height * width} are NaN or infinite (a depth "
            "camera that saw nothing in range); record or choose another message")
    return np.ascontiguousarray(P)

"""One ``sensor_msgs/PointCloud2`` from a recorded bag, without ROS.

ROS 1 bags (``.bag``) and ROS 2 bags (a folder with ``metadata.yaml``, or one ``.mcap`` or
``.db3`` storage file) are read by the pure-Python ``rosbags`` package
(``pip install 'mantra[rosbag]'``). Message types come from the bag's own definitions, or
from rosbags' ROS 2 kilted store for a storage file that carries none.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from mantra.errors import CloudFileError, ValidationError
from mantra.ros.pointcloud2 import pointcloud2_xyz

#: the message type read, as rosbags names it for ROS 1 and ROS 2 bags alike
POINTCLOUD2 = "sensor_msgs/msg/PointCloud2"
#: what a bag path may be
BAG_FORMS = ("a ROS 1 .bag file", "a ROS 2 bag folder (with metadata.yaml)",
             "a ROS 2 .mcap or .db3 file")


@dataclass(frozen=True)
class BagCloud:
    """A cloud read from a bag.

    Attributes
    ----------
    points : array of shape (n, 3)
        Finite points in the frame ``frame_id`` (NaNs removed).
    frame_id : str
        ``header.frame_id`` of the message: the camera's (optical) frame for a depth camera.
    stamp_ns : int
        ``header.stamp`` in nanoseconds.
    topic : str
    index : int
        Which message of the topic (0: the first recorded).
    n_messages : int
        Messages of the topic in the bag.
    bag_time_s : float
        When it was recorded, in seconds after the bag's first message.
    """

    points: np.ndarray
    frame_id: str
    stamp_ns: int
    topic: str
    index: int
    n_messages: int
    bag_time_s: float


def check_bag_path(path: str) -> str:
    """The problem with ``path`` as a bag (``""``: none): it must exist and be one of
    :data:`BAG_FORMS`."""
    p = Path(path).expanduser()
    if not p.exists():
        return "does not exist"
    if p.is_dir():
        if not (p / "metadata.yaml").is_file():
            return "is a folder without metadata.yaml, so not a ROS 2 bag"
        return ""
    if p.suffix.lower() not in (".bag", ".mcap", ".db3"):
        return f"has the extension {p.suffix or '(none)'!r}, which is not a bag's"
    return ""


def _rosbags() -> tuple[Any, Any, Any]:
    try:
        from rosbags.highlevel import AnyReader, AnyReaderError
        from rosbags.typesys import Stores, get_typestore
    except ImportError as exc:
        raise ValidationError(
            f"reading bags needs the 'rosbags' package ({exc}); install it with "
            "pip install -c requirements.lock 'mantra[rosbag]' (or mantra[ros], mantra[all])") from None
    return AnyReader, AnyReaderError, get_typestore(Stores.ROS2_KILTED)


class _open:
    """``AnyReader`` over ``path`` whose failures name the bag (CloudFileError)."""

    def __init__(self, path: str, AnyReader: Any, AnyReaderError: Any, store: Any) -> None:
        problem = check_bag_path(path)
        if problem:
            raise CloudFileError(f"bag {path!r} {problem}; give {', '.join(BAG_FORMS[:-1])} "
                                 f"or {BAG_FORMS[-1]}")
        self.path, self.error = path, AnyReaderError
        self.reader = AnyReader([Path(path).expanduser()], default_typestore=store)

    def __enter__(self) -> Any:
        try:
            self.reader.open()
        except (self.error, OSError, ValueError, KeyError) as exc:
            raise CloudFileError(f"cannot read the bag {self.path!r}: {exc}; is it a complete "
                                 "ROS 1 or ROS 2 bag (a recording still being written, or "
                                 "cut short, cannot be read)?") from None
        return self.reader

    def __exit__(self, *exc: Any) -> None:
        self.reader.close()


def read_bag_cloud(path: str, topic: str | None = None, *, index: int | None = None,
                   time_s: float | None = None) -> BagCloud:
    """Read one PointCloud2 of ``topic`` from the bag at ``path``.

    Parameters
    ----------
    path : str
        One of :data:`BAG_FORMS`.
    topic : str, optional
        The topic (default: the bag's only PointCloud2 topic).
    index : int, optional
        Which message of the topic, 0 (the default) the first recorded.
    time_s : float, optional
        Instead of ``index``: the first message recorded at or after ``time_s`` seconds
        after the bag's first message.

    Raises
    ------
    CloudFileError
        The bag is missing, unreadable, lacks the topic (the message lists the PointCloud2
        topics present), the topic is not PointCloud2, or no message matches.
    ValidationError
        The message holds no finite point or an unreadable cloud layout.
    """
    if index is not None and time_s is not None:
        raise ValidationError("give the message by index or by time, not both")
    AnyReader, AnyReaderError, store = _rosbags()
    with _open(path, AnyReader, AnyReaderError, store) as reader:
        types = {t: str(info.msgtype) for t, info in reader.topics.items()}
        clouds = sorted(t for t, ty in types.items() if ty == POINTCLOUD2)
        listed = (f"its PointCloud2 topics: {', '.join(clouds)}" if clouds else
                  "it has no PointCloud2 topic (topics: " + (", ".join(
                      f"{t} [{ty}]" for t, ty in sorted(types.items())) or "none") + ")")
        if topic is None:
            if len(clouds) != 1:
                raise CloudFileError(f"bag {path!r}: give the topic to read (--topic); "
                                     f"{listed}")
            topic = clouds[0]
        if topic not in types:
            raise CloudFileError(f"bag {path!r} has no topic {topic!r}; {listed}")
        if types[topic] != POINTCLOUD2:
            raise CloudFileError(
                f"topic {topic!r} of bag {path!r} holds {types[topic]} messages, not "
                f"sensor_msgs/PointCloud2; {listed}")
        conns = [c for c in reader.connections if c.topic == topic]
        n = sum(int(c.msgcount) for c in conns)
        start = int(reader.start_time)
        where = f"topic {topic!r} of bag {path!r}"
        if n == 0:
            raise CloudFileError(f"{where} has no message; record the camera's cloud")
        if time_s is not None:
            chosen = None
            for i, (conn, t, raw) in enumerate(reader.messages(connections=conns)):
                if t >= start + round(time_s * 1e9):
                    chosen = (i, conn, t, raw)
                    break
            if chosen is None:
                end_s = (int(reader.end_time) - start) / 1e9
                raise CloudFileError(f"{where} has no message at or after {time_s:g} s (the "
                                     f"bag lasts {end_s:.3f} s); give an earlier time")
        else:
            i_want = 0 if index is None else index
            if not 0 <= i_want < n:
                raise CloudFileError(f"{where} has {n} message{'s' * (n != 1)}; the index "
                                     f"must be in 0..{n - 1}, got {i_want}")
            chosen = next((i, conn, t, raw) for i, (conn, t, raw)
                          in enumerate(reader.messages(connections=conns)) if i == i_want)
        i, conn, t, raw = chosen
        try:
            msg = reader.deserialize(raw, conn.msgtype)
        except AnyReaderError as exc:
            raise CloudFileError(f"message {i} of {where} cannot be decoded: {exc}") from None
        points = pointcloud2_xyz(msg, what=f"message {i} of {where}")
        stamp = msg.header.stamp
        return BagCloud(points=points, frame_id=str(msg.header.frame_id),
                        stamp_ns=int(stamp.sec) * 10**9 + int(stamp.nanosec), topic=topic,
                        index=i, n_messages=n, bag_time_s=(t - start) / 1e9)

"""Scenes of named, toggleable layers on a viser server (the browser 3-D viewer).

A :class:`Scene` owns one :class:`viser.ViserServer`; every capability adds its content as
*layers*: a layer is a scene-tree group ``/<name>`` with a checkbox in the GUI's "Layers"
folder (and an eye toggle in the scene tree, which is all an exported static page has).
A layer draws point clouds, normals, polylines, uncertainty tubes, meshes, hands posed by
forward kinematics, voxels, coordinate frames, camera frustums and labels::

    scene = Scene()                       # starts the server (127.0.0.1:8080)
    obj = scene.layer("object")
    obj.points("cloud", P, values=k1)     # coloured by a scalar (viridis)
    obj.normals("normals", P, N)
    scene.layer("grasp").hand("hand", hand, wrist_pose, q)
    scene.fit_camera(); scene.export_html("scene.html")

Poses are mantra's ``[tx, ty, tz, qx, qy, qz, qw]``; viser wants ``wxyz`` quaternions and
the conversion happens here only. viser is imported lazily (``pip install mantra[viz]``).
"""

from __future__ import annotations

import contextlib
import io
import re
import socket
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from mantra.errors import BackendError, ValidationError
from mantra.geometry import se3

#: stops of matplotlib's viridis colour map (0, 0.25, 0.5, 0.75, 1), RGB in [0, 1]
_VIRIDIS = np.array([[0.267, 0.005, 0.329], [0.229, 0.322, 0.546], [0.128, 0.567, 0.551],
                     [0.369, 0.789, 0.383], [0.993, 0.906, 0.144]])
_NAME = re.compile(r"^[A-Za-z0-9_.\-]+$")


def scalar_colors(values: Any, lo: float | None = None, hi: float | None = None
                  ) -> np.ndarray:
    """Viridis colours ``(n, 3)`` uint8 of ``values`` ``(n,)`` scaled to ``[lo, hi]``.

    ``lo``/``hi`` default to the 1st and 99th percentiles of the finite values (so a few
    outliers do not wash the map out); non-finite values are grey.
    """
    v = np.asarray(values, dtype=float).reshape(-1)
    finite = np.isfinite(v)
    out = np.full((len(v), 3), 128, dtype=np.uint8)
    if not finite.any():
        return out
    lo = float(np.percentile(v[finite], 1)) if lo is None else float(lo)
    hi = float(np.percentile(v[finite], 99)) if hi is None else float(hi)
    t = np.clip((v[finite] - lo) / (hi - lo if hi > lo else 1.0), 0.0, 1.0)
    x = t * (len(_VIRIDIS) - 1)
    i = np.minimum(x.astype(int), len(_VIRIDIS) - 2)
    f = (x - i)[:, None]
    out[finite] = np.round(255 * ((1 - f) * _VIRIDIS[i] + f * _VIRIDIS[i + 1])).astype(np.uint8)
    return out


def decimate(n: int, max_points: int | None) -> np.ndarray:
    """Indices of an evenly spread subset of ``range(n)`` with at most ``max_points``
    (display only: the data themselves are never decimated)."""
    if max_points is None or n <= max_points:
        return np.arange(n)
    return np.linspace(0, n - 1, int(max_points)).astype(int)


def _wxyz(pose: Any) -> tuple[np.ndarray, np.ndarray]:
    p = se3.validate_poses(np.asarray(pose, dtype=float).reshape(7), "pose")
    return p[:3], np.array([p[6], p[3], p[4], p[5]])


def _rgb(color: Any) -> tuple[int, int, int]:
    c = np.asarray(color, dtype=float).reshape(-1)
    if c.shape != (3,):
        raise ValidationError(f"a colour is 3 values (RGB 0-255 or 0-1); got {color!r}")
    if c.max() <= 1.0:
        c = c * 255
    r, g, b = (int(round(x)) for x in np.clip(c, 0, 255))
    return (r, g, b)


def _check_name(name: str) -> str:
    if not _NAME.match(name):
        raise ValidationError(f"layer and node names use letters, digits, '_', '-' and '.'; "
                              f"got {name!r}")
    return name


def check_port_free(host: str, port: int) -> None:
    """Raise a one-line :class:`BackendError` when ``host:port`` is taken.

    viser silently moves to the next free port; a user who asked for a port must get
    that port or an error.
    """
    if port == 0:
        return
    with socket.socket(socket.AF_INET6 if ":" in host else socket.AF_INET) as s:
        try:
            s.bind((host, port))
        except OSError as exc:
            raise BackendError(
                f"cannot serve the viewer on {host}:{port}: {exc.strerror or exc}; choose "
                "another port with --port N (or --port 0 for any free one)") from None


class Layer:
    """A named group of scene nodes (``/<path>``) shown and hidden together.

    Obtained from :meth:`Scene.layer` (top level, with a GUI checkbox) or
    :meth:`Layer.group` (a nested group, toggled in the scene tree).
    """

    def __init__(self, scene: Scene, path: str, visible: bool = True) -> None:
        self.scene = scene
        self.path = path
        self.handle = scene.server.scene.add_frame(path, show_axes=False, visible=visible)
        self.nodes: dict[str, Any] = {}
        self.children: dict[str, Layer] = {}

    # -- visibility -----------------------------------------------------------------
    @property
    def visible(self) -> bool:
        return bool(self.handle.visible)

    @visible.setter
    def visible(self, value: bool) -> None:
        self.handle.visible = bool(value)

    def _node(self, name: str) -> str:
        return f"{self.path}/{_check_name(name)}"

    def _keep(self, name: str, handle: Any, points: Any = None) -> Any:
        self.nodes[name] = handle
        if points is not None:
            self.scene._extend_bounds(np.asarray(points, dtype=float).reshape(-1, 3))
        return handle

    def group(self, name: str, visible: bool = True) -> Layer:
        """A nested layer ``<path>/<name>``."""
        if name in self.children:
            return self.children[name]
        child = Layer(self.scene, self._node(name), visible)
        self.children[name] = child
        return child

    # -- content --------------------------------------------------------------------
    def points(self, name: str, points: Any, colors: Any = (60, 60, 60), *,
               values: Any = None, value_range: tuple[float, float] | None = None,
               point_size: float = 0.003, max_points: int | None = 20000) -> Any:
        """A point cloud.

        Parameters
        ----------
        points : array of shape (n, 3)
        colors : RGB triple or array of shape (n, 3)
            Ignored when ``values`` is given.
        values : array of shape (n,), optional
            A scalar per point (curvature, log-likelihood ...) drawn with viridis.
        max_points : int or None
            Decimate for display to at most this many points.
        """
        P = np.asarray(points, dtype=float).reshape(-1, 3)
        idx = decimate(len(P), max_points)
        if values is not None:
            lo, hi = value_range if value_range is not None else (None, None)
            C = scalar_colors(np.asarray(values, dtype=float).reshape(-1)[idx], lo, hi)
        else:
            c = np.asarray(colors)
            C = c[idx].astype(np.uint8) if c.ndim == 2 else np.asarray(_rgb(c), np.uint8)
        h = self.scene.server.scene.add_point_cloud(
            self._node(name), P[idx].astype(np.float32), C, point_size=point_size,
            point_shape="circle", precision="float32")
        return self._keep(name, h, P[idx])

    def segments(self, name: str, starts: Any, ends: Any, color: Any = (40, 40, 40), *,
                 thickness: float = 1.5) -> Any:
        """Line segments from ``starts`` ``(n, 3)`` to ``ends`` ``(n, 3)`` (screen-pixel
        ``thickness``)."""
        A = np.asarray(starts, dtype=np.float32).reshape(-1, 3)
        B = np.asarray(ends, dtype=np.float32).reshape(-1, 3)
        if A.shape != B.shape:
            raise ValidationError(f"segment starts {A.shape} and ends {B.shape} differ")
        h = self.scene.server.scene.add_line_segments(
            self._node(name), np.stack([A, B], axis=1), _rgb(color), thickness=thickness,
            thickness_units="screen")
        return self._keep(name, h, np.concatenate([A, B]))

    def normals(self, name: str, points: Any, normals: Any, *, length: float = 0.006,
                color: Any = (30, 110, 220), max_points: int | None = 3000) -> Any:
        """Normals ``(n, 3)`` at ``points`` ``(n, 3)`` as short segments of ``length`` (m)."""
        P = np.asarray(points, dtype=float).reshape(-1, 3)
        N = np.asarray(normals, dtype=float).reshape(-1, 3)
        idx = decimate(len(P), max_points)
        return self.segments(name, P[idx], P[idx] + length * N[idx], color, thickness=1.0)

    def polyline(self, name: str, points: Any, color: Any = (220, 120, 0), *,
                 thickness: float = 2.5) -> Any:
        """A polyline through ``points`` ``(n, 3)`` (a trajectory)."""
        P = np.asarray(points, dtype=float).reshape(-1, 3)
        if len(P) < 2:
            raise ValidationError(f"a polyline needs at least 2 points; got {len(P)}")
        return self.segments(name, P[:-1], P[1:], color, thickness=thickness)

    def tube(self, name: str, centers: Any, radii: Any, color: Any = (220, 120, 0), *,
             opacity: float = 0.3, sections: int = 12) -> Any:
        """A tube of varying radius around a polyline: ``centers`` ``(n, 3)``, ``radii``
        ``(n,)`` (e.g. a predicted trajectory with its standard deviation)."""
        C = np.asarray(centers, dtype=float).reshape(-1, 3)
        r = np.broadcast_to(np.asarray(radii, dtype=float), (len(C),))
        if len(C) < 2:
            raise ValidationError(f"a tube needs at least 2 centres; got {len(C)}")
        t = np.gradient(C, axis=0)
        t /= np.maximum(np.linalg.norm(t, axis=1, keepdims=True), 1e-12)
        ref = np.where(np.abs(t[:, 2:3]) < 0.9, [[0.0, 0, 1]], [[1.0, 0, 0]])
        u = np.cross(t, ref)
        u /= np.linalg.norm(u, axis=1, keepdims=True)
        w = np.cross(t, u)
        a = np.linspace(0, 2 * np.pi, sections, endpoint=False)
        ring = np.cos(a)[None, :, None] * u[:, None] + np.sin(a)[None, :, None] * w[:, None]
        V = (C[:, None] + r[:, None, None] * ring).reshape(-1, 3)
        i, j = np.meshgrid(np.arange(len(C) - 1), np.arange(sections), indexing="ij")
        a0, a1 = i * sections + j, i * sections + (j + 1) % sections
        b0, b1 = a0 + sections, a1 + sections
        F = np.concatenate([np.stack([a0, a1, b1], -1).reshape(-1, 3),
                            np.stack([a0, b1, b0], -1).reshape(-1, 3)])
        return self.mesh(name, V, F, color, opacity=opacity, side="double")

    def mesh(self, name: str, vertices: Any, faces: Any, color: Any = (170, 170, 170), *,
             pose: Any = None, opacity: float | None = None, side: str = "front",
             wireframe: bool = False) -> Any:
        """A triangle mesh ``vertices`` ``(V, 3)``, ``faces`` ``(F, 3)`` at ``pose`` (7,)."""
        V = np.asarray(vertices, dtype=np.float32).reshape(-1, 3)
        F = np.asarray(faces, dtype=np.uint32).reshape(-1, 3)
        pos, wxyz = _wxyz(se3.identity() if pose is None else pose)
        h = self.scene.server.scene.add_mesh_simple(
            self._node(name), V, F, color=_rgb(color), opacity=opacity, side=side,  # type: ignore[arg-type]
            wireframe=wireframe, position=pos, wxyz=wxyz)
        world = V if pose is None else se3.transform_points(np.asarray(pose, float), V)
        return self._keep(name, h, world)

    def hand(self, name: str, hand: Any, wrist_pose: Any, joints: Any, *,
             color: Any = (90, 150, 230), opacity: float | None = None,
             collision: bool = False) -> Layer:
        """The hand's link meshes at ``wrist_pose`` (7,) and ``joints`` (n_joints,), posed
        by ``hand.forward_kinematics``; a group ``<name>`` with one mesh per link."""
        from mantra.viz.hand_meshes import posed_link_meshes

        g = self.group(name)
        for link, (V, F, pose) in posed_link_meshes(hand, wrist_pose, joints,
                                                     collision=collision).items():
            g.mesh(link, V, F, color, pose=pose, opacity=opacity)
        return g

    def voxels(self, name: str, centers: Any, size: float, colors: Any = (120, 120, 120), *,
               opacity: float | None = None) -> Any:
        """Axis-aligned cubes of edge ``size`` at ``centers`` ``(n, 3)``, one instanced
        mesh (occupied or unknown cells of an occupancy map); ``colors`` an RGB triple or
        ``(n, 3)``."""
        C = np.asarray(centers, dtype=np.float32).reshape(-1, 3)
        if len(C) == 0:
            raise ValidationError(f"voxel layer {name!r} has no voxels")
        s = float(size) / 2
        V = np.array([[x, y, z] for x in (-s, s) for y in (-s, s) for z in (-s, s)],
                     dtype=np.float32)
        F = np.array([[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
                      [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]],
                     dtype=np.uint32)
        c = np.asarray(colors)
        cols = c.astype(np.uint8) if c.ndim == 2 else np.asarray(_rgb(c), np.uint8)
        q = np.tile(np.array([1.0, 0, 0, 0], np.float32), (len(C), 1))
        h = self.scene.server.scene.add_batched_meshes_simple(
            self._node(name), V, F, batched_wxyzs=q, batched_positions=C,
            batched_colors=cols, opacity=opacity, lod="off")
        return self._keep(name, h, C)

    def frame(self, name: str, pose: Any, *, axes_length: float = 0.03,
              axes_radius: float = 0.002) -> Any:
        """A coordinate frame at ``pose`` (7,)."""
        pos, wxyz = _wxyz(pose)
        h = self.scene.server.scene.add_frame(self._node(name), axes_length=axes_length,
                                              axes_radius=axes_radius, position=pos,
                                              wxyz=wxyz)
        return self._keep(name, h, pos[None])

    def label(self, name: str, text: str, position: Any) -> Any:
        """A text label anchored at ``position`` (3,)."""
        p = np.asarray(position, dtype=float).reshape(3)
        h = self.scene.server.scene.add_label(self._node(name), text, position=p,
                                              anchor="bottom-left")
        return self._keep(name, h, p[None])

    def cameras(self, name: str, poses: Any, *, fov: float = 1.0, aspect: float = 4 / 3,
                scale: float = 0.04, color: Any = (200, 60, 60), numbered: bool = True
                ) -> Layer:
        """Camera frustums at ``poses`` ``(n, 7)`` (optical frame: +z forward, +x right,
        +y down, as :mod:`mantra.vision.camera`), labelled 1..n in order if ``numbered``;
        the camera centres are joined by a polyline in that order."""
        P = se3.validate_poses(np.asarray(poses, dtype=float).reshape(-1, 7), "camera poses")
        g = self.group(name)
        for i, pose in enumerate(P):
            pos, wxyz = _wxyz(pose)
            g._keep(f"view_{i + 1:02d}", self.scene.server.scene.add_camera_frustum(
                g._node(f"view_{i + 1:02d}"), fov=fov, aspect=aspect, scale=scale,
                color=_rgb(color), position=pos, wxyz=wxyz, thickness=1.5,
                thickness_units="screen"), pos[None])
            if numbered:
                g.label(f"view_{i + 1:02d}_label", str(i + 1), pos)
        if numbered and len(P) > 1:
            g.polyline("order", P[:, :3], color, thickness=1.0)
        return g


class Scene:
    """A viser server and its layers.

    Parameters
    ----------
    host, port : where to serve (``port=0``: any free port). A taken port is an error
        (viser itself would silently move to another one).
    title : shown in the GUI panel.
    server : an existing :class:`viser.ViserServer` to draw into instead.
    """

    def __init__(self, host: str = "127.0.0.1", port: int = 8080, title: str = "mantra",
                 server: Any = None) -> None:
        if server is None:
            try:
                import viser
            except ImportError:
                raise BackendError("the 3-D viewer needs viser; install it with: "
                                   "pip install 'mantra[viz]'") from None
            check_port_free(host, port)
            with contextlib.redirect_stdout(io.StringIO()):  # viser prints a banner
                server = viser.ViserServer(host=host, port=port, label=title, verbose=False)
            if port != 0 and server.get_port() != port:
                server.stop()
                raise BackendError(f"port {port} on {host} was taken while the viewer "
                                   "started; choose another with --port N")
        self.server = server
        self.host = host
        self.layers: dict[str, Layer] = {}
        self._lo = np.full(3, np.inf)
        self._hi = np.full(3, -np.inf)
        self._gui_layers: Any = None
        self._checkboxes: dict[str, Any] = {}
        #: steps an exported page plays in turn (its playback bar is then a slider over
        #: them): (label, function that sets the scene to that step)
        self.timeline: list[tuple[str, Callable[[], None]]] = []
        server.scene.set_up_direction("+z")
        server.gui.add_markdown(f"**{title}**")

    @property
    def url(self) -> str:
        host = "localhost" if self.host in ("0.0.0.0", "::", "") else self.host
        return f"http://{host}:{self.server.get_port()}"

    def layer(self, name: str, label: str | None = None, visible: bool = True) -> Layer:
        """The top-level layer ``/<name>`` (created on first use, with a GUI checkbox)."""
        if name in self.layers:
            return self.layers[name]
        lay = Layer(self, f"/{_check_name(name)}", visible)
        self.layers[name] = lay
        if self._gui_layers is None:
            self._gui_layers = self.server.gui.add_folder("Layers")
        with self._gui_layers:
            cb = self.server.gui.add_checkbox(label or name, initial_value=visible)

        def toggle(_: Any, lay: Layer = lay, cb: Any = cb) -> None:
            lay.visible = cb.value

        cb.on_update(toggle)
        self._checkboxes[name] = cb
        return lay

    def set_visible(self, name: str, visible: bool) -> None:
        """Show or hide a top-level layer (and keep its GUI checkbox in step)."""
        self.layers[name].visible = visible
        self._checkboxes[name].value = bool(visible)

    def gui_folder(self, label: str) -> Any:
        """A GUI folder for a capability's own controls (sliders, text panels)."""
        return self.server.gui.add_folder(label)

    def on(self, handle: Any, callback: Callable[[Any], None]) -> None:
        """Call ``callback(handle.value)`` whenever a GUI control changes."""
        handle.on_update(lambda _e: callback(handle.value))

    def _extend_bounds(self, P: np.ndarray) -> None:
        P = P[np.all(np.isfinite(P), axis=1)]
        if len(P):
            self._lo = np.minimum(self._lo, P.min(axis=0))
            self._hi = np.maximum(self._hi, P.max(axis=0))

    @property
    def bounds(self) -> tuple[np.ndarray, np.ndarray] | None:
        """Axis-aligned box ``(lo (3,), hi (3,))`` of everything drawn, or None."""
        if not np.all(np.isfinite(self._lo)):
            return None
        return self._lo.copy(), self._hi.copy()

    def fit_camera(self, center: Sequence[float] | None = None) -> None:
        """Point the initial camera at ``center`` (default: the middle of the scene) from a
        distance that shows everything drawn."""
        b = self.bounds
        if b is None:
            return
        lo, hi = b
        c = (lo + hi) / 2 if center is None else np.asarray(center, dtype=float)
        r = max(float(np.linalg.norm(hi - lo)) / 2, 0.05)
        self.server.initial_camera.look_at = tuple(c)
        self.server.initial_camera.position = tuple(c + 1.1 * r * np.array([1.0, -1.1, 0.8]))
        self.server.initial_camera.near = 0.002

    def add_step(self, label: str, apply: Callable[[], None]) -> None:
        """Add a step to the exported page's timeline (e.g. one grasp of a ranking)."""
        self.timeline.append((label, apply))

    def export_html(self, path: str | Path, shared_client: str | Path | None = None, *,
                    step_s: float | None = None) -> Path:
        """Write the scene as a page that opens offline, with no server.

        The page holds the serialized scene (viser's scene serializer: every scene node,
        not the GUI) and viser's pre-built client. With ``shared_client`` (a ``.js`` path
        in the same folder), the ~0.8 MB client goes into that file once and the page
        loads it with a relative ``<script src>`` (for many pages side by side, such as a
        report's trial pages). Hidden layers stay hidden; toggle them in the page's
        scene-tree panel (top-right button).

        With ``step_s`` and a :attr:`timeline`, the page plays the steps in turn,
        ``step_s`` seconds each, looping; its playback bar (pause with the space bar)
        scrubs through them: the static page's stand-in for the GUI's ranking slider.
        """
        from mantra.viz.export import write_page

        steps = self.timeline if step_s else []
        if step_s is not None and step_s < 0:
            raise ValidationError(f"step_s must be >= 0 seconds; got {step_s}")
        return write_page(self.server, path, shared_client, steps=steps,
                          step_s=float(step_s or 0.0))

    def close(self) -> None:
        with contextlib.redirect_stdout(io.StringIO()):  # and "Server stopped"
            self.server.stop()

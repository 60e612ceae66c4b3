"""Conformance checks of ``sensor`` components.

A scene sensor (a camera) observes a scene given as a list of triangle meshes
``[(V (n, 3), F (m, 3)), ...]`` (what every simulation backend's ``scene_meshes()``
returns; the checks need no physics engine): here a 60 cm table top at ``z = 0`` and a
5 cm box on it, seen from the sensor's default pose. A sensor that observes something
else (a data glove's stream) gives its checks a source through a class attribute
``conformance_source``: a callable returning one. ``observe(source, rng)`` must return
:class:`~mantra.interfaces.sensor.PointCloud` or
:class:`~mantra.interfaces.sensor.DepthImage` objects, or finite numeric arrays.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from mantra.errors import MantraError
from mantra.interfaces.sensor import DepthImage, PointCloud
from mantra.testing.checks import register_check

_TABLE_HALF = 0.3
_BOX_HALF = 0.025
#: how far (m) observed points may lie outside the scene's bounding box (sensor noise)
_MARGIN = 0.01


def _box_mesh(half: float, center: Any) -> tuple[np.ndarray, np.ndarray]:
    c = np.asarray(center, dtype=float)
    V = np.array([[x, y, z] for x in (-half, half) for y in (-half, half)
                  for z in (-half, half)]) + c
    # two triangles per face of the cube (vertex index = 4 x + 2 y + z over {0, 1})
    F = np.array([[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
                  [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]])
    return V, F


def scene_meshes() -> list[tuple[np.ndarray, np.ndarray]]:
    """The checks' scene: a table top (plane z = 0, 60 cm square) and a 5 cm box."""
    h = _TABLE_HALF
    table = (np.array([[-h, -h, 0.0], [h, -h, 0.0], [h, h, 0.0], [-h, h, 0.0]]),
             np.array([[0, 1, 2], [0, 2, 3]]))
    return [table, _box_mesh(_BOX_HALF, [0.0, 0.0, _BOX_HALF])]


def _source(cls: type) -> Any:
    make = getattr(cls, "conformance_source", None)
    return make() if callable(make) else scene_meshes()


def _arrays(obs: Any) -> dict[str, np.ndarray]:
    """The numeric arrays of an observation, by name."""
    if isinstance(obs, (PointCloud, DepthImage)) or dataclasses.is_dataclass(obs):
        out = {}
        for f in dataclasses.fields(obs):
            v = getattr(obs, f.name)
            if v is None or isinstance(v, str):
                continue
            a = np.asarray(v)
            if a.dtype.kind in "biuf":  # names, labels and flags are not measurements
                out[f.name] = a
        return out
    if isinstance(obs, np.ndarray):
        return {"observation": obs}
    raise AssertionError(
        f"observe() returned a {type(obs).__name__}; expected a PointCloud, a DepthImage "
        "(mantra.interfaces.sensor) or a numeric array"
    )


@register_check("sensor")
def check_sensor_observation_types_and_shapes(cls: type) -> None:
    """``observe(source, rng)`` returns a PointCloud ``points (n, 3)`` float,
    ``view_index (n,)`` int, ``camera_positions (n_views, 3)`` with ``view_index`` in
    range; or a DepthImage ``depth (h, w)``, ``K (3, 3)``, ``pose (7,)``; or arrays."""
    obs = cls().observe(_source(cls), 0)
    arrays = _arrays(obs)
    if isinstance(obs, PointCloud):
        P, idx, C = arrays["points"], arrays["view_index"], arrays["camera_positions"]
        assert P.ndim == 2 and P.shape[1] == 3, f"points must be (n, 3); got {P.shape}"
        assert np.issubdtype(P.dtype, np.floating), f"points must be floats; got {P.dtype}"
        assert idx.shape == (len(P),), f"view_index must be ({len(P)},); got {idx.shape}"
        assert np.issubdtype(idx.dtype, np.integer), f"view_index must be ints; got {idx.dtype}"
        assert C.ndim == 2 and C.shape[1] == 3 and len(C) >= 1, (
            f"camera_positions must be (n_views >= 1, 3); got {C.shape}")
        assert len(P) > 0, "the sensor saw nothing of a box right in front of it"
        assert idx.min() >= 0 and idx.max() < len(C), "view_index out of range"
        assert len(obs) == len(P)
    elif isinstance(obs, DepthImage):
        assert arrays["depth"].ndim == 2, f"depth must be (h, w); got {arrays['depth'].shape}"
        assert arrays["K"].shape == (3, 3) and arrays["pose"].shape == (7,)
    else:
        for name, a in arrays.items():
            assert np.issubdtype(a.dtype, np.number), f"{name} is not numeric ({a.dtype})"


@register_check("sensor")
def check_sensor_points_finite_and_in_the_scene(cls: type) -> None:
    """Observed points are finite and lie on the scene (within its bounding box, up to
    the sensor's noise); depth images are positive where they saw something."""
    obs = cls().observe(_source(cls), 0)
    arrays = _arrays(obs)
    if isinstance(obs, PointCloud):
        P = arrays["points"]
        assert np.all(np.isfinite(P)), "observed points are not all finite"
        if getattr(cls, "conformance_source", None) is None:
            lo = np.array([-_TABLE_HALF, -_TABLE_HALF, 0.0]) - _MARGIN
            hi = np.array([_TABLE_HALF, _TABLE_HALF, 2 * _BOX_HALF]) + _MARGIN
            out = ~np.all((P >= lo) & (P <= hi), axis=1)
            assert not out.any(), (
                f"{int(out.sum())} of {len(P)} points lie off the scene, e.g. "
                f"{P[out][0].tolist()} (wrong camera frame or back-projection?)")
        assert np.all(np.isfinite(arrays["camera_positions"]))
    elif isinstance(obs, DepthImage):
        z = arrays["depth"]
        assert np.all(z[np.isfinite(z)] > 0), "depth must be > 0 (NaN where nothing was hit)"
        assert np.all(np.isfinite(arrays["K"])) and np.all(np.isfinite(arrays["pose"]))
    else:
        for name, a in arrays.items():
            assert np.all(np.isfinite(a)), f"{name} is not all finite"


@register_check("sensor")
def check_sensor_deterministic_under_seed(cls: type) -> None:
    """The same seed gives the same observation (an int seed and a Generator seeded
    alike too), so noisy trials are reproducible. Each observation gets a fresh source:
    a stream source advances when it is read (and a stream sensor keeps stream state)."""
    a = _arrays(cls().observe(_source(cls), 3))
    b = _arrays(cls().observe(_source(cls), 3))
    c = _arrays(cls().observe(_source(cls), np.random.default_rng(3)))
    for name in a:
        assert np.array_equal(a[name], b[name], equal_nan=True), (
            f"{name} differs between two observations with seed 3")
        assert np.array_equal(a[name], c[name], equal_nan=True), (
            f"{name} differs between seed 3 and default_rng(3)")


@register_check("sensor")
def check_sensor_rejects_bad_input(cls: type) -> None:
    """Something that is not a source (a number, a string) is refused with a mantra
    error naming what was expected, not a crash deep inside a renderer."""
    sensor = cls()
    for bad in (42, "a scene"):
        try:
            sensor.observe(bad, 0)
        except MantraError as exc:
            assert str(exc), "the error has no message"
        else:
            raise AssertionError(f"observe({bad!r}) was accepted")

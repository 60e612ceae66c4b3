"""Point clouds: the one validator, the one file loader (``.ply``/``.pcd``/``.npz``), and
preprocessing.

Every cloud that enters mantra goes through :func:`validate_cloud` (arrays) or
:func:`load_point_cloud` (files): the same fault raises the same error everywhere (a bad
file: :class:`~mantra.errors.CloudFileError`; bad coordinates:
:class:`~mantra.errors.ValidationError`). Preprocessing steps are free functions on
``(N, 3)`` arrays (numpy only): crop to a box, remove the table plane (RANSAC), voxel
down-sample, statistical outlier removal. Each checks its input and raises
:class:`mantra.errors.ValidationError` saying what was wrong.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from scipy.spatial import cKDTree

from mantra.errors import CloudFileError, ValidationError
from mantra.geometry.open3d_lib import open3d
from mantra.geometry.ply import read_ply
from mantra.geometry.se3 import transform_points, validate_poses


def validate_cloud(points: Any, min_points: int = 1, what: str = "points") -> np.ndarray:
    """A float64 C-contiguous ``(N, 3)`` finite cloud with ``N >= min_points``."""
    P = np.asarray(points, dtype=np.float64)
    if P.ndim != 2 or P.shape[1] != 3:
        raise ValidationError(f"{what} must have shape (N, 3); got shape {P.shape}")
    if P.shape[0] == 0:
        raise ValidationError(f"{what} is an empty point cloud")
    if P.shape[0] < min_points:
        raise ValidationError(f"{what} has {P.shape[0]} points; need at least {min_points}")
    if not np.all(np.isfinite(P)):
        rows = np.flatnonzero(~np.all(np.isfinite(P), axis=1))
        raise ValidationError(
            f"{what} has {len(rows)} points with NaN or infinite coordinates (first: row "
            f"{int(rows[0])}, {P[rows[0]].tolist()}); drop them, e.g. "
            "P[np.isfinite(P).all(axis=1)]")
    return np.ascontiguousarray(P)


def load_point_cloud(path: Any, hint: str = "") -> tuple[np.ndarray, np.ndarray | None]:
    """Read a cloud file.

    Parameters
    ----------
    path : str or Path
        ``.npz`` with key ``points`` ``(N, 3)`` and optional ``normals`` ``(N, 3)``
        (loaded without pickle), ``.ply`` (ASCII or binary, :func:`mantra.geometry.ply.
        read_ply`) or ``.pcd`` (header checked, then read by open3d).
    hint : str
        Appended to the message when the file does not exist (e.g. how the caller
        resolved the path).

    Returns
    -------
    points : array of shape (N, 3)
    normals : array of shape (N, 3) or None

    Raises
    ------
    CloudFileError
        Missing or unreadable file, unsupported format, no ``points`` array.
    ValidationError
        Points empty, not ``(N, 3)`` or not finite; normals not matching.
    """
    p = Path(path)
    if not p.is_file():
        raise CloudFileError(f"point-cloud file {str(p)!r} does not exist{hint}")
    ext = p.suffix.lower()
    if ext == ".npz":
        try:
            with np.load(p, allow_pickle=False) as z:
                if "points" not in z.files:
                    raise CloudFileError(
                        f"{str(p)!r} has no 'points' array (keys: {sorted(z.files)}); save the "
                        "cloud with np.savez(path, points=P, normals=N)"
                    )
                pts = np.asarray(z["points"], dtype=np.float64)
                nrm = np.asarray(z["normals"], dtype=np.float64) if "normals" in z.files else None
        except CloudFileError:
            raise
        except Exception as exc:
            raise CloudFileError(f"cannot read {str(p)!r} as .npz: {exc}") from None
    elif ext == ".ply":  # our strict reader: open3d's returns garbage on bad values
        pts, nrm = read_ply(p)
    elif ext == ".pcd":
        _check_pcd_header(p)
        o3d = open3d(f"reading {ext} files")
        pc = o3d.io.read_point_cloud(str(p))  # type: ignore[arg-type]
        pts = np.asarray(pc.points, dtype=np.float64)
        nrm = np.asarray(pc.normals, dtype=np.float64) if pc.has_normals() else None
    else:
        raise CloudFileError(
            f"unsupported point-cloud format {ext!r} for {str(p)!r}; use .ply, .pcd or .npz"
        )
    pts = validate_cloud(pts, what=f"points of {p.name}")
    if nrm is not None:
        if nrm.shape != pts.shape or not np.all(np.isfinite(nrm)):
            raise ValidationError(
                f"normals of {p.name} must be finite with shape {pts.shape}; got {nrm.shape}"
            )
    return pts, nrm


def _check_pcd_header(p: Path) -> None:
    """Check a PCD header before open3d reads it: it must end (DATA line) within 64 KB
    and its POINTS count must fit in the file (open3d trusts the count and allocates it)."""
    with open(p, "rb") as f:
        head = f.read(1 << 16)
    lines = head.split(b"\n")
    fields: dict[str, list[bytes]] = {}
    for i, ln in enumerate(lines):
        tok = ln.split()
        if not tok or tok[0].startswith(b"#"):
            continue
        fields[tok[0].decode("ascii", "replace").upper()] = tok[1:]
        if tok[0].upper() == b"DATA":
            break
        if i == len(lines) - 1:
            raise CloudFileError(f"{str(p)!r}: the PCD header has no DATA line (a truncated "
                                 "or corrupt file); re-export the cloud")
    else:
        raise CloudFileError(f"{str(p)!r}: the PCD header has no DATA line (a truncated or "
                             "corrupt file); re-export the cloud")
    try:
        n = int(fields.get("POINTS", [b"0"])[0])
        size = sum(int(s) * int(c) for s, c in zip(fields.get("SIZE", []),
                                                      fields.get("COUNT", [b"1"] * 64),
                                                      strict=False))
    except ValueError:
        raise CloudFileError(f"{str(p)!r}: malformed PCD header (POINTS/SIZE/COUNT)") from None
    kind = (fields.get("DATA") or [b"ascii"])[0].lower()
    total = p.stat().st_size
    need = n * size if kind == b"binary" else n * 2  # ascii: at least "0\n" per point
    if n < 0 or need > total:
        raise CloudFileError(f"{str(p)!r}: the PCD header announces {n} points but the file "
                             f"holds {total} bytes (truncated or corrupt); re-export the cloud")


def cloud_in_frame(pose: Any, points: Any, normals: Any = None
                   ) -> tuple[np.ndarray, np.ndarray | None]:
    """A cloud given in a sensor's frame, expressed in the frame in which that sensor has
    the pose ``pose`` (a camera's cloud brought into the world frame).

    Parameters
    ----------
    pose : array of shape (7,)
        ``[tx, ty, tz, qx, qy, qz, qw]`` of the cloud's frame in the target frame.
    points : array of shape (N, 3)
    normals : array of shape (N, 3), optional
        Rotated with the points.

    Returns
    -------
    points, normals : arrays of shape (N, 3) (normals None if none were given)
    """
    T = validate_poses(np.asarray(pose, dtype=np.float64), what="camera pose")
    P = transform_points(T, validate_cloud(points))
    if normals is None:
        return P, None
    rot = transform_points(np.r_[0.0, 0.0, 0.0, T[3:]], np.asarray(normals, dtype=np.float64))
    return P, rot


def camera_cloud(points: Any, normals: Any = None, *, pose: Any = None, box: Any = None
                 ) -> tuple[np.ndarray, np.ndarray | None]:
    """A camera's cloud made ready for synthesis: brought into the frame in which the camera
    has the pose ``pose`` (:func:`cloud_in_frame`; None: left in the camera's frame), then
    cropped to ``box`` in that frame (the object, without the rest of the scene).

    Parameters
    ----------
    points : array of shape (N, 3)
    normals : array of shape (N, 3), optional
    pose : array of shape (7,), optional
    box : array of shape (6,), optional
        ``[xmin, ymin, zmin, xmax, ymax, zmax]`` (m).

    Raises
    ------
    ValidationError
        A bad pose or box, or a box that holds no point.
    """
    P = validate_cloud(points)
    N = None if normals is None else np.asarray(normals, dtype=np.float64)
    if pose is not None:
        P, N = cloud_in_frame(pose, P, N)
    if box is not None:
        b = np.asarray(box, dtype=np.float64).reshape(-1)
        if b.shape != (6,):
            raise ValidationError(f"a crop box is [xmin, ymin, zmin, xmax, ymax, zmax]; got "
                                  f"{b.size} values")
        keep = crop_box(P, b[:3], b[3:])
        if keep.size == 0:
            lo, hi = P.min(axis=0).round(3).tolist(), P.max(axis=0).round(3).tolist()
            raise ValidationError(
                f"the crop box {b.tolist()} holds none of the {len(P)} points (they span "
                f"{lo} to {hi}{' after the camera pose' if pose is not None else ''}); give "
                "a box around the object in the same frame")
        P, N = P[keep], (None if N is None else N[keep])
    return P, N


def save_point_cloud_npz(path: Any, points: np.ndarray, normals: np.ndarray | None = None) -> None:
    """Write ``points`` (and ``normals``) to an ``.npz`` readable by :func:`load_point_cloud`."""
    P = validate_cloud(points)
    arrays: dict[str, Any] = {"points": P}
    if normals is not None:
        arrays["normals"] = np.asarray(normals, dtype=np.float64)
    np.savez(Path(path), **arrays)


def crop_box(points: Any, lower: Any, upper: Any) -> np.ndarray:
    """Indices ``(M,)`` of points inside the axis-aligned box ``[lower, upper]`` (3 each)."""
    P = validate_cloud(points)
    lo = np.asarray(lower, dtype=float).reshape(-1)
    hi = np.asarray(upper, dtype=float).reshape(-1)
    if lo.shape != (3,) or hi.shape != (3,) or np.any(lo > hi):
        raise ValidationError(f"crop box needs lower <= upper, 3 values each; got {lo}, {hi}")
    # column by column: 3x faster than np.all over an (N, 3) mask on a 640x480 frame
    m = (P[:, 0] >= lo[0]) & (P[:, 0] <= hi[0])
    for k in (1, 2):
        m &= (P[:, k] >= lo[k]) & (P[:, k] <= hi[k])
    return np.flatnonzero(m)


def fit_plane_ransac(points: Any, threshold: float = 0.005, n_iter: int = 200,
                     rng: Any = None) -> tuple[np.ndarray, np.ndarray]:
    """Dominant plane by RANSAC, refined by least squares on its inliers.

    Returns
    -------
    plane : array of shape (4,)
        ``(a, b, c, d)`` with unit normal ``(a, b, c)``: ``a x + b y + c z + d = 0``.
    inliers : array of int, indices of points within ``threshold`` of the plane.
    """
    P = validate_cloud(points, min_points=3)
    if threshold <= 0:
        raise ValidationError(f"threshold must be > 0; got {threshold}")
    g = np.random.default_rng(rng)
    best_n, best = -1, None
    tri = g.integers(0, len(P), size=(n_iter, 3))
    a, b, c = P[tri[:, 0]], P[tri[:, 1]], P[tri[:, 2]]
    nrm = np.cross(b - a, c - a)
    ln = np.linalg.norm(nrm, axis=1)
    ok = ln > 1e-12
    nrm, a = nrm[ok] / ln[ok, None], a[ok]
    if len(nrm) == 0:
        raise ValidationError("cannot fit a plane: the points are (nearly) collinear")
    # evaluate hypotheses in chunks: distances (n_hyp, N)
    for s in range(0, len(nrm), 32):
        d = np.abs(nrm[s:s + 32] @ P.T - np.einsum("ij,ij->i", nrm[s:s + 32], a[s:s + 32])[:, None])
        counts = (d < threshold).sum(axis=1)
        k = int(np.argmax(counts))
        if counts[k] > best_n:
            best_n, best = int(counts[k]), (nrm[s + k], a[s + k])
    assert best is not None
    n0, p0 = best
    inl = np.flatnonzero(np.abs((P - p0) @ n0) < threshold)
    c0 = P[inl].mean(axis=0)
    _, _, vt = np.linalg.svd(P[inl] - c0, full_matrices=False)
    n1 = vt[-1]
    inl = np.flatnonzero(np.abs((P - c0) @ n1) < threshold)
    return np.append(n1, -n1 @ c0), inl


def remove_plane(points: Any, threshold: float = 0.005, n_iter: int = 200,
                 rng: Any = None) -> np.ndarray:
    """Indices of the points *off* the dominant plane (the table) found by RANSAC."""
    P = validate_cloud(points, min_points=3)
    _, inl = fit_plane_ransac(P, threshold=threshold, n_iter=n_iter, rng=rng)
    keep = np.ones(len(P), dtype=bool)
    keep[inl] = False
    return np.flatnonzero(keep)


def voxel_downsample(points: Any, voxel: float, normals: Any = None
                     ) -> tuple[np.ndarray, np.ndarray | None]:
    """Centroid of the points in each occupied cubic voxel of side ``voxel``.

    Returns the down-sampled points ``(M, 3)`` and, if given, averaged re-normalised
    normals ``(M, 3)``.
    """
    P = validate_cloud(points)
    if not voxel > 0:
        raise ValidationError(f"voxel size must be > 0; got {voxel!r}")
    ijk = np.floor((P - P.min(axis=0)) / voxel).astype(np.int64)
    # one int64 key per voxel, ordered as the (i, j, k) rows lexicographically (the order
    # np.unique(axis=0) gave, ~10x slower); sums by bincount in input order
    ext = ijk.max(axis=0) + 1
    key = (ijk[:, 0] * ext[1] + ijk[:, 1]) * ext[2] + ijk[:, 2]
    _, inv, cnt = np.unique(key, return_inverse=True, return_counts=True)
    inv = inv.reshape(-1)
    out: np.ndarray = np.stack(
        [np.bincount(inv, weights=P[:, d], minlength=len(cnt)) for d in range(3)], axis=1)
    out /= cnt[:, None]
    nout = None
    if normals is not None:
        Nn = np.asarray(normals, dtype=float)
        if Nn.shape != P.shape:
            raise ValidationError(f"normals must have shape {P.shape}; got {Nn.shape}")
        nout = np.zeros((len(cnt), 3))
        np.add.at(nout, inv, Nn)
        nout /= np.maximum(np.linalg.norm(nout, axis=1, keepdims=True), 1e-12)
    return out, nout


def remove_statistical_outliers(points: Any, k: int = 20, std_ratio: float = 2.0) -> np.ndarray:
    """Indices of inliers: mean distance to the ``k`` nearest neighbours within
    ``mean + std_ratio * std`` of all points' (PCL's StatisticalOutlierRemoval)."""
    P = validate_cloud(points, min_points=k + 1)
    if k < 1 or std_ratio <= 0:
        raise ValidationError(f"need k >= 1 and std_ratio > 0; got k={k}, std_ratio={std_ratio}")
    d, _ = cKDTree(P).query(P, k=k + 1)
    md = d[:, 1:].mean(axis=1)
    return np.flatnonzero(md <= md.mean() + std_ratio * md.std())


def preprocess_cloud(points: Any, *, box: tuple[Any, Any] | None = None,
                     remove_table: bool = False, table_threshold: float = 0.005,
                     voxel: float | None = None, outlier_k: int | None = 20,
                     outlier_std: float = 2.0, rng: Any = 0) -> np.ndarray:
    """The usual chain: crop to ``box=(lower, upper)``, drop the table plane (RANSAC),
    voxel down-sample, remove statistical outliers. Returns the cleaned ``(M, 3)`` cloud;
    a step that would leave nothing raises :class:`ValidationError` naming the step."""
    P = validate_cloud(points)

    def nonempty(Q: np.ndarray, step: str) -> np.ndarray:
        if len(Q) == 0:
            raise ValidationError(f"preprocessing step {step!r} removed every point")
        return Q

    if box is not None:
        P = nonempty(P[crop_box(P, box[0], box[1])], "crop box")
    if remove_table:
        P = nonempty(P[remove_plane(P, threshold=table_threshold, rng=rng)], "remove table")
    if voxel is not None:
        P = voxel_downsample(P, voxel)[0]
    if outlier_k is not None and len(P) > outlier_k:
        P = nonempty(P[remove_statistical_outliers(P, k=outlier_k, std_ratio=outlier_std)],
                     "outlier removal")
    return P

"""numba kernels of :mod:`mantra.geometry.features` (imported lazily: needs numba).

Both passes walk the voxel grid cell by cell: the 27 neighbour-cell ranges are looked up
once per occupied cell (binary search on the sorted cell keys), then shared by all the
points of that cell, whose coordinates are stored contiguously (cell order).
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numba import njit


@njit(cache=True)
def _stencil(keys, starts, ijk, ext, ci, lo_out, hi_out):
    """Point ranges ``[lo, hi)`` (sorted order) of the 27 cells around cell ``ci``."""
    m = 0
    for dz in range(-1, 2):
        for dy in range(-1, 2):
            for dx in range(-1, 2):
                key = (ijk[0] + dx) + ext[0] * ((ijk[1] + dy) + ext[1] * (ijk[2] + dz))
                pos = np.searchsorted(keys, key)
                if pos < keys.shape[0] and keys[pos] == key:
                    lo_out[m] = starts[pos]
                    hi_out[m] = starts[pos + 1]
                    m += 1
    return m


@njit(cache=True)
def _smallest_eigvec(a00, a01, a02, a11, a12, a22):
    """Unit eigenvector of the smallest eigenvalue of a symmetric 3x3 (closed form)."""
    p1 = a01 * a01 + a02 * a02 + a12 * a12
    q = (a00 + a11 + a22) / 3.0
    b00, b11, b22 = a00 - q, a11 - q, a22 - q
    p2 = b00 * b00 + b11 * b11 + b22 * b22 + 2.0 * p1
    p = math.sqrt(p2 / 6.0)
    if p < 1e-300:
        return 0.0, 0.0, 1.0
    det = (b00 * (b11 * b22 - a12 * a12) - a01 * (a01 * b22 - a12 * a02)
           + a02 * (a01 * a12 - b11 * a02)) / (p * p * p)
    r = min(max(det / 2.0, -1.0), 1.0)
    phi = math.acos(r) / 3.0
    lam = q + 2.0 * p * math.cos(phi + 2.0 * math.pi / 3.0)
    # eigenvector: largest cross product of two rows of (A - lam I)
    r0x, r0y, r0z = a00 - lam, a01, a02
    r1x, r1y, r1z = a01, a11 - lam, a12
    r2x, r2y, r2z = a02, a12, a22 - lam
    c0x, c0y, c0z = r0y * r1z - r0z * r1y, r0z * r1x - r0x * r1z, r0x * r1y - r0y * r1x
    c1x, c1y, c1z = r0y * r2z - r0z * r2y, r0z * r2x - r0x * r2z, r0x * r2y - r0y * r2x
    c2x, c2y, c2z = r1y * r2z - r1z * r2y, r1z * r2x - r1x * r2z, r1x * r2y - r1y * r2x
    n0 = c0x * c0x + c0y * c0y + c0z * c0z
    n1 = c1x * c1x + c1y * c1y + c1z * c1z
    n2 = c2x * c2x + c2y * c2y + c2z * c2z
    if n0 >= n1 and n0 >= n2:
        vx, vy, vz, nn = c0x, c0y, c0z, n0
    elif n1 >= n2:
        vx, vy, vz, nn = c1x, c1y, c1z, n1
    else:
        vx, vy, vz, nn = c2x, c2y, c2z, n2
    if nn < 1e-300:
        return 0.0, 0.0, 1.0
    s = 1.0 / math.sqrt(nn)
    return vx * s, vy * s, vz * s


@njit(cache=True)
def normals_kernel(P, order, keys, starts, ijk, ext, radius, out, counts):
    """PCA normals: smallest-eigenvalue eigenvector of each neighbourhood's covariance."""
    S = P[order]  # contiguous in cell order
    cell_ijk = ijk[order]
    r2 = radius * radius
    lo = np.empty(27, np.int64)
    hi = np.empty(27, np.int64)
    for c in range(keys.shape[0]):
        m = _stencil(keys, starts, cell_ijk[starts[c]], ext, c, lo, hi)
        for a in range(starts[c], starts[c + 1]):
            px, py, pz = S[a, 0], S[a, 1], S[a, 2]
            n = 0
            sx = sy = sz = 0.0
            sxx = sxy = sxz = syy = syz = szz = 0.0
            for t in range(m):
                for b in range(lo[t], hi[t]):
                    dx = S[b, 0] - px
                    dy = S[b, 1] - py
                    dz = S[b, 2] - pz
                    if dx * dx + dy * dy + dz * dz <= r2:
                        n += 1
                        sx += dx
                        sy += dy
                        sz += dz
                        sxx += dx * dx
                        sxy += dx * dy
                        sxz += dx * dz
                        syy += dy * dy
                        syz += dy * dz
                        szz += dz * dz
            i = order[a]
            counts[i] = n
            if n < 3:
                out[i, 0], out[i, 1], out[i, 2] = 0.0, 0.0, 1.0
                continue
            inv = 1.0 / n
            mx, my, mz = sx * inv, sy * inv, sz * inv
            vx, vy, vz = _smallest_eigvec(sxx * inv - mx * mx, sxy * inv - mx * my,
                                          sxz * inv - mx * mz, syy * inv - my * my,
                                          syz * inv - my * mz, szz * inv - mz * mz)
            out[i, 0], out[i, 1], out[i, 2] = vx, vy, vz


@njit(cache=True)
def _tangent_basis(nx, ny, nz):
    """Two unit vectors completing ``n`` to an orthonormal basis."""
    if abs(nx) < 0.9:
        ax, ay, az = 1.0, 0.0, 0.0
    else:
        ax, ay, az = 0.0, 1.0, 0.0
    d = ax * nx + ay * ny + az * nz
    ux, uy, uz = ax - d * nx, ay - d * ny, az - d * nz
    s = 1.0 / math.sqrt(ux * ux + uy * uy + uz * uz)
    ux, uy, uz = ux * s, uy * s, uz * s
    return ux, uy, uz, ny * uz - nz * uy, nz * ux - nx * uz, nx * uy - ny * ux


@njit(cache=True)
def _quat_from_axes(xx, xy, xz, yx, yy, yz, zx, zy, zz):
    """Quaternion ``[x, y, z, w]`` of the rotation with columns x, y, z (Shepperd)."""
    tr = xx + yy + zz
    if tr > 0.0:
        s = 2.0 * math.sqrt(tr + 1.0)
        return (yz - zy) / s, (zx - xz) / s, (xy - yx) / s, 0.25 * s
    if xx >= yy and xx >= zz:
        s = 2.0 * math.sqrt(1.0 + xx - yy - zz)
        return 0.25 * s, (yx + xy) / s, (zx + xz) / s, (yz - zy) / s
    if yy >= zz:
        s = 2.0 * math.sqrt(1.0 + yy - xx - zz)
        return (yx + xy) / s, 0.25 * s, (zy + yz) / s, (zx - xz) / s
    s = 2.0 * math.sqrt(1.0 + zz - xx - yy)
    return (zx + xz) / s, (zy + yz) / s, 0.25 * s, (xy - yx) / s


@njit(cache=True)
def curvatures_kernel(P, N, order, keys, starts, ijk, ext, radius, curv, dirs, frames,
                      counts):
    """Principal curvatures (PCA of projected normals, PCL-style) and frames."""
    S = P[order]
    NS = N[order]
    cell_ijk = ijk[order]
    r2 = radius * radius
    lo = np.empty(27, np.int64)
    hi = np.empty(27, np.int64)
    for c in range(keys.shape[0]):
        m = _stencil(keys, starts, cell_ijk[starts[c]], ext, c, lo, hi)
        for a in range(starts[c], starts[c + 1]):
            px, py, pz = S[a, 0], S[a, 1], S[a, 2]
            nx, ny, nz = NS[a, 0], NS[a, 1], NS[a, 2]
            ux, uy, uz, vx, vy, vz = _tangent_basis(nx, ny, nz)
            n = 0
            su = sv = suu = suv = svv = 0.0  # projected normals (tangent coordinates)
            sa = sb = saa = sab = sbb = 0.0  # projected offsets
            for t in range(m):
                for b in range(lo[t], hi[t]):
                    dx = S[b, 0] - px
                    dy = S[b, 1] - py
                    dz = S[b, 2] - pz
                    if dx * dx + dy * dy + dz * dz <= r2:
                        n += 1
                        mx, my, mz = NS[b, 0], NS[b, 1], NS[b, 2]
                        # (I - n n^T) n_j in the tangent basis = (u.n_j, v.n_j)
                        pu = ux * mx + uy * my + uz * mz
                        pv = vx * mx + vy * my + vz * mz
                        su += pu
                        sv += pv
                        suu += pu * pu
                        suv += pu * pv
                        svv += pv * pv
                        qa = ux * dx + uy * dy + uz * dz
                        qb = vx * dx + vy * dy + vz * dz
                        sa += qa
                        sb += qb
                        saa += qa * qa
                        sab += qa * qb
                        sbb += qb * qb
            i = order[a]
            counts[i] = n
            k1 = k2 = 0.0
            ex, ey = 1.0, 0.0
            if n >= 3:
                inv = 1.0 / n
                c00 = suu * inv - (su * inv) ** 2
                c01 = suv * inv - (su * inv) * (sv * inv)
                c11 = svv * inv - (sv * inv) ** 2
                th = 0.5 * math.atan2(2.0 * c01, c00 - c11)
                ex, ey = math.cos(th), math.sin(th)
                half = 0.5 * (c00 + c11)
                dd = math.sqrt(0.25 * (c00 - c11) ** 2 + c01 * c01)
                l1 = half + dd
                l2 = max(half - dd, 0.0)
                x00 = saa * inv - (sa * inv) ** 2
                x01 = sab * inv - (sa * inv) * (sb * inv)
                x11 = sbb * inv - (sb * inv) ** 2
                v1 = ex * ex * x00 + 2.0 * ex * ey * x01 + ey * ey * x11
                v2 = ey * ey * x00 - 2.0 * ex * ey * x01 + ex * ex * x11
                if v1 > 1e-300:
                    k1 = math.sqrt(l1 / v1)
                if v2 > 1e-300:
                    k2 = math.sqrt(l2 / v2)
                if k2 > k1:  # normalisation can reorder them: keep k1 >= k2
                    k1, k2 = k2, k1
                    ex, ey = -ey, ex
            curv[i, 0], curv[i, 1] = k1, k2
            # frame: z = normal, x = first principal direction, y = z cross x
            xx, xy, xz = ex * ux + ey * vx, ex * uy + ey * vy, ex * uz + ey * vz
            yx, yy, yz = ny * xz - nz * xy, nz * xx - nx * xz, nx * xy - ny * xx
            dirs[i, 0], dirs[i, 1], dirs[i, 2] = xx, xy, xz
            qx, qy, qz, qw = _quat_from_axes(xx, xy, xz, yx, yy, yz, nx, ny, nz)
            qn = 1.0 / math.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
            frames[i, 0], frames[i, 1], frames[i, 2] = px, py, pz
            frames[i, 3], frames[i, 4] = qx * qn, qy * qn
            frames[i, 5], frames[i, 6] = qz * qn, qw * qn


def compile_kernels(nb=numba) -> dict:
    """The kernels by name (compiled on first call; cached on disk by numba)."""
    return {"normals": normals_kernel, "curvatures": curvatures_kernel}

"""numba kernels of :mod:`mantra.vision.occupancy` (imported lazily: needs numba).

Storage: voxels live in dense 8^3 blocks (``logodds[slot, 512]`` float32, NaN = never
observed); a block's integer coordinates are packed into one int64 key and found through
an open-addressing hash table (``tab_keys`` int64, -1 = empty; ``tab_vals`` int32 slot),
linear probing, kept at most half full, with a direct-mapped cache of recent blocks in
front of it during insertion. The insertion kernel never reallocates: when the block
arrays are full it returns where it stopped, the caller grows them and resumes.

The ray traversal is OctoMap's ``computeRayKeys`` (Amanatides-Woo 3-D DDA) step by step,
including its float32 arithmetic on directions and its stopping rule, so both maps
discretise the same rays into the same voxels.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

BLOCK_BITS = 3
BLOCK = 1 << BLOCK_BITS  # 8 voxels per block edge
BLOCK_MASK = BLOCK - 1
VOXELS_PER_BLOCK = BLOCK**3
_OFF = 1 << 20  # block coordinates in [-2^20, 2^20) pack into 21 bits each
_B21 = (1 << 21) - 1
#: voxel coordinates must stay within +- this many voxels (so that voxel keys, used for
#: the ``interest`` sets, pack into 21 bits per axis as block keys do): +-2.6 km at 2.5 mm
MAX_VOXEL_INDEX = (1 << 20) - 1


@njit(cache=True, inline="always")
def pack_block(bx, by, bz):
    return ((bx + _OFF) << 42) | ((by + _OFF) << 21) | (bz + _OFF)


@njit(cache=True)
def unpack_blocks(keys):
    """Block coordinates ``(n, 3)`` int64 of packed block keys ``(n,)``."""
    out = np.empty((keys.shape[0], 3), np.int64)
    for i in range(keys.shape[0]):
        k = keys[i]
        out[i, 0] = ((k >> 42) & _B21) - _OFF
        out[i, 1] = ((k >> 21) & _B21) - _OFF
        out[i, 2] = (k & _B21) - _OFF
    return out


@njit(cache=True)
def pack_voxels(ijk):
    """Packed keys ``(n,)`` of integer voxel coordinates ``(n, 3)`` (same packing as
    blocks; coordinates within +-MAX_VOXEL_INDEX)."""
    out = np.empty(ijk.shape[0], np.int64)
    for i in range(ijk.shape[0]):
        out[i] = pack_block(ijk[i, 0], ijk[i, 1], ijk[i, 2])
    return out


@njit(cache=True, inline="always")
def _hash(key, mask):
    h = key ^ (key >> 29) ^ (key >> 43)
    h = h * np.int64(-7046029254386353131)  # 0x9E3779B97F4A7C15, wraps in int64
    h = h ^ (h >> 32)
    return h & mask


@njit(cache=True, inline="always")
def find_block(tab_keys, tab_vals, key):
    """Slot of block ``key`` or -1."""
    mask = tab_keys.shape[0] - 1
    i = _hash(key, mask)
    while True:
        k = tab_keys[i]
        if k == key:
            return tab_vals[i]
        if k == -1:
            return -1
        i = (i + 1) & mask


@njit(cache=True, inline="always")
def _table_put(tab_keys, tab_vals, key, slot):
    mask = tab_keys.shape[0] - 1
    i = _hash(key, mask)
    while tab_keys[i] != -1:
        i = (i + 1) & mask
    tab_keys[i] = key
    tab_vals[i] = slot


@njit(cache=True)
def build_table(blk_keys, n_blocks, size):
    """A fresh hash table of ``size`` (power of two) entries over the first blocks."""
    tab_keys = np.full(size, -1, np.int64)
    tab_vals = np.full(size, -1, np.int32)
    for s in range(n_blocks):
        _table_put(tab_keys, tab_vals, blk_keys[s], s)
    return tab_keys, tab_vals


@njit(cache=True, inline="always")
def _slot(tab_keys, tab_vals, blk_keys, logodds, scratch, n_blocks, key):
    """``(slot, n_blocks)`` of block ``key``, created (all voxels unknown) when missing;
    slot -1 when the arrays are full (the caller grows them and resumes). The table is
    kept at least twice the block capacity, so it never fills up in here."""
    s = find_block(tab_keys, tab_vals, key)
    if s >= 0:
        return s, n_blocks
    if n_blocks == blk_keys.shape[0]:
        return -1, n_blocks
    blk_keys[n_blocks] = key
    logodds[n_blocks, :] = np.nan
    scratch[n_blocks, :] = 0
    _table_put(tab_keys, tab_vals, key, n_blocks)
    return n_blocks, n_blocks + 1


@njit(cache=True, inline="always")
def _local(i, j, k):
    return ((i & BLOCK_MASK) << (2 * BLOCK_BITS)) | ((j & BLOCK_MASK) << BLOCK_BITS) | (k & BLOCK_MASK)


@njit(cache=True, inline="always")
def _update(logodds, s, li, delta, lmin, lmax):
    v = logodds[s, li]
    if v != v:  # never observed: the prior is log-odds 0 (p = 0.5)
        v = np.float32(0.0)
    v = np.float32(v + delta)
    if v < lmin:
        v = lmin
    elif v > lmax:
        v = lmax
    logodds[s, li] = v


@njit(cache=True)
def insert_scan(tab_keys, tab_vals, blk_keys, logodds, scratch, n_blocks, points, origin,
                max_range, res, l_hit, l_miss, l_min, l_max, start_pass, start_ray):
    """Integrate one scan (OctoMap ``insertPointCloud``, discretize=False semantics).

    ``points`` ``(N, 3)`` float32 and ``origin`` ``(3,)`` float32. Every voxel a ray passes
    (origin voxel included, end voxel excluded) is free, the end voxel of a ray shorter
    than ``max_range`` (< 0: no limit) occupied; a longer ray is free up to
    ``max_range`` and has no hit. ``scratch`` (one bit per voxel, 64 bytes per block,
    zero at the start of a scan) makes every voxel update once per scan, occupied first (OctoMap's key sets:
    occupied wins over free).

    Returns ``(done, pass, ray, n_blocks)``: when the block arrays fill up the kernel
    stops with ``done = False`` at ``(pass, ray)``; grow the arrays and call again from
    there (voxels already updated are skipped thanks to ``scratch``).
    """
    inv = 1.0 / res
    lh, lm = np.float32(l_hit), np.float32(l_miss)
    lo, hi = np.float32(l_min), np.float32(l_max)
    n = points.shape[0]
    ox, oy, oz = origin[0], origin[1], origin[2]
    mr = np.float32(max_range)
    if start_pass == 0:
        # pass 1: end points within range are occupied
        for p in range(start_ray, n):
            dx = points[p, 0] - ox
            dy = points[p, 1] - oy
            dz = points[p, 2] - oz
            dist = math.sqrt(np.float64(dx * dx + dy * dy + dz * dz))
            if max_range >= 0 and dist > max_range:
                continue
            i = int(math.floor(inv * np.float64(points[p, 0])))
            j = int(math.floor(inv * np.float64(points[p, 1])))
            k = int(math.floor(inv * np.float64(points[p, 2])))
            key = pack_block(i >> BLOCK_BITS, j >> BLOCK_BITS, k >> BLOCK_BITS)
            s, n_blocks = _slot(tab_keys, tab_vals, blk_keys, logodds, scratch, n_blocks, key)
            if s < 0:
                return False, 0, p, n_blocks
            li = _local(i, j, k)
            if (scratch[s, li >> 3] >> (li & 7)) & 1 == 0:
                scratch[s, li >> 3] |= np.uint8(1 << (li & 7))
                _update(logodds, s, li, lh, lo, hi)
        start_ray = 0
    # pass 2: free space along the rays (OctoMap's computeRayKeys, scalar DDA)
    i0 = int(math.floor(inv * np.float64(ox)))
    j0 = int(math.floor(inv * np.float64(oy)))
    k0 = int(math.floor(inv * np.float64(oz)))
    big = 1.0e308
    cache_keys = np.full(4096, -1, np.int64)
    cache_slots = np.zeros(4096, np.int64)
    for p in range(start_ray, n):
        dx = points[p, 0] - ox
        dy = points[p, 1] - oy
        dz = points[p, 2] - oz
        dist = math.sqrt(np.float64(dx * dx + dy * dy + dz * dz))
        ex, ey, ez = points[p, 0], points[p, 1], points[p, 2]
        if max_range >= 0 and dist > max_range:
            fl = np.float32(dist)
            ex = np.float32(ox + np.float32(dx / fl) * mr)
            ey = np.float32(oy + np.float32(dy / fl) * mr)
            ez = np.float32(oz + np.float32(dz / fl) * mr)
        ei = int(math.floor(inv * np.float64(ex)))
        ej = int(math.floor(inv * np.float64(ey)))
        ek = int(math.floor(inv * np.float64(ez)))
        if ei == i0 and ej == j0 and ek == k0:
            continue
        ux = np.float32(ex - ox)
        uy = np.float32(ey - oy)
        uz = np.float32(ez - oz)
        length = np.float32(math.sqrt(np.float64(ux * ux + uy * uy + uz * uz)))
        ux = np.float32(ux / length)
        uy = np.float32(uy / length)
        uz = np.float32(uz / length)
        ci, cj, ck = i0, j0, k0
        si = 1 if ux > 0 else (-1 if ux < 0 else 0)
        sj = 1 if uy > 0 else (-1 if uy < 0 else 0)
        sk = 1 if uz > 0 else (-1 if uz < 0 else 0)
        ti, dti, tj, dtj, tk, dtk = big, big, big, big, big, big
        if si != 0:
            ti = ((ci + 0.5) * res + np.float32(si * res * 0.5) - np.float64(ox)) / np.float64(ux)
            dti = res / abs(np.float64(ux))
        if sj != 0:
            tj = ((cj + 0.5) * res + np.float32(sj * res * 0.5) - np.float64(oy)) / np.float64(uy)
            dtj = res / abs(np.float64(uy))
        if sk != 0:
            tk = ((ck + 0.5) * res + np.float32(sk * res * 0.5) - np.float64(oz)) / np.float64(uz)
            dtk = res / abs(np.float64(uz))
        flen = np.float64(length)
        bkey = pack_block(ci >> BLOCK_BITS, cj >> BLOCK_BITS, ck >> BLOCK_BITS)
        s, n_blocks = _slot(tab_keys, tab_vals, blk_keys, logodds, scratch, n_blocks, bkey)
        if s < 0:
            return False, 1, p, n_blocks
        li = _local(ci, cj, ck)
        if (scratch[s, li >> 3] >> (li & 7)) & 1 == 0:  # the origin voxel is free
            scratch[s, li >> 3] |= np.uint8(1 << (li & 7))
            _update(logodds, s, li, lm, lo, hi)
        while True:
            if ti < tj:
                if ti < tk:
                    ci += si
                    ti += dti
                else:
                    ck += sk
                    tk += dtk
            else:
                if tj < tk:
                    cj += sj
                    tj += dtj
                else:
                    ck += sk
                    tk += dtk
            if ci == ei and cj == ej and ck == ek:
                break
            if min(ti, min(tj, tk)) > flen:
                break
            bi, bj, bk = ci >> BLOCK_BITS, cj >> BLOCK_BITS, ck >> BLOCK_BITS
            nkey = pack_block(bi, bj, bk)
            if nkey != bkey:
                bkey = nkey
                # neighbouring rays cross the same blocks: a direct-mapped cache of
                # 16^3 blocks in front of the hash table
                c = ((bi & 15) << 8) | ((bj & 15) << 4) | (bk & 15)
                if cache_keys[c] == bkey:
                    s = cache_slots[c]
                else:
                    s, n_blocks = _slot(tab_keys, tab_vals, blk_keys, logodds, scratch,
                                        n_blocks, bkey)
                    if s < 0:
                        return False, 1, p, n_blocks
                    cache_keys[c] = bkey
                    cache_slots[c] = s
            li = _local(ci, cj, ck)
            if (scratch[s, li >> 3] >> (li & 7)) & 1 == 0:
                scratch[s, li >> 3] |= np.uint8(1 << (li & 7))
                _update(logodds, s, li, lm, lo, hi)
    return True, 2, n, n_blocks


@njit(cache=True)
def query_logodds(tab_keys, tab_vals, logodds, points, res):
    """Log-odds ``(N,)`` float32 at ``points`` ``(N, 3)``; NaN where never observed."""
    inv = 1.0 / res
    n = points.shape[0]
    out = np.empty(n, np.float32)
    last_key = np.int64(-1)
    s = -1
    for p in range(n):
        i = int(math.floor(inv * np.float64(points[p, 0])))
        j = int(math.floor(inv * np.float64(points[p, 1])))
        k = int(math.floor(inv * np.float64(points[p, 2])))
        key = pack_block(i >> BLOCK_BITS, j >> BLOCK_BITS, k >> BLOCK_BITS)
        if key != last_key:
            s = find_block(tab_keys, tab_vals, key)
            last_key = key
        out[p] = np.nan if s < 0 else logodds[s, _local(i, j, k)]
    return out


@njit(cache=True, inline="always")
def _entropy(L):
    """Bernoulli entropy (nats) of log-odds ``L`` (eq. 6.7 with p from eq. 6.10)."""
    p = 1.0 - 1.0 / (1.0 + math.exp(L))
    if p <= 0.0 or p >= 1.0:
        return 0.0
    return -p * math.log(p) - (1.0 - p) * math.log(1.0 - p)


@njit(cache=True, inline="always")
def hit_likelihoods(l_hit, l_miss):
    """``(P(hit | occupied), P(hit | free))``: the sensor model whose Bayes update is the
    map's inverse sensor model (eq. 6.9), i.e. ``ln(a / b) = l_hit`` and
    ``ln((1 - a) / (1 - b)) = l_miss``; OctoMap's 0.85 / -0.4 give (0.467, 0.2)."""
    eh, em = math.exp(l_hit), math.exp(l_miss)
    b = (1.0 - em) / (eh - em)
    return b * eh, b


@njit(cache=True, inline="always")
def information_gain_of(L, l_hit, l_miss, l_min, l_max):
    """eq. 6.8-6.12: ``H(s) - E[H(s | o')]``, the imagined update clamped like a real one
    (OctoMap).

    The expectation over the imaginary measurement o' uses its predictive probability
    ``P(hit) = p_s a + (1 - p_s) b`` under the sensor model implied by the map's own
    log-odds increments (:func:`hit_likelihoods`), not the uniform ``p(o') = 1/2`` of
    eq. 6.11. With OctoMap's asymmetric increments (+0.85 / -0.41) the uniform assumption
    moves the imagined log-odds by +0.22 on average, so a voxel already believed
    occupied is predicted to become more certain for free: a voxel hit once scored
    0.062 nats against 0.051 for an unknown one, and after one view the planner preferred
    re-observing the seen surface to looking at the unseen side, against the intent of
    section 6.1.3 ("sculpt the cube"). With the predictive probability the expected
    posterior equals the prior, I is the mutual information of voxel and measurement
    (>= 0 before clamping) and it peaks near p = 0.5: unknown 0.041, free once 0.040,
    occupied once 0.035, occupied twice 0.016 nats. A clamped voxel still gets I < 0
    (an imagined hit would raise its entropy, a miss cannot lower it)."""
    a, b = hit_likelihoods(l_hit, l_miss)
    p = 1.0 - 1.0 / (1.0 + math.exp(L))
    p_hit = p * a + (1.0 - p) * b
    lo = min(max(L + l_hit, l_min), l_max)
    lf = min(max(L + l_miss, l_min), l_max)
    return _entropy(L) - (p_hit * _entropy(lo) + (1.0 - p_hit) * _entropy(lf))


@njit(cache=True)
def information_gain_views(tab_keys, tab_vals, logodds, res, origins, dirs, box_lo, box_hi,
                           max_range, interest, l_hit, l_miss, l_min, l_max, l_occ,
                           free_gain, opaque_lo, opaque_hi):
    """Visible-voxel information gain of every view (eq. 6.13, frustum culling of 6.1.3).

    ``origins`` ``(V, 3)``, ``dirs`` ``(V, R, 3)`` unit ray directions in the world.
    Only voxels inside the box ``[box_lo, box_hi]`` take part (Lambda_object): outside it
    everything is transparent; inside, free voxels are transparent and unknown or
    occupied ones (log-odds >= ``l_occ``) are counted and stop the ray. Each voxel counts
    once per view. ``interest`` (sorted packed voxel keys; empty = all) restricts which
    visible voxels are counted (eq. 6.17). With ``free_gain`` False a visible known-free
    voxel counts in D but adds no gain (the safety utility: a cleared voxel carries no
    information about eq. 6.15). Occupied voxels occlude anywhere in the box, unknown ones
    inside ``[opaque_lo, opaque_hi]`` (pass the box itself for Lambda_object) or when they
    are voxels of interest; elsewhere an unknown voxel is transparent and not counted.

    Returns ``(gain_sum (V,), n_visible (V,))``.
    """
    inv = 1.0 / res
    V, R = dirs.shape[0], dirs.shape[1]
    klo = np.empty(3, np.int64)
    ext = np.empty(3, np.int64)
    olo = np.empty(3, np.int64)
    ohi = np.empty(3, np.int64)
    for a in range(3):
        klo[a] = int(math.floor(box_lo[a] * inv))
        ext[a] = int(math.floor(box_hi[a] * inv)) - klo[a] + 1
        olo[a] = int(math.floor(opaque_lo[a] * inv))
        ohi[a] = int(math.floor(opaque_hi[a] * inv))
    stamp = np.zeros(ext[0] * ext[1] * ext[2], np.int32)
    gain = np.zeros(V, np.float64)
    count = np.zeros(V, np.int64)
    use_interest = interest.shape[0] > 0
    # voxels of interest as a mask over the box (one lookup per ray step)
    in_mask = np.zeros(ext[0] * ext[1] * ext[2] if use_interest else 0, np.bool_)
    if use_interest:
        ijk = unpack_blocks(interest)
        for n in range(ijk.shape[0]):
            m0 = ijk[n, 0] - klo[0]
            m1 = ijk[n, 1] - klo[1]
            m2 = ijk[n, 2] - klo[2]
            if 0 <= m0 < ext[0] and 0 <= m1 < ext[1] and 0 <= m2 < ext[2]:
                in_mask[m0 + ext[0] * (m1 + ext[1] * m2)] = True
    step = np.empty(3, np.int64)
    tmax = np.empty(3, np.float64)
    tdelta = np.empty(3, np.float64)
    cur = np.empty(3, np.int64)
    for v in range(V):
        o = origins[v]
        for r in range(R):
            d = dirs[v, r]
            # slab clip of the ray against the box
            t0, t1 = 0.0, max_range
            for a in range(3):
                if abs(d[a]) < 1e-12:
                    if o[a] < box_lo[a] or o[a] > box_hi[a]:
                        t0, t1 = 1.0, 0.0
                else:
                    ta = (box_lo[a] - o[a]) / d[a]
                    tb = (box_hi[a] - o[a]) / d[a]
                    if ta > tb:
                        ta, tb = tb, ta
                    t0 = max(t0, ta)
                    t1 = min(t1, tb)
            if t0 >= t1:
                continue
            ts = t0 + 1e-9
            for a in range(3):
                x = o[a] + d[a] * ts
                cur[a] = int(math.floor(x * inv))
                if d[a] > 0:
                    step[a] = 1
                    tmax[a] = ((cur[a] + 1) * res - o[a]) / d[a]
                    tdelta[a] = res / d[a]
                elif d[a] < 0:
                    step[a] = -1
                    tmax[a] = (cur[a] * res - o[a]) / d[a]
                    tdelta[a] = -res / d[a]
                else:
                    step[a] = 0
                    tmax[a] = 1.0e308
                    tdelta[a] = 1.0e308
            last_key = np.int64(-1)
            s = -1
            t = ts
            while t < t1:
                li0 = cur[0] - klo[0]
                li1 = cur[1] - klo[1]
                li2 = cur[2] - klo[2]
                if li0 < 0 or li1 < 0 or li2 < 0 or li0 >= ext[0] or li1 >= ext[1] or li2 >= ext[2]:
                    break
                bkey = pack_block(cur[0] >> BLOCK_BITS, cur[1] >> BLOCK_BITS, cur[2] >> BLOCK_BITS)
                if bkey != last_key:
                    s = find_block(tab_keys, tab_vals, bkey)
                    last_key = bkey
                L = np.nan if s < 0 else np.float64(logodds[s, _local(cur[0], cur[1], cur[2])])
                known = L == L
                if not known:
                    L = 0.0
                idx = li0 + ext[0] * (li1 + ext[1] * li2)
                is_int = (not use_interest) or in_mask[idx]
                opaque = known and L >= l_occ
                if not known:
                    opaque = is_int or (olo[0] <= cur[0] <= ohi[0] and olo[1] <= cur[1] <= ohi[1]
                                        and olo[2] <= cur[2] <= ohi[2])
                if is_int and (known or opaque) and stamp[idx] != v + 1:
                    stamp[idx] = v + 1
                    if free_gain or opaque:
                        gain[v] += information_gain_of(L, l_hit, l_miss, l_min, l_max)
                    count[v] += 1
                if opaque:
                    break
                if tmax[0] < tmax[1]:
                    dim = 0 if tmax[0] < tmax[2] else 2
                else:
                    dim = 1 if tmax[1] < tmax[2] else 2
                t = tmax[dim]
                cur[dim] += step[dim]
                tmax[dim] += tdelta[dim]
    return gain, count

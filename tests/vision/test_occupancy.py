"""Occupancy map: OctoMap's numbers, ray insertion against octomap-python, sparse memory,
files, bad input."""

import json
import math

import numpy as np
import pytest

pytest.importorskip("numba")

from mantra.errors import ModelFileError, NotFittedError, ValidationError  # noqa: E402
from mantra.interfaces.sensor import PointCloud  # noqa: E402
from mantra.vision.occupancy import FREE, OCCUPIED, UNKNOWN, OccupancyMap  # noqa: E402

S = 0.01  # 1 cm voxels keep the scenes small


def test_logodds_constants_are_octomaps_defaults():
    m = OccupancyMap()
    assert m.voxel_size == 0.0025
    # OctoMap's defaults: prob_hit 0.7, prob_miss 0.4, clamping 0.1192 / 0.971 (float32)
    assert m.l_hit == pytest.approx(0.8472978472709656, abs=1e-7)
    assert m.l_miss == pytest.approx(-0.40546509623527527, abs=1e-7)
    assert m.l_min == pytest.approx(-2.000027894973755, abs=1e-6)
    assert m.l_max == pytest.approx(3.511030673980713, abs=1e-6)
    octomap = pytest.importorskip("octomap")
    t = octomap.OcTree(0.0025)
    assert (m.l_hit, m.l_miss) == pytest.approx((t.getProbHitLog(), t.getProbMissLog()), abs=1e-6)
    assert (m.l_min, m.l_max) == pytest.approx(
        (t.getClampingThresMinLog(), t.getClampingThresMaxLog()), abs=1e-6)


def test_hits_and_misses_add_and_clamp():
    m = OccupancyMap(S)
    end, origin = [0.205, 0.005, 0.005], [0.005, 0.005, 0.005]
    mid = [[0.105, 0.005, 0.005]]
    expect_end, expect_mid = 0.0, 0.0
    for k in range(8):
        m.insert_cloud([end], origin)
        expect_end = min(expect_end + m.l_hit, m.l_max)
        expect_mid = max(expect_mid + m.l_miss, m.l_min)
        assert m.log_odds([end])[0] == pytest.approx(expect_end, abs=1e-5), k
        assert m.log_odds(mid)[0] == pytest.approx(expect_mid, abs=1e-5), k
    # clamped: 0.971 and 0.1192 in probability
    assert m.probability([end])[0] == pytest.approx(0.971, abs=1e-4)
    assert m.probability(mid)[0] == pytest.approx(0.1192, abs=1e-4)
    # the probability is 1 - 1 / (1 + exp(L)) (eq. 6.10)
    L = m.log_odds(mid)[0]
    assert m.probability(mid)[0] == pytest.approx(1 - 1 / (1 + math.exp(L)))
    # a miss after clamped hits: 3.511 - 0.405
    m.insert_cloud([[0.405, 0.005, 0.005]], origin)
    assert m.log_odds([end])[0] == pytest.approx(m.l_max + m.l_miss, abs=1e-5)


def test_single_ray_labels():
    m = OccupancyMap(S).insert_cloud([[0.095, 0.005, 0.005]], origin=[0.005, 0.005, 0.005])
    xs = (np.arange(-2, 13) + 0.5) * S
    lab = m.labels(np.stack([xs, np.full_like(xs, 0.005), np.full_like(xs, 0.005)], 1))
    # voxels 0..8 free (origin voxel included), 9 occupied, the rest unknown
    assert lab.tolist() == [UNKNOWN] * 2 + [FREE] * 9 + [OCCUPIED] + [UNKNOWN] * 3
    assert m.known([[0.005, 0.015, 0.005]]).tolist() == [False]


def test_max_range_marks_free_and_no_hit():
    m = OccupancyMap(S).insert_cloud([[0.505, 0.005, 0.005]], [0.005, 0.005, 0.005],
                                     max_range=0.2)
    assert m.labels([[0.505, 0.005, 0.005]])[0] == UNKNOWN
    assert m.labels([[0.155, 0.005, 0.005]])[0] == FREE
    assert m.labels([[0.305, 0.005, 0.005]])[0] == UNKNOWN
    assert len(m.voxel_centers("occupied")) == 0


def test_one_update_per_voxel_per_scan_occupied_wins():
    o = [0.005, 0.005, 0.005]
    # 50 rays to the same end voxel: one hit, and one miss for each voxel on the way
    ends = np.full((50, 3), 0.105) * [1, 0, 0] + [0.0, 0.005, 0.005]
    ends[:, 0] += np.linspace(-0.004, 0.004, 50)
    m = OccupancyMap(S).insert_cloud(ends, o)
    assert m.log_odds([[0.105, 0.005, 0.005]])[0] == pytest.approx(m.l_hit, abs=1e-6)
    assert m.log_odds([[0.055, 0.005, 0.005]])[0] == pytest.approx(m.l_miss, abs=1e-6)
    # a voxel that is one ray's end and on another ray's path: occupied only
    m2 = OccupancyMap(S).insert_cloud([[0.055, 0.005, 0.005], [0.105, 0.005, 0.005]], o)
    assert m2.log_odds([[0.055, 0.005, 0.005]])[0] == pytest.approx(m2.l_hit, abs=1e-6)


def _scene(rng, n=3000):
    """End points on a noisy sphere patch and a plane, seen from an off-grid origin."""
    o = np.array([0.0131, -0.0207, 0.3119])
    d = rng.normal(size=(n, 3))
    d[:, 2] = -np.abs(d[:, 2]) - 1.0
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    t = np.where(rng.random(n) < 0.5, 0.25 + 0.01 * rng.random(n), -o[2] / d[:, 2])
    return o, o + d * t[:, None]


def test_labels_agree_with_octomap_python():
    octomap = pytest.importorskip("octomap")
    rng = np.random.default_rng(0)
    o, P = _scene(rng)
    ours = OccupancyMap(S).insert_cloud(P, o, max_range=0.4)
    tree = octomap.OcTree(S)
    tree.insertPointCloud(P, o, maxrange=0.4)
    o2, P2 = _scene(rng, 1000)  # a second scan from elsewhere
    o2 = o2 + [0.1, 0.05, 0.0]
    ours.insert_cloud(P2 + [0.1, 0.05, 0.0], o2, max_range=0.4)
    tree.insertPointCloud(P2 + [0.1, 0.05, 0.0], o2, maxrange=0.4)
    Q = (np.floor(rng.uniform([-0.4, -0.4, -0.05], [0.4, 0.4, 0.35], (40000, 3)) / S) + 0.5) * S
    a, b = ours.labels(Q), tree.getLabels(Q)
    assert (a == b).mean() > 0.999, np.unique(a[a != b], return_counts=True)
    assert (b == OCCUPIED).sum() > 50 and (b == FREE).sum() > 1000
    known = b >= 0
    L = ours.log_odds(Q[known][:300])
    ref = np.array([tree.search(q).getLogOdds() for q in Q[known][:300]])
    assert np.mean(np.abs(L - ref) < 1e-5) > 0.99


def test_memory_grows_with_observed_space_not_a_box():
    o = np.array([0.0, 0.0, 0.3])
    g = np.random.default_rng(1)
    small = o + 0.1 * g.normal(size=(500, 3)) * [0.2, 0.2, 0] - [0, 0, 0.2]
    big = o + g.normal(size=(500, 3)) * [0.5, 0.5, 0] - [0, 0, 0.3]
    a = OccupancyMap(S).insert_cloud(small, o)
    b = OccupancyMap(S).insert_cloud(big, o)
    assert b.nbytes > 2 * a.nbytes
    # sparse: far below a dense float32 box over the bounds of what was seen
    lo, hi = b.bounds()
    dense = np.prod(np.ceil((hi - lo) / S)) * 4
    assert b.nbytes < 0.5 * dense
    # two far-apart scans cost about twice one, not the box between them
    c = OccupancyMap(S).insert_cloud(small, o).insert_cloud(small + [5.0, 0, 0], o + [5.0, 0, 0])
    assert c.nbytes < 3 * a.nbytes


def test_save_load_round_trip_and_version(tmp_path):
    rng = np.random.default_rng(2)
    o, P = _scene(rng, 500)
    m = OccupancyMap(S, prob_hit=0.8).insert_cloud(P, o)
    path = m.save(tmp_path / "map")
    assert path.suffix == ".npz"
    back = OccupancyMap.load(path)
    Q = rng.uniform([-0.3, -0.3, 0.0], [0.3, 0.3, 0.3], (2000, 3))
    np.testing.assert_array_equal(back.log_odds(Q), m.log_odds(Q))
    assert back.prob_hit == 0.8 and back.voxel_size == S and back.n_scans == 1
    with np.load(path) as z:
        arrays = {k: z[k] for k in z.files}
    meta = json.loads(bytes(arrays["__meta__"]).decode())
    meta["format_version"] = 99
    arrays["__meta__"] = np.frombuffer(json.dumps(meta).encode(), np.uint8)
    np.savez(tmp_path / "v99.npz", **arrays)
    with pytest.raises(ModelFileError, match="format version 99"):
        OccupancyMap.load(tmp_path / "v99.npz")
    (tmp_path / "junk.npz").write_bytes(b"not a zip")
    with pytest.raises(ModelFileError, match="not a mantra occupancy map"):
        OccupancyMap.load(tmp_path / "junk.npz")
    with pytest.raises(ModelFileError, match="does not exist"):
        OccupancyMap.load(tmp_path / "missing.npz")


def test_octomap_export(tmp_path):
    octomap = pytest.importorskip("octomap")
    rng = np.random.default_rng(3)
    o, P = _scene(rng, 500)
    m = OccupancyMap(S).insert_cloud(P, o)
    tree = m.to_octomap()
    Q = m.voxel_centers("known")[:500]
    assert (tree.getLabels(Q) == m.labels(Q)).all()
    p = m.write_octomap(tmp_path / "map.bt")
    back = octomap.OcTree(str(p).encode())
    assert (back.getLabels(Q) == m.labels(Q)).all()
    with pytest.raises(ValidationError, match=".bt or .ot"):
        m.write_octomap(tmp_path / "map.txt")


def test_point_cloud_views_insert_from_their_own_origins():
    cams = np.array([[0.0, 0.0, 0.3], [0.2, 0.0, 0.3]])
    P = np.array([[0.0, 0.0, 0.05], [0.2, 0.0, 0.05]])
    m = OccupancyMap(S).insert_point_cloud(PointCloud(P, np.array([0, 1]), cams))
    assert m.labels(P).tolist() == [OCCUPIED, OCCUPIED] and m.n_scans == 2
    assert m.labels([[0.2, 0.0, 0.2]])[0] == FREE
    with pytest.raises(ValidationError, match="no sensor origin"):
        OccupancyMap(S).insert_point_cloud(PointCloud(P, np.array([0, 0]), np.zeros((0, 3))))


@pytest.mark.parametrize("bad, match", [
    (dict(points=np.zeros((0, 3))), "empty"),
    (dict(points=[[0.1, 0.0, np.nan]]), "NaN"),
    (dict(points=[[0.1, 0.0]]), r"shape \(N, 3\)"),
    (dict(origin=None), "sensor origin"),
    (dict(origin=[0.0, np.inf, 0.0]), "sensor origin"),
    (dict(max_range=0.0), "max_range"),
    (dict(points=[[1e6, 0.0, 0.0]]), "spans"),
])
def test_bad_insertions_are_named(bad, match):
    kw = dict(points=[[0.1, 0.0, 0.0]], origin=[0.0, 0.0, 0.0], max_range=None) | bad
    with pytest.raises(ValidationError, match=match):
        OccupancyMap(S).insert_cloud(kw["points"], kw["origin"], kw["max_range"])


@pytest.mark.parametrize("size", [0.0, -0.01, float("nan"), "big"])
def test_bad_voxel_size(size):
    with pytest.raises(ValidationError, match="voxel_size"):
        OccupancyMap(size)


def test_empty_map_queries_raise():
    m = OccupancyMap(S)
    for fn in (m.log_odds, m.probability, m.labels, m.known):
        with pytest.raises(NotFittedError, match="empty"):
            fn([[0.0, 0.0, 0.0]])
    with pytest.raises(NotFittedError, match="empty"):
        m.bounds()
    m.insert_cloud([[0.1, 0, 0]], [0, 0, 0])
    with pytest.raises(ValidationError, match="NaN"):
        m.labels([[np.nan, 0, 0]])

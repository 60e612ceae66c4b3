"""Bad and borderline inputs found while using mantra (issue 10): each one a clear error
naming the input and the fix, or (a flat patch) a finite answer."""

import numpy as np
import pytest

from mantra.errors import ValidationError
from mantra.geometry import se3
from mantra.geometry.features import ObjectModel
from mantra.geometry.pointcloud import load_point_cloud
from mantra.grasp import synthesize
from mantra.grasp.contact_model import as_object_model
from mantra.grasp.query_density import fit_query_densities
from mantra.grasp.synthesis import ProductOfExperts, SynthesisConfig
from mantra.interfaces.expert import BaseExpert, ExpertContext, GraspBatch
from mantra.motion.reach import reach_waypoints


def _flat_patch(n=1500, seed=0):
    xy = np.random.default_rng(seed).uniform(-0.03, 0.03, (n, 2))
    return np.c_[xy, np.full(n, 0.05)]


@pytest.mark.parametrize("cloud, match", [
    (np.tile([0.1, 0.2, 0.3], (500, 1)), "no extent"),
    (np.c_[np.linspace(0, 0.1, 500), np.zeros(500), np.zeros(500)], "on a line"),
])
def test_degenerate_clouds_rejected(cloud, match, wsg_model_gmm):
    with pytest.raises(ValidationError, match=match):
        ObjectModel.from_points(cloud)
    with pytest.raises(ValidationError, match=match):
        synthesize(wsg_model_gmm, cloud, rng=0, config={"n_iterations": 0})


@pytest.mark.filterwarnings("ignore::mantra.errors.ConvergenceWarning")  # a plane in 6-D
@pytest.mark.parametrize("density", ["gmm", "kde"])
def test_flat_patch_gives_finite_scores(density, wsg_model_gmm, wsg_model_kde):
    model = wsg_model_gmm if density == "gmm" else wsg_model_kde
    om = as_object_model(_flat_patch())
    q = fit_query_densities(model, om, 300, 0)
    for ln, d in q.densities.items():
        s = d.score_samples(q.samples[ln])
        assert np.all(np.isfinite(s)) and np.all(s < 100), (ln, s.max())
    gr = synthesize(model, om, rng=0, config={"n_iterations": 5, "close_to_contact": False})
    assert gr and all(np.isfinite(g.log_value) and abs(g.log_value) < 1e5 for g in gr)


def _ply(path, body, n=3, fmt="ascii"):
    path.write_bytes(f"ply\nformat {fmt} 1.0\nelement vertex {n}\nproperty float x\n"
                     f"property float y\nproperty float z\nend_header\n".encode() + body)
    return path


def test_ply_bad_values_and_truncation(tmp_path):
    with pytest.raises(ValidationError, match="infinite.*row 1"):
        load_point_cloud(_ply(tmp_path / "inf.ply", b"0 0 0\ninf 0 0\n1 1 1\n"))
    with pytest.raises(ValidationError, match="NaN"):
        load_point_cloud(_ply(tmp_path / "nan.ply", b"0 0 0\nnan 0 0\n1 1 1\n"))
    with pytest.raises(ValidationError, match="does not parse"):
        load_point_cloud(_ply(tmp_path / "junk.ply", b"0 0 0\nabc 0 0\n1 1 1\n"))
    with pytest.raises(ValidationError, match="fewer"):
        load_point_cloud(_ply(tmp_path / "short.ply", b"0 0 0\n", n=3))
    (tmp_path / "head.ply").write_bytes(b"ply\nformat binary_little_endian 1.0\n"
                                        b"element vertex 99999999999999\nproperty float x\n")
    with pytest.raises(ValidationError, match="end_header"):
        load_point_cloud(tmp_path / "head.ply")
    with pytest.raises(ValidationError, match="99999999999999 vertices"):
        load_point_cloud(_ply(tmp_path / "big.ply", b"\0" * 12, n=99999999999999,
                              fmt="binary_little_endian"))
    P = np.random.default_rng(0).normal(size=(20, 3)).astype("<f4")
    Q, N = load_point_cloud(_ply(tmp_path / "ok.ply", P.tobytes(), n=20,
                                 fmt="binary_little_endian"))
    np.testing.assert_allclose(Q, P, atol=1e-6)
    assert N is None


def test_pcd_truncated_header(tmp_path):
    (tmp_path / "a.pcd").write_text("# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\n"
                                    "TYPE F F F\nCOUNT 1 1 1\nWIDTH 99999999999\n")
    with pytest.raises(ValidationError, match="DATA"):
        load_point_cloud(tmp_path / "a.pcd")
    (tmp_path / "b.pcd").write_text("VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n"
                                    "COUNT 1 1 1\nWIDTH 99999999999\nHEIGHT 1\n"
                                    "POINTS 99999999999\nDATA binary\n")
    with pytest.raises(ValidationError, match="99999999999 points"):
        load_point_cloud(tmp_path / "b.pcd")


@pytest.mark.parametrize("fn, args", [
    (se3.compose, ([0, 0, 0, 0, 0, 0, 0], se3.identity())),
    (se3.compose, (se3.identity(), [0, 0, np.nan, 0, 0, 0, 1])),
    (se3.inverse, ([0, 0, 0, np.nan, 0, 0, 1],)),
    (se3.inverse, ([0, 0, 0, 0, 0, 0, 0],)),
    (se3.log_map, ([0, 0, 0, 0],)),
    (se3.log_map, ([np.inf, 0, 0, 1],)),
])
def test_se3_rejects_nan_and_zero_quaternions(fn, args):
    with pytest.raises(ValidationError, match="zero quaternion|NaN or infinite"):
        fn(*args)


def test_zero_approach_axis():
    with pytest.raises(ValidationError, match="approach_axis"):
        reach_waypoints(se3.identity(), [0, 0, 0])
    with pytest.raises(ValueError, match="approach_axis"):
        SynthesisConfig(approach_axis=[0.0, 0.0, 0.0])
    with pytest.raises(ValidationError, match="lift_height"):
        reach_waypoints(se3.identity(), [0, 0, 1], lift_height=float("nan"))


class _NaNExpert(BaseExpert):
    name = "nan_expert"
    hard = False

    def log_value(self, grasps, context):
        v = np.zeros(len(grasps))
        v[1] = np.nan
        return v


def test_nan_scores_are_errors_not_floors(wsg50):
    poe = ProductOfExperts([_NaNExpert()])
    g = GraspBatch(np.tile(se3.identity(), (3, 1)), np.zeros((3, len(wsg50.joint_names))))
    with pytest.raises(ValidationError, match="nan_expert.*NaN.*1 of 3"):
        poe.evaluate(g, ExpertContext(hand=wsg50))


def test_contact_query_nan_density_is_an_error(wsg50, wsg_model_gmm):
    from mantra import registry
    om = as_object_model(_flat_patch(600))
    q = fit_query_densities(wsg_model_gmm, om, 100, 0)

    class Broken:
        def score_samples(self, X):
            return np.full(len(X), np.nan)

    q.densities = {k: Broken() for k in q.densities}
    e = registry.create("expert", "contact_query", {})
    g = GraspBatch(np.tile(se3.identity(), (2, 1)), np.zeros((2, len(wsg50.joint_names))))
    with pytest.raises(ValidationError, match="NaN log-likelihoods"):
        e.log_value(g, ExpertContext(hand=wsg50, query=q))


def test_unit_hint_and_zero_normals():
    from mantra.geometry.features import estimate_features
    with pytest.raises(ValidationError, match="millimetres"):
        estimate_features(np.random.default_rng(0).uniform(0, 100, (3000, 3)))
    with pytest.raises(ValidationError, match="zero vectors.*row 0"):
        estimate_features(np.random.default_rng(0).uniform(0, 0.1, (3000, 3)),
                          normals=np.zeros((3000, 3)))


def test_cli_error_message_is_not_markup(capsys):
    import mantra.cli.main as cm
    from mantra.errors import MantraError

    main, app = cm.main, cm.app

    @app.command("raise-test-bracket", hidden=True)
    def _boom() -> None:
        raise MantraError("bad row [inf, 0.0, 0.0]; fix with P[np.isfinite(P).all(axis=1)]")

    with pytest.raises(SystemExit) as ex:
        main(["raise-test-bracket"])
    assert ex.value.code == 2
    err = capsys.readouterr().err
    assert "[inf, 0.0, 0.0]" in err and "P[np.isfinite(P).all(axis=1)]" in err


def test_cli_execute_rejects_negative_rank(tmp_path):
    from helpers import run_cli

    (tmp_path / "g.json").write_text('{"grasps": []}')
    r = run_cli("grasp", "execute", str(tmp_path / "g.json"), "--object", "box_050_050_050",
                "--rank", "-1")
    assert r.returncode == 2 and "--rank" in r.stderr

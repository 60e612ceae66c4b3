"""`bench grasp`'s online stream is the online campaign's: the same camera size and
triggers, and depth images back-projected inside the timing as an episode does."""

from pathlib import Path

import numpy as np
import pytest
import yaml

CONFIG = Path(__file__).resolve().parents[2] / "configs" / "campaign_online_20x3.yaml"


def test_the_bench_stream_is_the_campaigns():
    from mantra.bench.grasp import CAMPAIGN_STREAM

    settings = yaml.safe_load(CONFIG.read_text())["settings"]
    for k, v in CAMPAIGN_STREAM.items():
        assert settings[k] == v, k


@pytest.mark.sim
def test_depth_stream_back_projects_to_the_episode_frames():
    from mantra.eval.online_trial import record_depth_stream, record_stream

    kw = {"direction_deg": 30.0, "image_size": [160, 120]}
    cam, imgs = record_depth_stream("mug", 10, seed=4, **kw)
    assert [i.depth.shape for i in imgs] == [(120, 160)] * 10
    clouds = record_stream("mug", 10, seed=4, **kw)
    for img, pts in zip(imgs, clouds, strict=True):
        assert len(pts) == np.isfinite(img.depth).sum() > 100
        np.testing.assert_allclose(pts, cam.back_project(img.depth, img.pose))
    # the mug is carried at 5 cm/s: over 9 frames at 30 Hz its points move about 1.5 cm
    top = [c[c[:, 2] > 0.01].mean(axis=0)[:2] for c in (clouds[0], clouds[-1])]
    shift = np.linalg.norm(top[1] - top[0])
    assert 0.005 < shift < 0.03
    # noise is on (the episodes' default): another seed gives other depths
    _, other = record_depth_stream("mug", 1, seed=5, **kw)
    assert not np.allclose(np.nan_to_num(other[0].depth), np.nan_to_num(imgs[0].depth))

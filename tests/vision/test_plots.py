"""Pictures of active vision: the occupancy cross-section and the numbered view sphere."""

import numpy as np
import pytest

pytest.importorskip("matplotlib")
pytest.importorskip("numba")

from mantra.errors import ValidationError  # noqa: E402
from mantra.vision.occupancy import OccupancyMap  # noqa: E402
from mantra.vision.plots import (  # noqa: E402
    occupancy_slice,
    plot_occupancy_slice,
    plot_swept_volume,
    plot_view_sphere,
)
from mantra.vision.views import ViewSet  # noqa: E402


def test_slice_labels_and_picture(tmp_path):
    m = OccupancyMap(0.01).insert_cloud([[0.095, 0.005, 0.005]], [0.005, 0.005, 0.005])
    lab = occupancy_slice(m, 0.005, [-0.02, 0.0], [0.12, 0.0])
    assert lab.shape == (1, 15)
    assert lab[0].tolist() == [-1, -1] + [0] * 9 + [1] + [-1] * 3
    p = tmp_path / "slice.png"
    plot_occupancy_slice(m, 0.005, [-0.02, -0.02], [0.12, 0.02], path=p, camera=[0, 0, 0])
    assert p.stat().st_size > 5000
    with pytest.raises(ValidationError, match="min <= max"):
        occupancy_slice(m, 0.0, [0.1, 0.0], [0.0, 0.1])


def test_view_sphere_picture(tmp_path):
    vs = ViewSet.thesis([0, 0, 0.03])
    p = tmp_path / "views.png"
    plot_view_sphere(vs.poses, vs.center, chosen=[3, 7, 11], scores=np.arange(34.0), path=p,
                     points=np.random.default_rng(0).normal(0, 0.02, (100, 3)))
    assert p.stat().st_size > 20000


def test_swept_volume_picture_counts_each_label(tmp_path):
    """The legend counts the swept points by the map's label (and the left-out ones)."""
    m = OccupancyMap(0.01).insert_cloud([[0.095, 0.005, 0.005]], [0.005, 0.005, 0.005])
    swept = np.array([[0.035, 0.005, 0.005], [0.045, 0.005, 0.005],  # free (on the ray)
                      [0.095, 0.005, 0.005],  # occupied (the hit)
                      [0.3, 0.3, 0.3]])  # unknown
    p = tmp_path / "swept.png"
    fig = plot_swept_volume(m, swept, outside=np.zeros((5, 3)), points=swept[:1],
                            probability=0.5)
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert labels == ["left out (5)", "free (2)", "unknown (1)", "occupied (1)", "object cloud"]
    assert "p = 0.5" in fig.axes[0].get_title()
    plot_swept_volume(m, swept, path=p)
    assert p.stat().st_size > 5000
    with pytest.raises(ValidationError, match="finite"):
        plot_swept_volume(m, [[np.nan, 0, 0]])

"""A view utility declares its role in Alg. 9-13; an episode's config picks the utility of
each role (issue 21): one from an out-of-tree package replaces the information-gain phase
by config alone."""

import json

import pytest

from mantra.errors import ValidationError
from mantra.vision.episode import ActiveVisionConfig, view_utility_for

OUT_OF_TREE = '''
import numpy as np
from mantra import Params, hookimpl
from mantra.interfaces.view_utility import BaseViewUtility


class FarthestView(BaseViewUtility):
    """Information gain by distance from the views taken (a stand-in)."""

    name = "farthest_view"
    role = "information_gain"
    requires = ()

    class Params(Params):
        stride: int = 8

    def _score(self, views, context):
        if not len(context.views_taken):
            return np.zeros(len(views))
        d = np.linalg.norm(views[:, None, :3] - context.views_taken[None, :, :3], axis=2)
        return d.min(axis=1)


@hookimpl
def mantra_register(registry):
    registry.add("view_utility", FarthestView)
'''


def test_built_in_utilities_declare_their_roles():
    cfg = ActiveVisionConfig()
    for role in ("contact", "information_gain", "safety"):
        assert view_utility_for(cfg, role).role == role
    assert view_utility_for(cfg, "information_gain").params.stride == cfg.ig_stride


def test_a_utility_of_another_role_is_refused():
    cfg = ActiveVisionConfig(utilities={"information_gain": "safety"})
    with pytest.raises(ValidationError, match="declares the role 'safety'"):
        view_utility_for(cfg, "information_gain")
    with pytest.raises(Exception, match="unknown roles"):
        ActiveVisionConfig(utilities={"greed": "contact"})


def test_an_out_of_tree_utility_fills_the_information_gain_phase(tmp_path):
    from helpers import make_fake_distribution, run_python

    make_fake_distribution(tmp_path, "farthest-view", "0.1", {"farthest": "farthest_view"},
                           {"farthest_view": OUT_OF_TREE})
    code = """
import json, numpy as np
from mantra.vision.episode import ActiveVisionConfig, view_utility_for
from mantra.interfaces.view_utility import ViewContext
cfg = ActiveVisionConfig(utilities={"information_gain": "farthest_view"},
                         utility_params={"farthest_view": {"stride": 4}})
u = view_utility_for(cfg, "information_gain")
ctx = ViewContext(occupancy=None, intrinsics=cfg.intrinsics(), region=None, grasp=None,
                  trajectory=None, views_taken=np.array([[0.5, 0, 0, 0, 0, 0, 1.0]]))
views = np.array([[0.5, 0, 0, 0, 0, 0, 1.0], [-0.5, 0, 0, 0, 0, 0, 1.0]])
print(json.dumps({"name": u.name, "stride": u.params.stride,
                  "scores": u.score(views, ctx).tolist()}))
"""
    r = run_python(code, extra_path=[str(tmp_path)])
    assert r.returncode == 0, r.stderr
    got = json.loads(r.stdout.strip().splitlines()[-1])
    assert got["name"] == "farthest_view" and got["stride"] == 4
    assert got["scores"][1] > got["scores"][0]

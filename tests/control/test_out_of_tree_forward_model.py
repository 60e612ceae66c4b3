"""A forward model from another package is used by every push capability with no kernel
edit: `mantra push train` (its Params are the training defaults, the CLI lists it), the
push pipeline's MPPI, and the push experiments."""

import json

import numpy as np

from helpers import make_fake_distribution, run_cli, run_python

LINEAR = '''
import numpy as np
from mantra import Params, hookimpl
from mantra.interfaces.forward_model import BaseForwardModel


class LinearModel(BaseForwardModel):
    """Least squares from [x, u, 1] to the state change; constant residual variance."""

    name = "linear_push"

    class Params(Params):
        ridge: float = 1e-6

    def _fit(self, ds):
        H = np.c_[ds.X, ds.U, np.ones(len(ds.X))]
        A = H.T @ H + self.params.ridge * np.eye(H.shape[1])
        self.W_ = np.linalg.solve(A, H.T @ ds.delta)
        self.var_ = np.var(ds.delta - H @ self.W_, axis=0) + 1e-9

    def _predict_numpy(self, X, U):
        H = np.c_[X, U, np.ones(len(X))]
        return H @ self.W_, np.broadcast_to(self.var_, (len(X), self.dx_)).copy()

    def _get_state(self):
        return {"W": self.W_, "var": self.var_}, {}

    def _set_state(self, arrays, meta):
        self.W_, self.var_ = np.asarray(arrays["W"]), np.asarray(arrays["var"])


@hookimpl
def mantra_register(registry):
    registry.add("forward_model", LinearModel)
'''


def _package(tmp_path):
    make_fake_distribution(tmp_path / "site", "linear-push", "0.1",
                           {"linear_push": "linear_push"}, {"linear_push": LINEAR})
    return str(tmp_path / "site")


def test_push_train_and_mppi_use_an_out_of_tree_forward_model(tmp_path):
    from mantra.control.push_data import random_pushes

    site = _package(tmp_path)
    data = tmp_path / "pushes.npz"
    random_pushes(200, seed=0).save(data)
    r = run_cli("push", "train", "--help", extra_path=[site])
    assert "linear_push" in r.stdout, r.stdout  # the help lists the registry's names
    model = tmp_path / "lin.npz"
    r = run_cli("push", "train", str(data), "--model", "linear_push", "-o", str(model),
                extra_path=[site])
    assert r.returncode == 0, r.stderr
    code = f'''
import json, numpy as np
from mantra.control.push_pipeline import load_model, make_mppi, PushPipeline
m = load_model({str(model)!r})
ctrl = make_mppi(m, PushPipeline(pipeline="push").mppi)
ctrl.set_goal([0.1, 0.0, 0.0])
u = ctrl.command(np.zeros(3))
print(json.dumps({{"name": m.name, "u": u.tolist()}}))
'''
    r = run_python(code, [site])
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["name"] == "linear_push" and np.isfinite(out["u"]).all()


def test_the_push_experiments_take_an_out_of_tree_forward_model(tmp_path):
    site = _package(tmp_path)
    code = '''
import json
from mantra.control.experiments import controller_dynamics, push_world
import numpy as np
dyn, arrays = controller_dynamics("linear_push", push_world(0), seed=0)
mean, var = dyn(np.zeros((2, 3)), np.array([[1.0, 0.0, 0.5], [0.0, 1.0, 0.5]]))
print(json.dumps({"arrays": arrays, "dx": mean[:, :2].tolist()}))
'''
    r = run_python(code, [site])
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    # a numpy-native model, and it learnt that a push along x moves the box along x
    assert out["arrays"] == "numpy"
    assert out["dx"][0][0] > 0.01 and abs(out["dx"][0][1]) < 0.005
    assert out["dx"][1][1] > 0.01

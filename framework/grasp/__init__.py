"""Generative grasp synthesis from demonstration (thesis chapter 5).

Public entry points (used by the CLI ``mantra grasp learn|synthesize``)::

    from mantra.grasp import learn, synthesize, GraspModel
    model = learn("demo.yaml", density="gmm")            # contact models + C(h_c)
    model.save("model.npz"); model = GraspModel.load("model.npz")
    grasps = synthesize([model], cloud, hand="wsg50", rng=0)   # ranked Grasp list
    save_grasps("grasps.json", grasps); grasps, meta = load_grasps("grasps.json")
    plot_grasps("grasps.png", ...)

Modules: :mod:`~mantra.grasp.demonstration` (file format, validation),
:mod:`~mantra.grasp.contact_model` (eq. 5.10-5.14), :mod:`~mantra.grasp.query_density`
(Alg. 6, eq. 5.15), :mod:`~mantra.grasp.sampling` (5.2.4.2),
:mod:`~mantra.grasp.synthesis` (eq. 5.21, Alg. 7), :mod:`~mantra.grasp.online_queue`
(Alg. 8 on object clouds), :mod:`~mantra.grasp.online` (Alg. 8 on raw depth frames),
:mod:`~mantra.grasp.plotting`.
"""

from mantra.grasp.contact_model import (
    ContactModel,
    GraspModel,
    HandConfigurationModel,
    as_object_model,
    learn,
    learn_grasp_model,
)
from mantra.grasp.demonstration import (
    Demonstration,
    bundled_demo,
    bundled_demos,
    load_demonstration,
    validate_demonstration,
)
from mantra.grasp.online_queue import OnlineSynthesizer, synthesize_online
from mantra.grasp.query_density import QueryModel, fit_query_densities
from mantra.grasp.sampling import sample_grasps
from mantra.grasp.synthesis import (
    Grasp,
    ProductOfExperts,
    SynthesisConfig,
    load_grasps,
    save_grasps,
    synthesize,
)


def plot_grasps(*args, **kwargs):  # noqa: D103 - lazy: matplotlib only when plotting
    from mantra.grasp.plotting import plot_grasps as _plot

    return _plot(*args, **kwargs)


plot_grasps.__doc__ = "See :func:`mantra.grasp.plotting.plot_grasps` (imports matplotlib)."

__all__ = [
    "ContactModel", "Demonstration", "Grasp", "GraspModel", "HandConfigurationModel",
    "OnlineSynthesizer", "ProductOfExperts", "QueryModel", "SynthesisConfig",
    "as_object_model", "bundled_demo", "bundled_demos", "fit_query_densities", "learn",
    "learn_grasp_model", "load_demonstration", "load_grasps", "plot_grasps", "sample_grasps", "save_grasps",
    "synthesize", "synthesize_online", "validate_demonstration",
]

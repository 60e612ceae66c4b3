"""Interactive 3-D viewer in the browser (viser; ``pip install mantra[viz]``).

From notebooks and scripts::

    import mantra.viz
    scene = mantra.viz.show(grasps="grasps.json", model="model.npz", cloud="cloud.npz")
    print(scene.url)                  # the server keeps running; scene.server is viser's
    scene.export_html("scene.html")   # a page that opens offline

The layer API (:class:`Scene`, :class:`Layer`) is what every capability draws with:
clouds, normals, polylines, tubes, meshes, hands by forward kinematics, voxels, camera
frustums in order and labels, each in a named layer toggled in the GUI.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from mantra.viz.layers import Layer, Scene, scalar_colors

__all__ = ["Layer", "Scene", "scalar_colors", "show"]


def show(grasps: Any = None, model: Any = None, cloud: Any = None, *, hand: Any = None,
         top_k: int = 5, host: str = "127.0.0.1", port: int = 8080) -> Scene:
    """Serve a scene of grasps, a grasp model and/or an object cloud; returns the
    :class:`Scene` (its viser server is ``scene.server``, its address ``scene.url``).

    Parameters
    ----------
    grasps : path of a grasps JSON, or list of Grasp, optional
    model : path of a grasp-model ``.npz``, or GraspModel, optional
    cloud : path of a cloud file, array of shape (N, 3), or ObjectModel, optional
    hand : BaseHand, optional
        Default: the hand the grasps (or the model) were made for.
    top_k : int, default 5
        Grasps of the ranking drawn.
    host, port : where to serve (``port=0``: any free port).
    """
    from mantra.viz import files, scenes

    scene = Scene(host=host, port=port)
    try:
        if cloud is not None:
            if isinstance(cloud, (str, Path)):
                files.show_file(scene, cloud, "cloud")
            else:
                from mantra.grasp import as_object_model

                scenes.add_object(scene, as_object_model(cloud))
        if model is not None:
            if isinstance(model, (str, Path)):
                files.show_file(scene, model, "grasp_model")
            else:
                h = hand or files.hand_for(model.hand, "the grasp model")
                scenes.add_grasp_model(scene, model, files._model_demonstration(model, h), h)
        if grasps is not None:
            if isinstance(grasps, (str, Path)):
                files.show_file(scene, grasps, "grasps", top_k=top_k)
            elif len(grasps):
                h = hand or files.hand_for(grasps[0].hand, "the grasps")
                scenes.add_grasps(scene, list(grasps), h, top_k=top_k)
        scene.fit_camera()
    except BaseException:
        scene.close()
        raise
    return scene

"""Write the visual meshes of the example ``panda_like`` gripper (authored here, not copied).

    python scripts/make_meshes.py

Simple shapes built with trimesh, in each link's frame (metres): the hand housing (a box
with rounded ends, STL) and one finger (a box tapering to a pad, OBJ; the second finger
uses the same mesh, its joint frame is rotated). The collision geometry of the URDF is
primitive boxes of the same size.
"""

from pathlib import Path

import numpy as np
import trimesh

OUT = Path(__file__).resolve().parents[1] / "src" / "mantra_example_plugin" / "urdf" / "meshes"


def housing() -> trimesh.Trimesh:
    """Housing 0.06 (x) x 0.20 (y) x 0.0584 (z), bottom face (the flange) at z = 0."""
    body = trimesh.creation.box((0.06, 0.14, 0.0584))
    ends = [trimesh.creation.cylinder(radius=0.03, height=0.0584, sections=32) for _ in (0, 1)]
    ends[0].apply_translation((0, 0.07, 0)), ends[1].apply_translation((0, -0.07, 0))
    m = trimesh.util.concatenate([body, *ends])
    m.apply_translation((0, 0, 0.0292))
    return m


def finger() -> trimesh.Trimesh:
    """Finger 0.02 (x) x 0.02 (y) x 0.054 (z) in its joint frame: the inner pad at y = 0,
    the body towards +y, the tip at z = 0.054; the outer face tapers over the top third."""
    v = np.array([
        [-0.01, 0.0, 0.0], [0.01, 0.0, 0.0], [0.01, 0.02, 0.0], [-0.01, 0.02, 0.0],
        [-0.01, 0.0, 0.054], [0.01, 0.0, 0.054], [0.01, 0.008, 0.054], [-0.01, 0.008, 0.054],
        [-0.01, 0.02, 0.036], [0.01, 0.02, 0.036],
    ])
    return trimesh.convex.convex_hull(v)


if __name__ == "__main__":
    OUT.mkdir(parents=True, exist_ok=True)
    housing().export(OUT / "hand.stl")
    finger().export(OUT / "finger.obj")
    print(f"wrote {OUT / 'hand.stl'} and {OUT / 'finger.obj'}")

"""Simulation benchmark: grasp execution on both engines, depth rendering two ways.

Metrics (seconds unless named otherwise):

- ``pybullet_grasp_s``, ``sapien_grasp_s``: one :func:`mantra.grasp.execution.execute_grasp` (reach, close,
  lift 20 cm, hold 2 s = 4.35 s simulated) of the fixture-free 5 cm box with a built-in
  two-jaw gripper made on the fly, and their ratio ``sapien_vs_pybullet_grasp``;
- ``restore_pybullet_s``, ``restore_sapien_s``: one ``set_state`` (per trial);
- ``depth_raycast_640x480_s`` (open3d) and ``depth_tiny_640x480_s`` (pybullet TINY
  renderer) of the same scene and their ratio ``tiny_vs_raycast``;
- ``stitch_4_views_s``: 4 noisy 640x480 views back-projected and stitched.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

from mantra import registry
from mantra.bench import best_time
from mantra.grasp.execution import execute_grasp
from mantra.objects import get_object
from mantra.vision.camera import thesis_views

_GRIPPER = """<robot name="bench_gripper">
  <link name="palm"><inertial><mass value="0.3"/>
    <inertia ixx="4e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="4e-4"/></inertial>
    <collision><geometry><box size="0.03 0.14 0.02"/></geometry></collision></link>
  <link name="l"><inertial><origin xyz="0 0.005 0.05"/><mass value="0.05"/>
    <inertia ixx="3e-5" ixy="0" ixz="0" iyy="3e-5" iyz="0" izz="1e-6"/></inertial>
    <collision><origin xyz="0 0.005 0.05"/><geometry><box size="0.02 0.01 0.08"/></geometry>
    </collision></link>
  <link name="r"><inertial><origin xyz="0 -0.005 0.05"/><mass value="0.05"/>
    <inertia ixx="3e-5" ixy="0" ixz="0" iyy="3e-5" iyz="0" izz="1e-6"/></inertial>
    <collision><origin xyz="0 -0.005 0.05"/><geometry><box size="0.02 0.01 0.08"/></geometry>
    </collision></link>
  <joint name="jl" type="prismatic"><parent link="palm"/><child link="l"/><axis xyz="0 1 0"/>
    <limit lower="0" upper="0.05" effort="40" velocity="0.2"/></joint>
  <joint name="jr" type="prismatic"><parent link="palm"/><child link="r"/><axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.05" effort="40" velocity="0.2"/></joint>
</robot>
"""


def run(quick: bool = False) -> dict[str, float]:
    DepthCamera = registry.get("sensor", "depth_camera")
    down = [1.0, 0.0, 0.0, 0.0]
    traj = [([0, 0, 0.25, *down], [0.045, 0.045]), ([0, 0, 0.1, *down], [0.045, 0.045])]
    repeat = 1 if quick else 3
    out: dict[str, float] = {}
    with tempfile.TemporaryDirectory() as d:
        urdf = Path(d) / "bench_gripper.urdf"
        urdf.write_text(_GRIPPER)
        for name in ("pybullet", "sapien"):
            b = registry.get("backend", name)()
            b.reset()
            b.load_object(get_object("box_050_050_050"))
            b.load_hand(str(urdf), [0, 0, 0.3, *down])
            s = b.get_state()

            def grasp(b=b, s=s):
                b.set_state(s)
                if not execute_grasp(b, traj, [0.0, 0.0]).success:
                    raise RuntimeError(f"benchmark grasp failed in {b.name}")

            out[f"{name}_grasp_s"] = best_time(grasp, repeat=repeat)
            out[f"restore_{name}_s"] = best_time(lambda b=b, s=s: b.set_state(s), repeat=repeat)
            if name == "pybullet":
                pb_backend = b
        out["sapien_vs_pybullet_grasp"] = out["sapien_grasp_s"] / out["pybullet_grasp_s"]
    pose = thesis_views([0, 0, 0.025])[0]
    ray = DepthCamera(noise=False)
    tiny = DepthCamera(noise=False, renderer="pybullet")
    meshes = pb_backend.scene_meshes()
    out["depth_raycast_640x480_s"] = best_time(lambda: ray.render_depth(meshes, pose),
                                               repeat=repeat + 2)
    out["depth_tiny_640x480_s"] = best_time(lambda: tiny.render_depth(pb_backend, pose),
                                            repeat=repeat + 2)
    out["tiny_vs_raycast"] = out["depth_tiny_640x480_s"] / out["depth_raycast_640x480_s"]
    cam = DepthCamera()
    views = thesis_views([0, 0, 0.025])
    out["stitch_4_views_s"] = best_time(lambda: cam.observe(meshes, rng=0, poses=views),
                                        repeat=repeat)
    return out

"""Simulation benchmark: grasp execution on the three engines, depth rendering two ways.

Metrics (seconds unless named otherwise):

- ``pybullet_grasp_s``, ``sapien_grasp_s``, ``mujoco_grasp_s``: one
  :func:`mantra.grasp.execution.execute_grasp` (reach, close, lift 20 cm, hold 2 s = 4.35 s
  simulated) of the fixture-free 5 cm box with a built-in two-jaw gripper made on the fly,
  and the ratios ``sapien_vs_pybullet_grasp``, ``mujoco_vs_pybullet_grasp``;
- ``restore_pybullet_s``, ``restore_sapien_s``, ``restore_mujoco_s``: one ``set_state``
  (per trial);
- the same grasp executions in every engine (:data:`GRASPS`: top grasps of three objects,
  centred and off-centre; 2 with ``--quick``): ``{engine}_lifted`` (how many lift and hold
  their object), ``{engine}_mean_lift_m`` (mean rise of the object) and
  ``mujoco_pybullet_agreement``, ``sapien_pybullet_agreement`` (share of the executions
  whose outcome, lifted or not, is PyBullet's);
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


ENGINES = ("pybullet", "sapien", "mujoco")
#: (object, wrist x offset (m), wrist height (m)) of the outcome comparison: top grasps,
#: the jaws closing across the object's x axis, centred and 2 cm off-centre
GRASPS = [("box_050_050_050", 0.0, 0.1), ("box_050_050_050", 0.02, 0.1),
          ("cylinder_030_090", 0.0, 0.14), ("cylinder_030_090", 0.02, 0.14),
          ("sphere_030", 0.0, 0.07), ("sphere_030", 0.015, 0.07)]


def _outcomes(urdf: str, quick: bool) -> dict[str, float]:
    """The executions of :data:`GRASPS` in every engine: successes, mean lift, agreement."""
    from mantra.grasp.execution import grasp_trial

    down = [1.0, 0.0, 0.0, 0.0]
    grasps = GRASPS[:2] if quick else GRASPS
    lifted: dict[str, list[bool]] = {}
    out: dict[str, float] = {}
    for name in ENGINES:
        b = registry.get("backend", name)()
        rows = []
        for obj, dx, z in grasps:
            traj = [([dx, 0, z + 0.15, *down], [0.045, 0.045]), ([dx, 0, z, *down], [0.045, 0.045])]
            rows.append(grasp_trial(b, get_object(obj), urdf, traj, [0.0, 0.0]))
        b.close()
        lifted[name] = [r.success for r in rows]
        out[f"{name}_lifted"] = float(sum(lifted[name]))
        out[f"{name}_mean_lift_m"] = sum(r.lift_height_achieved for r in rows) / len(rows)
    for name in ("mujoco", "sapien"):
        same = [a == b for a, b in zip(lifted[name], lifted["pybullet"], strict=True)]
        out[f"{name}_pybullet_agreement"] = sum(same) / len(same)
    return out


def run(quick: bool = False) -> dict[str, float]:
    DepthCamera = registry.get("sensor", "depth_camera")
    down = [1.0, 0.0, 0.0, 0.0]
    traj = [([0, 0, 0.25, *down], [0.045, 0.045]), ([0, 0, 0.1, *down], [0.045, 0.045])]
    repeat = 1 if quick else 3
    out: dict[str, float] = {}
    with tempfile.TemporaryDirectory() as d:
        urdf = Path(d) / "bench_gripper.urdf"
        urdf.write_text(_GRIPPER)
        for name in ENGINES:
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
        out["mujoco_vs_pybullet_grasp"] = out["mujoco_grasp_s"] / out["pybullet_grasp_s"]
        out.update(_outcomes(str(urdf), quick))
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

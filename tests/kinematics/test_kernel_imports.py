"""The kinematics and motion kernel import and run with numpy only (no pybullet/trimesh/yourdfpy)."""

import subprocess
import sys

CODE = """
import sys
for mod in ("pybullet", "pybullet_data", "trimesh", "yourdfpy", "torch", "open3d"):
    sys.modules[mod] = None  # any import of these now fails
import numpy as np
import mantra.kinematics, mantra.kinematics.ik, mantra.kinematics.arm, mantra.motion
import mantra.interfaces.hand
import mantra
hand = mantra.registry.get("hand", "dlr_hit2")()
assert hand.forward_kinematics(hand.grasp_configuration()).shape == (1, 27, 7)
hand.sample_link_surface("index_distal", 10, 0)
print("ok")
"""


def test_kernel_imports_without_optional_dependencies():
    out = subprocess.run([sys.executable, "-c", CODE], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip().endswith("ok")

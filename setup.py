"""Package mapping: ``framework/`` installs as ``mantra``, ``plugins/`` as ``mantra.plugins``.

Everything else lives in pyproject.toml. Listing the packages here (instead of
``packages.find``) guarantees that no top-level ``framework`` or ``plugins`` package
reaches site-packages.
"""

from setuptools import find_packages, setup

packages = ["mantra", "mantra.plugins"]
packages += ["mantra." + p for p in find_packages("framework")]
packages += ["mantra.plugins." + p for p in find_packages("plugins")]

DATA = ["*.urdf", "*.yaml", "*.yml", "*.json", "*.npz", "*.ply", "*.obj", "*.mtl", "*.stl",
        "*.xacro", "*.xml", "py.typed", "LICENSE", "SHA256SUMS", "SOURCE.md"]

setup(
    packages=packages,
    package_dir={"mantra": "framework", "mantra.plugins": "plugins"},
    # up to four folders deep: mantra/data/objects/primitives/*.urdf is kernel data,
    # mantra/plugins/hands/published/allegro/meshes/visual/*.obj a published hand's meshes
    package_data={p: DATA + [d + e for d in ("*/", "*/*/", "*/*/*/", "*/*/*/*/") for e in DATA]
                  for p in packages},
)

"""Demonstrations shipped by this package (the ``mantra.demonstrations`` entry points).

``demos/panda_like_box.yaml`` was recorded with::

    mantra grasp record --hand panda_like --object box_050_050_050 \
        -o src/mantra_example_plugin/demos/panda_like_box.yaml
"""

from pathlib import Path

PANDA_LIKE_BOX = Path(__file__).resolve().parent / "demos" / "panda_like_box.yaml"

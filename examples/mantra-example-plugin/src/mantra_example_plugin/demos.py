"""Demonstrations shipped by this package (registered in ``panda_like.mantra_register``).

``demos/panda_like_box.yaml`` was recorded with::

    mantra grasp record --hand panda_like --object box_040_060_100 \
        -o src/mantra_example_plugin/demos/panda_like_box.yaml

a top grasp of the 4 x 6 x 10 cm box across its 6 cm side, the fingertips 3 cm below the
top. The width a demonstration closes to matters: the hand-configuration model keeps the
synthesised grasps near it: this one lifts the 6 cm cylinder in 30 of 30 top-10 grasps
(three seeds), the same box grasped across its 4 cm side in 18 and the 5 cm cube in 16
(scripts/compare_with_wsg50.py).
"""

from pathlib import Path

PANDA_LIKE_BOX = Path(__file__).resolve().parent / "demos" / "panda_like_box.yaml"

"""Import pybullet without its "pybullet build time" banner on stderr.

The banner is printed by the C extension straight to file descriptor 2, so a CLI whose
error output is parsed (one line per problem) would start with it. The descriptor is
redirected to /dev/null for the duration of the import only.
"""

from __future__ import annotations

import os
import sys
from types import ModuleType


def import_pybullet() -> ModuleType:
    """``import pybullet`` with fd 2 silenced during the import."""
    if "pybullet" in sys.modules:
        return sys.modules["pybullet"]
    sys.stderr.flush()
    saved = os.dup(2)
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, 2)
        os.close(devnull)
        import pybullet
    finally:
        os.dup2(saved, 2)
        os.close(saved)
    return pybullet

"""The one place mantra imports open3d (lazily: it is an optional, heavy package).

open3d loads native libraries that a fresh Debian machine may not have
(``libusb-1.0.so.0``, ``libGL.so.1``, ``libgomp.so.1``, ``libEGL.so.1``): the import then
fails with an ``ImportError``/``OSError`` deep inside open3d. :func:`open3d` turns that, and
a missing open3d, into one :class:`~mantra.errors.BackendError` line that names what to
install, which the CLI prints without a traceback (exit status 2).
"""

from __future__ import annotations

import re
from types import ModuleType

from mantra.errors import BackendError

#: the Debian packages open3d needs at run time (scripts/bootstrap.sh installs them)
DEBIAN_PACKAGES = ("libusb-1.0-0", "libgl1", "libgomp1", "libegl1")


def open3d(purpose: str = "this") -> ModuleType:
    """Import and return open3d, or raise one BackendError that says how to get it.

    Parameters
    ----------
    purpose : str
        What needs it, for the message ("reading .pcd files", "depth rendering").
    """
    try:
        import open3d as o3d
    except ModuleNotFoundError as exc:
        if exc.name and exc.name.split(".")[0] != "open3d":
            raise _library_error(purpose, str(exc)) from None
        raise BackendError(
            f"{purpose} needs open3d, which is not installed; install it with: "
            "pip install -c requirements.lock 'mantra[vision]'"
        ) from None
    except (ImportError, OSError) as exc:
        raise _library_error(purpose, str(exc)) from None
    return o3d


def _library_error(purpose: str, detail: str) -> BackendError:
    m = re.search(r"([A-Za-z0-9_.+-]+\.so(?:\.[0-9]+)*)", detail)
    lib = f" ({m.group(1)} is missing)" if m else ""
    return BackendError(
        f"{purpose} needs open3d, which is installed but cannot load its system "
        f"libraries{lib}; install them with: sudo apt-get install {' '.join(DEBIAN_PACKAGES)}"
    )

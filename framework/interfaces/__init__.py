"""Interfaces of the component kinds, one module per kind.

Each module defines the ``Base<Kind>`` class every registered component of that kind
derives from. The registry enforces it at registration.
"""

from mantra.interfaces.backend import BaseBackend, SimulationBackend
from mantra.interfaces.density import BaseDensity
from mantra.interfaces.expert import BaseExpert
from mantra.interfaces.forward_model import BaseForwardModel
from mantra.interfaces.hand import BaseHand
from mantra.interfaces.sensor import BaseSensor
from mantra.interfaces.view_utility import BaseViewUtility

__all__ = [
    "BaseBackend",
    "BaseDensity",
    "BaseExpert",
    "BaseForwardModel",
    "BaseHand",
    "BaseSensor",
    "BaseViewUtility",
    "SimulationBackend",
]

"""emps: explicit MPS (E-MPS) particle simulation for river engineering."""

from .case import Case, load_case, parse_case
from .keys import CaseError
from .simulation import CONTACT_PERIOD_STEPS, DUMMY, FLUID, INFLOW, RIGID, WALL, BlowUp, Simulation
from .sweepfile import Sweep, load_sweep
from .version import __version__

__all__ = [
    "BlowUp",
    "Case",
    "CaseError",
    "Simulation",
    "load_case",
    "parse_case",
    "Sweep",
    "load_sweep",
    "FLUID",
    "WALL",
    "DUMMY",
    "RIGID",
    "INFLOW",
    "CONTACT_PERIOD_STEPS",
    "__version__",
]

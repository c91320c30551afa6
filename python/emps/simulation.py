"""`emps.Simulation`: a case's simulation, advanced from Python, its arrays as numpy."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np

from . import _core
from .case import Case, load_case
from .core_config import core_config
from .keys import CaseError

#: Raised by `Simulation.advance` after a step that blew up: `args[0]` says what, where and
#: when, `args[1]` is a dict of the facts (fault, value, id, kind, position, velocity, step, t).
BlowUp = _core.BlowUp

#: Steps of the water's settling before t = 0 between two calls of `Simulation`'s `settling`.
SETTLE_CHUNK = 200

FLUID, WALL, DUMMY, RIGID, INFLOW = (_core.KIND_FLUID, _core.KIND_WALL, _core.KIND_DUMMY, _core.KIND_RIGID, _core.KIND_INFLOW)
#: Time steps in one oscillation period of a block's face resting on a surface with the DEM
#: contacts: their stiffness, k = M ω_c² / N_f with ω_c = 2π / (this × Δt) (docs/model.md section 4).
CONTACT_PERIOD_STEPS: float = _core.CONTACT_PERIOD_STEPS


class Simulation:
    """A simulation of a validated case.

    >>> sim = Simulation("validation/dambreak/case.toml")
    >>> sim.advance(100)          # steps
    >>> sim.run_until(0.1)        # simulated seconds
    >>> sim.positions[sim.kinds == FLUID]

    The arrays are copies taken when read; their order changes between steps (the core sorts
    the particles by cell), `ids` labels each particle for good.
    """

    def __init__(self, case: Case | str | Path, settling: Callable[[int, int], None] | None = None):
        """The simulation of `case` at t = 0, its water settled first where the case asks
        (`numerics.initial_state`, docs/model.md eqs. 11d–e); `settling(done, total)` is called
        every `SETTLE_CHUNK` steps of that settling, for a progress bar."""
        self.case = case if isinstance(case, Case) else load_case(case)
        self._core = _unsettled_core(self.case)
        done, total = self.settling_steps
        while done < total:
            self.settle(SETTLE_CHUNK)
            done = min(done + SETTLE_CHUNK, total)
            if settling is not None:
                settling(done, total)

    @classmethod
    def unsettled(cls, case: Case | str | Path) -> Simulation:
        """The simulation of `case` with its water's settling before t = 0 still to go
        (`settle`, `settling_steps`); `Simulation(case)` is this settled to the end."""
        sim = cls.__new__(cls)
        sim.case = case if isinstance(case, Case) else load_case(case)
        sim._core = _unsettled_core(sim.case)
        return sim

    def settle(self, steps: int) -> None:
        """Up to `steps` more steps of the water's settling; after its last the clock is at 0.
        Raises ValueError if the water blew up while settling."""
        self._core.settle(int(steps))

    @property
    def settling_steps(self) -> tuple[int, int]:
        """The settling's steps done and in all; (0, 0) when there is none or it is over."""
        return self._core.settling_steps

    @classmethod
    def restore(cls, case: Case, state: bytes) -> Simulation:
        """The simulation of `case` in the state `snapshot()` returned (bit for bit)."""
        sim = cls.__new__(cls)
        sim.case = case
        sim._core = _core.Simulation.restore(core_config(case), state)
        return sim

    def snapshot(self) -> bytes:
        """The whole state, as bytes: `Simulation.restore(case, bytes)` goes on from it."""
        return self._core.snapshot()

    def advance(self, steps: int) -> None:
        """Advances by a number of steps; raises `BlowUp` (and stops) after a step that blew up."""
        self._core.advance(int(steps))

    def run_until(self, t: float) -> None:
        """Advances to the step nearest simulated time `t` (s)."""
        target = self.case.steps_for(t)
        if target > self.steps:
            self.advance(target - self.steps)

    @property
    def time(self) -> float:
        return self._core.time

    @property
    def steps(self) -> int:
        return self._core.steps

    def __len__(self) -> int:
        return len(self._core)

    @property
    def positions(self) -> np.ndarray:
        """(N, 2), m."""
        return self._core.positions()

    @property
    def velocities(self) -> np.ndarray:
        """(N, 2), m/s."""
        return self._core.velocities()

    @property
    def pressures(self) -> np.ndarray:
        """(N,), Pa."""
        return self._core.pressures()

    @property
    def number_densities(self) -> np.ndarray:
        """(N,), computed for fluid particles (0 for walls and dummies)."""
        return self._core.number_densities()

    @property
    def kinds(self) -> np.ndarray:
        """(N,), 0 fluid, 1 wall, 2 dummy, 3 rigid, 4 inflow."""
        return self._core.kinds()

    @property
    def ids(self) -> np.ndarray:
        return self._core.ids()

    @property
    def body_indices(self) -> np.ndarray:
        """(N,), the body of each rigid particle, -1 for the others."""
        return self._core.body_indices()

    @property
    def bodies(self) -> list[dict]:
        """Each rigid body's state: x, y (centroid, m), angle (rad), vx, vy (m/s), omega (rad/s),
        fx, fy (N/m), torque (N), friction (N/m), state (held, stuck, sliding, free), dx (m along
        the bed since release), contact, mass (kg/m), inertia (kg m²/m)."""
        return self._core.bodies()

    @property
    def n0(self) -> float:
        return self._core.n0

    @property
    def max_speed(self) -> float:
        """Largest fluid speed seen after any step so far, m/s."""
        return self._core.max_speed

    @property
    def acoustic_courant(self) -> float:
        return self._core.acoustic_courant

    @property
    def velocity_courant(self) -> float:
        """u_max Δt / l0 of the largest speed seen so far."""
        return self._core.velocity_courant

    @property
    def created(self) -> int:
        """Particles a channel's inflow created so far."""
        return self._core.created

    @property
    def removed(self) -> int:
        """Particles removed at a channel's sink so far (a fallen block's included)."""
        return self._core.removed

    @property
    def inlet_speed(self) -> float | None:
        """A channel's inlet velocity along the bed, m/s."""
        return self._core.inlet_speed

    def along_bed(self, xy: np.ndarray) -> np.ndarray:
        """Distance along the bed (from the inlet section of a channel), m, of points (N, 2)."""
        t = self._core.bed_tangent
        return xy[:, 0] * t[0] + xy[:, 1] * t[1]

    def above_bed(self, xy: np.ndarray) -> np.ndarray:
        """Height above the bed (normal to its first segment, from the bed's surface there), m,
        of points (N, 2)."""
        t = self._core.bed_tangent
        n = xy[:, 0] * -t[1] + xy[:, 1] * t[0]
        channel = self.case.geometry.channel
        if channel is None or not channel.bed_profile:
            return n
        return n - np.array([channel.bed_at(s) for s in self.along_bed(xy)])

    @property
    def memory_bytes(self) -> int:
        return self._core.memory_bytes

    def stage_seconds(self) -> dict[str, float]:
        return self._core.stage_seconds()

    @property
    def neighbor_sorts(self) -> int:
        """Sorts of the neighbour search since the simulation was built (or restored)."""
        return self._core.neighbor_sorts()


def _unsettled_core(case: Case) -> _core.Simulation:
    """The core's simulation of `case`, unsettled. A bound only the core checks (the settling's
    steps, the particle sites of a laid-out geometry), broken, is the case file's error: its key
    and value named, as the case's own checks name theirs."""
    try:
        return _core.Simulation.unsettled(core_config(case))
    except ValueError as exc:
        key, _, allowed = str(exc).partition(": ")
        value = case.model_dump(mode="json")
        for part in key.split("."):
            value = value.get(part) if isinstance(value, dict) else None
        if value is None or isinstance(value, (dict, list)):
            raise CaseError(case.source, "", None, str(exc)) from None
        raise CaseError(case.source, key, value, allowed) from None

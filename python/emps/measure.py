"""Quantities measured on a simulation's state, one function per column of `timeseries.csv`."""

from __future__ import annotations

from typing import Callable

import numpy as np

from .simulation import FLUID, Simulation


def _fluid(sim: Simulation) -> tuple[np.ndarray, np.ndarray]:
    f = sim.kinds == FLUID
    return sim.positions[f], sim.velocities[f]


def front_x(sim: Simulation) -> float:
    """Surge-front position, m from the tank's left (back) wall: the largest x of a fluid
    particle centre."""
    x, _ = _fluid(sim)
    return float(x[:, 0].max() - sim.case.geometry.tank.x[0]) if len(x) else float("nan")


def height(sim: Simulation) -> float:
    """Water height at the back wall, m above the tank bottom: the top of the water column in
    the strip within two particle spacings of the left wall, climbing from the bottom and
    stopping at the first vertical gap wider than two spacings (so that splashes above do not
    count), plus half a spacing (the top particle's extent)."""
    x, _ = _fluid(sim)
    l0 = sim.case.numerics.particle_spacing
    tank = sim.case.geometry.tank
    ys = np.sort(x[x[:, 0] < tank.x[0] + 2 * l0, 1])
    if len(ys) == 0 or ys[0] - tank.y[0] > 2 * l0:
        return 0.0
    gaps = np.nonzero(np.diff(ys) > 2 * l0)[0]
    top = ys[gaps[0]] if len(gaps) else ys[-1]
    return float(top - tank.y[0] + 0.5 * l0)


def kinetic_energy(sim: Simulation) -> float:
    """Kinetic energy of the fluid, J per m of width: Σ ½ ρ0 l0² |u|²."""
    _, u = _fluid(sim)
    l0 = sim.case.numerics.particle_spacing
    return float(0.5 * sim.case.fluid.density * l0 * l0 * np.sum(u * u))


def mean_speed(sim: Simulation) -> float:
    """Mean fluid speed, m/s."""
    _, u = _fluid(sim)
    return float(np.mean(np.hypot(u[:, 0], u[:, 1]))) if len(u) else 0.0


def max_speed(sim: Simulation) -> float:
    """Largest fluid speed now, m/s."""
    _, u = _fluid(sim)
    return float(np.max(np.hypot(u[:, 0], u[:, 1]))) if len(u) else 0.0


def particles(sim: Simulation) -> int:
    """Number of particles, of every kind."""
    return len(sim)


MEASUREMENTS: dict[str, Callable[[Simulation], float]] = {
    "front_x": front_x,
    "height": height,
    "kinetic_energy": kinetic_energy,
    "mean_speed": mean_speed,
    "max_speed": max_speed,
    "particles": particles,
}

"""Quantities measured on a simulation's state, one per column of `timeseries.csv`:
:data:`MEASUREMENTS` takes each name of the catalogue (`catalogue.MEASURED`, what a case's
`output.measurements` may name), the gauges' levels and the probes' pressures."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from .simulation import FLUID, INFLOW, Simulation


def _fluid(sim: Simulation) -> tuple[np.ndarray, np.ndarray]:
    f = sim.kinds == FLUID
    return sim.positions[f], sim.velocities[f]


def front_x(sim: Simulation) -> float:
    """Surge-front position, m from the tank's left (back) wall: the largest x of a fluid
    particle centre."""
    x, _ = _fluid(sim)
    return float(x[:, 0].max() - sim.case.geometry.tank.x[0]) if len(x) else float("nan")


def _column_top(heights: np.ndarray, l0: float) -> float:
    """The top of a column of water from the heights of its particles over the bottom: climbing
    from the bottom and stopping at the first vertical gap wider than two spacings (so that
    splashes above do not count), plus half a spacing (the top particle's extent); 0 when the
    lowest particle is more than two spacings up (the bottom is dry)."""
    ys = np.sort(heights)
    if len(ys) == 0 or ys[0] > 2 * l0:
        return 0.0
    gaps = np.nonzero(np.diff(ys) > 2 * l0)[0]
    return float((ys[gaps[0]] if len(gaps) else ys[-1]) + 0.5 * l0)


def height(sim: Simulation) -> float:
    """Water height at the back wall, m above the tank bottom: the top (:func:`_column_top`) of
    the water in the strip within two particle spacings of the left wall."""
    x, _ = _fluid(sim)
    tank = sim.case.geometry.tank
    return _column_top(x[x[:, 0] < tank.x[0] + 2 * sim.case.numerics.particle_spacing, 1] - tank.y[0], sim.case.numerics.particle_spacing)


def levels(sim: Simulation) -> dict[str, float]:
    """The gauges' water levels (`output.gauges`), m over the tank's bottom or the bed: the top
    (:func:`_column_top`) of the water within one spacing of each gauge's x (in a channel, its
    distance along the bed)."""
    gauges = sim.case.output.gauges
    if not gauges:
        return {}
    x, _ = _fluid(sim)
    l0 = sim.case.numerics.particle_spacing
    tank = sim.case.geometry.tank
    s, n = (x[:, 0], x[:, 1] - tank.y[0]) if tank is not None else (sim.along_bed(x), sim.above_bed(x))
    return {f"level_{g.name}": _column_top(n[np.abs(s - g.x) <= l0], l0) for g in gauges}


def probe_pressures(sim: Simulation) -> dict[str, float]:
    """The probes' pressures (`output.probes`), Pa: the water particles' pressures within the
    influence radius re of each point, weighted by Wendland's function (1 − q)⁴ (1 + 4q), q = r / re
    (docs/model.md eq. 9b); 0 where no water particle is that near (a dry sensor reads the
    atmosphere's)."""
    probes = sim.case.output.probes
    if not probes:
        return {}
    f = sim.kinds == FLUID
    x, pressure = sim.positions[f], sim.pressures[f]
    re = sim.case.numerics.re
    out = {}
    for pr in probes:
        q = np.hypot(x[:, 0] - pr.point[0], x[:, 1] - pr.point[1]) / re
        near = q < 1
        w = (1 - q[near]) ** 4 * (1 + 4 * q[near])
        out[f"pressure_{pr.name}"] = float(np.sum(w * pressure[near]) / np.sum(w)) if near.any() else 0.0
    return out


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


def created(sim: Simulation) -> int:
    """Particles a channel's inflow has created since the start."""
    return sim.created


def removed(sim: Simulation) -> int:
    """Particles removed at a channel's sink since the start (a fallen block's included)."""
    return sim.removed


#: The function that takes each measurement of the catalogue (`catalogue.MEASURED`) from the
#: state; None for the discharges, which :class:`Discharge` takes over an interval.
MEASUREMENTS: dict[str, Callable[[Simulation], float] | None] = {
    "front_x": front_x,
    "height": height,
    "kinetic_energy": kinetic_energy,
    "mean_speed": mean_speed,
    "max_speed": max_speed,
    "particles": particles,
    "discharge_in": None,
    "discharge_mid": None,
    "discharge_out": None,
    "created": created,
    "removed": removed,
}


class Discharge:
    """Discharges per unit width of a channel over the interval since the previous call, m²/s:
    `discharge_in` from the particles the inflow created (each carries l0² of water), and
    `discharge_mid` (at half the bed length) and `discharge_out` (at the end of the bed) from
    the particles that crossed the section downstream minus those that crossed it upstream,
    followed by id between the two calls. The first call gives NaN."""

    def __init__(self, sim: Simulation):
        self.l0 = sim.case.numerics.particle_spacing
        length = sim.case.geometry.channel.length
        self.sections = {"discharge_mid": 0.5 * length, "discharge_out": length}
        self.previous: tuple[float, int, np.ndarray, np.ndarray] | None = None

    def __call__(self, sim: Simulation) -> dict[str, float]:
        water = (sim.kinds == FLUID) | (sim.kinds == INFLOW)
        ids = sim.ids[water]
        order = np.argsort(ids)
        ids, s = ids[order], sim.along_bed(sim.positions[water])[order]
        out = {"discharge_in": float("nan"), **{k: float("nan") for k in self.sections}}
        if self.previous is not None:
            t0, created0, ids0, s0 = self.previous
            dt = sim.time - t0
            if dt > 0:
                area = self.l0 * self.l0
                out["discharge_in"] = (sim.created - created0) * area / dt
                _, a, b = np.intersect1d(ids0, ids, assume_unique=True, return_indices=True)
                before, after = s0[a], s[b]
                for key, section in self.sections.items():
                    net = np.count_nonzero((before < section) & (after >= section)) - np.count_nonzero(
                        (before >= section) & (after < section)
                    )
                    out[key] = net * area / dt
        self.previous = (sim.time, sim.created, ids, s)
        return out


class Measurements:
    """The case's `output.measurements`, gauges and probes, taken together at each output time."""

    def __init__(self, sim: Simulation):
        self.names = list(sim.case.output.measurements)
        self.discharge = Discharge(sim) if any(MEASUREMENTS[n] is None for n in self.names) else None

    def __call__(self, sim: Simulation) -> dict[str, float]:
        flows = self.discharge(sim) if self.discharge else {}
        taken = {n: flows[n] if MEASUREMENTS[n] is None else MEASUREMENTS[n](sim) for n in self.names}
        return {"t": sim.time, **taken, **levels(sim), **probe_pressures(sim)}


class DepthProfile:
    """Water depth along a channel, averaged over the series outputs in a time window: per bin of
    two spacings along the bed, the height above the bed of the highest fluid particle plus half
    a spacing, m. Bins with no water at an output count as depth 0 there."""

    def __init__(self, sim: Simulation, window: tuple[float, float]):
        self.l0 = sim.case.numerics.particle_spacing
        self.window = window
        length = sim.case.geometry.channel.length
        self.edges = np.arange(0.0, length + 1e-9, 2 * self.l0)
        self.sum = np.zeros(len(self.edges) - 1)
        self.samples = 0

    def __call__(self, sim: Simulation) -> None:
        if not self.window[0] - 1e-9 <= sim.time <= self.window[1] + 1e-9:
            return
        xy = sim.positions[sim.kinds == FLUID]
        s, n = sim.along_bed(xy), sim.above_bed(xy)
        k = np.digitize(s, self.edges) - 1
        ok = (k >= 0) & (k < len(self.sum))
        top = np.zeros(len(self.sum))
        np.maximum.at(top, k[ok], n[ok] + 0.5 * self.l0)
        self.sum += top
        self.samples += 1

    def rows(self) -> list[dict]:
        mid = 0.5 * (self.edges[1:] + self.edges[:-1])
        depth = self.sum / max(self.samples, 1)
        return [{"s": float(a), "depth": float(d)} for a, d in zip(mid, depth)]

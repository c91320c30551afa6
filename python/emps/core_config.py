"""A validated case translated for the Rust core: exactly the physics, in SI, with the values that
follow from the case derived (`derived.py`: the influence radius from the weight, the collision
distance from the spacing, a channel's inflow depth from its discharge, each block's slip-filter
time; and the bed profile with its end sill, the perturbation's displacement in metres, a tank's
absorbers as stretches). The numerical model's name is not passed: its values are."""

from __future__ import annotations

from .case import Case
from .derived import slip_filter_time


def core_config(case: Case) -> dict:
    """The dict the core deserialises (`Config` in crates/emps-core/src/config.rs)."""
    n = case.numerics
    return {
        "fluid": case.fluid.model_dump(),
        "numerics": {
            "particle_spacing": n.particle_spacing,
            "influence_radius": n.re,
            "weight": n.weight,
            "time_step": n.time_step,
            "pressure_gradient": n.pressure_gradient,
            "wall_pressure": n.wall_pressure,
            "rigid_pressure": n.rigid_pressure,
            "initial_state": n.initial_state,
            "rigid_gradient": n.rigid_gradient,
            "particle_shifting": n.particle_shifting,
            "collision_distance": n.collision,
            "collision_restitution": n.collision_restitution,
            "artificial_viscosity": n.artificial_viscosity,
        },
        "geometry": _geometry(case),
        "blocks": [b.model_dump() | {"slip_filter_time": slip_filter_time(case, b)} for b in case.all_blocks],
        "contact": case.contact.model_dump(),
    } | _perturbation(case)


def _perturbation(case: Case) -> dict:
    """An ensemble member's displacement (docs/model.md eq. 11f), in m; no key for a case that is
    not a member."""
    p = case.perturbation
    return {} if p is None else {"perturbation": {"seed": p.seed, "displacement": p.amplitude * case.numerics.particle_spacing}}


def _geometry(case: Case) -> dict:
    g = case.geometry
    if g.channel is not None:
        ch = g.channel.model_dump(exclude={"outlet", "sill_height", "sill_length"})
        ch["inflow_depth"] = g.channel.depth_in(case.gravity)
        ch["profile"] = g.channel.bed_profile
        ch["water"] = [w.model_dump() for w in g.water]
        return {"channel": ch}
    (x0, x1) = g.tank.x
    absorbers = [
        {"start": x0 + a.length, "end": x0, "rate": a.rate} if a.end == "left" else {"start": x1 - a.length, "end": x1, "rate": a.rate}
        for a in g.absorbers
    ]
    water = [w.model_dump(exclude={"level_surface", "velocity"}) for w in g.water]
    return {"tank": {"walls": g.tank.model_dump(), "water": water, "absorbers": absorbers}}

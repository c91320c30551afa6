"""`emps check`: what a valid case will do, before it runs: its particles, steps, Courant numbers,
outputs, and its run time measured over a few steps on this machine."""

from __future__ import annotations

import math
import time

from . import _core
from .case import Case
from .case_models import NUMERICAL_MODELS
from .derived import slip_filter_time, water_depth
from .keys import as_written
from .simulation import DUMMY, FLUID, INFLOW, RIGID, WALL, Simulation

# The run-time estimate: steps run first and not timed (the neighbour grid's first sort, the
# buffers' allocation and the thread pool's start, which a run pays once), then steps timed in
# chunks until PROBE_SECONDS of wall time or PROBE_MAX_STEPS have passed.
WARM_UP_STEPS = 20
PROBE_SECONDS = 1.0
PROBE_CHUNK = 10
PROBE_MAX_STEPS = 2000
# Bytes of a frame per particle, measured on the paper cases' frames (VTU, binary arrays: positions,
# velocity, pressure, number density, kind, id, body), for the disk estimate.
FRAME_BYTES_PER_PARTICLE = 55


def _fluid_speed(case: Case) -> tuple[float, str]:
    """A speed the flow will reach, m/s, and what it is: the inlet speed of a channel or the
    free-fall speed over the water's height in a tank."""
    g = case.gravity
    if case.geometry.channel is not None:
        ch = case.geometry.channel
        depth = ch.depth_in(g)
        return ch.discharge / depth, "inlet speed"
    height = max(w.y[1] for w in case.geometry.water) - min(w.y[0] for w in case.geometry.water)
    return math.sqrt(2 * g * height), "free fall over the water's height"


def numerical_keys(case: Case) -> list[tuple[str, str, str]]:
    """Every numerical key of the case, resolved: (key, value as TOML writes it, where it came
    from: the case file, the model, or derived with its formula)."""
    model = case.numerics.model
    out = [("numerics.model", as_written(model), "the case file" if "numerics.model" in case.given else "the default")]
    for table, values in NUMERICAL_MODELS[model].items():
        for k in values:
            key = f"{table}.{k}"
            out.append((key, as_written(getattr(getattr(case, table), k)), "the case file" if key in case.given else f"model '{model}'"))
    n = case.numerics
    for key, value, formula in (
        ("numerics.influence_radius", n.re, "3.1 l0 with Wendland's weight, 2.1 l0 with the paper's"),
        ("numerics.collision_distance", n.collision, "0.8 l0"),
    ):
        out.append((key, f"{value:g}", "the case file" if key in case.given else f"derived: {formula}"))
    for k, b in enumerate(case.all_blocks):
        tau = slip_filter_time(case, b)
        if b.slip_filter_time is not None:
            how = "the case file"
        else:
            how = f"derived: 2 H / c, H = {water_depth(case, b):.4g} m" if tau > 0 else f"model '{model}': none"
        out.append((f"{case.block_key(k)}.slip_filter_time", f"{tau:g}", how))
    return out


def check_case(case: Case) -> dict:
    """Builds the case's particles and advances a few steps (of the water's settling before t = 0,
    where the case asks for it); returns the facts `emps check` prints."""
    sim = Simulation.unsettled(case)
    settling = sim.settling_steps[1]
    kinds = sim.kinds
    counts = {
        name: int((kinds == k).sum())
        for name, k in (("fluid", FLUID), ("wall", WALL), ("dummy", DUMMY), ("rigid", RIGID), ("inflow", INFLOW))
    }
    n = len(sim)
    n_num = case.numerics
    steps = case.steps_for(case.case.end_time)
    rate, probe = _rate(sim, settling or steps, bool(settling))
    speed, speed_is = _fluid_speed(case)
    frames = steps // case.steps_for(case.output.frame_interval) + 1
    return {
        "case": case.case.name,
        "geometry": "channel" if case.geometry.channel is not None else "tank",
        "particles": counts | {"total": n},
        "blocks": len(case.all_blocks),
        "contact": f"DEM contacts (e = {case.contact.restitution:g})" if case.contact.model == "dem" else "the paper's contact model",
        "bed": _bed(case.geometry.channel),
        "particle_spacing_m": n_num.particle_spacing,
        "influence_radius_over_spacing": n_num.re / n_num.particle_spacing,
        "time_step_s": n_num.time_step,
        "end_time_s": case.case.end_time,
        "steps": steps,
        "settling_steps": settling,
        "acoustic_courant": case.acoustic_courant,
        "courant_limit": n_num.courant_limit,
        "flow_speed_m_s": speed,
        "flow_speed_is": speed_is,
        "velocity_courant": speed * n_num.time_step / n_num.particle_spacing,
        "viscous_number": case.fluid.kinematic_viscosity * n_num.time_step / n_num.particle_spacing / n_num.particle_spacing,
        "frames": frames,
        "frames_bytes": frames * n * FRAME_BYTES_PER_PARTICLE,
        "threads": _core.threads(),
        "probe_steps": probe,
        "particle_steps_per_second": rate,
        "estimated_run_s": n * (steps + settling) / rate,
        "numerical_keys": numerical_keys(case),
    }


def _rate(sim: Simulation, available: int, settling: bool) -> tuple[float, int]:
    """Particle-steps per second of `sim` on this machine, and the steps timed: after
    WARM_UP_STEPS untimed, chunks of PROBE_CHUNK steps until PROBE_SECONDS or PROBE_MAX_STEPS (or
    the `available` steps, of the settling before t = 0 where `settling`, which steps as the run
    does from rest, or of the run)."""
    step = sim.settle if settling else sim.advance
    warm = min(WARM_UP_STEPS, available // 2)
    step(warm)
    left = min(available - warm, PROBE_MAX_STEPS)
    done, t0 = 0, time.perf_counter()
    while done < max(left, 1) and (time.perf_counter() - t0 < PROBE_SECONDS or done == 0):
        k = max(min(PROBE_CHUNK, left - done), 1)
        step(k)
        done += k
    return len(sim) * done / max(time.perf_counter() - t0, 1e-9), done


def _duration(seconds: float) -> str:
    if seconds < 120:
        return f"{seconds:.0f} s"
    if seconds < 7200:
        return f"{seconds / 60:.0f} min"
    return f"{seconds / 3600:.1f} h"


def format_check(source: str, c: dict) -> str:
    """The one-screen summary of `check_case`."""
    p = c["particles"]
    kinds = ", ".join(f"{v:,} {k}" for k, v in p.items() if k != "total" and v)
    lines = [
        f"{source}: valid ({c['geometry']}, case '{c['case']}')",
        f"  particles      {p['total']:,} ({kinds}); {c['blocks']} block(s)" + (f" with {c['contact']}" if c["blocks"] else ""),
        *([f"  bed            {c['bed']}"] if c["bed"] else []),
        f"  resolution     l0 = {c['particle_spacing_m']:g} m, re = {c['influence_radius_over_spacing']:.2f} l0",
        f"  time           Δt = {c['time_step_s']:g} s to {c['end_time_s']:g} s: {c['steps']:,} steps"
        + (f", after {c['settling_steps']:,} settling the water before t = 0" if c["settling_steps"] else ""),
        f"  Courant        acoustic c·Δt/l0 = {c['acoustic_courant']:.3g} (limit {c['courant_limit']:g}); "
        f"velocity u·Δt/l0 = {c['velocity_courant']:.3g} at u = {c['flow_speed_m_s']:.2f} m/s ({c['flow_speed_is']})",
        f"  viscosity      ν·Δt/l0² = {c['viscous_number']:.2g}",
        f"  outputs        {c['frames']:,} frames, about {c['frames_bytes'] / 1e6:,.0f} MB",
        f"  run time       about {_duration(c['estimated_run_s'])} on {c['threads']} thread(s) "
        f"({c['particle_steps_per_second'] / 1e6:.1f} M particle-steps/s over {c['probe_steps']} steps; "
        "it varies with the flow)",
        "  numerics       each key, resolved, and where it came from:",
        *_keys_table(c["numerical_keys"]),
    ]
    return "\n".join(lines)


def _keys_table(rows: list[tuple[str, str, str]], most_blocks: int = 5) -> list[str]:
    """The resolved numerical keys, one a line; past `most_blocks` blocks' slip filters, a count."""
    shown, blocks = [], 0
    for key, value, origin in rows:
        if key.endswith(".slip_filter_time"):
            blocks += 1
            if blocks > most_blocks:
                continue
        shown.append((key, value, origin))
    width = max(len(k) for k, _, _ in shown)
    lines = [f"    {k:<{width}} = {v:<22} {o}" for k, v, o in shown]
    if blocks > most_blocks:
        lines.append(f"    (and the slip filters of {blocks - most_blocks} more blocks)")
    return lines


def _bed(channel) -> str | None:
    """A channel's bed in words: its profile and its end sill, if any."""
    if channel is None or not channel.bed_profile:
        return None
    parts = [f"profile of {len(channel.profile)} points, lowest {channel.lowest:g} m"] if channel.profile else []
    if channel.outlet == "sill":
        parts.append(f"an end sill {channel.sill_height:g} m high, its crest {channel.sill_length:g} m long")
    return "; ".join(parts)

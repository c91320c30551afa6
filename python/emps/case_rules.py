"""The rules of the schema that join tables: the Courant number with the spacing and the sound
speed, the geometry with the spacing, the blocks with the lattice, the domain and each other, and
the outputs with the domain and the run. Each rule has its one owner here (or, for a rule within a
table, beside that table's keys); :class:`emps.case.Case` calls them in the order below, and each
raises a :class:`~emps.keys.Rule` naming the key at fault. The core keeps guards of its own, which
a case validated here never reaches (tests/test_guards.py)."""

from __future__ import annotations

import math
from typing import Protocol

from .case_blocks import BlockSection, overlap
from .case_geometry import GeometrySection
from .case_numerics import FluidSection, NumericsSection
from .case_output import OutputSection
from .catalogue import where_measured
from .keys import MAX_SITES, Rule, whole


class Sections(Protocol):
    """What the rules read of a case (:class:`emps.case.Case`)."""

    fluid: FluidSection
    numerics: NumericsSection
    geometry: GeometrySection
    output: OutputSection

    @property
    def case(self): ...
    @property
    def block_rows(self) -> list: ...
    @property
    def all_blocks(self) -> list[BlockSection]: ...
    @property
    def gravity(self) -> float: ...
    @property
    def acoustic_courant(self) -> float: ...
    def block_key(self, k: int) -> str: ...


def courant_and_geometry(case: Sections) -> None:
    """The acoustic Courant number within its limit; exactly one of a tank or a channel, each
    checked as such."""
    n, g = case.numerics, case.geometry
    if case.acoustic_courant > n.courant_limit:
        dt_max = n.courant_limit * n.particle_spacing / case.fluid.sound_speed
        raise Rule(
            "numerics.time_step",
            n.time_step,
            f"the acoustic Courant number c·Δt/l0 = {case.acoustic_courant:.3g} exceeds numerics.courant_limit = "
            f"{n.courant_limit}; use a time step of at most {dt_max:.3g} s",
        )
    if (g.tank is None) == (g.channel is None):
        raise Rule(
            "geometry",
            sorted(k for k in ("tank", "channel") if getattr(g, k) is not None),
            "give exactly one of [geometry.tank] (with [[geometry.water]]) or [geometry.channel]",
        )
    if g.tank is not None:
        check_tank(case)
    else:
        check_channel(case)


def blocks_on_the_lattice(case: Sections) -> None:
    """Rows whose gaps and stagger keep the blocks on the lattice; blocks of whole spacings that
    do not overlap."""
    l0 = case.numerics.particle_spacing
    for r, row in enumerate(case.block_rows):
        if not whole(row.gap, l0):
            raise Rule(
                f"block_rows[{r}].gap",
                row.gap,
                f"must be a whole number of particle spacings ({l0} m), so that the blocks stay on the particles' lattice",
            )
        if row.stagger and not whole(0.5 * (row.length + row.gap), l0):
            raise Rule(
                f"block_rows[{r}].stagger",
                True,
                f"shifts every other layer by half of length + gap ({0.5 * (row.length + row.gap):.4g} m), which must be a whole "
                f"number of particle spacings ({l0} m): make length + gap an even number of spacings",
            )
    blocks = case.all_blocks
    if len(blocks) > 10_000:
        raise Rule("block_rows", len(blocks), "at most 10,000 blocks in a case")
    for k, b in enumerate(blocks):
        name = case.block_key(k)
        for side in ("length", "height"):
            v = getattr(b, side)
            if not whole(v, l0) or round(v / l0) < 1:
                raise Rule(f"{name}.{side}", v, f"must be a whole number of particle spacings ({l0} m), at least one")
        for m, other in enumerate(blocks[:k]):
            if overlap(b, other):
                raise Rule(f"{name}.centroid", b.centroid, f"the block overlaps {case.block_key(m)}")


def outputs(case: Sections) -> None:
    """Measurements where they are taken, distinct names, gauges and probes in the domain,
    intervals within the run."""
    n, o, end = case.numerics, case.output, case.case.end_time
    where = "channel" if case.geometry.channel is not None else "tank"
    for name in o.measurements:
        if where_measured(name) not in ("any", where):
            raise Rule("output.measurements", o.measurements, f"'{name}' is measured only in a {where_measured(name)}")
    for what, items in (("gauges", o.gauges), ("probes", o.probes)):
        names = [g.name for g in items]
        for k, name in enumerate(names):
            if name in names[:k]:
                raise Rule(f"output.{what}[{k}].name", name, f"must differ from the other {what}' names")
    extent = gauge_extent(case)
    for k, g in enumerate(o.gauges):
        if not extent[0] <= g.x <= extent[1]:
            raise Rule(f"output.gauges[{k}].x", g.x, f"must lie within [{extent[0]}, {extent[1]}] m ({where})")
    tank = case.geometry.tank
    for k, pr in enumerate(o.probes):
        if tank is not None and not (tank.x[0] <= pr.point[0] <= tank.x[1] and tank.y[0] <= pr.point[1] <= tank.y[1]):
            raise Rule(f"output.probes[{k}].point", pr.point, f"must lie in the tank, x in {tank.x} and y in {tank.y} m")
    for k in ("series_interval", "frame_interval"):
        v = getattr(o, k)
        if v < n.time_step:
            raise Rule(f"output.{k}", v, f"must be at least numerics.time_step ({n.time_step} s)")
    if o.series_interval > end:
        raise Rule("output.series_interval", o.series_interval, f"must be at most case.end_time ({end} s)")
    if o.profile_window is not None and not (0 <= o.profile_window[0] < o.profile_window[1] <= end):
        raise Rule("output.profile_window", o.profile_window, f"must be [start, end] with 0 <= start < end <= case.end_time ({end} s)")
    if not math.isfinite(end / n.time_step) or end / n.time_step > 1e9:
        raise Rule("case.end_time", end, "needs more than 1e9 steps; use a shorter end time or a larger time step")


def gauge_extent(case: Sections) -> tuple[float, float]:
    """Where a gauge may stand: a tank's x range, or a channel's bed from the inlet to its end, m."""
    tank, channel = case.geometry.tank, case.geometry.channel
    return (tank.x[0], tank.x[1]) if tank is not None else (0.0, channel.length)


def check_size(case: Sections, key: str, value: object, area: float) -> None:
    """A domain of `area` that fits in memory at the case's spacing."""
    l0 = case.numerics.particle_spacing
    sites = area / l0 / l0  # (l0 ** 2 overflows for a huge l0)
    if not sites <= MAX_SITES:
        raise Rule(
            key,
            value,
            f"makes a domain of {sites:.3g} particle spacings squared; at most {MAX_SITES:.0e} fit in memory (about 12 GB): use a "
            "larger numerics.particle_spacing or a smaller domain (tank, or channel length, back_wall_height and sink_depth)",
        )


def check_tank(case: Sections) -> None:
    """A tank of whole spacings, its water blocks and blocks inside it, absorbers shorter than it."""
    t, l0 = case.geometry.tank, case.numerics.particle_spacing
    # The neighbour grid spans the tank and as much again above it, for splashes.
    check_size(case, "numerics.particle_spacing", l0, (t.x[1] - t.x[0]) * 2 * (t.y[1] - t.y[0]))
    if not case.geometry.water:
        raise Rule("geometry.water", [], "a tank needs at least one [[geometry.water]] block")
    for axis, (lo, hi) in (("x", t.x), ("y", t.y)):
        cells = (hi - lo) / l0
        if abs(cells - round(cells)) > 1e-6 * max(1.0, cells) or round(cells) < 2:
            raise Rule(
                f"geometry.tank.{axis}",
                [lo, hi],
                f"the tank's size along {axis} must be a whole number (at least 2) of particle spacings ({l0} m)",
            )
    for k, w in enumerate(case.geometry.water):
        if w.level_surface:
            raise Rule(
                f"geometry.water[{k}].level_surface", True, "applies only in a channel (in a tank a water block's top is level already)"
            )
        if any(w.velocity):
            raise Rule(f"geometry.water[{k}].velocity", w.velocity, "applies only in a channel (in a tank the water starts at rest)")
        for axis in ("x", "y"):
            lo, hi = getattr(w, axis)
            tlo, thi = getattr(t, axis)
            if lo < tlo - 1e-12 or hi > thi + 1e-12:
                raise Rule(
                    f"geometry.water[{k}].{axis}", [lo, hi], f"the water block must lie inside the tank ({axis} within [{tlo}, {thi}])"
                )
            if hi - lo < l0:
                raise Rule(f"geometry.water[{k}].{axis}", [lo, hi], f"the water block must be at least one particle spacing ({l0} m) thick")
    for k, a in enumerate(case.geometry.absorbers):
        if a.length >= t.x[1] - t.x[0]:
            raise Rule(f"geometry.absorbers[{k}].length", a.length, f"must be shorter than the tank ({t.x[1] - t.x[0]:g} m)")
    top = t.y[1] + (t.y[1] - t.y[0])  # the tank and as much room above it (a block may be dropped in)
    for k, b in enumerate(case.all_blocks):
        for cx, cy in b.corners():
            if not (t.x[0] - 1e-9 <= cx <= t.x[1] + 1e-9 and t.y[0] - 1e-9 <= cy <= top + 1e-9):
                raise Rule(
                    f"{case.block_key(k)}.centroid",
                    b.centroid,
                    f"the block (corner at ({cx:.4g}, {cy:.4g}) m) must lie inside the tank, between x = {t.x[0]} and {t.x[1]}, "
                    f"above its bottom y = {t.y[0]} and below y = {top:.4g} (its height again above its top)",
                )


def check_channel(case: Sections) -> None:
    """A channel's profile and sill on the lattice, its water on the bed, an inflow that the
    spacing and the time step resolve, its blocks on the bed."""
    c, l0 = case.geometry.channel, case.numerics.particle_spacing
    if case.geometry.absorbers:
        raise Rule("geometry.absorbers", [a.model_dump() for a in case.geometry.absorbers], "apply to a tank only")
    # The channel's domain: from the back wall to past the sink (length + 2 sink_depth), from
    # the sink up to the back wall's top.
    check_size(
        case,
        "numerics.particle_spacing",
        l0,
        (c.length + 2 * c.sink_depth) * (c.back_wall_height + c.slope * c.length + c.sink_depth - c.lowest),
    )
    for k, q in enumerate(c.profile or []):
        if not all(whole(v, l0) for v in q):
            raise Rule(f"geometry.channel.profile[{k}]", q, f"must lie on the particles' lattice: whole numbers of spacings ({l0} m)")
        if q[1] > c.back_wall_height:
            raise Rule(
                f"geometry.channel.profile[{k}]",
                q,
                f"rises above the back wall's top (geometry.channel.back_wall_height = {c.back_wall_height} m)",
            )
    if c.outlet == "sill":
        for k in ("sill_height", "sill_length"):
            if not whole(getattr(c, k), l0):
                raise Rule(f"geometry.channel.{k}", getattr(c, k), f"must be a whole number of particle spacings ({l0} m)")
        foot = c.bed_profile[-3]
        if not whole(foot[1], l0):
            raise Rule(
                "geometry.channel.sill_length",
                c.sill_length,
                f"puts the sill's face where the bed (n = {foot[1]:.4g} m at s = {foot[0]:.4g} m) is off the particles' lattice",
            )
        if c.bed_profile[-1][1] > c.back_wall_height:
            raise Rule(
                "geometry.channel.sill_height",
                c.sill_height,
                f"its crest rises above the back wall's top (geometry.channel.back_wall_height = {c.back_wall_height} m)",
            )
    for k, w in enumerate(case.geometry.water):
        if w.x[0] < -1e-12 or w.x[1] > c.length + 1e-12:
            raise Rule(
                f"geometry.water[{k}].x",
                w.x,
                f"in a channel x is the distance along the bed from the inlet section; the water block must lie within [0, {c.length}]",
            )
        if w.y[0] < c.lowest - 1e-12:
            raise Rule(
                f"geometry.water[{k}].y",
                w.y,
                "in a channel y is the height above the bed (the line of its first segment, for a profile); "
                f"the water block must not reach below the bed's lowest point (y >= {c.lowest})",
            )
        if w.y[1] > c.back_wall_height + 1e-12:
            raise Rule(
                f"geometry.water[{k}].y",
                w.y,
                f"the water block's top must not be above geometry.channel.back_wall_height ({c.back_wall_height} m): "
                "it would spill over the back wall",
            )
        if any(w.velocity) and case.numerics.initial_state != "lattice":
            raise Rule(
                f"geometry.water[{k}].velocity",
                w.velocity,
                f"a moving start needs numerics.initial_state = 'lattice' ('{case.numerics.initial_state}' settles the water at rest "
                "before t = 0)",
            )
        for axis in ("x", "y"):
            lo, hi = getattr(w, axis)
            if hi - lo < l0:
                raise Rule(f"geometry.water[{k}].{axis}", [lo, hi], f"the water block must be at least one particle spacing ({l0} m) thick")
    if not whole(c.length, l0):
        raise Rule("geometry.channel.length", c.length, f"must be a whole number of particle spacings ({l0} m)")
    h = c.depth_in(case.gravity)
    if h < l0:
        raise Rule("geometry.channel.inflow_depth", h, f"must be at least one particle spacing ({l0} m)")
    if c.back_wall_height < h:
        raise Rule("geometry.channel.back_wall_height", c.back_wall_height, f"must be at least the inflow depth ({h:.4g} m)")
    inflow_courant = c.discharge / h * case.numerics.time_step / l0
    if inflow_courant > case.numerics.courant_limit:
        raise Rule(
            "geometry.channel.discharge",
            c.discharge,
            f"makes an inflow speed q_in / h_in = {c.discharge / h:.3g} m/s whose Courant number U Δt / l0 = {inflow_courant:.3g} "
            f"exceeds numerics.courant_limit = {case.numerics.courant_limit}; use a smaller discharge or time step, or a deeper inflow",
        )
    for k, b in enumerate(case.all_blocks):
        for s_, n_ in b.corners():
            if not (-1e-9 <= s_ <= c.length + 1e-9 and n_ >= c.bed_at(s_) - 1e-9):
                raise Rule(
                    f"{case.block_key(k)}.centroid",
                    b.centroid,
                    "in a channel the centroid is (distance along the bed from the inlet, height above the bed); the block (corner at "
                    f"({s_:.4g}, {n_:.4g}) m) must lie on the bed between 0 and {c.length}",
                )

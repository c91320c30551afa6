"""Case files: TOML, validated once into a :class:`Case`.

Every error names the file, the key, the value and what is allowed (:class:`CaseError`); the
CLI turns it into a one-paragraph message and exit code 2. All values are SI; the README lists
every key with its unit and default.
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, PrivateAttr, ValidationError, field_validator

PositiveFloat = Annotated[float, Field(gt=0, allow_inf_nan=False)]
Interval = Annotated[list[Annotated[float, Field(allow_inf_nan=False)]], Field(min_length=2, max_length=2)]

MEASUREMENTS = ("front_x", "height", "kinetic_energy", "mean_speed", "max_speed", "particles",
                "discharge_in", "discharge_mid", "discharge_out", "created", "removed")
CHANNEL_ONLY = ("discharge_in", "discharge_mid", "discharge_out", "created", "removed")
TANK_ONLY = ("front_x", "height")
PLOTS = ("dambreak_front", "final_state", "washout")


class CaseError(Exception):
    """A case file that cannot be run: which file, which key, which value, what is allowed."""

    what = "case file"

    def __init__(self, file: str | Path, key: str, value: Any, allowed: str):
        self.file, self.key, self.value, self.allowed = str(file), key, value, allowed
        shown = repr(value)
        if len(shown) > 80:
            shown = shown[:77] + "..."
        where = f"key '{key}' = {shown}: " if key else ""
        super().__init__(f"error in {self.what} {self.file}: {where}{allowed}")


class Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=False, frozen=True)


class CaseSection(Strict):
    name: str = Field(min_length=1, pattern=r"^[A-Za-z0-9_.-]+$")
    end_time: PositiveFloat  # s
    description: str = ""


class FluidSection(Strict):
    density: PositiveFloat = 1000.0  # kg/m³
    kinematic_viscosity: Annotated[float, Field(ge=0, allow_inf_nan=False)] = 1.0e-6  # m²/s
    sound_speed: PositiveFloat = 10.0  # m/s
    gravity: Interval = [0.0, -9.81]  # m/s²


class NumericsSection(Strict):
    particle_spacing: PositiveFloat = 5.0e-3  # m
    influence_radius: PositiveFloat | None = None  # m; default 2.1 × particle_spacing
    time_step: PositiveFloat = 2.0e-4  # s
    pressure_gradient: Literal["koshizuka", "symmetric"] = "symmetric"
    courant_limit: Annotated[float, Field(gt=0, le=1)] = 0.4  # acoustic, c Δt / l0
    collision_distance: Annotated[float, Field(ge=0, allow_inf_nan=False)] | None = None  # m; default 0.8 × particle_spacing
    collision_restitution: Annotated[float, Field(ge=0, le=1)] = 0.2

    @property
    def re(self) -> float:
        return self.influence_radius if self.influence_radius is not None else 2.1 * self.particle_spacing

    @property
    def collision(self) -> float:
        return self.collision_distance if self.collision_distance is not None else 0.8 * self.particle_spacing


class RectSection(Strict):
    x: Interval  # m
    y: Interval  # m

    @field_validator("x", "y")
    @classmethod
    def increasing(cls, v: list[float]) -> list[float]:
        if not v[0] < v[1]:
            raise ValueError("must be [low, high] with low < high")
        return v


class WaterSection(RectSection):
    level_surface: bool = False  # channel only: the top is level (true horizontal) through (x[1], y[1])


class ChannelSection(Strict):
    length: PositiveFloat = 2.0  # m, from the inlet section to the overfall
    slope: Annotated[float, Field(ge=0, le=0.5, allow_inf_nan=False)] = 0.01  # I = tan θ_b
    discharge: PositiveFloat  # m²/s, q_in
    inflow_depth: PositiveFloat | None = None  # m, h_in; default the critical depth (q²/g)^(1/3)
    back_wall_height: PositiveFloat = 0.2  # m
    sink_depth: PositiveFloat = 0.1  # m below the end of the bed
    profile: list[Interval] | None = None  # m, the bed's surface (s, n) from (0, 0) to (length, n): steps, drops, aprons

    def bed_at(self, s: float) -> float:
        """Height n of the bed's surface at s (the top of a vertical step), m (0 for a straight bed)."""
        p = self.profile
        if not p:
            return 0.0
        heights = [a[1] + (s - a[0]) * (b[1] - a[1]) / (b[0] - a[0]) if b[0] > a[0] else max(a[1], b[1])
                   for a, b in zip(p, p[1:]) if a[0] - 1e-12 <= s <= b[0] + 1e-12]
        return max(heights) if heights else p[0][1] if s < 0 else p[-1][1]

    @property
    def lowest(self) -> float:
        """Lowest n of the bed's surface, m."""
        return min((q[1] for q in self.profile), default=0.0) if self.profile else 0.0

    def depth_in(self, g: float) -> float:
        """h_in: as given, or the critical depth (q_in² / g)^(1/3) (infinite without gravity)."""
        if self.inflow_depth is not None:
            return self.inflow_depth
        return self.discharge ** (2 / 3) / g ** (1 / 3) if g > 0 else math.inf


class GeometrySection(Strict):
    tank: RectSection | None = None  # m, a tank's interior
    water: list[WaterSection] = []  # m, water blocks: in a tank (x, y); in a channel (s along the bed, n above it)
    channel: ChannelSection | None = None


class BlockSection(Strict):
    length: PositiveFloat  # m, along x at angle 0
    height: PositiveFloat  # m
    centroid: Interval  # m
    angle: Annotated[float, Field(allow_inf_nan=False)] = 0.0  # rad, counter-clockwise
    density: PositiveFloat = 2300.0  # kg/m³
    static_friction: Annotated[float, Field(ge=0, allow_inf_nan=False)] = 0.6  # μ
    kinetic_friction: Annotated[float, Field(ge=0, allow_inf_nan=False)] = 0.5  # μ'
    release_time: Annotated[float, Field(ge=0, allow_inf_nan=False)] = 0.0  # s, held fixed until then
    normal_force: Literal["submerged_weight"] = "submerged_weight"

    def corners(self) -> list[tuple[float, float]]:
        c, s = math.cos(self.angle), math.sin(self.angle)
        hl, hh = self.length / 2, self.height / 2
        return [(self.centroid[0] + c * u - s * v, self.centroid[1] + s * u + c * v)
                for u, v in ((-hl, -hh), (hl, -hh), (hl, hh), (-hl, hh))]


class BlockRowSection(Strict):
    """Rows of identical blocks side by side along x (the bed, in a channel), in layers each
    resting on the one below: an apron's armour."""

    count: Annotated[int, Field(ge=1, le=10_000)]  # blocks in a row
    layers: Annotated[int, Field(ge=1, le=100)] = 1  # rows stacked, each on the one below
    first: Interval  # m, centroid of the first block (upstream, lowest layer), as a block's centroid
    gap: Annotated[float, Field(ge=0, allow_inf_nan=False)] = 0.0  # m between neighbours in a row
    stagger: bool = False  # every other layer shifted by half a pitch, one block fewer: each on two below (a brick bond)
    length: PositiveFloat  # m
    height: PositiveFloat  # m
    density: PositiveFloat = 2300.0  # kg/m³
    static_friction: Annotated[float, Field(ge=0, allow_inf_nan=False)] = 0.6  # μ
    kinetic_friction: Annotated[float, Field(ge=0, allow_inf_nan=False)] = 0.5  # μ'
    release_time: Annotated[float, Field(ge=0, allow_inf_nan=False)] = 0.0  # s

    def blocks(self) -> list[BlockSection]:
        """Layer by layer from the bottom, each from upstream."""
        pitch = self.length + self.gap
        keys = ("length", "height", "density", "static_friction", "kinetic_friction", "release_time")
        return [BlockSection(centroid=[round(self.first[0] + (i + (0.5 if self.stagger and j % 2 else 0.0)) * pitch, 12),
                                       round(self.first[1] + j * self.height, 12)], **{k: getattr(self, k) for k in keys})
                for j in range(self.layers) for i in range(self.count - (1 if self.stagger and j % 2 else 0))]


class ContactSection(Strict):
    model: Literal["paper", "dem"] = "paper"  # blocks meet the bed by the paper's eq. 7, or by DEM contacts (also block-block)
    restitution: Annotated[float, Field(gt=0, le=1, allow_inf_nan=False)] = 0.5  # e of a DEM contact


class OutputSection(Strict):
    series_interval: PositiveFloat = 0.01  # s
    frame_interval: PositiveFloat = 0.1  # s
    measurements: list[Literal[MEASUREMENTS]] = ["kinetic_energy", "particles"]  # type: ignore[valid-type]
    plots: list[Literal[PLOTS]] = []  # type: ignore[valid-type]
    profile_window: Interval | None = None  # s; a channel's depth profile is averaged over it (default: the last 2 s)
    checkpoint_interval: PositiveFloat = 1.0  # s of simulated time (rounded to whole series intervals) between checkpoints

    def window(self, end_time: float) -> tuple[float, float]:
        w = self.profile_window
        return (w[0], w[1]) if w is not None else (max(0.0, end_time - 2.0), end_time)


class Case(Strict):
    case: CaseSection
    fluid: FluidSection = FluidSection()
    numerics: NumericsSection = NumericsSection()
    geometry: GeometrySection
    blocks: list[BlockSection] = []
    block_rows: list[BlockRowSection] = []
    contact: ContactSection = ContactSection()
    output: OutputSection = OutputSection()
    _source: str = PrivateAttr("<memory>")

    @property
    def source(self) -> str:
        """The file the case was read from."""
        return self._source

    @property
    def all_blocks(self) -> list[BlockSection]:
        """The blocks of `[[blocks]]`, then those of each `[[block_rows]]`: the bodies, in the
        order of their outputs (`block<k>.csv`)."""
        return [*self.blocks, *(b for row in self.block_rows for b in row.blocks())]

    def block_key(self, k: int) -> str:
        """How the case file names block k: `blocks[k]`, or the row it comes from."""
        if k < len(self.blocks):
            return f"blocks[{k}]"
        k -= len(self.blocks)
        for r, row in enumerate(self.block_rows):
            n = len(row.blocks())
            if k < n:
                return f"block_rows[{r}] (its block {k})"
            k -= n
        raise IndexError(k)

    def core_config(self) -> dict:
        """The dict the Rust core deserialises: exactly the physics, in SI."""
        n = self.numerics
        return {
            "fluid": self.fluid.model_dump(),
            "numerics": {
                "particle_spacing": n.particle_spacing,
                "influence_radius": n.re,
                "time_step": n.time_step,
                "pressure_gradient": n.pressure_gradient,
                "collision_distance": n.collision,
                "collision_restitution": n.collision_restitution,
            },
            "geometry": self._core_geometry(),
            "blocks": [b.model_dump() for b in self.all_blocks],
            "contact": self.contact.model_dump(),
        }

    def _core_geometry(self) -> dict:
        g = self.geometry
        if g.channel is not None:
            ch = g.channel.model_dump()
            ch["inflow_depth"] = g.channel.depth_in(self.gravity)
            ch["profile"] = g.channel.profile or []
            ch["water"] = [w.model_dump() for w in g.water]
            return {"channel": ch}
        return {"tank": {"walls": g.tank.model_dump(), "water": [w.model_dump(exclude={"level_surface"}) for w in g.water]}}

    @property
    def gravity(self) -> float:
        """|g|, m/s²."""
        return math.hypot(*self.fluid.gravity)

    @property
    def acoustic_courant(self) -> float:
        return self.fluid.sound_speed * self.numerics.time_step / self.numerics.particle_spacing

    def steps_for(self, seconds: float) -> int:
        return max(1, round(seconds / self.numerics.time_step))


def _key(loc: tuple) -> str:
    out = ""
    for part in loc:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out


def _lookup(data: Any, loc: tuple) -> Any:
    for part in loc:
        try:
            data = data[part]
        except (KeyError, IndexError, TypeError):
            return None
    return data


def _allowed(err: dict, model: type[BaseModel], loc: tuple) -> str:
    kind = err["type"]
    if kind == "extra_forbidden":
        section: Any = model
        for part in loc[:-1]:
            if isinstance(part, int):
                continue
            ann = section.model_fields[part].annotation
            section = next((a for a in getattr(ann, "__args__", ()) if isinstance(a, type) and issubclass(a, BaseModel)), ann)
        keys = ", ".join(section.model_fields) if isinstance(section, type) and issubclass(section, BaseModel) else ""
        return f"unknown key; the keys allowed here are: {keys}"
    if kind == "missing":
        return "this key is required"
    return err["msg"].removeprefix("Value error, ")


def _check_consistency(case: Case, file: str) -> None:
    n, g = case.numerics, case.geometry
    l0, re = n.particle_spacing, n.re
    if re <= l0:
        raise CaseError(file, "numerics.influence_radius", re, f"must be larger than numerics.particle_spacing ({l0} m); 2.1 × spacing is usual")
    if re > 5 * l0:
        raise CaseError(file, "numerics.influence_radius", re, f"must be at most 5 × numerics.particle_spacing ({5 * l0} m)")
    if n.collision >= l0:
        raise CaseError(file, "numerics.collision_distance", n.collision, f"must be smaller than numerics.particle_spacing ({l0} m)")
    if case.acoustic_courant > n.courant_limit:
        dt_max = n.courant_limit * l0 / case.fluid.sound_speed
        raise CaseError(
            file, "numerics.time_step", n.time_step,
            f"the acoustic Courant number c·Δt/l0 = {case.acoustic_courant:.3g} exceeds numerics.courant_limit = "
            f"{n.courant_limit}; use a time step of at most {dt_max:.3g} s",
        )
    if (g.tank is None) == (g.channel is None):
        raise CaseError(file, "geometry", sorted(k for k in ("tank", "channel") if getattr(g, k) is not None),
                        "give exactly one of [geometry.tank] (with [[geometry.water]]) or [geometry.channel]")
    if g.tank is not None:
        _check_tank(case, file)
    else:
        _check_channel(case, file)
    for r, row in enumerate(case.block_rows):
        whole = lambda v: abs(v / l0 - round(v / l0)) <= 1e-6 * max(1.0, v / l0)  # noqa: E731
        if not whole(row.gap):
            raise CaseError(file, f"block_rows[{r}].gap", row.gap, f"must be a whole number of particle spacings ({l0} m), so that the blocks stay on the particles' lattice")
        if row.stagger and not whole(0.5 * (row.length + row.gap)):
            raise CaseError(file, f"block_rows[{r}].stagger", True, f"shifts every other layer by half of length + gap ({0.5 * (row.length + row.gap):.4g} m), "
                            f"which must be a whole number of particle spacings ({l0} m): make length + gap an even number of spacings")
    blocks = case.all_blocks
    if len(blocks) > 10_000:
        raise CaseError(file, "block_rows", len(blocks), "at most 10,000 blocks in a case")
    for k, b in enumerate(blocks):
        name = case.block_key(k)
        for key in ("length", "height"):
            v = getattr(b, key)
            if abs(v / l0 - round(v / l0)) > 1e-6 * max(1.0, v / l0) or round(v / l0) < 1:
                raise CaseError(file, f"{name}.{key}", v, f"must be a whole number of particle spacings ({l0} m), at least one")
        if b.kinetic_friction > b.static_friction:
            raise CaseError(file, f"{name}.kinetic_friction", b.kinetic_friction,
                            f"must not exceed {name}.static_friction ({b.static_friction})")
        for m, other in enumerate(blocks[:k]):
            if _near(b, other) and _overlap(b, other):
                raise CaseError(file, f"{name}.centroid", b.centroid, f"the block overlaps {case.block_key(m)}")
    wrong = TANK_ONLY if g.channel is not None else CHANNEL_ONLY
    for name in case.output.measurements:
        if name in wrong:
            raise CaseError(file, "output.measurements", case.output.measurements,
                            f"'{name}' is measured only in a {'tank' if g.channel is not None else 'channel'}")
    o = case.output
    for key in ("series_interval", "frame_interval"):
        v = getattr(o, key)
        if v < n.time_step:
            raise CaseError(file, f"output.{key}", v, f"must be at least numerics.time_step ({n.time_step} s)")
    if o.series_interval > case.case.end_time:
        raise CaseError(file, "output.series_interval", o.series_interval, f"must be at most case.end_time ({case.case.end_time} s)")
    if o.profile_window is not None and not (0 <= o.profile_window[0] < o.profile_window[1] <= case.case.end_time):
        raise CaseError(file, "output.profile_window", o.profile_window, f"must be [start, end] with 0 <= start < end <= case.end_time ({case.case.end_time} s)")
    if "dambreak_front" in o.plots and "front_x" not in o.measurements:
        raise CaseError(file, "output.plots", o.plots, "the plot 'dambreak_front' needs 'front_x' in output.measurements")
    if not math.isfinite(case.case.end_time / n.time_step) or case.case.end_time / n.time_step > 1e9:
        raise CaseError(file, "case.end_time", case.case.end_time, "needs more than 1e9 steps; use a shorter end time or a larger time step")


# Lattice sites (area / l0²) a domain may span: a particle takes about 250 bytes, so 5e7 sites
# are some 12 GB when full, and the neighbour grid of an emptier domain still has a cell per 5.
MAX_SITES = 5.0e7


def _check_size(file: str, key: str, value: object, area: float, l0: float) -> None:
    sites = area / l0 / l0  # (l0 ** 2 overflows for a huge l0)
    if not sites <= MAX_SITES:
        raise CaseError(file, key, value, f"makes a domain of {sites:.3g} particle spacings squared; at most {MAX_SITES:.0e} fit in "
                        "memory (about 12 GB): use a larger numerics.particle_spacing or a smaller domain (tank, or channel "
                        "length, back_wall_height and sink_depth)")


def _check_tank(case: Case, file: str) -> None:
    t, l0 = case.geometry.tank, case.numerics.particle_spacing
    # The neighbour grid spans the tank and as much again above it, for splashes.
    _check_size(file, "numerics.particle_spacing", l0, (t.x[1] - t.x[0]) * 2 * (t.y[1] - t.y[0]), l0)
    if not case.geometry.water:
        raise CaseError(file, "geometry.water", [], "a tank needs at least one [[geometry.water]] block")
    for axis, (lo, hi) in (("x", t.x), ("y", t.y)):
        cells = (hi - lo) / l0
        if abs(cells - round(cells)) > 1e-6 * max(1.0, cells) or round(cells) < 2:
            raise CaseError(file, f"geometry.tank.{axis}", [lo, hi], f"the tank's size along {axis} must be a whole number (at least 2) of particle spacings ({l0} m)")
    for k, w in enumerate(case.geometry.water):
        if w.level_surface:
            raise CaseError(file, f"geometry.water[{k}].level_surface", True, "applies only in a channel (in a tank a water block's top is level already)")
        for axis in ("x", "y"):
            lo, hi = getattr(w, axis)
            tlo, thi = getattr(t, axis)
            if lo < tlo - 1e-12 or hi > thi + 1e-12:
                raise CaseError(file, f"geometry.water[{k}].{axis}", [lo, hi], f"the water block must lie inside the tank ({axis} within [{tlo}, {thi}])")
            if hi - lo < l0:
                raise CaseError(file, f"geometry.water[{k}].{axis}", [lo, hi], f"the water block must be at least one particle spacing ({l0} m) thick")
    top = t.y[1] + (t.y[1] - t.y[0])  # the tank and as much room above it (a block may be dropped in)
    for k, b in enumerate(case.all_blocks):
        for cx, cy in b.corners():
            if not (t.x[0] - 1e-9 <= cx <= t.x[1] + 1e-9 and t.y[0] - 1e-9 <= cy <= top + 1e-9):
                raise CaseError(file, f"{case.block_key(k)}.centroid", b.centroid,
                                f"the block (corner at ({cx:.4g}, {cy:.4g}) m) must lie inside the tank, between x = {t.x[0]} and {t.x[1]}, "
                                f"above its bottom y = {t.y[0]} and below y = {top:.4g} (its height again above its top)")


def _check_channel(case: Case, file: str) -> None:
    c, l0 = case.geometry.channel, case.numerics.particle_spacing
    # The channel's domain: from the back wall to past the sink (length + 2 sink_depth), from the
    # sink up to the back wall's top.
    _check_size(file, "numerics.particle_spacing", l0,
                (c.length + 2 * c.sink_depth) * (c.back_wall_height + c.slope * c.length + c.sink_depth - c.lowest), l0)
    if c.profile is not None:
        _check_profile(c, l0, file)
    for k, w in enumerate(case.geometry.water):
        if w.x[0] < -1e-12 or w.x[1] > c.length + 1e-12:
            raise CaseError(file, f"geometry.water[{k}].x", w.x, f"in a channel x is the distance along the bed from the inlet section; the water block must lie within [0, {c.length}]")
        if w.y[0] < c.lowest - 1e-12:
            raise CaseError(file, f"geometry.water[{k}].y", w.y, "in a channel y is the height above the bed (the line of its first segment, for a profile); "
                            f"the water block must not reach below the bed's lowest point (y >= {c.lowest})")
        if w.y[1] > c.back_wall_height + 1e-12:
            raise CaseError(file, f"geometry.water[{k}].y", w.y, f"the water block's top must not be above geometry.channel.back_wall_height ({c.back_wall_height} m): it would spill over the back wall")
        for axis in ("x", "y"):
            lo, hi = getattr(w, axis)
            if hi - lo < l0:
                raise CaseError(file, f"geometry.water[{k}].{axis}", [lo, hi], f"the water block must be at least one particle spacing ({l0} m) thick")
    cells = c.length / l0
    if abs(cells - round(cells)) > 1e-6 * max(1.0, cells):
        raise CaseError(file, "geometry.channel.length", c.length, f"must be a whole number of particle spacings ({l0} m)")
    h = c.depth_in(case.gravity)
    if h < l0:
        raise CaseError(file, "geometry.channel.inflow_depth", h, f"must be at least one particle spacing ({l0} m)")
    if c.back_wall_height < h:
        raise CaseError(file, "geometry.channel.back_wall_height", c.back_wall_height, f"must be at least the inflow depth ({h:.4g} m)")
    inflow_courant = c.discharge / h * case.numerics.time_step / l0
    if inflow_courant > case.numerics.courant_limit:
        raise CaseError(file, "geometry.channel.discharge", c.discharge,
                        f"makes an inflow speed q_in / h_in = {c.discharge / h:.3g} m/s whose Courant number U Δt / l0 = {inflow_courant:.3g} "
                        f"exceeds numerics.courant_limit = {case.numerics.courant_limit}; use a smaller discharge or time step, or a deeper inflow")
    for k, b in enumerate(case.all_blocks):
        for s_, n_ in b.corners():
            if not (-1e-9 <= s_ <= c.length + 1e-9 and n_ >= c.bed_at(s_) - 1e-9):
                raise CaseError(file, f"{case.block_key(k)}.centroid", b.centroid,
                                f"in a channel the centroid is (distance along the bed from the inlet, height above the bed); the block (corner at ({s_:.4g}, {n_:.4g}) m) must lie on the bed between 0 and {c.length}")


def _near(a: BlockSection, b: BlockSection) -> bool:
    """Whether the circles around two blocks meet (a quick test before the exact one)."""
    reach = 0.5 * (math.hypot(a.length, a.height) + math.hypot(b.length, b.height))
    return math.hypot(a.centroid[0] - b.centroid[0], a.centroid[1] - b.centroid[1]) < reach


def _check_profile(c: ChannelSection, l0: float, file: str) -> None:
    """A bed profile: from (0, 0) to (length, n), s never decreasing, on the particles' lattice."""
    p = c.profile
    if len(p) < 2 or p[0] != [0.0, 0.0]:
        raise CaseError(file, "geometry.channel.profile", p, "needs at least two points, the first [0.0, 0.0] (the inlet section on the bed)")
    if abs(p[-1][0] - c.length) > 1e-9 * max(1.0, c.length):
        raise CaseError(file, "geometry.channel.profile", p[-1], f"must end at s = geometry.channel.length ({c.length} m): the overfall")
    for k, (a, b) in enumerate(zip(p, p[1:])):
        if b[0] < a[0] or b == a:
            raise CaseError(file, f"geometry.channel.profile[{k + 1}]", b, f"must not go upstream of, nor repeat, the point before it {a}")
    for k, q in enumerate(p):
        for v in q:
            if abs(v / l0 - round(v / l0)) > 1e-6 * max(1.0, abs(v) / l0):
                raise CaseError(file, f"geometry.channel.profile[{k}]", q, f"must lie on the particles' lattice: whole numbers of spacings ({l0} m)")
    if c.lowest < -(c.back_wall_height + c.length):
        raise CaseError(file, "geometry.channel.profile", p, "reaches farther below the inlet than the channel is long and high")
    for k, q in enumerate(p):
        if q[1] > c.back_wall_height:
            raise CaseError(file, f"geometry.channel.profile[{k}]", q, f"rises above the back wall's top (geometry.channel.back_wall_height = {c.back_wall_height} m)")


def _overlap(a: BlockSection, b: BlockSection) -> bool:
    """Whether two rectangles overlap (separating-axis test on their four edge normals)."""
    ca, cb = a.corners(), b.corners()
    for rect in (a, b):
        for ang in (rect.angle, rect.angle + math.pi / 2):
            ax = (math.cos(ang), math.sin(ang))
            pa = [x * ax[0] + y * ax[1] for x, y in ca]
            pb = [x * ax[0] + y * ax[1] for x, y in cb]
            if max(pa) <= min(pb) + 1e-12 or max(pb) <= min(pa) + 1e-12:
                return False
    return True


def validated(model: type[BaseModel], data: dict, file: str, error: type[CaseError] = CaseError) -> Any:
    """`model` validated from `data`, or `error` naming the first wrong key."""
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        err = exc.errors()[0]
        loc = tuple(err["loc"])
        raise error(file, _key(loc), _lookup(data, loc), _allowed(err, model, loc)) from None


def read_toml(path: str | Path, error: type[CaseError] = CaseError) -> dict:
    """A TOML file's contents, or `error` saying why it cannot be read."""
    path = Path(path)
    if not path.exists():
        raise error(path, "", None, "the file does not exist")
    if not path.is_file():
        raise error(path, "", None, "is not a file")
    try:
        text = path.read_bytes().decode("utf-8")
    except UnicodeDecodeError:
        raise error(path, "", None, f"is not a UTF-8 text file (a {error.what} is TOML)") from None
    except OSError as exc:
        raise error(path, "", None, f"cannot be read: {exc.strerror}") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise error(path, "", None, f"is not valid TOML: {exc}") from None


def parse_case(data: dict, file: str = "<memory>") -> Case:
    """Validates a case given as a dict (the parsed TOML)."""
    case = validated(Case, data, file)
    _check_consistency(case, file)
    case._source = file
    return case


def load_case(path: str | Path) -> Case:
    """Reads and validates a case file."""
    data = read_toml(path)
    if not data:
        raise CaseError(path, "", None, "is empty; a case needs at least [case] and [geometry]")
    return parse_case(data, str(path))

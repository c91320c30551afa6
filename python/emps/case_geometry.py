"""The schema's `[geometry]` tables: a tank and its water blocks and absorbers, or an open channel
with its bed profile and outlet, with the rules that join a table's own keys (the rules that join
them to the spacing and the blocks are in `case_rules.py`)."""

from __future__ import annotations

import math
from typing import Annotated, Literal

from pydantic import Field, field_validator, model_validator

from .keys import Interval, PositiveFloat, Rule, Strict, key


class RectSection(Strict):
    x: Interval = key(doc="[low, high]", unit="m")
    y: Interval = key(doc="[low, high]", unit="m")

    @field_validator("x", "y")
    @classmethod
    def increasing(cls, v: list[float]) -> list[float]:
        if not v[0] < v[1]:
            raise ValueError("must be [low, high] with low < high")
        return v


class WaterSection(RectSection):
    """A water block at the start: in a tank (x, y); in a channel x = [s0, s1] along the bed from
    the inlet section, y = [n0, n1] above the bed."""

    level_surface: bool = key(
        False, doc="channel only: the top is level (horizontal in true coordinates) through (x[1], y[1]), a pond at rest"
    )
    velocity: Interval = key(
        [0.0, 0.0],
        doc="channel only: the water's velocity at the start, (along the bed downstream, normal to it); (q / h, 0) starts a "
        "channel in its steady flow, without the surge and the seiche of a start from rest",
        unit="m/s",
    )


def _profile_height(p: list[list[float]], s: float) -> float:
    """Height n at s of the polyline p of (s, n) points (the top of a vertical step)."""
    heights = [
        a[1] + (s - a[0]) * (b[1] - a[1]) / (b[0] - a[0]) if b[0] > a[0] else max(a[1], b[1])
        for a, b in zip(p, p[1:])
        if a[0] - 1e-12 <= s <= b[0] + 1e-12
    ]
    return max(heights) if heights else p[0][1] if s < 0 else p[-1][1]


class ChannelSection(Strict):
    length: PositiveFloat = key(2.0, doc="bed length from the inlet section to the overfall (whole spacings)", unit="m")
    slope: Annotated[float, Field(ge=0, le=0.5, allow_inf_nan=False)] = key(0.01, doc="I = tan θ_b; the bed descends downstream")
    discharge: PositiveFloat = key(doc="q_in, the inflow's discharge per unit width", unit="m²/s")
    inflow_depth: PositiveFloat | None = key(None, doc="h_in; default the critical depth (q_in²/g)^(1/3)", unit="m")
    back_wall_height: PositiveFloat = key(0.2, doc="the wall behind the inflow zone (at least h_in)", unit="m")
    sink_depth: PositiveFloat = key(0.1, doc="particles that fell this far below the bed's end, past it, are removed", unit="m")
    profile: list[Interval] | None = key(
        None,
        doc="the bed's surface as (s, n) points from (0, 0) to (length, n), s never decreasing (a vertical step is two "
        "points at one s), on the particles' lattice; default the straight bed",
        unit="m",
    )
    outlet: Literal["free_overfall", "sill"] = key(
        "free_overfall",
        doc="the downstream end: the bed ends in a free overfall, or in an end sill over whose crest the water falls, "
        "which holds a tailwater behind it (docs/model.md section 3)",
    )
    sill_height: PositiveFloat | None = key(
        None, doc="with outlet = 'sill': its crest's height above the bed at its face (whole spacings)", unit="m"
    )
    sill_length: PositiveFloat | None = key(
        None, doc="with outlet = 'sill': its crest's length, the last stretch of the bed up to `length` (whole spacings)", unit="m"
    )

    @property
    def bed_profile(self) -> list[list[float]]:
        """The bed's surface as the core takes it: the profile (or the straight bed) with the end
        sill on it, its face at s = length − sill_length; empty for the straight bed."""
        p = [list(q) for q in self.profile] if self.profile else []
        if self.outlet != "sill":
            return p
        face = self.length - self.sill_length
        foot = _profile_height(p, face) if p else 0.0
        crest = foot + self.sill_height
        upstream = [q for q in p if q[0] < face - 1e-12] or [[0.0, 0.0]]
        return [*upstream, [face, foot], [face, crest], [self.length, crest]]

    def bed_at(self, s: float) -> float:
        """Height n of the bed's surface at s (the top of a vertical step), m (0 for a straight bed)."""
        p = self.bed_profile
        return _profile_height(p, s) if p else 0.0

    @property
    def lowest(self) -> float:
        """Lowest n of the bed's surface, m."""
        return min((q[1] for q in self.bed_profile), default=0.0)

    def depth_in(self, g: float) -> float:
        """h_in: as given, or the critical depth (q_in² / g)^(1/3) (infinite without gravity)."""
        if self.inflow_depth is not None:
            return self.inflow_depth
        return self.discharge ** (2 / 3) / g ** (1 / 3) if g > 0 else math.inf

    @model_validator(mode="after")
    def _profile(self) -> ChannelSection:
        """A bed profile runs from (0, 0) to (length, n), s never decreasing, within the box."""
        p = self.profile
        if p is None:
            return self
        if len(p) < 2 or p[0] != [0.0, 0.0]:
            raise Rule("profile", p, "needs at least two points, the first [0.0, 0.0] (the inlet section on the bed)")
        if abs(p[-1][0] - self.length) > 1e-9 * max(1.0, self.length):
            raise Rule("profile", p[-1], f"must end at s = geometry.channel.length ({self.length} m): the overfall")
        for k, (a, b) in enumerate(zip(p, p[1:])):
            if b[0] < a[0] or b == a:
                raise Rule(f"profile[{k + 1}]", b, f"must not go upstream of, nor repeat, the point before it {a}")
        if self.lowest < -(self.back_wall_height + self.length):
            raise Rule("profile", p, "reaches farther below the inlet than the channel is long and high")
        return self

    @model_validator(mode="after")
    def _sill(self) -> ChannelSection:
        """An end sill has its height and length, within the bed, its crest above the bed under it."""
        given = {k: getattr(self, k) for k in ("sill_height", "sill_length") if getattr(self, k) is not None}
        if self.outlet != "sill":
            if given:
                k = next(iter(given))
                raise Rule(k, given[k], 'applies only with outlet = "sill"')
            return self
        for k in ("sill_height", "sill_length"):
            if k not in given:
                raise Rule(k, None, 'is needed with outlet = "sill"')
        if self.sill_length >= self.length:
            raise Rule("sill_length", self.sill_length, f"must be shorter than the bed (length = {self.length} m)")
        crest = self.bed_profile[-1][1]
        if self.profile and any(q[1] >= crest for q in self.profile if q[0] > self.length - self.sill_length):
            raise Rule("sill_height", self.sill_height, f"the crest (n = {crest:g} m) must stand above the profile under it")
        return self


class AbsorberSection(Strict):
    """A sponge layer at an end of a tank (docs/model.md section 3), where the waves that reach it
    lose their energy, as if the tank went on as open water."""

    end: Literal["left", "right"] = key(doc="the tank's end wall it lies against")
    length: PositiveFloat = key(doc="from that wall into the tank", unit="m")
    rate: PositiveFloat = key(
        5.0,
        doc="γ, the damping rate at the wall (s² γ at a fraction s of the way from the open water to it); a wave of group "
        "velocity c_g that crosses the layer and back keeps about exp(-4 γ L / (3 c_g)) of its energy",
        unit="1/s",
    )


class GeometrySection(Strict):
    tank: RectSection | None = key(None, doc="a tank's interior: walls left, right and bottom, open top", unit="m")
    water: list[WaterSection] = key([], doc="water blocks at the start (overlaps merge); in a tank at least one")
    absorbers: list[AbsorberSection] = key([], doc="tank only: sponge layers at its ends, which absorb the waves that reach them")
    channel: ChannelSection | None = key(None, doc="instead of a tank: an open channel (docs/model.md section 3)")

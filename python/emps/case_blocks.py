"""The schema's blocks: `[[blocks]]`, `[[block_rows]]`, their `[contact]` and an ensemble member's
`[perturbation]`, with the rules that join a table's own keys, and the test of whether two blocks
overlap."""

from __future__ import annotations

import math
from typing import Annotated

from pydantic import Field, model_validator

from .case_models import DEFAULT, NUMERICAL_MODELS
from .keys import Finite, Interval, NonNegative, PositiveFloat, Rule, Strict, choice, key


class Friction(Strict):
    density: PositiveFloat = key(2300.0, doc="ρ_r", unit="kg/m³")
    static_friction: NonNegative = key(0.6, doc="μ")
    kinetic_friction: NonNegative = key(0.5, doc="μ' (at most μ)")
    release_time: NonNegative = key(0.0, doc="held fixed until then", unit="s")
    slip_filter_time: Annotated[float, Field(ge=0, le=1, allow_inf_nan=False)] | None = key(
        None,
        doc="τ: a block at rest starts to slide when its along-bed drive low-passed over τ exceeds static friction "
        "(docs/model.md eq. 7c); default derived: with numerics.model = 'emps' 2 H / c, the sound's round trip over the "
        "depth H of the water column where the block stands at the start (in a channel without water there, the inflow's "
        "depth), with 'paper' 0, which decides on each step's force",
        unit="s",
    )

    @model_validator(mode="after")
    def _kinetic_below_static(self) -> Friction:
        if self.kinetic_friction > self.static_friction:
            raise Rule("kinetic_friction", self.kinetic_friction, f"must not exceed static_friction ({self.static_friction})")
        return self


class BlockSection(Friction):
    """A rigid rectangular block."""

    length: PositiveFloat = key(doc="side along x at angle 0, a whole number of spacings", unit="m")
    height: PositiveFloat = key(doc="a whole number of spacings", unit="m")
    centroid: Interval = key(doc="in a tank (x, y); in a channel (distance along the bed from the inlet, height above it)", unit="m")
    angle: Finite = key(0.0, doc="counter-clockwise (in a channel, from the bed)", unit="rad")
    normal_force: choice("normal_force") = key(
        "submerged_weight",
        doc="normal force of the friction law: the submerged weight (ρ_r − ρ_w) g A (the paper's, docs/model.md eq. 7), or the "
        "weight less the buoyancy of the block's wetted part, (ρ_r A − ρ_w A_wet) g (eq. 7b), for a block that sticks out of "
        "a shallow sheet",
    )

    def corners(self) -> list[tuple[float, float]]:
        c, s = math.cos(self.angle), math.sin(self.angle)
        hl, hh = self.length / 2, self.height / 2
        return [
            (self.centroid[0] + c * u - s * v, self.centroid[1] + s * u + c * v) for u, v in ((-hl, -hh), (hl, -hh), (hl, hh), (-hl, hh))
        ]


class BlockRowSection(Friction):
    """Rows of identical blocks side by side along x (the bed, in a channel), in layers each
    resting on the one below: an apron's armour."""

    count: Annotated[int, Field(ge=1, le=10_000)] = key(doc="blocks in a row")
    layers: Annotated[int, Field(ge=1, le=100)] = key(1, doc="rows stacked, each on the one below")
    first: Interval = key(doc="centroid of the first block (upstream, lowest layer), as a block's centroid", unit="m")
    gap: NonNegative = key(0.0, doc="between neighbours in a row (a whole number of spacings)", unit="m")
    stagger: bool = key(False, doc="every other layer shifted by half a pitch, one block fewer: each on two below (a brick bond)")
    length: PositiveFloat = key(doc="of each block", unit="m")
    height: PositiveFloat = key(doc="of each block", unit="m")

    def blocks(self) -> list[BlockSection]:
        """Layer by layer from the bottom, each from upstream."""
        pitch = self.length + self.gap
        keys = ("length", "height", "density", "static_friction", "kinetic_friction", "release_time", "slip_filter_time")
        return [
            BlockSection(
                centroid=[
                    round(self.first[0] + (i + (0.5 if self.stagger and j % 2 else 0.0)) * pitch, 12),
                    round(self.first[1] + j * self.height, 12),
                ],
                **{k: getattr(self, k) for k in keys},
            )
            for j in range(self.layers)
            for i in range(self.count - (1 if self.stagger and j % 2 else 0))
        ]


class ContactSection(Strict):
    model: choice("contact") = key(
        "paper",
        doc="'paper': blocks meet the bed through their particles' pressure and collisions, with the friction of eq. 7; "
        "'dem': spring–dashpot contacts on the blocks' outer particles, block–bed and block–block",
    )
    restitution: Annotated[float, Field(gt=0, le=1, allow_inf_nan=False)] = key(0.5, doc="e of a 'dem' contact")
    wall_force: choice("wall_force") = key(
        NUMERICAL_MODELS[DEFAULT]["contact"]["wall_force"],
        doc="the direction a wall particle's pressure pushes a block's particle: along each pair (the paper's; with 'dem' "
        "contacts a block then feels no wall particle) or along the wall's normal (a smooth wall, docs/model.md eq. 13c; "
        "with 'dem', the uplift of the water under a block)",
    )


#: Why a thousandth of a spacing: the members must differ below what the method resolves. Measured
#: on the paper's CASE1 (its E-MPS, from the lattice at P = 0): at 0.001 the displacement changes
#: the water's pressure at the first step by 27 Pa rms, 4.2 % of ρ g H (H = 0.066 m, the pond's
#: depth), a seventh of the pressure scatter the method carries from particle to particle through
#: the spin-up (each water particle's pressure against the mean of those within re: 29–31 % of
#: ρ g H at 1, 4 and 8 s); at 0.01 it is 42 %, beyond that scatter (docs/model.md eq. 11f).
DEFAULT_AMPLITUDE = 0.001


class PerturbationSection(Strict):
    """An ensemble member: the initial water's particles, and a channel's inflow zone's, moved by
    a small seeded displacement (docs/model.md eq. 11f), so that the members of one case differ
    below the resolution only."""

    seed: Annotated[int, Field(ge=0, lt=2**63)] = key(doc="the generator's seed: the member (0 to 2⁶³ − 1)")
    amplitude: Annotated[float, Field(gt=0, le=0.1, allow_inf_nan=False)] = key(
        DEFAULT_AMPLITUDE,
        doc="each particle of the initial water and of a channel's inflow zone moves by up to this along each axis, in "
        "particle spacings (uniform; at most 0.1)",
    )


def _near(a: BlockSection, b: BlockSection) -> bool:
    """Whether the circles around two blocks meet (a quick test before the exact one)."""
    reach = 0.5 * (math.hypot(a.length, a.height) + math.hypot(b.length, b.height))
    return math.hypot(a.centroid[0] - b.centroid[0], a.centroid[1] - b.centroid[1]) < reach


def overlap(a: BlockSection, b: BlockSection) -> bool:
    """Whether two blocks overlap: the circles around them meet, and the separating-axis test on
    their four edge normals finds no gap."""
    if not _near(a, b):
        return False
    ca, cb = a.corners(), b.corners()
    for rect in (a, b):
        for ang in (rect.angle, rect.angle + math.pi / 2):
            ax = (math.cos(ang), math.sin(ang))
            pa = [x * ax[0] + y * ax[1] for x, y in ca]
            pb = [x * ax[0] + y * ax[1] for x, y in cb]
            if max(pa) <= min(pb) + 1e-12 or max(pb) <= min(pa) + 1e-12:
                return False
    return True

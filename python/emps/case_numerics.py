"""The schema's `[fluid]` and `[numerics]` tables: the water's properties, the spacing, the time
step and the numerical models, with the rules that join the numerics' own keys."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field, model_validator

from .case_models import DEFAULT, NUMERICAL_MODELS
from .keys import Interval, NonNegative, PositiveFloat, Rule, Strict, choice, key

#: The default model's values, the defaults of a `[numerics]` table built alone.
_OWN = NUMERICAL_MODELS[DEFAULT]["numerics"]


def _modelled(name: str, doc: str):
    """A key a numerical model sets: its default the default model's value (a case's data gets its
    own model's values before validation, `case_models.with_model`)."""
    return key(_OWN[name], doc=doc)


#: What a rule's message adds when the key at fault may have come from the model.
_FROM_MODEL = (
    "; if the case does not set numerics.{key}, it is the model's (numerics.model = '{model}'): set it, or name "
    "numerics.model = 'paper' for the paper's numerics"
)


class FluidSection(Strict):
    density: PositiveFloat = key(1000.0, doc="ρ0, the water's density", unit="kg/m³")
    kinematic_viscosity: NonNegative = key(1.0e-6, doc="ν", unit="m²/s")
    sound_speed: PositiveFloat = key(10.0, doc="c, the artificial sound speed of the equation of state", unit="m/s")
    gravity: Interval = key([0.0, -9.81], doc="x along the tank or channel, y up", unit="m/s²")


class NumericsSection(Strict):
    model: Literal[tuple(NUMERICAL_MODELS)] = key(  # type: ignore[valid-type]
        DEFAULT,
        doc="the numerical model: 'emps', the project's (the validation suite's), or 'paper', the paper's E-MPS; each "
        "numerical key of [numerics] and [contact] that the case file leaves out takes the model's value, one it sets "
        "overrides it (the table of models on this page; docs/model.md section 6)",
    )
    particle_spacing: PositiveFloat = key(5.0e-3, doc="l0 (the paper's particle diameter d)", unit="m")
    influence_radius: PositiveFloat | None = key(
        None, doc="re; default 2.1 × particle_spacing with the paper's weight, 3.1 × with Wendland's; in (l0, 5 l0]", unit="m"
    )
    weight: choice("weight") = _modelled(
        "weight", "the weight function of the operators: the paper's re/r − 1, or Wendland's (docs/model.md eq. 9)"
    )
    time_step: PositiveFloat = key(2.0e-4, doc="Δt, fixed", unit="s")
    pressure_gradient: choice("pressure_gradient") = _modelled(
        "pressure_gradient",
        "the pressure-gradient model: the E-MPS symmetric form (the paper's), Koshizuka & Oka's, or well balanced, the "
        "water's hydrostatic part exactly and the pairs on the rest, with Wendland's weight (docs/model.md eq. 13, 13e)",
    )
    particle_shifting: choice("particle_shifting") = _modelled(
        "particle_shifting",
        "whether the water's particles are shifted from where they crowd to where they are sparse (Lind et al. 2012's "
        'Fickian shifting, docs/model.md eq. 13f; with pressure_gradient = "well_balanced", whose pairs then keep a quarter '
        "of its background), or move with the water only (the paper's)",
    )
    wall_pressure: choice("wall_pressure") = _modelled(
        "wall_pressure",
        "how wall particles get their pressure: the nearest moving particle's (docs/model.md eq. 12), or hydrostatic (12b)",
    )
    initial_state: choice("initial_state") = _modelled(
        "initial_state",
        "how the water starts: on the square lattice at P = 0 (the paper's; it then compresses under its weight), "
        "settled at rest under its own weight before t = 0 (docs/model.md eq. 11d; a channel's water blocks, its inflow zone "
        "held and waiting), "
        "or settled and then its surface levelled, its first seiche damped (eq. 11e: for a pool of uneven depth that must start still)",
    )
    rigid_pressure: choice("rigid_pressure") = _modelled(
        "rigid_pressure",
        "how a block's particles get their pressure: the paper's, or from the water around the block (docs/model.md eq. 11c)",
    )
    rigid_gradient: choice("rigid_gradient") = _modelled(
        "rigid_gradient",
        "how a block's particles take the pressure gradient: over the pairs, as the water's (the paper's), or well balanced, "
        "the hydrostatic part of the water's pressure exactly and the pairs on the rest (docs/model.md eq. 13d)",
    )
    courant_limit: Annotated[float, Field(gt=0, le=1)] = key(0.4, doc="largest acoustic Courant number c Δt / l0 allowed")
    collision_distance: NonNegative | None = key(
        None, doc="particles closer than this collide; default 0.8 × particle_spacing, below it", unit="m"
    )
    collision_restitution: Annotated[float, Field(ge=0, le=1)] = key(0.2, doc="coefficient of restitution of particle collisions")
    artificial_viscosity: Annotated[float, Field(ge=0, le=1)] = _modelled(
        "artificial_viscosity",
        "α of the artificial viscosity along the lines of centres, α c re (docs/model.md eq. 10b); 0, the paper's E-MPS, is off",
    )

    @property
    def re(self) -> float:
        if self.influence_radius is not None:
            return self.influence_radius
        return (3.1 if self.weight == "wendland" else 2.1) * self.particle_spacing

    @property
    def collision(self) -> float:
        return self.collision_distance if self.collision_distance is not None else 0.8 * self.particle_spacing

    @model_validator(mode="after")
    def _radii(self) -> NumericsSection:
        l0, re = self.particle_spacing, self.re
        if re <= l0:
            raise Rule("influence_radius", re, f"must be larger than numerics.particle_spacing ({l0} m); 2.1 × spacing is usual")
        if re > 5 * l0:
            raise Rule("influence_radius", re, f"must be at most 5 × numerics.particle_spacing ({5 * l0} m)")
        if self.collision >= l0:
            raise Rule("collision_distance", self.collision, f"must be smaller than numerics.particle_spacing ({l0} m)")
        if self.pressure_gradient == "well_balanced" and (self.weight != "wendland" or re < 3.0 * l0 - 1e-12):
            raise Rule(
                "pressure_gradient",
                self.pressure_gradient,
                f'needs numerics.weight = "wendland" and an influence_radius of at least 3 particle spacings ({3 * l0:g} m) '
                f'(here weight = "{self.weight}", influence_radius = {re:g} m)'
                + _FROM_MODEL.format(key="pressure_gradient", model=self.model),
            )
        if self.particle_shifting != "none" and self.pressure_gradient != "well_balanced":
            raise Rule(
                "particle_shifting",
                self.particle_shifting,
                f'needs numerics.pressure_gradient = "well_balanced" (here "{self.pressure_gradient}"): the shifting stops at the '
                "surface layer that gradient finds" + _FROM_MODEL.format(key="particle_shifting", model=self.model),
            )
        return self

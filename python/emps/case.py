"""Case files: TOML, validated once into a :class:`Case`.

The tables of a case file are defined, each with its keys' types (strict: a boolean or a string
is never read as a number), constraints, defaults, units and descriptions, in the schema's modules
(`case_numerics.py`, `case_geometry.py`, `case_blocks.py`, `case_output.py`); the rules that join
tables are in `case_rules.py`; this module puts them together as the one schema of a case file.
The key reference on the site and `docs/case.schema.json` are generated from it (`emps schema`).
Every error names the file, the key, the value as written and what is allowed (:class:`CaseError`);
the CLI prints it on one line and exits with code 2.
"""

from __future__ import annotations

import math
from pathlib import Path

from pydantic import PrivateAttr, model_validator

from . import case_rules
from .case_blocks import DEFAULT_AMPLITUDE, BlockRowSection, BlockSection, ContactSection, PerturbationSection
from .case_geometry import GeometrySection
from .case_models import with_model
from .case_numerics import FluidSection, NumericsSection
from .case_output import OutputSection
from .keys import CaseError, PositiveFloat, Strict, key, read_toml, validated

__all__ = ["DEFAULT_AMPLITUDE", "Case", "CaseError", "load_case", "parse_case"]


class CaseSection(Strict):
    name: str = key(doc="names the default output folder: letters, digits, _ . -", min_length=1, pattern=r"^[A-Za-z0-9_.-]+$")
    end_time: PositiveFloat = key(doc="simulated time of the run", unit="s")
    description: str = key("", doc="free text")


class Case(Strict):
    case: CaseSection
    fluid: FluidSection = FluidSection()
    numerics: NumericsSection = NumericsSection()
    geometry: GeometrySection
    blocks: list[BlockSection] = key([], doc="rigid rectangular blocks")
    block_rows: list[BlockRowSection] = key([], doc="rows of identical blocks, after the [[blocks]] in block<k>.csv order")
    contact: ContactSection = ContactSection()
    output: OutputSection = OutputSection()
    perturbation: PerturbationSection | None = key(None, doc="an ensemble member's seeded displacement of the initial water")
    _source: str = PrivateAttr("<memory>")
    _given: frozenset[str] = PrivateAttr(frozenset())

    @property
    def source(self) -> str:
        """The file the case was read from."""
        return self._source

    @property
    def given(self) -> frozenset[str]:
        """The keys of `[numerics]` and `[contact]` the case file set itself (`numerics.weight`...),
        as against those its model or the derivations gave."""
        return self._given

    @model_validator(mode="before")
    @classmethod
    def _model(cls, data: object) -> object:
        """Each numerical key the case leaves out, its model's value (case_models.py)."""
        return with_model(data) if isinstance(data, dict) else data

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

    @property
    def gravity(self) -> float:
        """|g|, m/s²."""
        return math.hypot(*self.fluid.gravity)

    @property
    def acoustic_courant(self) -> float:
        return self.fluid.sound_speed * self.numerics.time_step / self.numerics.particle_spacing

    def steps_for(self, seconds: float) -> int:
        return max(1, round(seconds / self.numerics.time_step))

    # The rules that join tables (case_rules.py), in the order they are checked.

    @model_validator(mode="after")
    def _courant_and_geometry(self) -> Case:
        case_rules.courant_and_geometry(self)
        return self

    @model_validator(mode="after")
    def _blocks_on_the_lattice(self) -> Case:
        case_rules.blocks_on_the_lattice(self)
        return self

    @model_validator(mode="after")
    def _outputs(self) -> Case:
        case_rules.outputs(self)
        return self


def parse_case(data: dict, file: str = "<memory>") -> Case:
    """Validates a case given as a dict (the parsed TOML)."""
    case = validated(Case, data, file)
    case._source = file
    case._given = frozenset(f"{table}.{k}" for table in ("numerics", "contact") for k in data.get(table, {}))
    return case


def load_case(path: str | Path) -> Case:
    """Reads and validates a case file."""
    data = read_toml(path)
    if not data:
        raise CaseError(path, "", None, "is empty; a case needs at least [case] and [geometry]")
    return parse_case(data, str(path))

"""Each rule that joins keys has one owner, the schema. The core keeps guards of its own
(`Config::check` in crates/emps-core/src/config.rs) for a configuration that reaches it without
the schema; a validated case never reaches them. For each guard that joins keys: the same
breach, written in a case file, is refused by the schema with a CaseError naming its key, and the
translated configuration with the breach put in past the schema is refused by the core's guard."""

from __future__ import annotations

import copy

import pytest

from conftest import CASES, VALIDATION
from emps import _core
from emps.case import load_case, parse_case
from emps.core_config import core_config
from emps.keys import CaseError, read_toml

TANK = VALIDATION / "dambreak" / "case.toml"
CHANNEL = CASES / "sweep" / "channel_block.toml"


def _set(data: dict, path: tuple, value) -> dict:
    data = copy.deepcopy(data)
    node = data
    for part in path[:-1]:
        node = node.setdefault(part, {}) if isinstance(part, str) else node[part]
    node[path[-1]] = value
    return data


#: (the guard's key in the core, the case file, the case-file key broken and its value, the key
#: the schema names; the same breach goes into the core's configuration at the same place).
GUARDS = [
    ("numerics.influence_radius", TANK, ("numerics", "influence_radius"), 0.004, "numerics.influence_radius"),
    ("numerics.influence_radius", TANK, ("numerics", "influence_radius"), 0.03, "numerics.influence_radius"),
    ("numerics.collision_distance", TANK, ("numerics", "collision_distance"), 0.006, "numerics.collision_distance"),
    ("numerics.pressure_gradient", TANK, ("numerics", "pressure_gradient"), "well_balanced", "numerics.pressure_gradient"),
    ("numerics.particle_shifting", TANK, ("numerics", "particle_shifting"), "fickian", "numerics.particle_shifting"),
    ("geometry.channel.inflow_depth", CHANNEL, ("geometry", "channel", "inflow_depth"), 0.004, "geometry.channel.inflow_depth"),
    ("geometry.channel.back_wall_height", CHANNEL, ("geometry", "channel", "back_wall_height"), 0.02, "geometry.channel.back_wall_height"),
    ("blocks.length", CHANNEL, ("blocks", 0, "length"), 0.004, "blocks[0].length"),
    ("blocks.static_friction", CHANNEL, ("blocks", 0, "static_friction"), 0.2, "blocks[0].kinetic_friction"),
]


@pytest.mark.parametrize(("guard", "source", "path", "value", "named"), GUARDS)
def test_the_schema_owns_the_rule_and_the_core_s_guard_is_a_backstop(guard, source, path, value, named):
    with pytest.raises(CaseError) as refused:
        parse_case(_set(read_toml(source), path, value), str(source))
    assert refused.value.key == named
    config = _set(core_config(load_case(source)), path, value)
    with pytest.raises(ValueError, match=guard.replace(".", r"\.")):
        _core.Simulation.unsettled(config)

"""The named numerical models a case may choose (`numerics.model`): each fixes the value of every
numerical key that the case file leaves out. `emps` is the default, the project's model, which the
validation suite runs; `paper` is the paper's E-MPS, for reproducing the paper. A key the case file sets
overrides its model's value. The values that follow from the case (the influence radius from the
weight, the collision distance from the spacing, each block's slip-filter time from the water column
it stands in and the sound speed) are derived, not part of a model (`derived.py`)."""

from __future__ import annotations

#: The default model.
DEFAULT = "emps"

#: The models by name: the value of each numerical key, by its table.
NUMERICAL_MODELS: dict[str, dict[str, dict[str, object]]] = {
    "emps": {
        "numerics": {
            "weight": "wendland",
            "pressure_gradient": "well_balanced",
            "particle_shifting": "fickian",
            "wall_pressure": "hydrostatic",
            "initial_state": "hydrostatic",
            "rigid_pressure": "surrounding_water",
            "rigid_gradient": "well_balanced",
            "artificial_viscosity": 0.0,
        },
        "contact": {"wall_force": "normal"},
    },
    "paper": {
        "numerics": {
            "weight": "paper",
            "pressure_gradient": "symmetric",
            "particle_shifting": "none",
            "wall_pressure": "nearest",
            "initial_state": "lattice",
            "rigid_pressure": "number_density",
            "rigid_gradient": "pairs",
            "artificial_viscosity": 0.0,
        },
        "contact": {"wall_force": "pairs"},
    },
}

#: Whether each model derives a block's slip-filter time from the water over it (docs/model.md
#: eq. 7c: 2 H / c, the sound's round trip over the water's depth H); without it, 0 (the paper's).
SLIP_FILTER: dict[str, bool] = {"emps": True, "paper": False}

#: What each model is, in a line (the key reference, `emps check`).
DESCRIBED: dict[str, str] = {
    "emps": "Wendland's weight, the well-balanced pressure gradient with particle shifting, hydrostatic walls, the water "
    "settled before t = 0, a block's pressure from the water around it and its hydrostatic part exactly, walls pushing blocks "
    "along their normal, the slip filter over the water's acoustic round trip (docs/model.md eqs. 7c, 9b, 11c, 11d, 12b, 13c–13f)",
    "paper": "the paper's E-MPS: its weight re/r − 1, the symmetric pressure gradient, walls at the nearest particle's pressure, "
    "the water from the lattice at P = 0, the block's pressure from its number density, no slip filter (docs/model.md eqs. 7–15)",
}


def with_model(data: dict) -> dict:
    """The case's data (the parsed TOML) with each numerical key it leaves out set to its model's
    value; data that is not a table of tables is returned as it is, for the schema to refuse."""
    if not all(isinstance(data.get(t, {}), dict) for t in ("numerics", "contact")):
        return data
    name = data.get("numerics", {}).get("model", DEFAULT)
    model = NUMERICAL_MODELS.get(name) if isinstance(name, str) else None
    if model is None:
        return data
    out = dict(data)
    for table, values in model.items():
        out[table] = {**values, **data.get(table, {})}
    return out

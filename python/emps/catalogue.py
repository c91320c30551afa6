"""The names a case's `[output]` may use, below the schema: the columns of `timeseries.csv`
(`output.measurements`) with where each is measured, and the plots a run writes at its end
(`output.plots`). The schema builds its choices from these; `measure.py` and `plots.py` hold the
functions that take or draw each name (a test checks that the two agree)."""

from __future__ import annotations

#: The measurements by name: where each is taken (`tank`, `channel` or `any`) and what it is.
MEASURED: dict[str, tuple[str, str]] = {
    "front_x": ("tank", "the surge front: the largest x of a water particle's centre from the tank's left wall, m"),
    "height": ("tank", "the water's height at the tank's left wall, m"),
    "kinetic_energy": ("any", "the water's kinetic energy, J per m of width"),
    "mean_speed": ("any", "the water's mean speed, m/s"),
    "max_speed": ("any", "the water's largest speed, m/s"),
    "particles": ("any", "the number of particles, of every kind"),
    "discharge_in": ("channel", "the inflow's discharge over the last interval, m²/s"),
    "discharge_mid": ("channel", "the discharge through the section at half the bed's length, m²/s"),
    "discharge_out": ("channel", "the discharge through the bed's end, m²/s"),
    "created": ("channel", "the particles the inflow has created since the start"),
    "removed": ("channel", "the particles removed at the sink since the start"),
}

#: The plots by name and what each draws.
PLOTTED: dict[str, str] = {
    "final_state": "the last frame: the particles coloured by speed, and a true-scale zoom on the blocks (final_state.png)",
    "washout": "an animation of the run's frames, the water coloured by speed, true scale (washout.gif)",
}


def where_measured(name: str) -> str:
    """Where measurement `name` is taken: `tank`, `channel` or `any`."""
    return MEASURED[name][0]

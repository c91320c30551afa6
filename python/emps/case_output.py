"""The schema's `[output]` table: the intervals of the series and the frames, the measurements,
gauges, probes and plots a run writes (their names from `catalogue.py`)."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field

from .catalogue import MEASURED, PLOTTED
from .keys import Finite, Interval, PositiveFloat, Strict, key

Name = Annotated[str, Field(pattern=r"^[A-Za-z0-9_]{1,32}$")]


class _Column(Strict):
    """A measurement that a case places, a column of timeseries.csv named by it."""

    name: Name = key(doc="the column's suffix: letters, digits and _, at most 32")


class GaugeSection(_Column):
    """A water-level gauge: a column `level_<name>` of timeseries.csv."""

    x: Finite = key(
        doc="where: in a tank x; in a channel the distance along the bed from the inlet. The level is the top of the water "
        "over the strip within one spacing of x, climbing from the bottom and stopping at the first gap wider than two "
        "spacings (a splash above does not count), plus half a spacing, above the tank's bottom or the bed; 0 when dry",
        unit="m",
    )


class ProbeSection(_Column):
    """A pressure probe: a column `pressure_<name>` of timeseries.csv."""

    point: Interval = key(
        doc="where, in true coordinates (a sensor on a wall: the point of the wall's surface). The pressure is the water "
        "particles' within the influence radius, weighted by Wendland's function of the distance (docs/model.md eq. 9b); "
        "0 where no water is that near",
        unit="m",
    )


class OutputSection(Strict):
    series_interval: PositiveFloat = key(
        0.01, doc="rows of timeseries.csv and block<N>.csv (at least time_step, at most end_time)", unit="s"
    )
    frame_interval: PositiveFloat = key(0.1, doc="VTU frames (at least time_step)", unit="s")
    measurements: list[Literal[tuple(MEASURED)]] = key(  # type: ignore[valid-type]
        ["kinetic_energy", "particles"], doc="columns of timeseries.csv (see Measurements)"
    )
    gauges: list[GaugeSection] = key([], doc="water-level gauges, columns level_<name> of timeseries.csv (m)")
    probes: list[ProbeSection] = key([], doc="pressure probes, columns pressure_<name> of timeseries.csv (Pa)")
    plots: list[Literal[tuple(PLOTTED)]] = key([], doc="plots written at the end of the run (see Plots)")  # type: ignore[valid-type]
    profile_window: Interval | None = key(None, doc="a channel's depth profile is averaged over it; default the last 2 s", unit="s")
    checkpoint_interval: PositiveFloat = key(1.0, doc="simulated time between checkpoints (rounded to whole series intervals)", unit="s")

    def columns(self) -> list[str]:
        """The columns of timeseries.csv after t: the measurements, the gauges' levels, the probes' pressures."""
        return [*self.measurements, *(f"level_{g.name}" for g in self.gauges), *(f"pressure_{p.name}" for p in self.probes)]

    def window(self, end_time: float) -> tuple[float, float]:
        w = self.profile_window
        return (w[0], w[1]) if w is not None else (max(0.0, end_time - 2.0), end_time)

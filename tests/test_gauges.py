"""Gauges and probes (`[[output.gauges]]`, `[[output.probes]]`): columns of timeseries.csv that
read the water's level and pressure where the case puts them."""

from __future__ import annotations

import numpy as np

from conftest import VALIDATION, case_with
from emps.output import read_series
from emps.run import run_case


def test_gauges_read_the_laid_out_column_and_a_dry_bed(tmp_path):
    # The dam break's column, 0.292 m high over x < 0.146 m, as laid out at t = 0: 58 rows of
    # l0 = 5 mm (the lattice's sites inside the block), its top particle's centre half a spacing
    # under 0.29 m, so the level is 0.29 m to rounding; the bed beyond the column is dry.
    case = case_with(
        VALIDATION / "dambreak" / "case.toml",
        case={"end_time": 0.01},
        output={"series_interval": 0.005, "gauges": [{"name": "in", "x": 0.07}, {"name": "dry", "x": 0.5}]},
    )
    run_case(case, tmp_path, progress=False)
    s = read_series(tmp_path / "timeseries.csv")
    assert abs(s["level_in"][0] - 0.29) < 1e-9
    assert np.all(s["level_dry"] == 0.0)
    assert s["level_in"][-1] < 0.29  # the column has started to fall


def test_a_probe_in_settled_water_reads_its_hydrostatic_pressure(tmp_path):
    # The still-water tank settled at rest before t = 0 (docs/model.md eq. 11d): a probe 0.15 m
    # deep reads ρ g (depth) within 2 %: the settled water's pressure, binned by depth, is within
    # 1 % of ρ g depth (validation/still_water), the surface sinks under its compression by
    # g H² / (2 c²) = 4.4 mm (1.5 % of 0.3 m, which the depth below takes from the gauge), and one
    # output's weighted mean over some 28 particles carries their scatter (2–3 % of ρ g H each)
    # divided by √28. A probe in the air reads 0.
    case = case_with(
        VALIDATION / "still_water" / "case.toml",
        case={"end_time": 0.1},
        output={
            "series_interval": 0.05,
            "gauges": [{"name": "mid", "x": 0.15}],
            "probes": [{"name": "deep", "point": [0.15, 0.15]}, {"name": "air", "point": [0.15, 0.38]}],
        },
    )
    run_case(case, tmp_path, progress=False)
    s = read_series(tmp_path / "timeseries.csv")
    depth = s["level_mid"] - 0.15
    expected = case.fluid.density * case.gravity * depth
    assert np.all(np.abs(s["pressure_deep"] / expected - 1) < 0.02), (s["pressure_deep"], expected)
    assert np.all(s["pressure_air"] == 0.0)

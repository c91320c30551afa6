"""Rows of blocks (`[[block_rows]]`) with the DEM contacts: laid out as the rows say, and a
two-layer apron of five blocks under still water stays where it was laid."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pytest

import emps
from emps.output import read_series
from emps.run import run_case

CASE = {
    "case": {"name": "apron", "end_time": 3.0},
    "fluid": {"sound_speed": 10.0},
    "numerics": {"particle_spacing": 0.005, "time_step": 2e-4},
    "geometry": {"tank": {"x": [0.0, 0.3], "y": [0.0, 0.2]}, "water": [{"x": [0.0, 0.3], "y": [0.0, 0.1]}]},
    "block_rows": [
        {"count": 3, "layers": 2, "first": [0.1, 0.01], "gap": 0.01, "stagger": True, "length": 0.03, "height": 0.02, "release_time": 0.5}
    ],
    "contact": {"model": "dem"},
    "output": {"series_interval": 0.02, "frame_interval": 0.5},
}


def test_rows_lay_their_blocks_side_by_side_and_in_layers():
    case = emps.parse_case(CASE)
    got = [b.centroid for b in case.all_blocks]
    # Pitch 0.04 m (length + gap); the upper layer a height up, half a pitch downstream and one
    # block fewer, each block on two below.
    assert got == [[0.1, 0.01], [0.14, 0.01], [0.18, 0.01], [0.12, 0.03], [0.16, 0.03]]
    sim = emps.Simulation(case)
    assert len(sim.bodies) == 5
    assert int((sim.kinds == emps.RIGID).sum()) == 5 * 6 * 4  # 6 × 4 particles a block


def test_a_staggered_row_off_the_particles_lattice_is_refused():
    bad = {**CASE, "block_rows": [{**CASE["block_rows"][0], "gap": 0.005}]}  # half a pitch: 3.5 spacings
    try:
        emps.parse_case(bad, "apron.toml")
    except emps.CaseError as exc:
        assert exc.key == "block_rows[0].stagger" and "even number of spacings" in str(exc)
    else:
        raise AssertionError("a staggered row off the lattice was accepted")


@pytest.mark.parametrize(
    "model",
    [
        pytest.param(
            "emps",
            marks=pytest.mark.xfail(
                strict=True,
                reason="a known failure of the emps model: the stack drifts under 0.08 mm but its blocks slide for moments "
                "at 0.52-0.66 s, just after the release: the slip filter (docs/model.md eq. 7c) does not act on a contact "
                "between two blocks, whose springs take the water's unfiltered load",
            ),
        ),
        "paper",
    ],
)
def test_a_two_layer_apron_under_still_water_stays_put(results, model):
    case = emps.parse_case({**CASE, "numerics": {**CASE["numerics"], "model": model}})
    out = results / f"apron_{model}"
    run_case(case, out, progress=False)
    fig, ax = plt.subplots(figsize=(6, 3.2))
    for k in range(5):
        s = read_series(out / f"block{k}.csv")
        free = s["t"] > 0.5
        drift = np.hypot(s["x"][free] - s["x"][free][0], s["y"][free] - s["y"][free][0])
        ax.plot(s["t"][free], drift * 1e3, label=f"block {k}")
        # A stack at rest: under 1 mm over the run (2.5 s here), a fifth of a spacing, far below the
        # motion any flow would give it.
        assert drift.max() < 1e-3, (k, drift.max())
        assert np.abs(s["angle"][free]).max() < 0.01
        assert set(s["state"][free]) == {"stuck"}, (k, set(s["state"][free]))
    ax.set_xlabel("t (s)")
    ax.set_ylabel("distance from where released (mm)")
    ax.set_title(f"Two staggered layers (3 + 2 blocks) under still water (DEM contacts, model {model})", fontsize=9)
    ax.legend(fontsize=7, ncol=3)
    ax.grid(alpha=0.3)
    fig.savefig(results / f"apron_{model}.png", dpi=120, bbox_inches="tight")
    plt.close(fig)

"""A light block released at mid-depth of still water rises and floats at Archimedes' draft.

python validation/rising_block/compare.py [OUT]
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import emps
from emps.validation import Check, Report, main, refined, saved_figure, surface_level

FOLDER = Path(__file__).resolve().parent


def run(out: Path, refinement: int = 1) -> Report:
    out.mkdir(parents=True, exist_ok=True)
    case = refined(emps.load_case(FOLDER / "case.toml"), refinement)
    block = case.blocks[0]
    l0 = case.numerics.particle_spacing
    sim = emps.Simulation(case)
    t, drafts, heights, angles = [], [], [], []
    for time in np.arange(0.02, case.case.end_time + 1e-9, 0.02):
        sim.run_until(time)
        b = sim.bodies[0]
        surface = surface_level(sim, b["x"], 0.5 * block.length + 4 * l0)
        t.append(time)
        heights.append(b["y"])
        drafts.append(surface - (b["y"] - 0.5 * block.height))
        angles.append(b["angle"])
    t, drafts, heights, angles = map(np.array, (t, drafts, heights, angles))
    expected = block.density / case.fluid.density * block.height
    late = t >= case.case.end_time - 1.0
    draft = float(drafts[late].mean())
    risen = float(heights[late].mean() - block.centroid[1])

    fig, ax = plt.subplots(figsize=(6, 3.6))
    ax.plot(t, drafts * 1e3, label="emps: surface − block bottom")
    ax.axhline(expected * 1e3, color="k", ls="--", label=r"Archimedes $(\rho_r/\rho_w) H$")
    ax.axvline(block.release_time, color="0.6", lw=0.8)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("draft (mm)")
    ax.set_ylim(0, 1e3 * (drafts.max() + 0.01))
    ax.set_title(
        f"Rising block, ρ_r = {block.density:g} kg/m³: draft {draft * 1e3:.1f} mm (Archimedes {expected * 1e3:.1f} mm)", fontsize=9
    )
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    plot = saved_figure(fig, out / "rising_block.png")

    checks = [
        Check.that(
            "the block has risen to the surface (centroid up by more than half the water above it)",
            risen > 0.5 * (case.geometry.water[0].y[1] - block.centroid[1] - 0.5 * block.height),
            "a block lighter than water rises",
        ),
        Check(
            "draft over the last second against Archimedes' (ρ_r/ρ_w) H, relative difference",
            abs(draft - expected) / expected,
            0.05,
            "the draft spans eight spacings here, so 5 % is 0.4 l0: the block's bottom is exact and the surface (the mean over "
            "columns of the top particle plus l0/2) is resolved to a fraction of a spacing; a block held by the water instead "
            "of floating misses by the whole draft",
        ),
        Check("|angle| over the last second", float(np.abs(angles[late]).max()), 0.05, "a block this flat floats level", "rad"),
        Check.that("the block is free of the bed at the end", sim.bodies[0]["state"] == "free", "it floats"),
    ]
    figures = {
        "draft_m": draft,
        "analytic_m": expected,
        "risen_m": risen,
    }
    return Report("rising_block", checks, figures, [plot]).written(out)


if __name__ == "__main__":
    main(run, FOLDER)

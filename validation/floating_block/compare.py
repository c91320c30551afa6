"""A light block released at the free surface of still water floats at Archimedes' draft.

python validation/floating_block/compare.py [OUT]
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import emps
from emps.validation import Check, Report, folder_case, main, saved_figure, surface_level
from emps.variants import refined

FOLDER = Path(__file__).resolve().parent


def run(out: Path, refinement: int = 1, quick: bool = False) -> Report:
    out.mkdir(parents=True, exist_ok=True)
    case = refined(folder_case(FOLDER, quick), refinement)
    block = case.blocks[0]
    l0 = case.numerics.particle_spacing
    sim = emps.Simulation(case)
    t, drafts, vy = [], [], []
    for time in np.arange(0.02, case.case.end_time + 1e-9, 0.02):
        sim.run_until(time)
        b = sim.bodies[0]
        bottom = b["y"] - 0.5 * block.height  # the block stays within a few degrees of level
        t.append(time)
        drafts.append(surface_level(sim, b["x"], 0.5 * block.length + 4 * l0) - bottom)
        vy.append(b["vy"])
    t, drafts, vy = map(np.array, (t, drafts, vy))
    expected = block.density / case.fluid.density * block.height
    late = t >= case.case.end_time - 1.0
    first = (t >= block.release_time) & (t < block.release_time + 0.5)
    draft = float(drafts[late].mean())
    heave_late, heave_first = float(np.sqrt(np.mean(vy[late] ** 2))), float(np.sqrt(np.mean(vy[first] ** 2)))

    fig, ax = plt.subplots(figsize=(6, 3.6))
    ax.plot(t, drafts * 1e3, label="emps")
    ax.axhline(expected * 1e3, color="k", ls="--", label=r"Archimedes $(\rho_r/\rho_w) H$")
    ax.axvline(block.release_time, color="0.6", lw=0.8)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("draft (mm)")
    ax.set_title(
        f"Floating block, ρ_r = {block.density:g} kg/m³: draft {draft * 1e3:.1f} mm (analytic {expected * 1e3:.1f} mm)", fontsize=9
    )
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    plot = saved_figure(fig, out / "floating_block.png")

    checks = [
        Check(
            "draft over the last second against Archimedes' (ρ_r/ρ_w) H, difference",
            abs(draft - expected),
            l0,
            "the block's surface and the water's are each resolved to a particle spacing",
            "m",
        ),
        Check(
            "standard deviation of the draft over the last second",
            float(drafts[late].std()),
            1e-3,
            "it comes to rest: a fifth of a spacing",
            "m",
        ),
        Check(
            "heave RMS over the last second over its RMS in the first 0.5 s after the release",
            heave_late / heave_first,
            0.1,
            "the heave decays (to a floor of 4.5–5.7 mm/s in half-second windows that the E-MPS pressure noise keeps, and that "
            "moves with the last bits of the run), so the bound is on the decay, not on the floor",
        ),
        Check.that("the block is free of the bed at the end", sim.bodies[0]["state"] == "free", "it floats"),
    ]
    figures = {
        "draft_m": draft,
        "analytic_m": expected,
        "draft_std_m": float(drafts[late].std()),
        "heave_rms_m_s": heave_late,
        "heave_rms_after_release_m_s": heave_first,
    }
    return Report("floating_block", checks, figures, [plot]).written(out)


if __name__ == "__main__":
    main(run, FOLDER)

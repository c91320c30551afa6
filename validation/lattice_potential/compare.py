"""Lattice potential: the along-bed fluid force on the paper's block held on the bed of still
water at offsets of 0, ¼, ½ and ¾ of a spacing from the bed's particle lattice, against the
block's submerged weight W.

python validation/lattice_potential/compare.py [OUT] [REFINEMENT]
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

import emps
from emps.validation import Check, Report, folder_case, held_block_forces, main, saved_figure
from emps.variants import refined

FOLDER = Path(__file__).resolve().parent
SETTLED = 1.0  # s: the water's start-up is over
OFFSETS = (0.0, 0.25, 0.5, 0.75)  # spacings along the bed


def moved(case: emps.Case, offset: float) -> emps.Case:
    """`case` with its block moved along the bed by `offset` spacings."""
    block = case.blocks[0]
    x, y = block.centroid
    shifted = block.model_copy(update={"centroid": [x + offset * case.numerics.particle_spacing, y]})
    return case.model_copy(update={"blocks": [shifted]})


def run(out: Path, refinement: int = 1, quick: bool = False) -> Report:
    out.mkdir(parents=True, exist_ok=True)
    case = refined(folder_case(FOLDER, quick), refinement)
    block = case.blocks[0]
    weight = (block.density - case.fluid.density) * case.gravity * block.length * block.height
    means = []
    fig, ax = plt.subplots(figsize=(6.4, 3.4))
    for offset in OFFSETS:
        t, fx, _ = held_block_forces(moved(case, offset), SETTLED)
        means.append(float(fx.mean()))
        ax.plot(t, fx / weight, lw=0.7, label=f"offset {offset:g} l0: mean {means[-1] / weight:+.1%} W")
    spread = (max(means) - min(means)) / weight
    ax.axhspan(-0.01, 0.01, color="C2", alpha=0.12, label="±1 % W")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("along-bed fluid force / W")
    ax.set_title(f"Held block at offsets from the bed's lattice, W = {weight:.1f} N/m, spread {spread:.1%} W", fontsize=9)
    ax.legend(fontsize=7, loc="upper right")
    ax.grid(alpha=0.3)
    plot = saved_figure(fig, out / "lattice_potential.png")

    checks = [
        Check(
            "spread of the mean along-bed force over the four offsets, relative to W",
            spread,
            0.02,
            "on a smooth bed the force along it does not depend on where the block sits; 2 % of W is a tenth of the margin "
            "μW − drag of a few N/m that decides stick or slip in the paper's CASE1, so that the lattice cannot decide it",
        ),
    ]
    figures = {"submerged_weight_N_per_m": weight, "mean_along_bed_force_N_per_m": dict(zip(map(str, OFFSETS), means))}
    return Report("lattice_potential", checks, figures, [plot]).written(out)


if __name__ == "__main__":
    main(run, FOLDER)

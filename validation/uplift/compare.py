"""Uplift: the vertical fluid force on the paper's block resting on the bed of still water
against its buoyancy ρ_w g A, with the surrounding-water pressure of the block's particles and
with the paper's (their own number density).

python validation/uplift/compare.py [OUT]
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import emps
from emps.validation import Check, Report, folder_case, held_block_forces, main, saved_figure
from emps.variants import refined

FOLDER = Path(__file__).resolve().parent
SETTLED = 1.0  # s: the water's start-up is over
SHEET = 0.02  # m: the depth of a sheet the block sticks out of (it is 0.035 m high)


def vertical_fluid_force(case: emps.Case) -> tuple[np.ndarray, np.ndarray]:
    """Times (s) and the vertical fluid force on the held block (the net force less its weight),
    N/m, after the water has settled."""
    block = case.blocks[0]
    t, _, fy = held_block_forces(case, SETTLED)
    return t, fy + block.density * case.gravity * block.length * block.height


def run(out: Path, refinement: int = 1, quick: bool = False) -> Report:
    out.mkdir(parents=True, exist_ok=True)
    case = refined(folder_case(FOLDER, quick), refinement)
    block = case.blocks[0]
    buoyancy = case.fluid.density * case.gravity * block.length * block.height
    t, fy = vertical_fluid_force(case)
    paper = case.model_copy(update={"numerics": case.numerics.model_copy(update={"rigid_pressure": "number_density"})})
    t0, fy0 = vertical_fluid_force(paper)
    water = case.geometry.water[0]
    sheet = case.model_copy(
        update={"geometry": case.geometry.model_copy(update={"water": [water.model_copy(update={"y": [water.y[0], SHEET]})]})}
    )
    t1, fy1 = vertical_fluid_force(sheet)
    wetted = case.fluid.density * case.gravity * block.length * SHEET
    mean, mean0, mean1 = float(fy.mean()), float(fy0.mean()), float(fy1.mean())

    fig, ax = plt.subplots(figsize=(6.4, 3.4))
    ax.plot(
        t0, fy0 / buoyancy, lw=0.7, color="0.6", label=f"rigid pressure by number density (the paper's): mean {mean0 / buoyancy:+.2f} B"
    )
    ax.plot(t, fy / buoyancy, lw=0.8, color="C0", label=f"{case.numerics.rigid_pressure} (this case): mean {mean / buoyancy:+.2f} B")
    ax.plot(
        t1, fy1 / buoyancy, lw=0.8, color="C1", label=f"in a sheet {SHEET * 1e3:g} mm deep: mean {mean1 / wetted:.3f} of its wetted part's"
    )
    ax.axhline(1.0, color="k", ls="--", lw=0.8, label=r"buoyancy $B = \rho_w g A$")
    ax.axhline(wetted / buoyancy, color="C1", ls="--", lw=0.8, label=r"buoyancy of the wetted part, $\rho_w g A_{wet}$")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("vertical fluid force / B")
    ax.set_title(f"Block held on the bed of still water, B = {buoyancy:.1f} N/m", fontsize=9)
    ax.legend(fontsize=7, loc="lower right")
    ax.grid(alpha=0.3)
    plot = saved_figure(fig, out / "uplift.png")

    checks = [
        Check(
            "mean vertical fluid force against the buoyancy ρ_w g A, relative difference",
            abs(mean - buoyancy) / buoyancy,
            0.02,
            "the paper's friction law takes W = (ρ_r − ρ_w) g A as the normal force: the water must carry the buoyancy; 2 % "
            "is the accuracy asked of the still water's pressure (within 1 % of ρ g depth, away from the surface), twice it "
            "for the pressure on two faces",
        ),
        Check(
            f"the block sticking out of a sheet {SHEET * 1e3:g} mm deep: vertical fluid force against ρ_w g A_wet, relative difference",
            abs(mean1 - wetted) / wetted,
            0.02,
            "the buoyancy of the wetted part, which the normal force 'wetted_buoyancy' (docs/model.md eq. 7b) takes; the same 2 %",
        ),
    ]
    figures = {
        "buoyancy_N_per_m": buoyancy,
        "vertical_fluid_force_N_per_m": mean,
        "vertical_fluid_force_number_density_N_per_m": mean0,
        "wetted_buoyancy_in_the_sheet_N_per_m": wetted,
        "vertical_fluid_force_in_the_sheet_N_per_m": mean1,
    }
    return Report("uplift", checks, figures, [plot]).written(out)


if __name__ == "__main__":
    main(run, FOLDER)

"""The along-bed fluid force on the paper's block resting on the bed of still water: its noise
against the block's submerged weight W, with Wendland's weight, and with the paper's weight
without and with the artificial viscosity.

python validation/block_noise/compare.py [OUT]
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
SETTLED = 2.0  # s: the water's start-up (the column settling under its own weight) is over


def along_bed_force(case: emps.Case) -> tuple[np.ndarray, np.ndarray]:
    """Times (s) and the fluid force along the bed on the held block (N/m) after the water has
    settled."""
    t, fx, _ = held_block_forces(case, SETTLED)
    return t, fx


def variant(case: emps.Case, **numerics) -> emps.Case:
    """`case` with the paper's numerics but `numerics` (the influence radius back to its default
    for the weight; the paper's rigid pressure, gradients, wall condition, start and wall force,
    no shifting)."""
    data = case.model_dump(mode="json", exclude_none=True)
    data["numerics"].pop("influence_radius", None)
    data["numerics"].update(
        rigid_pressure="number_density",
        wall_pressure="nearest",
        pressure_gradient="symmetric",
        rigid_gradient="pairs",
        particle_shifting="none",
        initial_state="lattice",
        **numerics,
    )
    data["contact"]["wall_force"] = "pairs"
    return emps.parse_case(data, case.source)


def run(out: Path, refinement: int = 1, quick: bool = False) -> Report:
    out.mkdir(parents=True, exist_ok=True)
    case = refined(folder_case(FOLDER, quick), refinement)
    block = case.blocks[0]
    weight = (block.density - case.fluid.density) * case.gravity * block.length * block.height
    t, fx = along_bed_force(case)
    std, peak = float(fx.std() / weight), float(np.abs(fx).max() / weight)
    others = {
        "the paper's numerics": along_bed_force(variant(case, weight="paper", artificial_viscosity=0.0)),
        "the paper's numerics, artificial viscosity 0.01": along_bed_force(variant(case, weight="paper", artificial_viscosity=0.01)),
    }

    fig, ax = plt.subplots(figsize=(6.4, 3.4))
    for (name, (t1, f1)), color in zip(others.items(), ("0.6", "C1")):
        ax.plot(t1, f1 / weight, lw=0.6, color=color, label=f"{name}: std {f1.std() / weight:.1%} W")
    label = f"{case.numerics.weight} weight, eqs. 11c, 11d, 12b, 13c–f (this case): std {std:.1%} W, peak {peak:.1%} W"
    ax.plot(t, fx / weight, lw=0.8, color="C0", label=label)
    ax.axhspan(-0.1, 0.1, color="C2", alpha=0.12, label="±10 % W")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("along-bed fluid force / W")
    ax.set_title(f"Held block in still water, W = {weight:.1f} N/m, l0 = {case.numerics.particle_spacing * 1e3:g} mm", fontsize=9)
    ax.legend(fontsize=7, loc="upper right")
    ax.grid(alpha=0.3)
    plot = saved_figure(fig, out / "block_noise.png")

    margin = (
        "the water is at rest, so the exact along-bed force is 0 and all of it is noise; the stick/slip decision compares "
        "this force with μW, and in the paper's CASE1 the margin μW - drag is a few N/m, some 10 % of W: noise must stay "
        "well inside that margin for the flow, not the noise, to decide"
    )
    checks = [
        Check("standard deviation of the along-bed force over W", std, 0.03, margin),
        Check("largest |along-bed force| over W", peak, 0.10, margin),
    ]
    figures = {"weight_N_per_m": weight, "std_over_W": std, "peak_over_W": peak, "mean_over_W": float(fx.mean() / weight)}
    for name, (_, f1) in others.items():
        figures[f"std_over_W, {name}"] = float(f1.std() / weight)
        figures[f"peak_over_W, {name}"] = float(np.abs(f1).max() / weight)
    return Report("block_noise", checks, figures, [plot]).written(out)


if __name__ == "__main__":
    main(run, FOLDER)

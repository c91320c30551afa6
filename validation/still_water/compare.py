"""Still water in a tank against the hydrostatic pressure ρ g (depth).

python validation/still_water/compare.py [OUT]
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import emps
from emps.validation import Check, Report, main, refined, saved_figure

FOLDER = Path(__file__).resolve().parent
SETTLED = 2.0  # s: the start-up oscillation (the column settling under its own weight) is over


def run(out: Path, refinement: int = 1) -> Report:
    out.mkdir(parents=True, exist_ok=True)
    case = refined(emps.load_case(FOLDER / "case.toml"), refinement)
    rho, g = case.fluid.density, case.gravity
    l0 = case.numerics.particle_spacing
    tank = case.geometry.tank
    sim = emps.Simulation(case)
    bins = np.arange(0.0, 0.32, 2 * l0)  # depth bins below the free surface, m
    p_sum, p_count = np.zeros(len(bins) - 1), np.zeros(len(bins) - 1)
    surface, bottom, speeds, lowest, leftmost, rightmost = [], [], [], np.inf, np.inf, -np.inf
    for t in np.arange(0.02, 3.0 + 1e-9, 0.02):
        sim.run_until(t)
        fluid = sim.kinds == emps.FLUID
        xy, u, p = sim.positions[fluid], sim.velocities[fluid], sim.pressures[fluid]
        lowest, leftmost, rightmost = min(lowest, xy[:, 1].min()), min(leftmost, xy[:, 0].min()), max(rightmost, xy[:, 0].max())
        if t < SETTLED - 1e-9:
            continue
        speeds.append(np.hypot(u[:, 0], u[:, 1]).mean())
        # Free surface: the mean height of the top layer of particles plus half a spacing.
        ys = np.sort(xy[:, 1])[-int((tank.x[1] - tank.x[0]) / l0) :].mean() + 0.5 * l0
        surface.append(ys)
        k = np.digitize(ys - xy[:, 1], bins) - 1
        ok = (k >= 0) & (k < len(p_sum))
        np.add.at(p_sum, k[ok], p[ok])
        np.add.at(p_count, k[ok], 1)
        walls = sim.kinds == emps.WALL
        wall_xy = sim.positions[walls]
        first_layer = (wall_xy[:, 1] < tank.y[0]) & (wall_xy[:, 1] > tank.y[0] - l0)  # the hydrostatic condition has walls behind it
        floor = first_layer & (wall_xy[:, 0] > tank.x[0]) & (wall_xy[:, 0] < tank.x[1])
        bottom.append(sim.pressures[walls][floor].mean())

    h = float(np.mean(surface)) - tank.y[0]
    depth_mid = 0.5 * (bins[1:] + bins[:-1])
    p_mean = p_sum / np.maximum(p_count, 1)
    below_top = (bins[:-1] >= 3 * l0) & (depth_mid < h)
    rel = np.abs(p_mean[below_top] - rho * g * depth_mid[below_top]) / (rho * g * depth_mid[below_top])
    bottom_rel = abs(np.mean(bottom) - rho * g * h) / (rho * g * h)

    fig, ax = plt.subplots(figsize=(4.8, 5.2))
    ax.plot(rho * g * depth_mid / 1e3, depth_mid, "k-", label=r"$\rho g\,$depth")
    ax.plot(p_mean[p_count > 0] / 1e3, depth_mid[p_count > 0], "o", mfc="none", label="emps, time average 2–3 s")
    ax.plot([np.mean(bottom) / 1e3], [h], "s", color="C3", label="bottom wall particles")
    ax.invert_yaxis()
    ax.set_xlabel("pressure (kPa)")
    ax.set_ylabel("depth below the free surface (m)")
    ax.set_title(f"Still water, h = {h:.3f} m: largest bin error {100 * rel.max():.1f} %", fontsize=9)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    plot = saved_figure(fig, out / "hydrostatic.png")

    noise = "E-MPS pressure of one particle is noisy (weakly compressible, c = 10 m/s): compared as time and depth-bin means; "
    crossed = max(tank.y[0] - lowest, tank.x[0] - leftmost, rightmost - tank.x[1])
    checks = [
        Check(
            "binned pressure against ρ g depth below the top three layers, largest relative difference",
            float(rel.max()),
            0.05,
            noise + "the artificial compressibility alone changes the number density by g h / c² = 2.9 % over the depth, and a "
            "bin's mean keeps some of the noise: 5 %",
        ),
        Check("bottom-wall pressure against ρ g h, relative difference", float(bottom_rel), 0.05, noise + "the wall carries the weight"),
        Check.that("every fluid particle centre stays inside the wall surfaces", crossed < 0, "walls are impermeable"),
        Check(
            "mean speed after start-up, largest",
            float(max(speeds)),
            0.03,
            "the particles jitter with the pressure noise but the water stays still: under 2 % of the long-wave speed √(g h) ≈ 1.7 m/s",
            "m/s",
        ),
    ]
    figures = {
        "depth_m": depth_mid[below_top].tolist(),
        "relative_error": rel.tolist(),
        "bottom_wall_relative_error": float(bottom_rel),
        "water_depth_m": h,
        "mean_speed_max_m_s": float(max(speeds)),
    }
    return Report("still_water", checks, figures, [plot]).written(out)


if __name__ == "__main__":
    main(run, FOLDER)

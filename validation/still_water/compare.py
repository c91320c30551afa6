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
from emps.validation import Check, Report, folder_case, main, saved_figure
from emps.variants import refined

FOLDER = Path(__file__).resolve().parent
MEAN_WINDOW = (1.0, 2.0)  # s: the pressure is averaged over a second
RINGING_FROM = 2.0  # s: the acoustic oscillation is measured from here to the end


def run(out: Path, refinement: int = 1, quick: bool = False) -> Report:
    out.mkdir(parents=True, exist_ok=True)
    case = refined(folder_case(FOLDER, quick), refinement)
    rho, g = case.fluid.density, case.gravity
    l0 = case.numerics.particle_spacing
    tank = case.geometry.tank
    sim = emps.Simulation(case)
    bins = np.arange(0.0, 0.32, 2 * l0)  # depth bins below the free surface, m
    p_sum, p_count = np.zeros(len(bins) - 1), np.zeros(len(bins) - 1)
    surface, bottom, speeds, scatter, times, slopes = [], [], [], [], [], []
    lowest, leftmost, rightmost = np.inf, np.inf, -np.inf
    for t in np.arange(0.02, case.case.end_time + 1e-9, 0.02):
        sim.run_until(t)
        fluid = sim.kinds == emps.FLUID
        xy, u, p = sim.positions[fluid], sim.velocities[fluid], sim.pressures[fluid]
        lowest, leftmost, rightmost = min(lowest, xy[:, 1].min()), min(leftmost, xy[:, 0].min()), max(rightmost, xy[:, 0].max())
        # Free surface: the mean height of the top layer of particles plus half a spacing.
        ys = np.sort(xy[:, 1])[-int((tank.x[1] - tank.x[0]) / l0) :].mean() + 0.5 * l0
        depth = ys - xy[:, 1]
        interior = depth > 3 * l0
        # The slope of pressure against depth over the interior: ρ g at rest, its swing the
        # column's acoustic ringing.
        slopes.append(np.polyfit(depth[interior], p[interior], 1)[0] / (rho * g))
        times.append(t)
        if not MEAN_WINDOW[0] - 1e-9 <= t <= MEAN_WINDOW[1] + 1e-9:
            continue
        speeds.append(np.hypot(u[:, 0], u[:, 1]).mean())
        surface.append(ys)
        h_now = ys - tank.y[0]
        scatter.append(float(np.std(p[interior] - rho * g * depth[interior]) / (rho * g * h_now)))
        k = np.digitize(depth, bins) - 1
        ok = (k >= 0) & (k < len(p_sum))
        np.add.at(p_sum, k[ok], p[ok])
        np.add.at(p_count, k[ok], 1)
        walls = sim.kinds == emps.WALL
        wall_xy = sim.positions[walls]
        first_layer = (wall_xy[:, 1] < tank.y[0]) & (wall_xy[:, 1] > tank.y[0] - l0)  # the hydrostatic condition has walls behind it
        floor = first_layer & (wall_xy[:, 0] > tank.x[0]) & (wall_xy[:, 0] < tank.x[1])
        bottom.append(sim.pressures[walls][floor].mean() / (rho * g * (ys - wall_xy[floor, 1].mean())))

    h = float(np.mean(surface)) - tank.y[0]
    depth_mid = 0.5 * (bins[1:] + bins[:-1])
    p_mean = p_sum / np.maximum(p_count, 1)
    # The interior: deeper than 25 l0, where the free surface's placement (the top layer plus
    # l0/2, good to about a quarter spacing) is 1 % of the depth; the bins above it keep an
    # offset of the surface's.
    interior_bins = (bins[:-1] >= 25 * l0) & (depth_mid < h)
    below_top = (bins[:-1] >= 3 * l0) & (depth_mid < h)
    offset = p_mean[below_top] - rho * g * depth_mid[below_top]
    rel = np.abs(p_mean[interior_bins] - rho * g * depth_mid[interior_bins]) / (rho * g * depth_mid[interior_bins])
    bottom_rel = abs(float(np.mean(bottom)) - 1.0)
    times, slopes = np.array(times), np.array(slopes)
    late = times >= RINGING_FROM - 1e-9
    ringing = 0.5 * float(np.ptp(slopes[late]))

    fig, (ax, bx) = plt.subplots(1, 2, figsize=(10, 4.6))
    ax.plot(rho * g * depth_mid / 1e3, depth_mid, "k-", label=r"$\rho g\,$depth")
    window = f"{MEAN_WINDOW[0]:g}–{MEAN_WINDOW[1]:g} s"
    ax.plot(p_mean[p_count > 0] / 1e3, depth_mid[p_count > 0], "o", mfc="none", label=f"emps, mean over {window}")
    ax.plot([np.mean(bottom) * rho * g * (h + 0.5 * l0) / 1e3], [h + 0.5 * l0], "s", color="C3", label="bottom wall particles")
    ax.invert_yaxis()
    ax.set_xlabel("pressure (kPa)")
    ax.set_ylabel("depth below the free surface (m)")
    ax.set_title(f"Still water, h = {h:.3f} m: deeper than 25 l0 within {100 * rel.max():.2f} %", fontsize=9)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    bx.plot(times, 100 * (slopes - 1), "b-", lw=0.8)
    bx.axvspan(RINGING_FROM, times[-1], color="0.9", zorder=0)
    bx.set_xlabel("t (s)")
    bx.set_ylabel("slope of P against depth over ρ g, − 1 (%)")
    bx.set_title(f"Acoustic ringing from {RINGING_FROM:g} s: ±{100 * ringing:.2f} %", fontsize=9)
    bx.grid(alpha=0.3)
    plot = saved_figure(fig, out / "hydrostatic.png")

    crossed = max(tank.y[0] - lowest, tank.x[0] - leftmost, rightmost - tank.x[1])
    checks = [
        Check(
            f"pressure binned by depth (bins 2 l0) deeper than 25 l0, mean over {MEAN_WINDOW[0]:g}–{MEAN_WINDOW[1]:g} s, "
            "against ρ g depth, largest relative difference",
            float(rel.max()),
            0.01,
            "the water settled at rest before t = 0 (docs/model.md eq. 11d) is in hydrostatic balance, its particles' mean "
            "pressure ρ g depth; deeper than 25 l0 the free surface's placement, a quarter spacing, is 1 % of the depth",
        ),
        Check(
            "bottom-wall particles' pressure against ρ g (their depth), relative difference",
            float(bottom_rel),
            0.01,
            "the hydrostatic wall condition (eq. 12b) gives a wall particle the pressure of its own depth, half a spacing "
            "under the bed's surface; the wall carries the water's weight",
        ),
        Check(
            f"acoustic ringing over {RINGING_FROM:g}–{case.case.end_time:g} s: half the swing of the interior's slope of "
            "pressure against depth, over ρ g",
            ringing,
            0.005,
            "water at rest does not ring: the column settled before t = 0 keeps only what its settling left, which the water's "
            "damping must not let grow",
        ),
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
        "depth_m": depth_mid[interior_bins].tolist(),
        "offset_depth_m": depth_mid[below_top].tolist(),
        "relative_error": rel.tolist(),
        "offset_below_the_top_three_layers_pa": offset.tolist(),
        "bottom_wall_relative_error": float(bottom_rel),
        "water_depth_m": h,
        "mean_speed_max_m_s": float(max(speeds)),
        "ringing_after_2_s": ringing,
        "per_particle_scatter_over_rho_g_h": float(np.mean(scatter)),
    }
    return Report("still_water", checks, figures, [plot]).written(out)


if __name__ == "__main__":
    main(run, FOLDER)

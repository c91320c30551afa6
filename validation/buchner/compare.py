"""Dam break against a wall, Buchner (2002): the pressure on the far wall at P1 and P2.

python validation/buchner/compare.py [OUT] [REFINEMENT] [--quick]
"""

from __future__ import annotations

from pathlib import Path

import matplotlib
import meshio

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import emps
from emps.output import read_frame_index, read_series
from emps.run import run_case
from emps.validation import Check, Report, folder_case, main, saved_figure, window_means
from emps.variants import refined

FOLDER = Path(__file__).resolve().parent
DATA = FOLDER / "data"
SENSORS = {"P1": "buchner2002_P1_via_trixiparticles.csv", "P2": "buchner2002_P2_via_trixiparticles.csv"}
#: Windows over which the pressures are averaged, in t √(g/H) (as validation/lobovsky): the
#: extracted series carry the thesis figure's spikes, their means over such windows the load.
WINDOW = 0.25
#: After the impact's first rise the wall carries the water running up it and piled against it:
#: P1's window means are compared over this range of T (the measured series' plateau).
AFTER = (3.0, 5.5)
ARRIVAL = 0.1  # p / (ρ g H) that marks the surge's arrival at a sensor
#: The instants (T) of the run-up figure: the impact, the first window compared, its end, the plateau.
SNAPSHOTS = (2.6, 3.0, 3.4, 4.0)


def measured(sensor: str) -> tuple[np.ndarray, np.ndarray]:
    """T = t √(g/H) and p / (ρ g H) of the sensor's extracted series."""
    rows = [line for line in (DATA / SENSORS[sensor]).read_text().splitlines() if line and not line.startswith("#")]
    T, p = np.array([[float(v) for v in row.split(",")] for row in rows[1:]]).T  # rows[0]: the columns' names
    return T, p


def arrival(T: np.ndarray, p: np.ndarray) -> float:
    """The first T at which p / (ρ g H) exceeds ARRIVAL (NaN if it never does)."""
    over = np.nonzero(p > ARRIVAL)[0]
    return float(T[over[0]]) if len(over) else float("nan")


def runup_figure(out: Path, case, H: float, rate: float) -> tuple[Path, dict[str, float]]:
    """The water by the far wall at the frames nearest `SNAPSHOTS` (T = t √(g/H), `rate` = √(g/H)),
    coloured by p / (ρ g H), the sensors marked; and at each, the share of the water particles
    within two influence radii of P1 at zero pressure (eq. 11: n ≤ n0)."""
    frames = read_frame_index(out)
    wall, probe = case.geometry.tank.x[1], {pr.name: pr.point for pr in case.output.probes}
    rho_g_H = case.fluid.density * case.gravity * H
    fig, axes = plt.subplots(1, len(SNAPSHOTS), figsize=(3.2 * len(SNAPSHOTS), 3.9), sharey=True)
    shares = {}
    for ax, T in zip(axes, SNAPSHOTS):
        t, path = min(frames, key=lambda f: abs(f[0] * rate - T))
        m = meshio.read(path)
        water = m.point_data["kind"] == emps.FLUID
        x, p = m.points[water], m.point_data["pressure"][water] / rho_g_H
        near = np.hypot(x[:, 0] - probe["P1"][0], x[:, 1] - probe["P1"][1]) < 2 * case.numerics.re
        key = f"{t * rate:.2f}"
        shares[key] = float(np.mean(p[near] <= 0)) if near.any() else float("nan")
        shown = x[:, 0] > wall - 0.9
        sc = ax.scatter(x[shown, 0], x[shown, 1], c=p[shown], s=1.5, vmin=0, vmax=1.2, cmap="viridis")
        for name, (px, py) in probe.items():
            ax.plot(px, py, "r+", ms=10)
            ax.annotate(name, (px, py), xytext=(-16, 4), textcoords="offset points", color="r", fontsize=7)
        ax.set_xlim(wall - 0.9, wall + 0.02)
        ax.set_ylim(0, 1.0)
        ax.set_aspect("equal")
        ax.set_xlabel("x (m)")
        ax.set_title(f"T = {key}\n{100 * shares[key]:.0f} % of the water near P1 at p = 0", fontsize=8)
    axes[0].set_ylabel("y (m)")
    fig.colorbar(sc, ax=list(axes), label=r"$p / \rho g H$", shrink=0.8)
    fig.suptitle(f"The run-up on the far wall, l0 = {1000 * case.numerics.particle_spacing:g} mm", fontsize=10)
    return saved_figure(fig, out / "buchner_runup.png", dpi=110), shares


def run(out: Path, refinement: int = 1, quick: bool = False) -> Report:
    case = refined(folder_case(FOLDER, quick), refinement)
    run_case(case, out, progress=False)
    s = read_series(out / "timeseries.csv")
    H = case.geometry.water[0].y[1] - case.geometry.water[0].y[0]
    g, rho, l0 = case.gravity, case.fluid.density, case.numerics.particle_spacing
    T = s["t"] * np.sqrt(g / H)
    edges = np.arange(2.0, 6.0, WINDOW)
    after = (edges >= AFTER[0]) & (edges + WINDOW <= AFTER[1] + 1e-9)

    fig, axes = plt.subplots(1, 2, figsize=(12, 4.4))
    figures = {}
    for ax, sensor in zip(axes, SENSORS):
        Te, pe = measured(sensor)
        ps = s[f"pressure_{sensor}"] / (rho * g * H)
        me, ms = window_means(Te, pe, edges, WINDOW), window_means(T, ps, edges, WINDOW)
        figures[sensor] = {
            "T": edges.tolist(),
            "measured": me.tolist(),
            "emps": ms.tolist(),
            "arrival": [arrival(Te, pe), arrival(T, ps)],
            "largest_window_difference": float(np.nanmax(np.abs(ms - me)[after])),
        }
        ax.plot(T, ps, color="C0", lw=0.4, alpha=0.4, label=f"emps, every {1000 * case.output.series_interval:g} ms")
        ax.plot(Te, pe, "k.", ms=3, label="Buchner 2002 (extracted)")
        ax.step(edges, me, "k-", where="post", lw=1.2, label=f"its means over {WINDOW} in T")
        ax.step(edges, ms, "C0-", where="post", lw=1.2, label=f"emps, means over {WINDOW}")
        if sensor == "P1":
            ax.axvspan(*AFTER, color="0.92", zorder=0)
        ax.set_xlim(2, 6)
        ax.set_ylim(-0.2, 1.6)
        ax.set_xlabel(r"$T = t\,\sqrt{g/H}$")
        ax.set_ylabel(r"$p / \rho g H$")
        ax.grid(alpha=0.3)
        came, came_emps = figures[sensor]["arrival"]
        ax.set_title(f"{sensor}: arrival T = {came_emps:.2f} (measured {came:.2f})", fontsize=9)
    axes[0].legend(fontsize=7, loc="upper right")
    title = f"Dam break against a wall (Buchner 2002), l0 = {1000 * l0:g} mm; P1's window means compared over the grey span"
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    plot = saved_figure(fig, out / "buchner.png", dpi=110)

    runup, figures["zero_pressure_share_near_P1"] = runup_figure(out, case, H, np.sqrt(g / H))

    measured_arrival, arrived = figures["P1"]["arrival"]
    checks = [
        Check(
            "P1 (0.16 m up the far wall): the surge's arrival, p > 0.1 ρ g H, relative to the measured",
            abs(arrived - measured_arrival) / measured_arrival,
            0.05,
            "a good particle code gets it within a few per cent: the simulated P1 that TrixiParticles.jl's validation "
            "keeps as its reference (validation/dam_break_2d/sim_pressure_sensor_P1.csv; its plot labels the series "
            "the δ-SPH of Marrone et al. 2011) reaches 0.1 ρ g H at T = 2.57, 2.54 and 2.54 at H/40, H/80 and H/320 "
            "against the measured 2.49: 2.1–3.3 % late; 5 %",
        ),
        Check(
            f"P1: the largest difference of its means over windows of {WINDOW} in T from the measured ones over "
            f"T = {AFTER[0]:g}–{AFTER[1]:g}, in ρ g H",
            figures["P1"]["largest_window_difference"],
            0.1,
            "the same δ-SPH's window means stay within about 0.06 ρ g H of the measured ones there at each of its three "
            "resolutions (pointwise within 0.09), and the two extractions of the thesis figure agree within about 0.02 "
            "(the data's provenance): 0.1 ρ g H",
        ),
    ]
    return Report("buchner", checks, figures, [plot, runup]).written(out)


if __name__ == "__main__":
    main(run, FOLDER)

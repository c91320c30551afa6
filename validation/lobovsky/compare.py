"""Dam break against a wall, Lobovský et al. (2014): water levels at four gauges and the pressure
at the far wall's sensors.

python validation/lobovsky/compare.py [OUT] [REFINEMENT] [--quick]
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from emps.output import read_series
from emps.run import run_case
from emps.validation import Check, Report, folder_case, main, saved_figure, window_means
from emps.variants import refined

FOLDER = Path(__file__).resolve().parent
DATA = FOLDER / "data"
#: The gauges' published series (Lobovský et al. 2014, Fig. 16): one for H1, two for the others.
LEVELS = {"H1": ("H1_2",), "H2": ("H2_3", "H2_4"), "H3": ("H3_3", "H3_4"), "H4": ("H4_4", "H4_5")}
#: The far wall's sensors (Fig. 18, impact event 5): the file of each, by the sensor's name.
PRESSURES = {"sensor1": 5, "sensor2": 4, "sensor3": 2, "sensor4": 1}
#: The levels are compared up to this t √(g/H): later the water thrown up the far wall falls back
#: as a plunging wave, which reaches H4 from T ≈ 6 and breaks differently in each repetition.
T_LEVELS = 6.0
#: Windows over which the pressures are averaged, in t √(g/H): one impact's peaks scatter widely
#: between repetitions, their means over such windows do not (the data's provenance note).
WINDOW = 0.25
ARRIVAL = 0.1  # p / (ρ g H) that marks the surge's arrival at a sensor
#: After the impact (T from 3 to 6.5) the wall carries the water piled against it: the windows'
#: mean difference there is reported, not checked (README).
AFTER = (3.0, 6.5)


def levels() -> dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """Per gauge, T = t √(g/H), the mean h/H of its published series and their largest difference."""
    out = {}
    for gauge, files in LEVELS.items():
        series = [np.loadtxt(DATA / f"Fig16_WaterLevels_{f}.dat") for f in files]
        h = np.array([s[:, 1] for s in series])
        out[gauge] = (series[0][:, 0], h.mean(axis=0), h.max(axis=0) - h.min(axis=0))
    return out


def pressures() -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Per sensor, T and p / (ρ g H) of impact event 5."""
    return {name: tuple(np.loadtxt(DATA / f"Fig18_peak_event_5_sensors_{k}.dat").T) for name, k in PRESSURES.items()}


def run(out: Path, refinement: int = 1, quick: bool = False) -> Report:
    case = refined(folder_case(FOLDER, quick), refinement)
    run_case(case, out, progress=False)
    s = read_series(out / "timeseries.csv")
    H = case.geometry.water[0].y[1] - case.geometry.water[0].y[0]
    g, rho, l0 = case.gravity, case.fluid.density, case.numerics.particle_spacing
    T = s["t"] * np.sqrt(g / H)

    fig, axes = plt.subplots(2, 4, figsize=(16, 7))
    checks, figures = [], {}
    for ax, (gauge, (Te, he, spread)) in zip(axes[0], levels().items()):
        hs = np.interp(Te, T, s[f"level_{gauge}"] / H)
        keep = Te <= T_LEVELS
        error = float(np.mean(np.abs(hs - he)[keep]))
        figures[gauge] = {"mean_abs_difference": error, "published_series_differ_by_at_most": float(spread[keep].max())}
        ax.plot(Te, he, "k-", lw=1, label="Lobovský et al. 2014 (mean of the series)")
        ax.plot(T, s[f"level_{gauge}"] / H, "C0-", lw=1, label="emps")
        ax.axvline(T_LEVELS, color="0.5", ls="--", lw=0.8)
        ax.set_title(f"{gauge}: mean |Δh| / H = {error:.3f} up to T = {T_LEVELS:g}", fontsize=9)
        ax.set_xlabel(r"$T = t\,\sqrt{g/H}$")
        ax.set_ylabel("h / H")
        ax.grid(alpha=0.3)
        checks.append(
            Check(
                f"level at {gauge}, mean |h − h_exp| / H up to T = {T_LEVELS:g}",
                error,
                2 * l0 / H,
                "the level is the top particle of the column plus half a spacing, resolved to a spacing, and the surge's tip "
                "is a wedge that a particle model spreads over about one more; the published series of a gauge differ by "
                f"up to {spread[keep].max():.3f} H before T = {T_LEVELS:g}: two spacings of H, the bound of the residual "
                "column in validation/dambreak",
            )
        )
    axes[0][0].legend(fontsize=7)
    edges = np.arange(2.0, 7.0, WINDOW)
    for ax, (sensor, (Te, pe)) in zip(axes[1], pressures().items()):
        ps = s[f"pressure_{sensor}"] / (rho * g * H)
        me, ms = window_means(Te, pe, edges, WINDOW), window_means(T, ps, edges, WINDOW)
        arrival_e, arrival_s = float(Te[np.argmax(pe > ARRIVAL)]), float(T[np.argmax(ps > ARRIVAL)]) if np.any(ps > ARRIVAL) else np.nan
        after = (edges >= AFTER[0]) & (edges + WINDOW <= AFTER[1])
        difference = float(np.nanmean(np.abs(ms - me)[after]))
        figures[sensor] = {
            "T": edges.tolist(),
            "experiment": me.tolist(),
            "emps": ms.tolist(),
            "arrival": [arrival_e, arrival_s],
            "mean_abs_difference_after_the_impact": difference,
        }
        ax.plot(Te, pe, color="0.8", lw=0.5, label="event 5, 20 kHz")
        ax.step(edges, me, "k-", where="post", label=f"its means over {WINDOW} in T")
        ax.step(edges, ms, "C0-", where="post", label=f"emps, means over {WINDOW}")
        ax.set_xlim(2, 7)
        ax.set_ylim(-0.2, 3.5)
        ax.set_title(f"{sensor}: arrival T = {arrival_s:.2f} ({arrival_e:.2f}); after: mean |Δp| = {difference:.2f}", fontsize=9)
        ax.set_xlabel(r"$T = t\,\sqrt{g/H}$")
        ax.set_ylabel(r"$p / \rho g H$")
        ax.grid(alpha=0.3)
        if sensor == "sensor1":
            checks.append(
                Check(
                    "sensor 1 (3 mm over the bottom): the surge's arrival, p > 0.1 ρ g H, relative to the experiment's",
                    abs(arrival_s - arrival_e) / arrival_e,
                    0.15,
                    "the surge reaches the far wall 3.4 H from the column; particle codes released at once lead a dam break's "
                    "front by up to some 15 % (the time the gate takes to open; validation/dambreak's front check)",
                )
            )
    axes[1][0].legend(fontsize=7)
    fig.suptitle(f"Dam break against a wall (Lobovský et al. 2014), l0 = {1000 * l0:g} mm", fontsize=10)
    fig.tight_layout()
    plot = saved_figure(fig, out / "lobovsky.png", dpi=110)
    return Report("lobovsky", checks, figures, [plot]).written(out)


if __name__ == "__main__":
    main(run, FOLDER)

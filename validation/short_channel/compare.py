"""A short open channel: the inflow at the set discharge, the outflow over a free overfall, the
particle balance, and the depth along the bed against Bernoulli.

    python validation/short_channel/compare.py [OUT]
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import meshio
import numpy as np

import emps
from emps.output import read_series
from emps.run import run_case
from emps.validation import Check, Report, folder_case, main, saved_figure
from emps.variants import refined

FOLDER = Path(__file__).resolve().parent
STEADY = 2.0  # s: the front reaches the overfall after about 1 s


def bernoulli_depth(q: float, g: float, slope: float, s: float) -> float:
    """The supercritical depth h at s along a frictionless bed of slope I from the critical depth
    h_c at s = 0: h + q² / (2 g h²) = 1.5 h_c + I s."""
    hc = (q * q / g) ** (1 / 3)
    lo, hi = 0.3 * hc, hc
    for _ in range(60):
        m = 0.5 * (lo + hi)
        lo, hi = (m, hi) if m + q * q / (2 * g * m * m) > 1.5 * hc + slope * s else (lo, m)
    return 0.5 * (lo + hi)


def run(out: Path, refinement: int = 1, quick: bool = False) -> Report:
    case = refined(folder_case(FOLDER, quick), refinement)
    run_case(case, out, progress=False)
    s = read_series(out / "timeseries.csv")
    c, l0, g = case.geometry.channel, case.numerics.particle_spacing, case.gravity
    q = c.discharge
    steady = s["t"] > STEADY
    means = {k: float(np.mean(s[k][steady])) for k in ("discharge_in", "discharge_mid", "discharge_out")}
    column = round(c.depth_in(g) / l0) * l0**2  # the water of one column of inflow particles, m²
    d = read_series(out / "depth_profile.csv")
    hc = (q * q / g) ** (1 / 3)
    # Bernoulli's reach: gradually varied flow, three critical depths from the inlet (where the
    # inflow's parallel sheet adjusts to the accelerating one) and from the brink (its drawdown).
    middle = (d["s"] > 3 * hc) & (d["s"] < c.length - 3 * hc)
    expected = np.array([bernoulli_depth(q, g, c.slope, v) for v in d["s"][middle]])
    rel = (d["depth"][middle] - expected) / expected
    energy = d["depth"][middle] + q * q / (2 * g * d["depth"][middle] ** 2) - c.slope * d["s"][middle]
    energy_spread = float(np.ptp(energy) / energy.mean())
    m = meshio.read(sorted((out / "frames").glob("*.vtu"))[-1])
    theta = np.arctan(c.slope)
    along = m.points[:, 0] * np.cos(theta) - m.points[:, 1] * np.sin(theta)

    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 3.8))
    for k in ("discharge_in", "discharge_mid", "discharge_out"):
        ax.plot(s["t"], s[k], label=k.replace("discharge_", ""))
    ax.axhline(q, color="k", ls="--", lw=0.8, label="q_in")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("discharge (m²/s)")
    ax.set_title(f"Mean outflow after {STEADY:g} s {means['discharge_out']:.4f} m²/s for q_in = {q} m²/s", fontsize=9)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    bx.plot(d["s"], d["depth"] * 1e3, "o", ms=3, mfc="none", label="emps, mean over the last 2 s")
    bx.plot(d["s"][middle], expected * 1e3, "k-", label="Bernoulli from the critical depth")
    bx.set_xlabel("s along the bed (m)")
    bx.set_ylabel("depth (mm)")
    bx.set_title(f"Depth: up to {100 * np.abs(rel).max():.1f} % off Bernoulli, energy spread {100 * energy_spread:.1f} %", fontsize=9)
    bx.legend(fontsize=8)
    bx.grid(alpha=0.3)
    plot = saved_figure(fig, out / "short_channel.png")

    checks = [
        Check.that(
            "particle count = initial + created − removed at every row",
            bool(np.array_equal(s["particles"], s["particles"][0] + s["created"] - s["removed"])) and s["removed"][-1] > 1000,
            "mass is conserved exactly: particles are only created by the inflow and removed at the sink",
        ),
        Check(
            f"mean inflow after {STEADY:g} s against q_in",
            abs(means["discharge_in"] - q),
            column / (s["t"][-1] - STEADY) + 1e-12,
            "created particles carry q_in exactly on average; over a window they come in whole columns, so the mean is off by "
            "up to one column's water over the window",
            "m²/s",
        ),
        Check(
            f"mean outflow at the bed's end after {STEADY:g} s against q_in, relative",
            abs(means["discharge_out"] - q) / q,
            0.05,
            "the flow is steady after 2 s, so what comes in goes out; what is left is the change of the water stored in the "
            "channel over the window",
        ),
        Check(
            f"mean discharge at mid-channel after {STEADY:g} s against q_in, relative",
            abs(means["discharge_mid"] - q) / q,
            0.05,
            "the same, half way down",
        ),
        Check(
            "depth at the inlet against the critical depth", abs(float(d["depth"][0]) - hc), l0, "the depth is resolved to a spacing", "m"
        ),
        Check(
            "depth along the bed against Bernoulli, largest relative difference",
            float(np.abs(rel).max()),
            0.03,
            "the surface, the mean over 2 s of the top particle plus l0/2, is placed within about a fifth of a spacing, 1 mm, "
            "3 % of the 26–35 mm sheet; the bed's viscous shear (ν = 1e-6 m²/s, a boundary layer under a millimetre over "
            "0.6 m) takes well under 0.1 % of the energy",
        ),
        Check(
            "energy head h + q²/(2 g h²) − I s along the bed (farther than 3 h_c from both ends; the bed drops by I s), "
            "its spread over its mean",
            energy_spread,
            0.02,
            "Bernoulli: on a frictionless bed the energy head is the same at every section; the depth's 1 mm, in h and "
            "through q²/(2 g h²), moves it by about 1 %",
        ),
        Check.that(
            "inflow particles only upstream of the inlet section, fluid only above the sink",
            bool(np.all(along[m.point_data["kind"] == emps.INFLOW] < 0))
            and bool(np.all(m.points[m.point_data["kind"] == emps.FLUID, 1] > -np.tan(theta) * c.length - c.sink_depth)),
            "inflow particles become fluid at the inlet section; the sink removes what fell past it",
        ),
    ]
    figures = {"q_in": q, **means, "depth_relative_difference": rel.tolist(), "energy_spread": energy_spread}
    return Report("short_channel", checks, figures, [plot]).written(out)


if __name__ == "__main__":
    main(run, FOLDER)

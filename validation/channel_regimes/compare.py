"""An inflow of a given state on a horizontal, frictionless bed. Subcritical inflows against the
tailwater of an end sill, whose crest ends in a free overfall: the Froude number along the bed,
the energy head, the depth against Bernoulli, the outflow, and the end depth at the crest's brink
against the free overfall's measured 0.715 y_c. A supercritical inflow over a free overfall: the
same along the bed.

python validation/channel_regimes/compare.py [OUT] [REFINEMENT]
"""

from __future__ import annotations

from pathlib import Path
from typing import NamedTuple

import matplotlib
import meshio

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import emps
from emps.output import read_frame_index, read_series
from emps.run import run_case
from emps.validation import Check, Report, folder_case, main, saved_figure
from emps.variants import refined

FOLDER = Path(__file__).resolve().parent
STEADY = 6.0  # s: the discharge over the brink is averaged from here to the end, as the depth profile (case.toml)
ROUSE = 0.715  # y_e / y_c at the brink of a free overfall with a subcritical approach (Rouse 1936)


class Regime(NamedTuple):
    """One run: its name, the inflow's depth and discharge, the sill (None: a free overfall at the
    bed's end), the bed's length, and the reach of the bed (s from, to) whose flow is compared."""

    name: str
    depth: float
    discharge: float
    sill: tuple[float, float] | None
    length: float
    reach: tuple[float, float]


#: The run of `make test` (the case file's; `validation/short_channel` has a supercritical sheet
#: there), and the full set of `make validate` (a supercritical inflow, a second subcritical
#: discharge).
QUICK = (Regime("subcritical, h_in = 1.64 y_c", 0.05, 0.01662, (0.01, 0.1), 1.0, (0.1, 0.8)),)
FULL = (
    *QUICK,
    Regime("supercritical, h_in = 0.73 y_c", 0.025, 0.02, None, 0.6, (0.05, 0.5)),
    Regime("subcritical, h_in = 1.37 y_c", 0.05, 0.02181, (0.005, 0.1), 1.0, (0.1, 0.8)),
)


def case_of(base: emps.Case, regime: Regime) -> emps.Case:
    data = base.model_dump(mode="json", exclude_none=True)
    channel = data["geometry"]["channel"]
    channel.update(length=regime.length, discharge=regime.discharge, inflow_depth=regime.depth)
    for k in ("outlet", "sill_height", "sill_length"):
        channel.pop(k, None)
    if regime.sill is None:
        data["geometry"].pop("water", None)
    else:
        channel.update(outlet="sill", sill_height=regime.sill[0], sill_length=regime.sill[1])
        data["geometry"]["water"] = [{"x": [0.0, regime.length - regime.sill[1]], "y": [0.0, regime.depth]}]
    data["case"]["name"] = f"{base.case.name}_{'sub' if regime.sill else 'super'}critical_q{regime.discharge:g}"
    return emps.parse_case(data, base.source)


def run(out: Path, refinement: int = 1, regimes: tuple[Regime, ...] = QUICK, quick: bool = False) -> Report:
    out.mkdir(parents=True, exist_ok=True)
    base = refined(folder_case(FOLDER, quick), refinement)
    g = base.gravity
    checks, figures = [], {}
    fig, axes = plt.subplots(len(regimes), 1, figsize=(8, 2.6 * len(regimes)), squeeze=False)
    for ax, regime in zip(axes[:, 0], regimes):
        case = case_of(base, regime)
        folder = out / case.case.name
        run_case(case, folder, progress=False)
        series = read_series(folder / "timeseries.csv")
        profile = read_series(folder / "depth_profile.csv")
        q = regime.discharge
        yc = (q * q / g) ** (1 / 3)
        s, h = profile["s"], profile["depth"]
        on = (s > regime.reach[0]) & (s < regime.reach[1])
        froude = q / (h[on] * np.sqrt(g * h[on]))
        head = h[on] + q * q / (2 * g * h[on] ** 2)
        # Bernoulli on a horizontal frictionless bed: the head of the first section of the
        # reach, the same everywhere, and the depth of that head on the regime's branch.
        reference = float(head[0])
        subcritical = regime.sill is not None
        bernoulli = float(_depth_of_head(reference, q, g, subcritical))
        outflow = float(np.mean(series["discharge_out"][series["t"] > STEADY]))
        name = regime.name
        row = {
            "y_c": yc,
            "froude_range": [float(froude.min()), float(froude.max())],
            "head_spread": float(np.ptp(head) / head.mean()),
            "depth_against_bernoulli": float(np.abs(h[on] - bernoulli).max() / bernoulli),
            "outflow_relative": abs(outflow - q) / q,
        }
        regime_check = (
            Check(f"{name}: largest Froude number along the bed", row["froude_range"][1], 1.0, "a subcritical flow: F < 1")
            if subcritical
            else Check(
                f"{name}: smallest Froude number along the bed", row["froude_range"][0], 1.0, "a supercritical flow: F > 1", sense=">"
            )
        )
        checks += [
            Check.that(
                f"{name}: particle count = initial + created − removed at every row",
                bool(np.array_equal(series["particles"], series["particles"][0] + series["created"] - series["removed"]))
                and series["removed"][-1] > 0,
                "mass is conserved exactly: particles are only created by the inflow and removed past the brink",
            ),
            regime_check,
            Check(
                f"{name}: energy head h + q²/(2 g h²) along the bed, its spread over its mean",
                row["head_spread"],
                0.02,
                "Bernoulli: the same head at every section of a frictionless bed (the bed's viscous shear, ν = 1e-6 m²/s, takes "
                "well under 0.1 % over this metre); the surface, placed within about a fifth of a spacing, moves it by about 1 %",
            ),
            Check(
                f"{name}: depth along the bed against Bernoulli's from the head at s = {regime.reach[0]:g} m, largest relative difference",
                row["depth_against_bernoulli"],
                0.03,
                "the surface (the mean over 2 s of the top particle plus l0/2) is placed within about a fifth of a spacing, "
                "1 mm, 2–4 % of these 25–55 mm depths",
            ),
            Check(
                f"{name}: mean outflow over the brink after {STEADY:g} s against q, relative",
                row["outflow_relative"],
                0.01,
                "steady: what comes in goes out; the rest is the water stored in the channel, which the start at the steady "
                "depth keeps small",
            ),
        ]
        if subcritical:
            end = end_depth(folder, case)
            row["end_depth_over_y_c"] = end / yc
            checks.append(
                Check(
                    f"{name}: end depth at the crest's brink over y_c against the free overfall's {ROUSE}, relative difference",
                    abs(end / yc - ROUSE) / ROUSE,
                    0.05,
                    f"y_e / y_c = {ROUSE} for a free overfall with a subcritical approach (Rouse 1936, Civil Engineering 6, "
                    "257–260; 0.705–0.72 in later flumes, Rajaratnam & Muralidhar 1968); the brink's depth, some four spacings, "
                    "is resolved to about a fifth of one: 5 %",
                )
            )
        figures[name] = row
        ax.plot(s, h * 1e3, "b-", lw=1, label="emps: mean surface over the last 2 s")
        ax.axhline(bernoulli * 1e3, color="k", ls="--", lw=0.8, label=f"Bernoulli's depth: {bernoulli * 1e3:.1f} mm")
        ax.axhline(yc * 1e3, color="r", ls=":", lw=0.8, label=f"critical depth y_c = {yc * 1e3:.1f} mm")
        ax.axvspan(*regime.reach, color="0.9", zorder=0)
        ax.set_ylabel("surface over the bed (mm)")
        ax.set_title(
            f"{name}: F {row['froude_range'][0]:.2f}–{row['froude_range'][1]:.2f}, head spread {100 * row['head_spread']:.1f} %, "
            f"outflow {100 * row['outflow_relative']:.2f} % off q",
            fontsize=8,
        )
        ax.legend(fontsize=7, loc="lower left")
        ax.grid(alpha=0.3)
    axes[-1, 0].set_xlabel("s along the bed (m)")
    plots = [saved_figure(fig, out / "channel_regimes.png")]
    return Report("channel_regimes", checks, figures, plots).written(out)


def end_depth(folder: Path, case: emps.Case) -> float:
    """The depth at the brink, over the sill's crest: in each frame after STEADY, the highest
    water particle of the column one spacing wide upstream of the brink plus half a spacing,
    less the crest's height; the mean over the frames, m."""
    c, l0 = case.geometry.channel, case.numerics.particle_spacing
    depths = []
    for t, path in read_frame_index(folder):
        if t < STEADY:
            continue
        m = meshio.read(path)
        water = m.points[m.point_data["kind"] == emps.FLUID]
        column = water[(water[:, 0] > c.length - l0) & (water[:, 0] <= c.length)]
        depths.append(column[:, 1].max() + 0.5 * l0 - c.sill_height)
    return float(np.mean(depths))


def _depth_of_head(head: float, q: float, g: float, subcritical: bool) -> float:
    """The depth h with h + q²/(2 g h²) = head on the subcritical (h > y_c) or the supercritical
    branch, by bisection."""
    yc = (q * q / g) ** (1 / 3)
    lo, hi = (yc, head) if subcritical else (0.2 * yc, yc)
    for _ in range(80):
        m = 0.5 * (lo + hi)
        above = m + q * q / (2 * g * m * m) > head
        lo, hi = ((lo, m) if above else (m, hi)) if subcritical else ((m, hi) if above else (lo, m))
    return 0.5 * (lo + hi)


if __name__ == "__main__":
    main(run, FOLDER)

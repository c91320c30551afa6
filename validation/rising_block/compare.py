"""A light block released under still water (on the bed, just above it, at mid-depth) rises and
floats at Archimedes' draft; its heave decays, with a period reported against the hydrostatic
estimate.

python validation/rising_block/compare.py [OUT] [REFINEMENT]
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import emps
from emps.validation import Check, Report, folder_case, main, saved_figure, surface_level
from emps.variants import refined, with_contact_model

FOLDER = Path(__file__).resolve().parent
#: (where, density kg/m³, centroid height m, contact model) of the run in `make test` and of the
#: full set of `make validate`: the block (0.05 m high) laid on the bed, with one spacing of
#: water under it, at mid-depth; 500–900 kg/m³.
QUICK = (("mid-depth", 800.0, 0.08, "paper"),)
FULL = (
    ("mid-depth", 800.0, 0.08, "paper"),
    ("on the bed", 800.0, 0.025, "paper"),
    ("on the bed", 800.0, 0.025, "dem"),
    ("just above the bed", 800.0, 0.03, "paper"),
    ("mid-depth", 500.0, 0.08, "paper"),
    ("mid-depth", 900.0, 0.08, "paper"),
)
GRAVITY = 9.81


def rise(case: emps.Case, density: float, height: float, model: str) -> dict[str, np.ndarray]:
    """Runs `case` with its block of `density` held with its centroid at `height` and the contact
    `model`; the draft, centroid height and angle every 0.02 s."""
    data = with_contact_model(case, model).model_dump(mode="json", exclude_none=True)
    data["blocks"][0].update(density=density, centroid=[data["blocks"][0]["centroid"][0], height])
    case = emps.parse_case(data, case.source)
    block, l0 = case.blocks[0], case.numerics.particle_spacing
    sim = emps.Simulation(case)
    rows: dict[str, list] = {"t": [], "draft": [], "y": [], "angle": []}
    for time in np.arange(0.02, case.case.end_time + 1e-9, 0.02):
        sim.run_until(time)
        b = sim.bodies[0]
        surface = surface_level(sim, b["x"], 0.5 * block.length + 4 * l0)
        for k, v in (("t", time), ("draft", surface - (b["y"] - 0.5 * block.height)), ("y", b["y"]), ("angle", b["angle"])):
            rows[k].append(v)
    history = {k: np.array(v) for k, v in rows.items()}
    history["state"] = sim.bodies[0]["state"]
    return history


def heave_period(t: np.ndarray, y: np.ndarray, level: float) -> float:
    """The period of the heave about `level` after the block first passes it: twice the mean time
    between its first successive crossings of that level (nan if it crosses fewer than 3 times)."""
    above = y > level
    crossings = t[1:][above[1:] != above[:-1]]
    return float(2.0 * np.diff(crossings[:5]).mean()) if len(crossings) >= 3 else float("nan")


def run(out: Path, refinement: int = 1, starts: tuple[tuple[str, float, float, str], ...] = QUICK, quick: bool = False) -> Report:
    out.mkdir(parents=True, exist_ok=True)
    case = refined(folder_case(FOLDER, quick), refinement)
    block, l0, rho = case.blocks[0], case.numerics.particle_spacing, case.fluid.density
    surface0 = case.geometry.water[0].y[1]
    fig, ax = plt.subplots(figsize=(6.4, 3.8))
    checks, figures = [], {}
    for k, (where, density, height, model) in enumerate(starts):
        h = rise(case, density, height, model)
        expected = density / rho * block.height
        late = h["t"] >= case.case.end_time - 1.0
        draft = float(h["draft"][late].mean())
        risen = float(h["y"][late].mean() - height)
        level = float(h["y"][late].mean())
        period = heave_period(h["t"], h["y"], level)
        hydrostatic = 2.0 * np.pi * np.sqrt(density * block.height / (rho * GRAVITY))
        first = h["t"] > h["t"][np.argmax(h["y"] > level)]
        overshoot = float(np.abs(h["y"][first] - level).max()) if first.any() else 0.0
        swing = 0.5 * float(np.ptp(h["y"][late]))
        name = f"{density:g} kg/m³ released {where} ({model} contacts)"
        ax.plot(h["t"], h["draft"] * 1e3, color=f"C{k}", lw=0.9, label=f"{name}: {draft * 1e3:.1f} mm")
        ax.axhline(expected * 1e3, color=f"C{k}", ls="--", lw=0.7)
        bound = max(0.05, 0.4 * l0 / expected)
        checks += [
            Check.that(
                f"{name}: has risen to the surface (centroid up by more than half the water above it)",
                risen > 0.5 * (surface0 - height - 0.5 * block.height),
                "a block lighter than water rises",
            ),
            Check(
                f"{name}: draft over the last second against Archimedes' (ρ_r/ρ_w) H, relative difference",
                abs(draft - expected) / expected,
                bound,
                "5 % where the draft spans 8 spacings or more (0.4 l0 there), 0.4 l0 where it spans fewer: the block's bottom "
                "is exact and the surface (the mean over columns of the top particle plus l0/2) is resolved to a fraction of a "
                "spacing; a block held by the water instead of floating misses by the whole draft",
            ),
            Check(
                f"{name}: |angle| over the last second",
                float(np.abs(h["angle"][late]).max()),
                0.05,
                "a block this flat floats level",
                "rad",
            ),
            Check.that(f"{name}: free of the bed at the end", h["state"] == "free", "it floats"),
            Check(
                f"{name}: the heave decays (its amplitude over the last second, half the centroid's range, over its first overshoot)",
                swing / overshoot if overshoot > 0 else 1.0,
                0.5,
                "a floating body's heave is a damped oscillation (radiated waves, viscosity)",
                "",
            ),
        ]
        figures[name] = {
            "draft_m": draft,
            "analytic_m": expected,
            "risen_m": risen,
            "heave_period_s": period,
            "hydrostatic_period_s": float(hydrostatic),
            "first_overshoot_m": overshoot,
        }
    ax.axvline(block.release_time, color="0.6", lw=0.8)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("draft (mm): surface − block bottom")
    ax.set_title(
        f"Rising blocks, {block.length * 1e3:g} × {block.height * 1e3:g} mm, l0 = {l0 * 1e3:g} mm (dashed: Archimedes)", fontsize=9
    )
    ax.legend(fontsize=6)
    ax.grid(alpha=0.3)
    plot = saved_figure(fig, out / "rising_block.png")
    return Report("rising_block", checks, figures, [plot]).written(out)


if __name__ == "__main__":
    main(run, FOLDER)

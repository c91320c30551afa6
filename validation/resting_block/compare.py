"""A dense block released just above the bed of still water sinks onto it and stays put, with
either contact model.

    python validation/resting_block/compare.py [OUT]
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import meshio
import numpy as np

import emps
from emps.output import BLOCK_COLUMNS, read_series
from emps.run import run_case
from emps.validation import Check, Report, folder_case, main, saved_figure
from emps.variants import refined, with_contact_model

FOLDER = Path(__file__).resolve().parent
SETTLED = 2.0  # s: on the bed by then
MODELS = ("paper", "dem")


def checks_of(model: str, out: Path, refinement: int, quick: bool) -> tuple[list[Check], Path]:
    """Runs the case (its quick version if `quick`) with the contact model `model` into `out` and
    checks it."""
    case = with_contact_model(refined(folder_case(FOLDER, quick), refinement), model)
    run_case(case, out, progress=False)
    s = read_series(out / "block0.csv")
    t, x, y = s["t"], s["x"], s["y"]
    settled = t >= SETTLED
    drift = float(np.ptp(x[settled]))
    l0 = case.numerics.particle_spacing
    on_bed = case.geometry.tank.y[0] + 0.5 * case.blocks[0].height

    fig, (a1, a2) = plt.subplots(2, 1, figsize=(6, 4.8), sharex=True)
    a1.plot(t, (x - x[0]) * 1e3)
    a1.set_ylabel("x − x₀ (mm)")
    a1.set_title(f"Block of 2300 kg/m³ on the bed ({model} contact): drift {drift * 1e3:.3f} mm over {t[-1] - SETTLED:.0f} s", fontsize=9)
    a2.plot(t, y * 1e3)
    a2.set_ylabel("centroid y (mm)")
    a2.set_xlabel("t (s)")
    for a in (a1, a2):
        a.grid(alpha=0.3)
    plot = saved_figure(fig, out / "resting_block.png")

    frames = sorted((out / "frames").glob("*.vtu"))
    frames_expected = case.steps_for(case.case.end_time) // case.steps_for(case.output.frame_interval) + 1
    lowest_rigid, labelled = np.inf, True
    for f in frames:
        m = meshio.read(f)
        rigid = m.point_data["kind"] == emps.RIGID
        labelled &= bool(np.all(m.point_data["body"][rigid] == 0) and np.all(m.point_data["body"][~rigid] == -1))
        lowest_rigid = min(lowest_rigid, float(m.points[rigid, 1].min()))
    states = set(s["state"][settled])
    allowed = {"stuck", "sliding"} if model == "paper" else {"stuck"}
    checks = [
        Check.that(
            f"{model}: block0.csv has its columns and the block is held before its release",
            list(s) == BLOCK_COLUMNS and set(s["state"][t < case.blocks[0].release_time]) == {"held"},
            "the outputs a user reads",
        ),
        Check.that(
            f"{model}: in contact with the bed from t = {SETTLED:g} s ({', '.join(sorted(states))})",
            states <= allowed,
            "it sank onto the bed; the paper's model may flip to sliding on a step's noise (DEM contacts may not)",
        ),
        Check(
            f"{model}: centroid against where it rests on the bed, largest difference",
            float(np.abs(y[settled] - on_bed).max()),
            1.5 * l0,
            "a film of water one particle thick may stay under it (the particles cannot drain it)",
            "m",
        ),
        Check(
            f"{model}: drift along the bed over {t[-1] - SETTLED:.0f} s",
            drift,
            1e-3,
            "a block with friction on a level bed in still water stays put: a fifth of a spacing",
            "m",
        ),
        Check(
            f"{model}: tilt from its face over {t[-1] - SETTLED:.0f} s, largest",
            float(np.degrees(np.abs(s["angle"][settled]).max())),
            2.0,
            "a block rests flat on a level bed (as validation/sinking_block's); a film one particle thick under one end "
            f"only would tilt it by atan(l0 / L) = {np.degrees(np.arctan(l0 / case.blocks[0].length)):.1f}°",
            "°",
        ),
        Check.that(
            f"{model}: every rigid particle centre above the bed surface in all {len(frames)} frames, frames labelled by body",
            lowest_rigid > case.geometry.tank.y[0] and labelled and len(frames) == frames_expected,
            "no rigid particle crosses the wall",
        ),
    ]
    return checks, plot


def run(out: Path, refinement: int = 1, quick: bool = False) -> Report:
    checks, plots = [], []
    for model in MODELS:
        c, p = checks_of(model, out / model, refinement, quick)
        checks += c
        plots.append(p)
    out.mkdir(parents=True, exist_ok=True)
    return Report("resting_block", checks, {}, plots).written(out)


if __name__ == "__main__":
    main(run, FOLDER)

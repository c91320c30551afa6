"""Sinking and resting: a dense square block released under the surface of still water, its
sinking speed once past its start-up against the terminal speed of a square cylinder (drag
coefficient 2.1), and its pose and spin once it rests on the bed.

python validation/sinking_block/compare.py [OUT] [REFINEMENT]
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import emps
from emps.validation import Check, Report, folder_case, main, saved_figure
from emps.variants import refined, with_contact_model

FOLDER = Path(__file__).resolve().parent
DRAG_COEFFICIENT = 2.1  # square cylinder, a face forward, Re ~ 1e4 (Lyn et al. 1995)
AT_REST = 0.4  # s: the last 0.4 s, the block on the bed
#: The fall, in sides of the block below its release, over which its mean sinking speed is its
#: terminal speed: past 9 sides the start-up is over (three of its time constants, (M + m_a) /
#: (½ ρ C_D D v) = 0.14 s with the square's added mass 1.19 ρ D², take some 6 sides, and the
#: wake sheds by then); the block accelerates under the drag of a wake still growing and overshoots
#: the terminal speed before that. To 18 sides, two sides above the bed.
TERMINAL_FALL = (9.0, 18.0)


#: The contact models of the run in `make test` and of the full set of `make validate`.
QUICK = ("dem",)
FULL = ("dem", "paper")


def sink(case: emps.Case, model: str) -> dict[str, np.ndarray]:
    """Runs `case` with the contact model `model`; the block's history every ten steps after its
    release, with its lowest particle centre over the bed."""
    case = with_contact_model(case, model)
    sim = emps.Simulation(case)
    sim.run_until(case.blocks[0].release_time)
    rows: dict[str, list] = {k: [] for k in ("t", "y", "vy", "angle", "omega", "state", "lowest")}
    start = sim.bodies[0]["y"]
    while sim.steps < case.steps_for(case.case.end_time):
        sim.advance(10)
        b = sim.bodies[0]
        for k, v in (("t", sim.time), ("y", b["y"]), ("vy", b["vy"]), ("angle", b["angle"]), ("omega", b["omega"])):
            rows[k].append(v)
        rows["state"].append(b["state"])
        rows["lowest"].append(float(sim.positions[sim.kinds == emps.RIGID][:, 1].min()) - case.geometry.tank.y[0])
    history = {k: np.array(v) for k, v in rows.items()}
    history["fall"] = start - history["y"]
    return history


def spring_compression(case: emps.Case, model: str) -> float:
    """How far (m) a DEM contact under the block's whole submerged weight is pressed in: k = M ω_c² / N_f with ω_c =
    2π / (CONTACT_PERIOD_STEPS Δt) and N_f the particles along a face (docs/model.md section 4); 0 for the paper's
    contacts, which have no spring."""
    if model != "dem":
        return 0.0
    block, l0 = case.blocks[0], case.numerics.particle_spacing
    omega = 2.0 * np.pi / (emps.CONTACT_PERIOD_STEPS * case.numerics.time_step)
    face_particles = round(max(block.length, block.height) / l0)
    return face_particles * (block.density - case.fluid.density) * case.gravity / (block.density * omega**2)


def run(out: Path, refinement: int = 1, models: tuple[str, ...] = QUICK, quick: bool = False) -> Report:
    out.mkdir(parents=True, exist_ok=True)
    case = refined(folder_case(FOLDER, quick), refinement)
    block, rho = case.blocks[0], case.fluid.density
    side, l0 = block.length, case.numerics.particle_spacing
    terminal = float(np.sqrt(2.0 * (block.density - rho) * case.gravity * side / (rho * DRAG_COEFFICIENT)))
    fig, (ax, bx) = plt.subplots(2, 1, figsize=(6.4, 5.0), sharex=True)
    ax.axhline(terminal, color="k", ls="--", lw=0.8, label=f"terminal speed, C_D = {DRAG_COEFFICIENT}: {terminal:.3f} m/s")
    checks, figures = [], {}
    for k, model in enumerate(models):
        h = sink(case, model)
        rest = h["t"] > case.case.end_time - AT_REST
        peak = float(-h["vy"].min())
        falling = (h["fall"] >= TERMINAL_FALL[0] * side) & (h["fall"] <= TERMINAL_FALL[1] * side)
        speed = float(-h["vy"][falling].mean())
        tilt = float(np.degrees(np.abs((h["angle"][rest] + np.pi / 4) % (np.pi / 2) - np.pi / 4)).max())
        spin = float(np.abs(h["omega"][rest]).max())
        states = {s for s, r in zip(h["state"], rest) if r}
        reynolds = speed * side / case.fluid.kinematic_viscosity
        ax.plot(h["t"], -h["vy"], color=f"C{k}", lw=0.9, label=f"{model} contacts: {speed:.3f} m/s over the fall, peak {peak:.3f}")
        ax.axvspan(h["t"][falling][0], h["t"][falling][-1], color=f"C{k}", alpha=0.08)
        bx.plot(h["t"], np.degrees(h["angle"]), color=f"C{k}", lw=0.9, label=f"{model}: angle (°)")
        bx.plot(h["t"], h["omega"], color=f"C{k}", lw=0.6, ls=":", label=f"{model}: ω (rad/s)")
        name = f"{model} contacts"
        checks += [
            Check(
                f"{name}: mean sinking speed over {TERMINAL_FALL[0]:g}–{TERMINAL_FALL[1]:g} sides of fall against the terminal speed "
                "of a square cylinder, relative difference",
                abs(speed - terminal) / terminal,
                0.15,
                f"C_D = 2.1 for a square cylinder with a face forward at Re = 21,400 (Lyn et al. 1995), 2.0–2.2 over Re = "
                f"1e3–1e5; here Re = {reynolds:.0f}. The block tumbles a little on its way and the tank is 8 blocks wide: 15 %",
            ),
            Check(f"{name}: tilt from the nearest face at rest", tilt, 2.0, "a square block rests on a face", "°"),
            Check(f"{name}: largest |ω| at rest", spin, 0.01, "a block at rest does not turn", "rad/s"),
            Check.that(f"{name}: the block is stuck at rest, no state chatter", states == {"stuck"}, "a resting block sticks"),
            Check(
                f"{name}: lowest rigid particle centre above the bed surface, in spacings",
                float(h["lowest"][rest].min() / l0),
                0.5 - spring_compression(case, model) / l0 - 1e-6,
                "the contact keeps a block's particles, disks of diameter l0, out of the bed; a DEM contact is a spring, "
                "pressed in at rest by its load over its stiffness, at most the whole submerged weight on one contact",
                "",
                ">",
            ),
        ]
        figures[name] = {
            "terminal_speed_m_per_s": speed,
            "peak_speed_m_per_s": peak,
            "tilt_deg": tilt,
            "largest_spin_at_rest_rad_per_s": spin,
            "mean_spin_at_rest_rad_per_s": float(np.abs(h["omega"][rest]).mean()),
            "film_under_block_spacings": float(h["lowest"][rest].mean() / l0 - 0.5),
        }
    figures["terminal_speed_of_cd_m_per_s"] = terminal
    ax.set_ylabel("−v_y (m/s)")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    bx.set_xlabel("t (s)")
    bx.legend(fontsize=7)
    bx.grid(alpha=0.3)
    ax.set_title(f"Square block {side * 1e3:g} mm, {block.density:g} kg/m³, l0 = {l0 * 1e3:g} mm", fontsize=9)
    plot = saved_figure(fig, out / "sinking_block.png")
    return Report("sinking_block", checks, figures, [plot]).written(out)


if __name__ == "__main__":
    main(run, FOLDER)

"""Sinking and resting: a dense square block released under the surface of still water, its
largest sinking speed against the terminal speed of a square cylinder (drag coefficient 2.1), and
its pose and spin once it rests on the bed.

python validation/sinking_block/compare.py [OUT] [REFINEMENT]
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
DRAG_COEFFICIENT = 2.1  # square cylinder, a face forward, Re ~ 1e4 (Lyn et al. 1995)
AT_REST = 0.4  # s: the last 0.4 s, the block on the bed (it lands at about 0.8 s, at rest by 1.05 s)


def run(out: Path, refinement: int = 1) -> Report:
    out.mkdir(parents=True, exist_ok=True)
    case = refined(emps.load_case(FOLDER / "case.toml"), refinement)
    block, rho = case.blocks[0], case.fluid.density
    side, l0 = block.length, case.numerics.particle_spacing
    terminal = float(np.sqrt(2.0 * (block.density - rho) * case.gravity * side / (rho * DRAG_COEFFICIENT)))
    sim = emps.Simulation(case)
    sim.run_until(block.release_time)
    t, y, vy, angle, omega, state, lowest = [], [], [], [], [], [], []
    while sim.steps < case.steps_for(case.case.end_time):
        sim.advance(10)
        b = sim.bodies[0]
        t.append(sim.time)
        y.append(b["y"])
        vy.append(b["vy"])
        angle.append(b["angle"])
        omega.append(b["omega"])
        state.append(b["state"])
        lowest.append(float(sim.positions[sim.kinds == emps.RIGID][:, 1].min()) - case.geometry.tank.y[0])
    t, y, vy, angle, omega, lowest = map(np.array, (t, y, vy, angle, omega, lowest))
    rest = t > case.case.end_time - AT_REST
    speed = float(-vy.min())
    tilt = float(np.degrees(np.abs((angle[rest] + np.pi / 4) % (np.pi / 2) - np.pi / 4)).max())
    spin = float(np.abs(omega[rest]).max())
    states = {s for s, r in zip(state, rest) if r}
    reynolds = speed * side / case.fluid.kinematic_viscosity

    fig, (ax, bx) = plt.subplots(2, 1, figsize=(6.4, 5.0), sharex=True)
    ax.plot(t, -vy, lw=0.9, label="sinking speed")
    ax.axhline(terminal, color="k", ls="--", lw=0.8, label=f"terminal speed, C_D = {DRAG_COEFFICIENT}: {terminal:.3f} m/s")
    ax.set_ylabel("−v_y (m/s)")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    bx.plot(t, np.degrees(angle), lw=0.9, label="angle (°)")
    bx.plot(t, omega, lw=0.7, label="ω (rad/s)")
    bx.set_xlabel("t (s)")
    bx.legend(fontsize=7)
    bx.grid(alpha=0.3)
    ax.set_title(f"Square block {side * 1e3:g} mm, {block.density:g} kg/m³, l0 = {l0 * 1e3:g} mm: peak {speed:.3f} m/s", fontsize=9)
    plot = saved_figure(fig, out / "sinking_block.png")

    checks = [
        Check(
            "largest sinking speed against the terminal speed of a square cylinder, relative difference",
            abs(speed - terminal) / terminal,
            0.15,
            f"C_D = 2.1 for a square cylinder with a face forward at Re = 21,400 (Lyn et al. 1995), 2.0–2.2 over Re = "
            f"1e3–1e5; here Re = {reynolds:.0f}. The block tumbles a little on its way and the tank is 8 blocks wide: 15 %",
        ),
        Check("tilt from the nearest face at rest", tilt, 2.0, "a square block rests on a face", "°"),
        Check("largest |ω| at rest", spin, 0.01, "a block at rest does not turn", "rad/s"),
        Check.that("the block is stuck at rest, no state chatter", states == {"stuck"}, "a resting block sticks"),
        Check(
            "lowest rigid particle centre above the bed surface, in spacings",
            float(lowest[rest].min() / l0),
            0.5 - 1e-6,
            "the contact keeps a block's particles, disks of diameter l0, out of the bed",
            "",
            ">",
        ),
    ]
    figures = {
        "terminal_speed_m_per_s": terminal,
        "peak_speed_m_per_s": speed,
        "tilt_deg": tilt,
        "largest_spin_at_rest_rad_per_s": spin,
        "mean_spin_at_rest_rad_per_s": float(np.abs(omega[rest]).mean()),
        "film_under_block_spacings": float(lowest[rest].mean() / l0 - 0.5),
    }
    return Report("sinking_block", checks, figures, [plot]).written(out)


if __name__ == "__main__":
    main(run, FOLDER)

"""Dam break against Martin & Moyce (1952): the surge front of a water column of height 2a.

python validation/dambreak/compare.py [OUT]     # runs the case into OUT (default results/dambreak_validation)
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from emps.output import read_series
from emps.run import run_case
from emps.validation import Check, Report, folder_case, main, reference_table, saved_figure
from emps.variants import refined

FOLDER = Path(__file__).resolve().parent
T_MAX = 3.3  # the front reaches the far wall (5a) at T ≈ 3.8; the comparison stops before it
#: The front's speed is compared over this range of T, past the gate's opening (Table 2's front
#: moves at a steady dZ/dT from T ≈ 1.4).
SPEED_RANGE = (1.4, T_MAX)
#: The time shifts tried, in T: the experiment's gate took time to open, the model's column is
#: released at once.
SHIFTS = np.arange(0.0, 0.5 + 1e-9, 0.005)


def front_speed(T: np.ndarray, Z: np.ndarray) -> float:
    """dZ/dT over SPEED_RANGE: the slope of the least-squares line through the points there."""
    keep = (T >= SPEED_RANGE[0]) & (T <= SPEED_RANGE[1])
    return float(np.polyfit(T[keep], Z[keep], 1)[0])


def best_shift(T: np.ndarray, Z: np.ndarray, T_exp: np.ndarray, Z_exp: np.ndarray) -> tuple[float, float, float]:
    """The delay δT of the simulated front that brings it nearest Table 2's (least squares over
    Table 2's times up to T_MAX), and the root-mean-square and largest |ΔZ| with it."""
    keep = T_exp <= T_MAX
    rms = [np.sqrt(np.mean((np.interp(T_exp[keep] - d, T, Z) - Z_exp[keep]) ** 2)) for d in SHIFTS]
    d = float(SHIFTS[int(np.argmin(rms))])
    dZ = np.abs(np.interp(T_exp[keep] - d, T, Z) - Z_exp[keep])
    return d, float(np.sqrt(np.mean(dZ**2))), float(dZ.max())


def martin_moyce() -> tuple[dict, dict]:
    """Martin & Moyce (1952), a = 2.25 in, n² = 2: Table 2, the front Z = x/a against
    T = t √(2g/a); Table 6, the residual height H = η/(2a) at the back wall against τ = t √(g/a)."""
    return reference_table(FOLDER / "martin_moyce_1952_table2.csv"), reference_table(FOLDER / "martin_moyce_1952_table6.csv")


def run(out: Path, refinement: int = 1, quick: bool = False) -> Report:
    case = refined(folder_case(FOLDER, quick), refinement)
    run_case(case, out, progress=False)
    s = read_series(out / "timeseries.csv")
    a = case.geometry.water[0].x[1] - case.geometry.water[0].x[0]
    scale = np.sqrt(2 * case.gravity / a)
    front, height = martin_moyce()
    T_exp, Z_exp = front["T"], front["Z"]
    keep = T_exp <= T_MAX
    Z_sim = np.interp(T_exp[keep], s["t"] * scale, s["front_x"] / a)
    rel = np.abs(Z_sim - Z_exp[keep]) / Z_exp[keep]
    worst = int(np.argmax(rel))
    tau, H_exp = height["tau"], height["H"]
    H_sim = np.interp(tau, s["t"] * np.sqrt(case.gravity / a), s["height"] / (2 * a))
    dH = np.abs(H_sim - H_exp)
    l0 = case.numerics.particle_spacing
    speed, speed_exp = front_speed(s["t"] * scale, s["front_x"] / a), front_speed(T_exp, Z_exp)
    shift, shifted_rms, shifted_max = best_shift(s["t"] * scale, s["front_x"] / a, T_exp, Z_exp)

    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4.4))
    bx.plot(s["t"] * np.sqrt(case.gravity / a), s["height"] / (2 * a), "-", color="C0", label="emps")
    bx.plot(tau, H_exp, "o", mfc="none", color="k", label="Martin & Moyce 1952, Table 6")
    bx.set_xlabel(r"$\tau = t\,\sqrt{g/a}$")
    bx.set_ylabel(r"$H = \eta / 2a$ at the back wall")
    bx.set_title(f"Residual column: largest difference {dH.max():.3f} (2 l0 / 2a = {2 * l0 / (2 * a):.3f})", fontsize=9)
    bx.grid(alpha=0.3)
    bx.legend(fontsize=8)
    ax.plot(s["t"] * scale, s["front_x"] / a, "-", color="C0", label=f"emps E-MPS ({case.numerics.pressure_gradient} gradient)")
    ax.plot(s["t"] * scale + shift, s["front_x"] / a, "--", color="C1", lw=1, label=f"emps delayed by δT = {shift:.3f} (the gate)")
    ax.plot(T_exp, Z_exp, "o", mfc="none", color="k", label="Martin & Moyce 1952, Table 2, a = 2.25 in")
    far_wall = (case.geometry.tank.x[1] - case.geometry.tank.x[0]) / a
    ax.axhline(far_wall, color="0.5", lw=0.8, ls="--")
    ax.text(0.1, far_wall, "far wall", va="bottom", fontsize=8, color="0.4")
    ax.set_xlim(0, min(far_wall, float(s["t"][-1] * scale)))
    ax.set_ylim(0.9, far_wall + 0.6)
    ax.set_xlabel(r"$T = t\,\sqrt{2g/a}$")
    ax.set_ylabel(r"$Z = x_{front}/a$")
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right", fontsize=8)
    ax.set_title(f"Dam break, column of height 2a: largest difference up to T = {T_MAX} is {100 * rel[worst]:.1f} %", fontsize=9)
    plot = saved_figure(fig, out / "dambreak_front.png", dpi=130)

    checks = [
        Check(
            f"front Z against Table 2 up to T = {T_MAX} (largest at T = {T_exp[keep][worst]:.2f})",
            float(rel[worst]),
            0.15,
            "particle methods, which release the column at once, lead the measured front from the start: Koshizuka & Oka's "
            "own MPS front reads Z ≈ 1.70 at T = 1.16 in their figure [koshizuka1996], 16 % ahead of Table 2's 1.44 at "
            "T = 1.19; the usual explanation is the time the experiment took to release the column. 15 % is that lead.",
        ),
        Check(
            f"residual height H at the back wall against Table 6 (largest at τ = {tau[int(np.argmax(dH))]:.2f})",
            float(dH.max()),
            2 * l0 / (2 * a),
            "the height is the highest particle of the column plus half a spacing, resolved to a spacing; the measured "
            "heights are read to the same order (their steps); two spacings of 2a",
        ),
    ]
    span = SPEED_RANGE[1] - SPEED_RANGE[0]
    checks += [
        Check(
            f"front speed dZ/dT over T = {SPEED_RANGE[0]:g}–{SPEED_RANGE[1]:g} against Table 2's {speed_exp:.3f}, relative",
            abs(speed - speed_exp) / speed_exp,
            2 * (2 * l0 / a) / span / speed_exp,
            "past the gate's opening the front moves steadily; the front is resolved to a spacing and Table 2's to its "
            "steps: two spacings of a at either end of the range, over its span in T",
        ),
        Check(
            f"front Z against Table 2 up to T = {T_MAX} with the model delayed by the best δT (root mean square; "
            f"δT = {shift:.3f}, {shift / scale * 1000:.1f} ms)",
            shifted_rms,
            2 * l0 / a,
            "the experiment's gate took time to open, the model's column is released at once: delayed by that time the "
            "front must follow Table 2 to the resolution of both, two spacings of a as for the residual height",
        ),
    ]
    return Report(
        "dambreak",
        checks,
        {
            "front_speed": speed,
            "front_speed_experiment": speed_exp,
            "best_shift_T": shift,
            "shifted_rms": shifted_rms,
            "shifted_largest": shifted_max,
            "T": T_exp[keep].tolist(),
            "Z_experiment": Z_exp[keep].tolist(),
            "Z_simulated": Z_sim.tolist(),
            "relative_difference": rel.tolist(),
            "tau": tau.tolist(),
            "H_experiment": H_exp.tolist(),
            "H_simulated": H_sim.tolist(),
        },
        [plot],
    ).written(out)


if __name__ == "__main__":
    main(run, FOLDER)

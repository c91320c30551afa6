"""Friction under water: the paper's block on the bed of a tank of still water with gravity tilted
by θ, so that the bed is an incline of slope tan θ. It must hold where tan θ < μ and slide where
tan θ > μ, starting with the acceleration of eq. 7 with the water's added mass (potential flow,
`emps.added_mass`), and go on as eq. 7 with a drag.

python validation/incline_friction/compare.py [OUT] [REFINEMENT]
"""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import emps
from emps.added_mass import added_mass
from emps.validation import Check, Report, main, refined, saved_figure

FOLDER = Path(__file__).resolve().parent
#: (contact model, μ, tan θ / μ) of the runs in `make test`, and of the full set of `make validate`.
QUICK = tuple((model, 0.4, ratio) for model in ("paper", "dem") for ratio in (0.5, 2.0))
FULL = tuple((model, mu, ratio) for model in ("paper", "dem") for mu in (0.2, 0.4, 0.6) for ratio in (0.5, 0.8, 1.25, 2.0))
KINETIC = 0.75  # μ' / μ
START = 0.1  # s: the acceleration at release is fitted over the first 0.1 s of the slide
HOLD_DRIFT = 1.0e-3  # m over the 2 s after release


def tilted(case: emps.Case, model: str, mu: float, tan: float) -> emps.Case:
    """`case` with gravity tilted so that the bed slopes down along +x by tan θ, the water laid
    out in columns one spacing wide up to its level surface (normal to the tilted gravity), the
    contact model `model` and the block's friction μ, μ' = 0.75 μ."""
    data = case.model_dump(mode="json", exclude_none=True)
    theta = math.atan(tan)
    data["fluid"]["gravity"] = [case.gravity * math.sin(theta), -case.gravity * math.cos(theta)]
    (x0, x1), l0 = case.geometry.tank.x, case.numerics.particle_spacing
    level = surface(case, tan)
    data["geometry"]["water"] = [
        {
            "x": [max(x0 + i * l0 - 1e-9, x0), min(x0 + (i + 1) * l0 + 1e-9, x1)],
            "y": [0.0, l0 * round(level(x0 + (i + 0.5) * l0) / l0) + 1e-9],
        }
        for i in range(round((x1 - x0) / l0))
    ]
    data["blocks"][0].update(static_friction=mu, kinetic_friction=KINETIC * mu)
    data["contact"]["model"] = model
    data["case"]["name"] = f"{case.case.name}_{model}_mu{mu:g}_tan{tan:g}"
    return emps.parse_case(data, case.source)


def surface(case: emps.Case, tan: float):
    """The level surface of the tilted tank's water, y(x), m: the case's water depth over the
    block's centroid, rising along +x by tan θ."""
    depth, xc = case.geometry.water[0].y[1], case.blocks[0].centroid[0]
    return lambda x: depth + (x - xc) * tan


def slide(case: emps.Case) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[str]]:
    """Time since release (s), the block's displacement along the bed (m), its speed (m/s) and
    state, every 10 steps from its release to the end, or until the block is two spacings short
    of the tank's downhill wall."""
    sim = emps.Simulation(case)
    release = case.blocks[0].release_time
    sim.run_until(release)
    x0 = sim.bodies[0]["x"]
    room = case.geometry.tank.x[1] - x0 - 0.5 * case.blocks[0].length - 2.0 * case.numerics.particle_spacing
    t, x, v, state = [0.0], [0.0], [0.0], ["stuck"]
    while sim.steps < case.steps_for(case.case.end_time) and x[-1] < room:
        sim.advance(10)
        b = sim.bodies[0]
        t.append(sim.time - release)
        x.append(b["x"] - x0)
        v.append(b["vx"])
        state.append(b["state"])
    return np.array(t), np.array(x), np.array(v), state


def release_acceleration(t: np.ndarray, x: np.ndarray) -> float:
    """a of the least-squares fit x = a t²/2 + b t³ over the first `START` seconds: the
    acceleration at release, the cubic term taking the growth of the drag."""
    first = (t > 0) & (t <= START + 1e-9)
    basis = np.column_stack([0.5 * t[first] ** 2, t[first] ** 3])
    return float(np.linalg.lstsq(basis, x[first], rcond=None)[0][0])


def drag_fit(t: np.ndarray, x: np.ndarray, drive: float, mass: float, height: float, rho: float) -> tuple[float, np.ndarray]:
    """The drag coefficient C_D of the quadratic drag ½ ρ C_D h U² (h the block's height) for
    which eq. 7 with the added mass, (M + m_a) dU/dt = F − ½ ρ C_D h U², fits the slide x(t) best
    (least squares), and that fit: U = U_T tanh(t/τ), x = U_T τ ln cosh(t/τ), with U_T² = F / k,
    τ = (M + m_a) / √(F k), k = ½ ρ C_D h."""

    def path(cd: float) -> np.ndarray:
        k = 0.5 * rho * cd * height
        terminal, tau = math.sqrt(drive / k), mass / math.sqrt(drive * k)
        return terminal * tau * np.log(np.cosh(t / tau))

    grid = np.geomspace(0.1, 100.0, 400)
    cd = float(grid[np.argmin([((path(c) - x) ** 2).sum() for c in grid])])
    return cd, path(cd)


def run(out: Path, refinement: int = 1, runs: tuple[tuple[str, float, float], ...] = QUICK) -> Report:
    out.mkdir(parents=True, exist_ok=True)
    case = refined(emps.load_case(FOLDER / "case.toml"), refinement)
    block, rho, g = case.blocks[0], case.fluid.density, case.gravity
    area = block.length * block.height
    mass, weight = block.density * area, (block.density - rho) * g * area
    x_left, x_right = case.geometry.tank.x
    left = block.centroid[0] - x_left - 0.5 * block.length
    checks, figures = [], {}
    models, mus = sorted({r[0] for r in runs}, reverse=True), sorted({r[1] for r in runs})
    fig, axes = plt.subplots(len(models), len(mus), figsize=(4.4 * len(mus), 3.3 * len(models)), squeeze=False, sharex=True)
    for k, (model, mu, ratio) in enumerate(runs):
        ax = axes[models.index(model), mus.index(mu)]
        ax.set_title(f"{model} contacts, μ = {mu:g}, μ' = {KINETIC * mu:g}", fontsize=8)
        tan = mu * ratio
        theta = math.atan(tan)
        t, x, v, state = slide(tilted(case, model, mu, tan))
        name = f"{model} contacts, μ = {mu:g}, tan θ = {tan:g}"
        label = f"tan θ = {tan:g}"
        if tan < mu:
            drift = float(np.abs(x).max())
            checks.append(
                Check(
                    f"{name} (holds): largest drift along the bed over the {t[-1]:.0f} s after release",
                    drift * 1e3,
                    HOLD_DRIFT * 1e3,
                    "tan θ < μ: static friction holds the block (a fifth of a spacing)",
                    "mm",
                )
            )
            figures[name] = {"drift_mm": drift * 1e3}
            ax.plot(t, x * 1e3, color=f"C{k}", lw=1.0, label=f"{label}: holds, drift {drift * 1e3:.2f} mm")
            continue
        level = surface(case, tan)
        m_added = added_mass(
            x_right - x_left, lambda s, level=level: level(s + x_left), (left, left + block.length, 0.0, block.height), rho
        )
        drive = weight * (math.sin(theta) - KINETIC * mu * math.cos(theta))
        a_eq7 = drive / (mass + m_added)
        a = release_acceleration(t, x)
        cd, fitted = drag_fit(t, x, drive, mass + m_added, block.height, rho)
        checks.append(
            Check(
                f"{name} (slides): acceleration at release against eq. 7 with the added mass, relative difference",
                abs(a - a_eq7) / a_eq7,
                0.10,
                f"eq. 7 with the added mass of potential flow in this tank ({m_added:.2f} kg/m, {m_added / (rho * area):.2f} "
                f"of the water the block displaces; the grid's error 1 %): a = {a_eq7:.3f} m/s²; 10 % takes the water's "
                "acoustic start-up (c = 10 m/s) and the drag over the fit's first 0.1 s",
            )
        )
        checks.append(
            Check.that(
                f"{name} (slides): slides until the end or the tank's wall, never stuck again",
                all(s == "sliding" for s in state[1:]) and v[-1] > 0,
                "tan θ > μ' as well: nothing stops it",
            )
        )
        figures[name] = {
            "added_mass_kg_per_m": m_added,
            "acceleration_eq7_m_per_s2": a_eq7,
            "acceleration_m_per_s2": a,
            "speed_at_end_m_per_s": float(v[-1]),
            "distance_m": float(x[-1]),
            "drag_coefficient_fitted": cd,
            "drag_fit_rms_mm": float(np.sqrt(((fitted - x) ** 2).mean()) * 1e3),
        }
        ax.plot(t, x * 1e3, color=f"C{k}", lw=1.0, label=f"{label}: a = {a:.2f} m/s² (eq. 7: {a_eq7:.2f})")
        ax.plot(t, 0.5 * a_eq7 * t**2 * 1e3, color=f"C{k}", lw=0.7, ls="--")
        ax.plot(t, fitted * 1e3, color=f"C{k}", lw=0.7, ls=":", label=f"eq. 7 with a drag, C_D = {cd:.1f} (fitted)")
    for ax in axes.flat:
        top = max([float(np.max(line.get_ydata())) for line in ax.lines if line.get_linestyle() == "-"] + [5.0])
        ax.set_ylim(-0.05 * top, 1.1 * top)
        ax.legend(fontsize=6)
        ax.grid(alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("time since release (s)")
    for ax in axes[:, 0]:
        ax.set_ylabel("displacement along the bed (mm)")
    fig.suptitle(
        f"The paper's block on an inclined bed under water, l0 = {case.numerics.particle_spacing * 1e3:g} mm (dashed: eq. 7 "
        "with the added mass, no drag; dotted: with a fitted drag)",
        fontsize=9,
    )
    plot = saved_figure(fig, out / "incline_friction.png")
    return Report("incline_friction", checks, figures, [plot]).written(out)


if __name__ == "__main__":
    main(run, FOLDER)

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
from emps.validation import Check, Report, folder_case, main, saved_figure
from emps.variants import refined

FOLDER = Path(__file__).resolve().parent
#: (contact model, μ, tan θ / μ) of the runs in `make test` (the DEM's hold, as robust as its rest on a level
#: bed in `validation/resting_block`, is left to the full set), and of the full set of `make validate`.
QUICK = (("paper", 0.4, 0.5), ("paper", 0.4, 2.0), ("dem", 0.4, 2.0))
FULL = tuple((model, mu, ratio) for model in ("paper", "dem") for mu in (0.2, 0.4, 0.6) for ratio in (0.5, 0.8, 1.25, 2.0))
KINETIC = 0.75  # μ' / μ
START = 0.1  # s: the acceleration at release is fitted over the slide's first 0.1 s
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


def slide(case: emps.Case) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Time since release (s), the block's displacement along the bed (m) and its speed (m/s),
    every 10 steps from its release to the end, or until the block is two spacings short
    of the tank's downhill wall."""
    sim = emps.Simulation(case)
    release = case.blocks[0].release_time
    sim.run_until(release)
    x0 = sim.bodies[0]["x"]
    room = case.geometry.tank.x[1] - x0 - 0.5 * case.blocks[0].length - 2.0 * case.numerics.particle_spacing
    t, x, v = [0.0], [0.0], [0.0]
    while sim.steps < case.steps_for(case.case.end_time) and x[-1] < room:
        sim.advance(10)
        b = sim.bodies[0]
        t.append(sim.time - release)
        x.append(b["x"] - x0)
        v.append(b["vx"])
    return np.array(t), np.array(x), np.array(v)


def release_acceleration(t: np.ndarray, v: np.ndarray) -> float:
    """a of the least-squares fit v = a t over the slide's first `START` seconds."""
    first = (t > 0) & (t <= START + 1e-9)
    return float((t[first] * v[first]).sum() / (t[first] ** 2).sum())


def slide_fit(t: np.ndarray, x: np.ndarray) -> tuple[float, float, np.ndarray]:
    """The initial acceleration a and the time constant τ of eq. 7 with a quadratic drag,
    dU/dt = a (1 − U² / U_T²), U_T = a τ, whose path x = a τ² ln cosh(t/τ) fits the whole slide
    best (least squares; a linear for each τ of a grid), and that path."""
    best = (math.inf, 0.0, 1.0)
    for tau in np.geomspace(0.02, 20.0, 600):
        f = tau * tau * np.log(np.cosh(t / tau))
        a = float((f * x).sum() / (f * f).sum())
        best = min(best, (float(((a * f - x) ** 2).sum()), a, tau))
    _, a, tau = best
    return a, tau, a * tau * tau * np.log(np.cosh(t / tau))


def run(out: Path, refinement: int = 1, runs: tuple[tuple[str, float, float], ...] = QUICK, quick: bool = False) -> Report:
    out.mkdir(parents=True, exist_ok=True)
    case = refined(folder_case(FOLDER, quick), refinement)
    block, rho, g = case.blocks[0], case.fluid.density, case.gravity
    area = block.length * block.height
    mass, weight = block.density * area, (block.density - rho) * g * area
    x_left, x_right = case.geometry.tank.x
    left = block.centroid[0] - x_left - 0.5 * block.length
    checks, figures, traces, added = [], {}, [], {}
    models, mus = sorted({r[0] for r in runs}, reverse=True), sorted({r[1] for r in runs})
    fig, axes = plt.subplots(len(models), len(mus), figsize=(4.4 * len(mus), 3.3 * len(models)), squeeze=False, sharex=True)
    for k, (model, mu, ratio) in enumerate(runs):
        ax = axes[models.index(model), mus.index(mu)]
        ax.set_title(f"{model} contacts, μ = {mu:g}, μ' = {KINETIC * mu:g}", fontsize=8)
        tan = mu * ratio
        theta = math.atan(tan)
        t, x, v = slide(tilted(case, model, mu, tan))
        traces += [f"{model},{mu:g},{tan:g},{ti:.4f},{xi:.6e},{vi:.6e}" for ti, xi, vi in zip(t, x, v)]
        name = f"{model} contacts, μ = {mu:g}, tan θ = {tan:g}"
        label = f"tan θ = {tan:g}"
        if tan < mu:
            checks.append(hold(name, label, t, x, ax, f"C{k}", figures))
            continue
        if tan not in added:
            level = surface(case, tan)
            added[tan] = added_mass(
                x_right - x_left, lambda s, level=level: level(s + x_left), (left, left + block.length, 0.0, block.height), rho
            )
        m_added = added[tan]
        drive = weight * (math.sin(theta) - KINETIC * mu * math.cos(theta))
        a_eq7 = drive / (mass + m_added)
        a = release_acceleration(t, v)
        a_fit, tau, fitted = slide_fit(t, x)
        cd = 2.0 * drive / (rho * block.height * (a_fit * tau) ** 2)
        drag_at_start = 0.5 * rho * cd * block.height * (a_eq7 * START) ** 2 / drive
        checks.append(
            Check(
                f"{name} (slides): acceleration at release against eq. 7 with the added mass, relative difference",
                abs(a - a_eq7) / a_eq7,
                0.10,
                f"eq. 7 with the added mass of potential flow in this tank ({m_added:.2f} kg/m, {m_added / (rho * area):.2f} "
                f"of the water the block displaces; the grid's error 1 %): a = {a_eq7:.3f} m/s², against a of v = a t over "
                f"the first 0.1 s, in which the drag of the slide's fit grows to {drag_at_start:.1%} of the drive; 10 %: "
                "the along-bed force's noise over 0.1 s, a few per cent of W, on drives of 10–48 % of W",
            )
        )
        checks.append(
            Check.that(
                f"{name} (slides): never stops (speed above 1 mm/s from 0.05 s after release to the end or the tank's wall)",
                bool((v[t > 0.05] > 1.0e-3).all()),
                "tan θ > μ' as well: the kinetic friction cannot stop it, only the drag slows it",
            )
        )
        figures[name] = {
            "added_mass_kg_per_m": m_added,
            "acceleration_eq7_m_per_s2": a_eq7,
            "acceleration_m_per_s2": a,
            "speed_at_end_m_per_s": float(v[-1]),
            "distance_m": float(x[-1]),
            "drag_coefficient_fitted": cd,
            "slide_fit_acceleration_m_per_s2": a_fit,
            "slide_fit_rms_mm": float(np.sqrt(((fitted - x) ** 2).mean()) * 1e3),
        }
        ax.plot(t, x * 1e3, color=f"C{k}", lw=1.0, label=f"{label}: a = {a:.2f} m/s² over 0.1 s (eq. 7: {a_eq7:.2f})")
        ax.plot(t, 0.5 * a_eq7 * t**2 * 1e3, color=f"C{k}", lw=0.7, ls="--")
        ax.plot(t, fitted * 1e3, color=f"C{k}", lw=0.7, ls=":", label=f"eq. 7 with a drag fitted: a = {a_fit:.2f} m/s², C_D = {cd:.1f}")
    fig.suptitle(
        f"The paper's block on an inclined bed under water, l0 = {case.numerics.particle_spacing * 1e3:g} mm (dashed: eq. 7 "
        "with the added mass, no drag; dotted: with a fitted drag)",
        fontsize=9,
    )
    return Report("incline_friction", checks, figures, finish(fig, axes, traces, out, "incline_friction")).written(out)


def hold(name: str, label: str, t: np.ndarray, x: np.ndarray, ax, colour: str, figures: dict) -> Check:
    """The check of a block that must hold (tan θ < μ): its largest drift along the bed, drawn on
    `ax` and recorded in `figures`."""
    drift = float(np.abs(x).max())
    figures[name] = {"drift_mm": drift * 1e3}
    ax.plot(t, x * 1e3, color=colour, lw=1.0, label=f"{label}: holds, drift {drift * 1e3:.2f} mm")
    return Check(
        f"{name} (holds): largest drift along the bed over the {t[-1]:.0f} s after release",
        drift * 1e3,
        HOLD_DRIFT * 1e3,
        "tan θ < μ: static friction holds the block (a fifth of a spacing)",
        "mm",
    )


def finish(fig, axes, traces: list[str], out: Path, name: str) -> list[Path]:
    """Scales and labels the slides' panels, and saves the figure and the traces (`name`.png,
    `name`_traces.csv in `out`)."""
    for ax in axes.flat:
        top = max([float(np.max(line.get_ydata())) for line in ax.lines if line.get_linestyle() == "-"] + [5.0])
        ax.set_ylim(-0.05 * top, 1.1 * top)
        ax.legend(fontsize=6)
        ax.grid(alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("time since release (s)")
    for ax in axes[:, 0]:
        ax.set_ylabel("displacement along the bed (mm)")
    plot = saved_figure(fig, out / f"{name}.png")
    table = out / f"{name}_traces.csv"
    table.write_text("contacts,mu,tan_theta,t_s,x_m,v_m_per_s\n" + "\n".join(traces) + "\n")
    return [plot, table]


if __name__ == "__main__":
    main(run, FOLDER)

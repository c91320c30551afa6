"""Friction under water on a sloped channel bed: the paper's block on the bed of a channel of slope
tan θ under a pool that a sill at the end of the bed holds at rest, with true gravity. It must hold
where tan θ < μ and slide where tan θ > μ, starting with the acceleration of eq. 7 with the water's
added mass (potential flow, `emps.added_mass`), as on the tilted tank's bed of
`validation/incline_friction`, whose release and fit this shares.

python validation/channel_friction/compare.py [OUT] [REFINEMENT]
"""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import emps
from emps import validation
from emps.added_mass import added_mass
from emps.validation import Check, Report, folder_case, main
from emps.variants import refined

FOLDER = Path(__file__).resolve().parent
INCLINE = validation.load(FOLDER.parent / "incline_friction")
#: (contact model, μ, tan θ / μ) of the run in `make test` (the slide; the holds, as on the tilted
#: tank's bed, are in the full set) and of the full set of `make validate`: tan θ up to the case
#: file's limit on a channel's slope, 0.5.
QUICK = (("paper", 0.2, 2.0),)
FULL = tuple(
    (model, mu, ratio)
    for model in ("paper", "dem")
    for mu, ratios in ((0.2, (0.5, 0.8, 1.25, 2.0)), (0.4, (0.5, 0.8, 1.25)), (0.6, (0.5, 0.8)))
    for ratio in ratios
)
KINETIC = INCLINE.KINETIC
SILL = 0.55  # m along the bed: the sill's upstream face
COVER = 0.1  # m of water over the block's upstream top corner


def sloped(case: emps.Case, model: str, mu: float, tan: float) -> emps.Case:
    """`case` with the bed's slope tan θ, the sill raised (to whole spacings) so that the pool's
    level surface is `COVER` over the block's upstream top corner, the contact model `model` and
    the block's friction μ, μ' = 0.75 μ. The pool ends on the bed, upstream of the block: where
    its level surface would reach the inlet section, the bed, the block and the sill move
    downstream by whole spacings until it meets the bed two spacings short of the inlet."""
    data = case.model_dump(mode="json", exclude_none=True)
    block, l0 = case.blocks[0], case.numerics.particle_spacing
    upstream = block.centroid[0] - 0.5 * block.length
    sill = l0 * math.ceil((block.height + COVER + (SILL - upstream) * tan) / l0 - 1e-9)
    shift = l0 * max(0, math.ceil((sill / tan - SILL) / l0 - 1e-9) + 2)
    face = SILL + shift
    channel = data["geometry"]["channel"]
    channel.update(
        slope=tan,
        length=channel["length"] + shift,
        back_wall_height=sill + 0.03,
        profile=[[0.0, 0.0], [face, 0.0], [face, sill], [channel["length"] + shift, sill]],
    )
    data["geometry"]["water"] = [{"x": [0.0, face], "y": [0.0, sill], "level_surface": True}]
    data["blocks"][0]["centroid"][0] += shift
    data["blocks"][0].update(static_friction=mu, kinetic_friction=KINETIC * mu)
    data["contact"]["model"] = model
    data["case"]["name"] = f"{case.case.name}_{model}_mu{mu:g}_tan{tan:g}"
    return emps.parse_case(data, case.source)


def sill_face(case: emps.Case) -> tuple[float, float]:
    """The sill's upstream face along the bed and its height, m (the bed's profile of [`sloped`])."""
    (face, _), (_, height) = case.geometry.channel.profile[1], case.geometry.channel.profile[2]
    return face, height


def slide(case: emps.Case) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Time since release (s), the block's displacement along the bed (m) and its speed along it
    (m/s), every 10 steps from its release to the end, or until it is two spacings short of the
    sill."""
    sim = emps.Simulation(case)
    release, block = case.blocks[0].release_time, case.blocks[0]
    sim.run_until(release)

    def along() -> tuple[float, float]:
        b = sim.bodies[0]
        return float(sim.along_bed(np.array([[b["x"], b["y"]]]))[0]), float(sim.along_bed(np.array([[b["vx"], b["vy"]]]))[0])

    s0 = along()[0]
    room = sill_face(case)[0] - s0 - 0.5 * block.length - 2.0 * case.numerics.particle_spacing
    t, x, v = [0.0], [0.0], [0.0]
    while sim.steps < case.steps_for(case.case.end_time) and x[-1] < room:
        sim.advance(10)
        s, u = along()
        t.append(sim.time - release)
        x.append(s - s0)
        v.append(u)
    return np.array(t), np.array(x), np.array(v)


def run(out: Path, refinement: int = 1, runs: tuple[tuple[str, float, float], ...] = QUICK, quick: bool = False) -> Report:
    out.mkdir(parents=True, exist_ok=True)
    base = folder_case(FOLDER, quick)
    block, rho, g = base.blocks[0], base.fluid.density, base.gravity
    area = block.length * block.height
    mass, weight = block.density * area, (block.density - rho) * g * area
    checks, figures, traces = [], {}, []
    models, mus = sorted({r[0] for r in runs}, reverse=True), sorted({r[1] for r in runs})
    fig, axes = plt.subplots(len(models), len(mus), figsize=(4.4 * len(mus), 3.3 * len(models)), squeeze=False, sharex=True)
    for k, (model, mu, ratio) in enumerate(runs):
        ax = axes[models.index(model), mus.index(mu)]
        ax.set_title(f"{model} contacts, μ = {mu:g}, μ' = {KINETIC * mu:g}", fontsize=8)
        tan = mu * ratio
        theta = math.atan(tan)
        case = sloped(base, model, mu, tan)
        t, x, v = slide(refined(case, refinement))
        traces += [f"{model},{mu:g},{tan:g},{ti:.4f},{xi:.6e},{vi:.6e}" for ti, xi, vi in zip(t, x, v)]
        name = f"{model} contacts, μ = {mu:g}, tan θ = {tan:g}"
        label = f"tan θ = {tan:g}"
        if tan < mu:
            checks.append(INCLINE.hold(name, label, t, x, ax, f"C{k}", figures))
            continue
        face, sill = sill_face(case)
        upstream = case.blocks[0].centroid[0] - 0.5 * block.length
        m_added = added_mass(
            face,
            lambda s, face=face, sill=sill, tan=tan: sill - (face - s) * tan,
            (upstream, upstream + block.length, 0.0, block.height),
            rho,
        )
        drive = weight * (math.sin(theta) - KINETIC * mu * math.cos(theta))
        a_eq7 = drive / (mass + m_added)
        a = INCLINE.release_acceleration(t, v)
        a_fit, tau, fitted = INCLINE.slide_fit(t, x)
        cd = 2.0 * drive / (rho * block.height * (a_fit * tau) ** 2)
        checks.append(
            Check(
                f"{name} (slides): acceleration at release against eq. 7 with the added mass, relative difference",
                abs(a - a_eq7) / a_eq7,
                0.10,
                f"eq. 7 with the added mass of potential flow in this pool ({m_added:.2f} kg/m, {m_added / (rho * area):.2f} "
                f"of the water the block displaces): a = {a_eq7:.3f} m/s², against a of v = a t over the first 0.1 s; "
                "10 %, as on the tilted tank's bed (validation/incline_friction): the along-bed force's noise over 0.1 s",
            )
        )
        checks.append(
            Check.that(
                f"{name} (slides): never stops (speed above 1 mm/s from 0.05 s after release to the end or the sill)",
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
        }
        ax.plot(t, x * 1e3, color=f"C{k}", lw=1.0, label=f"{label}: a = {a:.2f} m/s² over 0.1 s (eq. 7: {a_eq7:.2f})")
        ax.plot(t, 0.5 * a_eq7 * t**2 * 1e3, color=f"C{k}", lw=0.7, ls="--")
        ax.plot(t, fitted * 1e3, color=f"C{k}", lw=0.7, ls=":", label=f"eq. 7 with a drag fitted: C_D = {cd:.1f}")
    fig.suptitle(
        f"The paper's block on a sloped channel bed under a pool, l0 = {base.numerics.particle_spacing * 1e3 / refinement:g} mm "
        "(dashed: eq. 7 with the added mass, no drag; dotted: with a fitted drag)",
        fontsize=9,
    )
    return Report("channel_friction", checks, figures, INCLINE.finish(fig, axes, traces, out, "channel_friction")).written(out)


if __name__ == "__main__":
    main(run, FOLDER)

"""The classical hydraulic jump: a supercritical inflow onto a horizontal bed against the
tailwater an end sill holds. The sequent depths against Bélanger's momentum balance, in the
jump's own frame; the jump's motion as the sill (the tailwater) is raised and lowered; the
length of its surface rise against the classical 6 y2.

python validation/hydraulic_jump/compare.py [OUT] [REFINEMENT]
"""

from __future__ import annotations

from pathlib import Path
from typing import NamedTuple

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import emps
from emps.validation import Check, Report, folder_case, main, saved_figure
from emps.variants import refined

FOLDER = Path(__file__).resolve().parent
GRAVITY = 9.81
WINDOW = 4.0  # s: the last 4 s, the jump formed
FORMED = 3.0  # s: the jump has formed by then; a shorter run (the quick version) averages from here
SAMPLE = 0.05  # s between surface samples


class Jump(NamedTuple):
    """One run: the inflow's Froude number (its depth is the case file's), the sill's height, the
    tailwater's start (the pool from `pool_from` to the sill, `pool_depth` deep), the bed's length,
    the sound speed (10 times the inflow's speed) and the time step (c Δt / l0 = 0.4)."""

    froude: float
    sill: float
    pool_from: float
    pool_depth: float
    length: float
    sound_speed: float
    #: Whether its sequent depths are compared (the runs with the sill raised and lowered show the
    #: jump's motion only: it may reach the inlet or the sill within the window).
    sequent: bool = True


#: The run of `make test`, and the full set of `make validate`: F1 = 2, 4 and 6, and at F1 = 4 the
#: sill (the tailwater) raised and lowered by two spacings.
QUICK = (Jump(2.0, 0.01, 0.75, 0.055, 1.5, 10.0),)
FULL = (
    *QUICK,
    Jump(4.0, 0.045, 1.0, 0.12, 2.0, 20.0),
    Jump(4.0, 0.055, 1.0, 0.12, 2.0, 20.0, sequent=False),
    Jump(4.0, 0.035, 1.0, 0.12, 2.0, 20.0, sequent=False),
    Jump(6.0, 0.085, 1.5, 0.19, 3.0, 30.0),
)


def belanger(froude: float) -> float:
    """Bélanger's sequent-depth ratio y2 / y1 = ½ ((1 + 8 F1²)^½ − 1): momentum across the jump
    with hydrostatic pressure on both sides and no bed shear (Bélanger 1828; Chow 1959, §15-2)."""
    return 0.5 * (np.sqrt(1.0 + 8.0 * froude**2) - 1.0)


def case_of(base: emps.Case, jump: Jump) -> emps.Case:
    """`base` with the discharge, sill, pool, length and sound speed of `jump`."""
    data = base.model_dump(mode="json", exclude_none=True)
    l0 = data["numerics"]["particle_spacing"]
    h1 = data["geometry"]["channel"]["inflow_depth"]
    data["fluid"]["sound_speed"] = jump.sound_speed
    data["numerics"]["time_step"] = 0.4 * l0 / jump.sound_speed
    data["geometry"]["channel"].update(
        length=jump.length,
        discharge=round(jump.froude * np.sqrt(GRAVITY * h1**3), 6),
        sill_height=jump.sill,
        back_wall_height=max(0.2, 2.0 * jump.pool_depth),
    )
    face = jump.length - data["geometry"]["channel"]["sill_length"]
    data["geometry"]["water"] = [{"x": [jump.pool_from, face], "y": [0.0, jump.pool_depth]}]
    data["case"]["name"] = f"{base.case.name}_F{jump.froude:g}_sill{jump.sill * 1e3:g}mm"
    return emps.parse_case(data, base.source)


def surfaces(case: emps.Case) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Runs `case`; the columns' centres along the bed (m), the sample times (s) of the last
    WINDOW (or from FORMED, if later), and the water's surface over each column one spacing wide at each (its highest
    particle plus l0/2; nan where a column is dry), m."""
    c, l0 = case.geometry.channel, case.numerics.particle_spacing
    columns = int(round(c.length / l0))
    sim = emps.Simulation(case)
    times, rows = [], []
    for t in np.arange(max(case.case.end_time - WINDOW, FORMED), case.case.end_time + 1e-9, SAMPLE):
        sim.run_until(t)
        xy = sim.positions[sim.kinds == emps.FLUID]
        k = np.floor(xy[:, 0] / l0).astype(int)
        inside = (k >= 0) & (k < columns)
        top = np.full(columns, -np.inf)
        np.maximum.at(top, k[inside], xy[inside, 1])
        rows.append(np.where(np.isfinite(top), top + 0.5 * l0, np.nan))
        times.append(sim.time)
    return (np.arange(columns) + 0.5) * l0, np.array(times), np.array(rows)


def toe_positions(s: np.ndarray, depth: np.ndarray, y1: float, y2: float) -> np.ndarray:
    """The jump's toe in each sample: the first column downstream of the inlet whose depth, over
    five columns, rises above the mean of the sequent depths."""
    threshold = 0.5 * (y1 + y2)
    kernel = np.ones(5) / 5
    toes = []
    for row in depth:
        smooth = np.convolve(np.nan_to_num(row), kernel, mode="same")
        above = np.nonzero((smooth > threshold) & (s > 0.02))[0]
        toes.append(s[above[0]] if above.size else np.nan)
    return np.array(toes)


def measure(case: emps.Case, jump: Jump) -> dict:
    """The jump's figures: y1 upstream of the toe, y2 downstream of its surface rise, the toe's
    mean position and speed upstream, F1 in the jump's frame, and the length of the rise."""
    c = case.geometry.channel
    s, t, depth = surfaces(case)
    face = c.length - c.sill_length
    h1, q = c.inflow_depth, c.discharge
    yc = (q * q / GRAVITY) ** (1 / 3)
    mean = np.nanmean(depth, axis=0)
    # The tailwater's depth, first over the reach from 0.1 m to 3 y_c upstream of the sill's face
    # (its drawdown), then over the reach past the rise.
    reach = (s > face - 3 * yc - 0.1) & (s < face - 3 * yc)
    y2 = float(np.nanmedian(mean[reach]))
    toes = toe_positions(s, depth, h1, y2)
    toe = float(np.nanmean(toes))
    speed = -float(np.polyfit(t[np.isfinite(toes)], toes[np.isfinite(toes)], 1)[0])
    upstream = (s > 0.02) & (s < np.nanmin(toes) - 2 * h1)
    y1 = float(np.nanmedian(depth[:, upstream])) if upstream.any() else float("nan")
    tail = (s > np.nanmax(toes) + 6 * y2) & (s < face - 3 * yc)
    if tail.any():
        y2 = float(np.nanmedian(mean[tail]))
    froude = (q / y1 + speed) / np.sqrt(GRAVITY * y1)
    rise = np.nonzero((s > toe) & (mean > 0.95 * y2))[0]
    length = float(s[rise[0]] - toe) if rise.size else float("nan")
    return dict(
        s=s,
        mean=mean,
        toes=toes,
        t=t,
        y1=y1,
        y2=y2,
        toe=toe,
        speed=speed,
        froude=float(froude),
        ratio=y2 / y1,
        expected=float(belanger(froude)),
        rise_length=length,
        tail_columns=int(tail.sum()),
        face=face,
        jump=jump,
    )


def run(out: Path, refinement: int = 1, jumps: tuple[Jump, ...] = QUICK, quick: bool = False) -> Report:
    out.mkdir(parents=True, exist_ok=True)
    base = refined(folder_case(FOLDER, quick), refinement)
    results = [measure(case_of(base, j), j) for j in jumps]
    checks, figures = [], {}
    fig, axes = plt.subplots(len(results), 1, figsize=(8, 2.4 * len(results)), squeeze=False)
    for ax, r in zip(axes[:, 0], results):
        j = r["jump"]
        name = f"F1 = {j.froude:g}, sill {j.sill * 1e3:g} mm"
        ax.plot(r["s"], r["mean"] * 1e3, "b-", lw=1, label="emps: mean surface over the last 4 s")
        ax.axhline(r["y1"] * 1e3, color="k", ls=":", lw=0.8, label=f"y1 = {r['y1'] * 1e3:.1f} mm")
        ax.axhline(
            r["y1"] * r["expected"] * 1e3, color="k", ls="--", lw=0.8, label=f"Bélanger's y2 = {r['y1'] * r['expected'] * 1e3:.1f} mm"
        )
        ax.axvspan(np.nanmin(r["toes"]), np.nanmax(r["toes"]), color="C1", alpha=0.3, label="the toe over the last 4 s")
        ax.axvline(r["face"], color="0.4", lw=1.5)
        ax.set_ylabel("surface (mm)")
        ax.set_title(
            f"{name}: F1 {r['froude']:.2f} in the jump's frame, y2/y1 = {r['ratio']:.3f} against {r['expected']:.3f}, "
            f"toe moving {'up' if r['speed'] > 0 else 'down'}stream at {abs(r['speed']) * 1e3:.0f} mm/s",
            fontsize=8,
        )
        ax.legend(fontsize=7, loc="lower right")
        ax.grid(alpha=0.3)
        figures[name] = {k: r[k] for k in ("y1", "y2", "toe", "speed", "froude", "ratio", "expected", "rise_length")}
        if not j.sequent:
            continue
        checks += [
            Check.that(
                f"{name}: a jump stands in the channel, with tailwater past its rise",
                bool(np.isfinite(r["y1"]) and r["tail_columns"] >= 3 and np.all(np.isfinite(r["toes"]))),
                "the tailwater the sill holds forms a jump between the inlet and the sill",
            ),
            Check(
                f"{name}: sequent-depth ratio y2/y1 against Bélanger's at the measured F1, relative difference",
                abs(r["ratio"] - r["expected"]) / r["expected"],
                0.05,
                "Bélanger's ratio is the momentum balance across the jump, which measured jumps on smooth beds follow within a "
                "few per cent, their bed shear lowering y2 (Hager 1992, Energy Dissipators and Hydraulic Jump, ch. 2): 5 %",
            ),
        ]
    axes[-1, 0].set_xlabel("s along the bed (m)")
    plots = [saved_figure(fig, out / "hydraulic_jump.png")]
    moved = [r for r in results if r["jump"].froude == 4.0]
    if len(moved) == 3:
        base_run, higher, lower = moved
        checks.append(
            Check.that(
                "F1 = 4: the toe moves upstream when the sill (the tailwater) is raised, downstream when it is lowered",
                higher["speed"] > base_run["speed"] > lower["speed"] and higher["speed"] > 0 > lower["speed"],
                "a tailwater above the sequent depth pushes the jump upstream, one below lets it run downstream",
            )
        )
    return Report("hydraulic_jump", checks, figures, plots).written(out)


if __name__ == "__main__":
    main(run, FOLDER)

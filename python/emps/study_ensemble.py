"""`emps study FOLDER --ensemble N`: the paper's study with N histories of each case. The members
run as the runs of a sweep (on this machine's cores or a Dask cluster, resumable as a sweep is,
into `runs/<id>/`); then Fig. 2 with each case's median ΔX(t) and its 10–90 % band, the members'
ΔX 20 s after release, Fig. 1 of each case's first member, and `study.csv` / `study.md` with the
statistics over the members (`emps.ensemble`)."""

from __future__ import annotations

import json
import math
import time
from pathlib import Path

import numpy as np

from .case import Case
from .ensemble import DEFAULT_AMPLITUDE, EnsembleSection, band, member, statistics, wilson, write_csv
from .figures import pyplot, save_png
from .output import read_frame_index
from .plots import flow_field
from .quantities import block_after_release
from .study import CASE_COLUMNS, MAIN_RUN, study_case
from .sweep import run_sweep
from .sweepfile import Run, Sweep, SweepFile, SweepSection, run_id

COLLECT = ["dx", "first_motion", "stick_slip_cycles", "peak_speed", "outflow", "left_at"]
STATS = ("mean", "std", "q10", "q50", "q90")
COLUMNS = [
    *CASE_COLUMNS,
    "members",
    *(f"dx_20s_{s}" for s in STATS),
    "first_motion_q10",
    "first_motion_q50",
    "first_motion_q90",
    "p_moved",
    "p_moved_lo",
    "p_moved_hi",
    *(f"stops_{s}" for s in STATS),
    "p_left",
    "p_left_lo",
    "p_left_hi",
    "peak_speed_q50",
    "wall_s",
]


def study_sweep(
    folder: Path, members: int, seed: int = 0, amplitude: float = DEFAULT_AMPLITUDE, quick: bool = False, refine: int = 1
) -> Sweep:
    """The ensemble study of the `case*.toml` of `folder` (at their spacing over `refine`) as a
    sweep: a run per case and member (member m has the seed `seed` + m in every case), its one
    parameter the case's name."""
    sources = sorted(Path(folder).glob("case*.toml"))
    if not sources:
        raise FileNotFoundError(f"no case*.toml in {folder}")
    cases = [study_case(s, quick, refine) for s in sources]
    horizon = horizon_of(cases[0])
    spec = SweepFile(
        sweep=SweepSection(name=f"{Path(folder).resolve().name}_ensemble", base=sources[0].name, collect=COLLECT, dx_at=[horizon]),
        runs=[{"case": c.case.name} for c in cases],
        ensemble=EnsembleSection(members=members, seed=seed, amplitude=amplitude),
    )
    runs = []
    for c in cases:
        for m in range(members):
            each = member(c, seed + m, amplitude)
            runs.append(Run(len(runs), {"case": c.case.name}, each, run_id(each), member=m))
    return Sweep(str(folder), spec, ["case"], runs)


def horizon_of(case: Case) -> float:
    """The main run after the release: the paper's 20 s, or the run's end if sooner (`--quick`)."""
    return min(MAIN_RUN, case.case.end_time - case.all_blocks[0].release_time)


def run_ensemble_study(
    folder: str | Path,
    out: str | Path,
    members: int,
    seed: int = 0,
    amplitude: float = DEFAULT_AMPLITUDE,
    quick: bool = False,
    workers: int | None = None,
    scheduler: str | None = None,
    shared: bool = True,
    progress: bool = True,
    refine: int = 1,
) -> list[dict]:
    """Runs the members not yet finished, then writes the table and the figures into `out`;
    returns the table's rows (a row per case)."""
    out = Path(out)
    started = time.perf_counter()
    sweep = study_sweep(Path(folder), members, seed, amplitude, quick, refine)
    table = run_sweep(sweep, out, workers=workers, scheduler=scheduler, shared=shared, progress=progress)
    horizon = sweep.spec.sweep.dx_at[0]
    dx_col = f"dx_{horizon:g}s"
    names = list(dict.fromkeys(r.values["case"] for r in sweep.runs))
    rows, curves = [], {}
    for name in names:
        runs = [r for r in sweep.runs if r.values["case"] == name]
        done = [(r, t) for r, t in zip(runs, (table[r.index] for r in runs)) if t["status"] == "finished"]
        case = runs[0].case
        row = {
            "case": name,
            "model": case.numerics.model,
            "q_in": case.geometry.channel.discharge,
            "mu_static": case.all_blocks[0].static_friction,
            "mu_kinetic": case.all_blocks[0].kinetic_friction,
            "members": len(done),
            "wall_s": sum(t["wall_s"] or 0.0 for _, t in done),
        }
        dx = statistics([t[dx_col] for _, t in done])
        row |= {f"dx_20s_{s}": dx[s] for s in STATS}
        first = [t["first_motion_s"] for _, t in done]
        row |= {f"first_motion_{s}": statistics(first)[s] for s in ("q10", "q50", "q90")}
        row |= dict(zip(("p_moved", "p_moved_lo", "p_moved_hi"), wilson(sum(math.isfinite(v) for v in first), len(done))))
        stops = statistics([t["stick_slip_cycles"] for _, t in done])
        row |= {f"stops_{s}": stops[s] for s in STATS}
        left = sum(math.isfinite(t["left_at_s"]) and t["left_at_s"] <= horizon + 1e-9 for _, t in done)
        row |= dict(zip(("p_left", "p_left_lo", "p_left_hi"), wilson(left, len(done))))
        row["peak_speed_q50"] = statistics([t["peak_speed_m_s"] for _, t in done])["q50"]
        rows.append(row)
        curves[name] = [_curve(r.case, out / "runs" / r.run_id) for r, _ in done]
    write_csv(out / "study.csv", rows, COLUMNS)
    _write_markdown(rows, out / "study.md", members, seed, amplitude, horizon)
    fig2_bands(rows, curves, horizon, out / "fig2_displacement.png", members)
    members_at_horizon(rows, curves, horizon, out / "fig2_members_dx.png")
    for name in names:
        first = next(r for r in sweep.runs if r.values["case"] == name)
        _fig1(first, out, horizon)
    (out / "study.json").write_text(
        json.dumps(
            {
                "rows": rows,
                "quick": quick,
                "members": members,
                "seed": seed,
                "amplitude": amplitude,
                "wall_s": time.perf_counter() - started,
            },
            indent=2,
        )
    )
    return rows


def _curve(case: Case, folder: Path) -> tuple[np.ndarray, np.ndarray]:
    b = block_after_release(case, folder)
    return b["t"], b["dx"]


def fig2_bands(rows: list[dict], curves: dict, horizon: float, path: Path, members: int) -> Path:
    """Fig. 2 of an ensemble: each case's median ΔX against time after release, its 10–90 %
    band shaded and its members thin."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    for row in rows:
        series = curves[row["case"]]
        if not series:
            continue
        grid, (lo, mid, hi) = band(series, horizon, 0.02)
        label = f"{row['case'].upper()}: q = {row['q_in']:g} m²/s, μ = {row['mu_static']:g}, μ' = {row['mu_kinetic']:g}"
        line = ax.plot(grid, mid, lw=1.8, label=label)[0]
        ax.fill_between(grid, lo, hi, color=line.get_color(), alpha=0.2, lw=0)
        for t, y in series:
            ax.plot(t, y, color=line.get_color(), lw=0.4, alpha=0.5)
    ax.set_xlabel("time after release (s)")
    ax.set_ylabel("streamwise displacement ΔX (m)")
    ax.set_xlim(0, horizon)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    models = ", ".join(dict.fromkeys(r["model"] for r in rows))
    ax.set_title(f"Fig. 2: block displacement, median and 10–90 % band of {members} members (numerical model {models})", fontsize=10)
    return save_png(fig, path, dpi=140)


def members_at_horizon(rows: list[dict], curves: dict, horizon: float, path: Path) -> Path:
    """Each member's ΔX at the horizon, a dot per member and case, the median a bar."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(5.2, 3.6))
    for k, row in enumerate(rows):
        values = [float(np.interp(horizon, t, y)) for t, y in curves[row["case"]]]
        jitter = np.linspace(-0.15, 0.15, len(values)) if len(values) > 1 else np.zeros(len(values))
        ax.plot(k + jitter, values, "o", ms=4, alpha=0.7)
        if values:
            ax.plot([k - 0.25, k + 0.25], [np.median(values)] * 2, "k-", lw=1.5)
    ax.set_xticks(range(len(rows)), [r["case"].upper() for r in rows])
    ax.set_ylabel(f"ΔX {horizon:g} s after release (m)")
    ax.grid(alpha=0.3, axis="y")
    ax.set_title("the members' displacement (bar: median)", fontsize=10)
    return save_png(fig, path, dpi=140)


def _fig1(first: Run, out: Path, horizon: float) -> Path:
    folder = out / "runs" / first.run_id
    t_last, last = read_frame_index(folder)[-1]
    name = first.case.case.name
    title = (
        f"Fig. 1: {name.upper()} (member {first.member}), {t_last - first.case.all_blocks[0].release_time:.1f} s after release "
        f"(numerical model {first.case.numerics.model})"
    )
    return flow_field(last, out / f"fig1_{name}.png", title)


def _write_markdown(rows: list[dict], path: Path, members: int, seed: int, amplitude: float, horizon: float) -> None:
    head = [
        "case",
        "members",
        f"ΔX {horizon:g} s after release: median [10–90 %]",
        "mean ± std",
        "P(moved)",
        "first motion (s), median",
        "stops, median",
        "P(left bed)",
    ]
    lines = [
        f"{members} members a case (seeds {seed} to {seed + members - 1}, the initial water moved by up to {amplitude:g} l0); "
        "intervals of probabilities 90 % (Wilson).",
        "",
        "| " + " | ".join(head) + " |",
        "|" + "---|" * len(head),
    ]
    for r in rows:
        cells = [
            r["case"],
            str(r["members"]),
            f"{r['dx_20s_q50']:.3f} [{r['dx_20s_q10']:.3f}–{r['dx_20s_q90']:.3f}] m",
            f"{r['dx_20s_mean']:.3f} ± {r['dx_20s_std']:.3f} m",
            f"{r['p_moved']:.2f} [{r['p_moved_lo']:.2f}–{r['p_moved_hi']:.2f}]",
            f"{r['first_motion_q50']:.2f}",
            f"{r['stops_q50']:g}",
            f"{r['p_left']:.2f} [{r['p_left_lo']:.2f}–{r['p_left_hi']:.2f}]",
        ]
        lines.append("| " + " | ".join(cells) + " |")
    path.write_text("\n".join(lines) + "\n")

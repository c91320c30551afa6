"""`emps study`: the paper's sensitivity study. Runs the cases of a folder in parallel processes
(one per core; cases that differ only in their blocks' friction share one spin-up, see
`shared_spin_ups`), then writes Fig. 1 (the flow field and the block 20 s after release, per case),
Fig. 2 (ΔX against time after release, all cases) and the table `study.csv` / `study.md`."""

from __future__ import annotations

import csv
import json
import math
import multiprocessing
import os
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from tqdm import tqdm  # noqa: E402

from . import _core, checkpoint  # noqa: E402
from .case import Case, load_case, parse_case  # noqa: E402
from .keys import CaseError  # noqa: E402
from .output import read_frame_index, read_series, write_json  # noqa: E402
from .plots import flow_field  # noqa: E402
from .quantities import count_stops, left_bed_at, release_time, spin_up_and_run_outflow  # noqa: E402
from .variants import refined  # noqa: E402

CASE_COLUMNS = ["case", "model", "q_in", "mu_static", "mu_kinetic"]  # a case of the study, in its table
COLUMNS = [
    *CASE_COLUMNS,
    "dx_20s",
    "stops",
    "peak_speed",
    "q_out_spinup",
    "q_out_run",
    "left_at",
    "wall_s",
]
MAIN_RUN = 20.0  # s after release, the paper's main run


def quick_version(case: Case) -> Case:
    """The `--quick` version of a paper case: particle spacing doubled (10 mm, block sides
    rounded to whole spacings), time step doubled (same Courant number), spin-up 3 s and main run
    3 s. For tests: it shows the set-up end to end, not the paper's numbers."""
    data = case.model_dump(mode="json", exclude_none=True)
    l0 = 2 * case.numerics.particle_spacing
    data["numerics"].update(particle_spacing=l0, influence_radius=2.1 * l0, time_step=2 * case.numerics.time_step)
    spin_up = 3.0
    for b in data["blocks"]:
        b["length"] = max(1, round(b["length"] / l0)) * l0
        b["height"] = max(1, round(b["height"] / l0)) * l0
        b["centroid"][1] = 0.5 * b["height"]
        b["release_time"] = spin_up
    data["case"]["end_time"] = spin_up + 3.0
    data["output"].update(frame_interval=0.5, series_interval=0.05)
    return parse_case(data, case.source)


def study_case(source: str | Path, quick: bool = False, refine: int = 1) -> Case:
    """A study's case from its file: as written, or its `--quick` version, at its particle
    spacing over `refine` (and with it the influence radius, the collision distance and the time
    step: the same Courant numbers, `emps.variants.refined`)."""
    case = load_case(source)
    return refined(quick_version(case) if quick else case, refine)


def prior_state(case: Case, out: Path) -> str:
    """What a study finds in a case's folder from an earlier run of the same case (the same
    resolved parameters, by the same build of emps): `finished`, `resumable` (a checkpoint to go
    on from) or `new`."""
    try:
        saved = json.loads((out / "case.json").read_text())
        same = parse_case(saved["parameters"], saved["source"]).model_dump(mode="json") == case.model_dump(mode="json")
    except (OSError, ValueError, KeyError, TypeError, CaseError):
        return "new"
    if not same:
        return "new"
    try:
        status = json.loads((out / "status.json").read_text()).get("status")
    except (OSError, ValueError, AttributeError):
        status = None
    if status == "finished" and (out / "summary.json").exists():
        try:
            built = json.loads((out / "summary.json").read_text()).get("git_commit")
        except (OSError, ValueError, AttributeError):
            built = None
        return "finished" if built == _core.GIT_COMMIT else "new"  # by this build, or run again
    try:
        checkpoint.newest(out, case)
    except checkpoint.CheckpointError:
        return "new"
    return "resumable"


def _run_one(args: tuple[str, str, bool, int]) -> dict:
    """In a worker process: one case, its outputs into its folder; a case that finished before
    is kept, one that was stopped goes on from its checkpoint."""
    from .run import resume_case, run_case

    source, out, quick, refine = args
    case = study_case(source, quick, refine)
    state = prior_state(case, Path(out))
    if state == "finished":
        return json.loads((Path(out) / "summary.json").read_text())
    if state == "resumable":
        return resume_case(out, progress=False)
    return run_case(case, out, progress=False)


FRICTION_KEYS = ("static_friction", "kinetic_friction", "normal_force")


def shared_spin_ups(cases: list[Case]) -> list[list[int]]:
    """Groups of cases (indices, two or more) that share their spin-up bit for bit: the same
    case but the name, the description and the blocks' friction, with the paper's contact model
    (the DEM contacts' springs remember friction even between held blocks) and every block held
    until one release time. Each group's first case runs the spin-up; the others start from its
    state at the release (`checkpoint.fork`)."""
    groups: dict[str, list[int]] = {}
    for k, case in enumerate(cases):
        releases = {b.release_time for b in case.all_blocks}
        if len(releases) != 1 or releases == {0.0} or case.contact.model != "paper":
            continue
        data = case.model_dump(mode="json")
        data["case"] = {key: v for key, v in data["case"].items() if key not in ("name", "description")}
        for b in [*data["blocks"], *data["block_rows"]]:
            for key in FRICTION_KEYS:
                b.pop(key, None)
        groups.setdefault(json.dumps(data, sort_keys=True), []).append(k)
    return [g for g in groups.values() if len(g) > 1]


def _spin_up(args: tuple[str, str, bool, int]) -> None:
    """In a worker process: a group's first case up to its release, with a checkpoint there."""
    from .run import spin_up

    source, out, quick, refine = args
    case = study_case(source, quick, refine)
    spin_up(case, out, case.steps_for(case.all_blocks[0].release_time))


def _one_thread() -> None:
    """Worker initialiser: one core's thread per case (set before the core's pool starts)."""
    os.environ["RAYON_NUM_THREADS"] = "1"


def analyse(case: Case, out: Path, summary: dict) -> dict:
    """One row of the study table from a finished case's outputs."""
    b = read_series(out / "block0.csv")
    t0 = release_time(case)
    free = b["t"] >= t0
    t, dx, state = b["t"][free] - t0, b["dx"][free], b["state"][free]
    horizon = min(MAIN_RUN, float(t[-1]))
    stops = count_stops(t, state)
    speed = np.hypot(b["vx"][free], b["vy"][free])
    channel = case.geometry.channel
    left_at = left_bed_at(case, {**{k: v[free] for k, v in b.items()}, "t": t})
    series = read_series(out / "timeseries.csv")
    q_spin, q_run = spin_up_and_run_outflow(series, t0)
    return {
        "case": case.case.name,
        "model": case.numerics.model,
        "q_in": channel.discharge,
        "mu_static": case.all_blocks[0].static_friction,
        "mu_kinetic": case.all_blocks[0].kinetic_friction,
        "dx_20s": float(np.interp(horizon, t, dx)),
        "stops": stops,
        "peak_speed": float(speed.max()),
        "q_out_spinup": q_spin,
        "q_out_run": q_run,
        "left_at": None if math.isnan(left_at) else left_at,
        "wall_s": summary["wall_time_s"],
    }


def fig2_displacement(rows: list[dict], cases: list[Case], out: Path) -> Path:
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    for case, row in zip(cases, rows):
        b = read_series(out / case.case.name / "block0.csv")
        t0 = release_time(case)
        free = b["t"] >= t0
        label = f"{case.case.name.upper()}: q = {row['q_in']:g} m²/s, μ = {row['mu_static']:g}, μ' = {row['mu_kinetic']:g}"
        ax.plot(b["t"][free] - t0, b["dx"][free], label=label)
    ax.set_xlabel("time after release (s)")
    ax.set_ylabel("streamwise displacement ΔX (m)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    models = ", ".join(dict.fromkeys(c.numerics.model for c in cases))
    ax.set_title(f"Fig. 2: block displacement (numerical model {models})", fontsize=10)
    path = out / "fig2_displacement.png"
    fig.savefig(path, dpi=140, bbox_inches="tight")
    plt.close(fig)
    return path


def fig1(case: Case, out: Path) -> Path:
    """The last frame of a case (20 s after release in the full study)."""
    t_last, last = read_frame_index(out / case.case.name)[-1]
    title = (
        f"Fig. 1: {case.case.name.upper()}, {t_last - release_time(case):.1f} s after release (t = {t_last:.1f} s; "
        f"numerical model {case.numerics.model})"
    )
    return flow_field(last, out / f"fig1_{case.case.name}.png", title)


def write_table(rows: list[dict], out: Path) -> None:
    with open(out / "study.csv", "w", newline="", encoding="utf-8") as f:
        w = csv.DictWriter(f, fieldnames=COLUMNS)
        w.writeheader()
        for r in rows:
            w.writerow({k: ("" if r[k] is None else r[k]) for k in COLUMNS})
    fmt = {
        "q_in": "{:g}",
        "dx_20s": "{:.3f}",
        "peak_speed": "{:.3f}",
        "q_out_spinup": "{:.4f}",
        "q_out_run": "{:.4f}",
        "left_at": "{:.1f}",
        "wall_s": "{:.0f}",
    }
    lines = ["| " + " | ".join(COLUMNS) + " |", "|" + "---|" * len(COLUMNS)]
    for r in rows:
        cells = ["" if r[k] is None else fmt.get(k, "{}").format(r[k]) for k in COLUMNS]
        lines.append("| " + " | ".join(cells) + " |")
    (out / "study.md").write_text("\n".join(lines) + "\n")


def _progress(out: Path, names: list[str], bars: dict[str, tqdm]) -> None:
    for name in names:
        try:
            status = json.loads((out / name / "status.json").read_text())
        except (OSError, ValueError):
            continue
        bar = bars[name]
        if "settling_steps" in status:
            bar.total = status["settling_steps"]
            bar.n = status["settling_step"]
            bar.set_postfix_str("settling the water before t = 0", refresh=False)
        if "steps" in status:
            bar.total = status["steps"]
            bar.n = status["step"]
            bar.set_postfix_str(f"t = {status['t']:.1f} s", refresh=False)
        if status.get("status") == "finished":
            bar.n = bar.total or bar.n
        bar.refresh()


def run_study(
    folder: str | Path, out: str | Path, quick: bool = False, workers: int | None = None, progress: bool = True, refine: int = 1
) -> list[dict]:
    """Runs every `case*.toml` of `folder` (at its spacing over `refine`) and writes the figures
    and the table into `out`."""
    sources = sorted(Path(folder).glob("case*.toml"))
    if not sources:
        raise FileNotFoundError(f"no case*.toml in {folder}")
    cases = [study_case(s, quick, refine) for s in sources]
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    workers = workers or min(len(cases), os.cpu_count() or 1)
    names = [c.case.name for c in cases]
    bars = {
        n: tqdm(
            total=1,
            desc=n,
            position=k,
            disable=not progress,
            bar_format="{desc}: {percentage:3.0f}%|{bar}| {postfix} [{elapsed}<{remaining}]",
        )
        for k, n in enumerate(names)
    }
    prior = {n: prior_state(c, out / n) for n, c in zip(names, cases)}
    if progress:
        from .run import run_status

        def told(name: str) -> str:
            if prior[name] == "resumable":
                status = run_status(out / name)
                how = status.get("status", "stopped") + (f" at step {status['step']}" if "step" in status else "")
                return f"{how}; goes on from its checkpoint"
            return {"finished": "finished before with this build, kept", "new": "to run"}[prior[name]]

        print("\n".join(f"{n}: {told(n)}" for n in names), flush=True)
    for name in names:
        (out / name).mkdir(exist_ok=True)
        if prior[name] == "new":
            (out / name / "summary.json").unlink(missing_ok=True)
            write_json(out / name / "status.json", {"status": "queued"})
    started = time.perf_counter()
    context = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(max_workers=workers, mp_context=context, initializer=_one_thread) as pool:

        def run(k: int):
            return pool.submit(_run_one, (str(sources[k]), str(out / names[k]), quick, refine))

        groups = [g for g in shared_spin_ups(cases) if all(prior[names[k]] == "new" for k in g)]
        spin_ups = {pool.submit(_spin_up, (str(sources[g[0]]), str(out / names[g[0]]), quick, refine)): g for g in groups}
        futures = {k: run(k) for k in range(len(cases)) if not any(k in g for g in groups)}
        while spin_ups or not all(f.done() for f in futures.values()):
            for f in [f for f in spin_ups if f.done()]:
                g = spin_ups.pop(f)
                f.result()
                for k in g[1:]:
                    checkpoint.fork(out / names[g[0]], cases[k], out / names[k])
                futures.update({k: run(k) for k in g})
            _progress(out, names, bars)
            time.sleep(0.5)
        _progress(out, names, bars)
        summaries = [futures[k].result() for k in range(len(cases))]
    for bar in bars.values():
        bar.close()
    rows = [analyse(c, out / c.case.name, s) for c, s in zip(cases, summaries)]
    write_table(rows, out)
    fig2_displacement(rows, cases, out)
    for c in cases:
        fig1(c, out)
    (out / "study.json").write_text(
        json.dumps({"rows": rows, "quick": quick, "refine": refine, "wall_s": time.perf_counter() - started, "workers": workers}, indent=2)
    )
    return rows

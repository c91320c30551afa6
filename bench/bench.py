"""`make bench`: E-MPS dam-break throughput at about 5,000, 20,000, 80,000, 320,000 and 1,280,000
particles, on 1 and 2 threads, with the time per stage, the memory per particle and the exponent
of the cost's growth with the particle count, on the paper's numerical model; the cost of emps's
model, the default, and of its options one by one, against the paper's model, as ratios measured
in one sitting; then the wall time of one full paper case (CASE1) on one thread. Prints
a table and writes `bench/results.json`. Each measurement runs in its own process
(RAYON_NUM_THREADS is read once per process), repeats_for(size) times with 1 and 2 threads
alternating, and the fastest is kept (this machine's noise only ever slows a run; the spread is
printed). Not a test: nothing here asserts a time."""

from __future__ import annotations

import json
import math
import os
import platform
import resource
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
TARGETS = (5_000, 20_000, 80_000, 320_000, 1_280_000)
PAPER_CASE = HERE.parent / "cases" / "paper" / "case1.toml"
PARTICLE_STEPS = 1.0e7  # per measurement, after a warm-up
A = 0.146  # column width, m (Koshizuka & Oka 1996)
DEVELOPED_AT = 0.05  # s of collapse before the "developed" measurement
DEVELOPED_UP_TO = 20_000  # sizes that also get it (the warm-up of larger ones takes minutes)
REPEATS = 3  # each measurement, 1 and 2 threads alternating; the fastest is kept (the machine's noise only slows)
REPEATS_SMALL = 5  # up to DEVELOPED_UP_TO: runs of a second or two, whose two-thread figure the noise moves most


def repeats_for(target: int) -> int:
    return REPEATS_SMALL if target <= DEVELOPED_UP_TO else REPEATS


def cells_for(target: int) -> int:
    """Column width in cells w for about `target` particles: 2w² fluid + about 39w wall/dummy."""
    w = 10
    while 2 * (w + 1) ** 2 + 39 * (w + 1) <= target:
        w += 1
    return w


#: The numerical models and options whose cost is measured against the paper's model: emps's
#: options one by one on the paper's model, each adding one to the last (`docs/model.md` eqs. 9b,
#: 12b, 13e, 13f), then emps's model itself. The dam break has no block, so emps's options for
#: blocks (11c, 13c, 13d) cost nothing here; its water is started on the lattice, since the
#: settling before t = 0 (11d), which the model runs otherwise, is a one-time cost outside the steps.
OPTIONS = {
    "paper": {"model": "paper"},
    "wendland": {"model": "paper", "weight": "wendland"},
    "wendland+hydrostatic_walls": {"model": "paper", "weight": "wendland", "wall_pressure": "hydrostatic"},
    "+well_balanced_gradient": {
        "model": "paper",
        "weight": "wendland",
        "wall_pressure": "hydrostatic",
        "pressure_gradient": "well_balanced",
    },
    "+particle_shifting": {
        "model": "paper",
        "weight": "wendland",
        "wall_pressure": "hydrostatic",
        "pressure_gradient": "well_balanced",
        "particle_shifting": "fickian",
    },
    "emps": {"model": "emps", "initial_state": "lattice"},
}
OPTIONS_TARGET = 20_000  # particles of the options' comparison


def case_for(w: int, options: str = "paper") -> dict:
    l0 = A / w
    c = 15.0
    numerics = {"particle_spacing": l0, "time_step": 0.15 * l0 / c, **OPTIONS[options]}
    if options == "paper":
        numerics["influence_radius"] = 2.1 * l0
    return {
        "case": {"name": f"bench_w{w}", "end_time": 1.0},
        "fluid": {"sound_speed": c},
        "numerics": numerics,
        "geometry": {"tank": {"x": [0.0, 5 * w * l0], "y": [0.0, 4 * w * l0]}, "water": [{"x": [0.0, w * l0], "y": [0.0, 2 * w * l0]}]},
    }


def _timed(sim, steps: int) -> dict:
    n = len(sim)
    before = sim.stage_seconds()
    t0 = time.perf_counter()
    sim.advance(steps)
    wall = time.perf_counter() - t0
    after = sim.stage_seconds()
    return {
        "steps": steps,
        "from_time_s": sim.time - steps * sim.case.numerics.time_step,
        "wall_s": wall,
        "particle_steps_per_second": n * steps / wall,
        "ms_per_step_by_stage": {k: (after[k] - before[k]) / steps * 1e3 for k in after},
    }


def measure(w: int, developed: bool, options: str = "paper") -> dict:
    """Runs in the child process: from rest (the particles still near their lattice), and, if
    `developed`, again once the column has collapsed for DEVELOPED_AT seconds (disordered
    particles cost more per neighbour: branches are less predictable)."""
    import emps

    rss0 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    sim = emps.Simulation(emps.parse_case(case_for(w, options)))
    n = len(sim)
    steps = max(50, int(PARTICLE_STEPS / n))
    sim.advance(20)
    row = {"particles": n, "threads": emps._core.threads(), "from_rest": _timed(sim, steps)}
    if developed:
        sim.run_until(DEVELOPED_AT)
        row["developed"] = _timed(sim, steps)
    rss1 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    row["core_bytes_per_particle"] = sim.memory_bytes / n
    row["peak_rss_growth_bytes_per_particle"] = (rss1 - rss0) / n
    return row


def best_of(tries: list[dict], developed: bool) -> dict:
    """The fastest of repeated measurements, phase by phase, with every try's throughput kept
    (`tries_particle_steps_per_second`) to show the spread."""
    phases = ("from_rest", "developed") if developed else ("from_rest",)
    row = dict(tries[0])
    for phase in phases:
        row[phase] = max((t[phase] for t in tries), key=lambda r: r["particle_steps_per_second"])
        row[phase]["tries_particle_steps_per_second"] = [t[phase]["particle_steps_per_second"] for t in tries]
    return row


def _line(row: dict, phase: str) -> str:
    r = row[phase]
    s = r["ms_per_step_by_stage"]
    return (
        f"{row['particles']:>7} particles, {row['threads']} thread{'s' if row['threads'] > 1 else ' '}, "
        f"{phase.replace('_', ' '):>9}: {r['particle_steps_per_second'] / 1e6:6.2f} M particle-steps/s "
        f"(best of {len(r['tries_particle_steps_per_second'])}: {min(r['tries_particle_steps_per_second']) / 1e6:.2f}–"
        f"{max(r['tries_particle_steps_per_second']) / 1e6:.2f}) | ms/step: "
        + ", ".join(f"{k} {v:.3f}" for k, v in s.items())
        + f" | core {row['core_bytes_per_particle']:.0f} B/particle, "
        f"peak RSS growth {row['peak_rss_growth_bytes_per_particle']:.0f} B/particle"
    )


def scaling_exponent(rows: list[dict]) -> float:
    """Least-squares slope of log(wall time per step) against log(particles), one thread, from
    rest: 1 for a cost linear in the particle count."""
    pts = [(math.log(r["particles"]), math.log(r["from_rest"]["wall_s"] / r["from_rest"]["steps"])) for r in rows if r["threads"] == 1]
    mx = sum(x for x, _ in pts) / len(pts)
    my = sum(y for _, y in pts) / len(pts)
    return sum((x - mx) * (y - my) for x, y in pts) / sum((x - mx) ** 2 for x, _ in pts)


def paper_case() -> dict:
    """CASE1 of the paper study as the study runs it (the paper's Δt, 2e-4 s: 140,000 steps), run by
    the CLI on one thread into a temporary folder."""
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        env = {**os.environ, "RAYON_NUM_THREADS": "1"}
        t0 = time.perf_counter()
        subprocess.run(
            [str(Path(sys.executable).with_name("emps")), "run", str(PAPER_CASE), "--out", str(Path(tmp) / "out"), "--quiet"],
            env=env,
            check=True,
        )
        wall = time.perf_counter() - t0
        summary = json.loads((Path(tmp) / "out" / "summary.json").read_text())
    return {
        "case": str(PAPER_CASE.relative_to(HERE.parent)),
        "time_step_s": summary["parameters"]["numerics"]["time_step"],
        "threads": 1,
        "wall_s": wall,
        "compute_s": summary["compute_time_s"],
        "steps": summary["steps"],
        "particles_at_end": summary["particles"],
        "neighbor_sorts": summary["neighbor_sorts"],
        "stage_seconds": summary["stage_seconds"],
    }


def options_cost() -> dict:
    """One thread, from rest, at about OPTIONS_TARGET particles: each option's throughput, best of
    REPEATS with the options alternating, and its ratio to the paper's numerics."""
    w = cells_for(OPTIONS_TARGET)
    env = {**os.environ, "RAYON_NUM_THREADS": "1"}
    best = dict.fromkeys(OPTIONS, 0.0)
    for _ in range(REPEATS):
        for name in OPTIONS:
            out = subprocess.run(
                [sys.executable, __file__, "--child", str(w), "0", name], env=env, check=True, capture_output=True, text=True
            ).stdout
            rate = json.loads(out.strip().splitlines()[-1])["from_rest"]["particle_steps_per_second"]
            best[name] = max(best[name], rate)
    return {name: {"particle_steps_per_second": rate, "cost_over_paper": best["paper"] / rate} for name, rate in best.items()}


def main() -> None:
    if len(sys.argv) in (4, 5) and sys.argv[1] == "--child":
        print(json.dumps(measure(int(sys.argv[2]), sys.argv[3] == "1", *sys.argv[4:])))
        return
    rows = []
    for target in TARGETS:
        w = cells_for(target)
        developed = target <= DEVELOPED_UP_TO
        tries: dict[int, list[dict]] = {1: [], 2: []}
        for _ in range(repeats_for(target)):
            for threads in (1, 2):
                env = {**os.environ, "RAYON_NUM_THREADS": str(threads)}
                out = subprocess.run(
                    [sys.executable, __file__, "--child", str(w), "1" if developed else "0"],
                    env=env,
                    check=True,
                    capture_output=True,
                    text=True,
                ).stdout
                tries[threads].append(json.loads(out.strip().splitlines()[-1]))
        for threads in (1, 2):
            row = best_of(tries[threads], developed)
            rows.append(row)
            for phase in ("from_rest", "developed") if developed else ("from_rest",):
                print(_line(row, phase), flush=True)
        one, two = rows[-2], rows[-1]
        phases = ("from_rest", "developed") if developed else ("from_rest",)
        for phase in phases:
            two[phase]["parallel_efficiency"] = two[phase]["particle_steps_per_second"] / (2 * one[phase]["particle_steps_per_second"])
        print(
            f"{two['particles']:>7} particles, parallel efficiency on 2 threads: "
            + ", ".join(f"{phase.replace('_', ' ')} {two[phase]['parallel_efficiency']:.0%}" for phase in phases),
            flush=True,
        )
    exponent = scaling_exponent(rows)
    print(f"cost ~ particles^{exponent:.3f} (1 thread, from rest, {rows[0]['particles']:,} to {rows[-1]['particles']:,} particles)")
    options = options_cost()
    for name, r in options.items():
        rate = r["particle_steps_per_second"] / 1e6
        print(
            f"model or options {name}: {rate:.2f} M particle-steps/s, cost x{r['cost_over_paper']:.2f} of the paper's model (1 thread)",
            flush=True,
        )
    paper = paper_case()
    print(
        f"paper case {paper['case']}: {paper['wall_s']:.1f} s wall ({paper['compute_s']:.1f} s stepping), "
        f"{paper['steps']:,} steps, {paper['neighbor_sorts'] / paper['steps']:.2f} neighbour sorts a step, 1 thread",
        flush=True,
    )
    result = {
        "machine": {"cpus": os.cpu_count(), "platform": platform.platform(), "python": platform.python_version()},
        "case": "dam break (column a x 2a in a tank 5a x 4a), c = 15 m/s, c dt / l0 = 0.15",
        "developed_at_s": DEVELOPED_AT,
        "runs": rows,
        "scaling_exponent": exponent,
        "options": options,
        "paper_case": paper,
    }
    (HERE / "results.json").write_text(json.dumps(result, indent=2) + "\n")
    print(f"written {HERE / 'results.json'}")


if __name__ == "__main__":
    main()

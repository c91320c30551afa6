"""Running a case: the step loop, outputs at their intervals, progress, summary."""

from __future__ import annotations

import platform
import time
from pathlib import Path

from tqdm import tqdm

from . import _core, __version__
from .case import Case
from .measure import DepthProfile, Measurements
from .output import BLOCK_COLUMNS, FrameWriter, SeriesWriter, write_json
from .plots import PLOTS
from .simulation import FLUID, BlowUp, Simulation


def _write_profile(path: Path, rows: list[dict]) -> None:
    tmp = path.with_name(path.name + ".tmp")
    writer = SeriesWriter(tmp, ["s", "depth"])
    for r in rows:
        writer.write(r)
    writer.close()
    tmp.replace(path)


def _summary_of_bodies(sim: Simulation) -> list[dict]:
    return [{k: b[k] for k in ("x", "y", "angle", "state", "dx", "mass", "inertia")} for b in sim.bodies]


def run_case(case: Case, out_dir: str | Path, progress: bool = True) -> dict:
    """Runs `case` to its end time, writing its outputs into `out_dir`; returns the summary.

    `summary.json` is written last, and only when the run has finished; until then
    `status.json` says `running` (or `failed` / `killed` with the reason).
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    (out / "summary.json").unlink(missing_ok=True)
    write_json(out / "status.json", {"status": "running", "case": case.source})
    started = time.perf_counter()
    try:
        summary = _run(case, out, progress, started)
    except KeyboardInterrupt:
        write_json(out / "status.json", {"status": "killed", "case": case.source, "reason": "interrupted"})
        raise
    except BlowUp as exc:
        write_json(out / "status.json", {"status": "failed", "case": case.source, "reason": exc.args[0], "blow_up": exc.args[1]})
        raise
    except BaseException as exc:
        write_json(out / "status.json", {"status": "failed", "case": case.source, "reason": f"{type(exc).__name__}: {exc}"})
        raise
    write_json(out / "summary.json", summary)
    write_json(out / "status.json", {"status": "finished", "case": case.source})
    return summary


def _run(case: Case, out: Path, progress: bool, started: float) -> dict:
    sim = Simulation(case)
    o = case.output
    end = case.steps_for(case.case.end_time)
    every_series, every_frame = case.steps_for(o.series_interval), case.steps_for(o.frame_interval)
    measure = Measurements(sim)
    profile = DepthProfile(sim, o.window(case.case.end_time)) if case.geometry.channel is not None else None
    frames = FrameWriter(out)
    series = SeriesWriter(out / "timeseries.csv", ["t", *o.measurements])
    blocks = [SeriesWriter(out / f"block{k}.csv", BLOCK_COLUMNS) for k in range(len(case.blocks))]
    compute = 0.0
    dt = case.numerics.time_step
    bar = tqdm(total=end, unit="step", disable=not progress, desc=case.case.name, dynamic_ncols=True, mininterval=0.5,
               bar_format="{desc}: {percentage:3.0f}%|{bar}| {n_fmt}/{total_fmt} steps{postfix} [{elapsed}<{remaining}]")
    try:
        while True:
            if sim.steps % every_series == 0 or sim.steps == end:
                series.write(measure(sim))
                for writer, body in zip(blocks, sim.bodies):
                    writer.write({"t": sim.time, **body})
                if profile is not None:
                    profile(sim)
            if sim.steps % every_frame == 0 or sim.steps == end:
                frames.write(sim)
            if sim.steps >= end:
                break
            target = min(end, (sim.steps // every_series + 1) * every_series, (sim.steps // every_frame + 1) * every_frame)
            tick = time.perf_counter()
            n = target - sim.steps
            try:
                sim.advance(n)
            except BlowUp:
                frames.write(sim)  # the state that blew up, to look at in ParaView
                raise
            compute += time.perf_counter() - tick
            bar.set_postfix_str(f"t = {sim.time:.3f} / {end * dt:.3f} s, {sim.steps / compute:,.0f} steps/s", refresh=False)
            bar.update(n)
            write_json(out / "status.json", {"status": "running", "case": case.source, "step": sim.steps, "steps": end, "t": sim.time})
    finally:
        bar.close()
        for writer in (series, *blocks):
            writer.close()
    if profile is not None:
        _write_profile(out / "depth_profile.csv", profile.rows())
    for name in o.plots:
        PLOTS[name](case, out)
    particles = len(sim)
    return {
        "case": case.source,
        "parameters": case.model_dump(mode="json"),
        "influence_radius_used": case.numerics.re,
        "n0": sim.n0,
        "steps": sim.steps,
        "simulated_time_s": sim.time,
        "particles": particles,
        "fluid_particles": int((sim.kinds == FLUID).sum()),
        "wall_time_s": time.perf_counter() - started,
        "compute_time_s": compute,
        "particle_steps_per_second": particles * sim.steps / compute if compute > 0 else None,
        "threads": _core.threads(),
        "courant_acoustic": sim.acoustic_courant,
        "courant_velocity_max": sim.velocity_courant,
        "max_speed_m_s": sim.max_speed,
        "stage_seconds": sim.stage_seconds(),
        "bodies_at_end": _summary_of_bodies(sim),
        "memory_bytes_core": sim.memory_bytes,
        "version": __version__,
        "git_commit": _core.GIT_COMMIT,
        "python": platform.python_version(),
    }

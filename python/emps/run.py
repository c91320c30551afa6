"""Running a case: the step loop, outputs at their intervals, checkpoints, progress, summary;
and resuming a run from its last checkpoint."""

from __future__ import annotations

import errno
import json
import os
import platform
import shutil
import signal
import socket
import threading
import time
from pathlib import Path

from tqdm import tqdm

from . import _core, checkpoint
from .case import Case
from .measure import DepthProfile, Measurements
from .output import BLOCK_COLUMNS, FrameWriter, SeriesWriter, write_json
from .plots import PLOTS
from .quantities import block_report
from .simulation import FLUID, BlowUp, Simulation
from .version import __version__


class Interrupted(Exception):
    """SIGINT or SIGTERM stopped the run; it wrote a checkpoint and a frame first."""

    def __init__(self, signum: int, step: int):
        super().__init__(f"{signal.Signals(signum).name} at step {step}")
        self.signum, self.step = signum, step


class DiskFull(Exception):
    """A write failed for want of space (or over a file-size limit)."""


def _write_profile(path: Path, rows: list[dict]) -> None:
    _write_rows(path, ["s", "depth"], rows)


def _write_rows(path: Path, columns: list[str], rows: list[dict]) -> None:
    """A CSV of `rows`, written whole to a temporary file and renamed."""
    tmp = path.with_name(path.name + ".tmp")
    writer = SeriesWriter(tmp, columns)
    for r in rows:
        writer.write(r)
    writer.close()
    tmp.replace(path)


def _whoami() -> dict:
    """The process that writes a `running` status, so that a reader can tell it was killed."""
    return {"pid": os.getpid(), "host": socket.gethostname()}


def run_status(out_dir: str | Path) -> dict:
    """A run folder's `status.json`, with `running` turned into `killed` when the process that
    wrote it is gone (on this host; a status written elsewhere is taken as it is). Empty if
    there is none."""
    try:
        status = json.loads((Path(out_dir) / "status.json").read_text())
    except (OSError, ValueError):
        return {}
    if status.get("status") == "running" and status.get("host") == socket.gethostname() and "pid" in status:
        try:
            os.kill(int(status["pid"]), 0)
        except ProcessLookupError:
            status["status"] = "killed"
        except (PermissionError, ValueError, OverflowError):
            pass
    return status


def _summary_of_bodies(sim: Simulation) -> list[dict]:
    return [{k: b[k] for k in ("x", "y", "angle", "state", "dx", "mass", "inertia")} for b in sim.bodies]


def run_case(case: Case, out_dir: str | Path, progress: bool = True) -> dict:
    """Runs `case` to its end time, writing its outputs into `out_dir`; returns the summary.

    `summary.json` is written last, and only when the run has finished; until then
    `status.json` says `running` (or `failed` / `interrupted` with the reason). The case's
    resolved parameters go to `case.json`, for `emps resume`.
    """
    return _guarded(case, _fresh_folder(case, out_dir), progress, None)


def spin_up(case: Case, out_dir: str | Path, until_step: int) -> None:
    """Runs `case` into `out_dir` as `run_case` does, but stops at step `until_step` with a
    checkpoint there (status `paused`): the spin-up other cases can start from
    (`checkpoint.fork`), and from which `resume_case` goes on to the end."""
    _guarded(case, _fresh_folder(case, out_dir), False, None, stop_at=until_step)


def _fresh_folder(case: Case, out_dir: str | Path) -> Path:
    """A run folder for a new run of `case`: an earlier run's summary, frames and checkpoints
    cleared, the case's resolved parameters written (`case.json`)."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    (out / "summary.json").unlink(missing_ok=True)
    for folder in (out / "frames", out / checkpoint.FOLDER):
        shutil.rmtree(folder, ignore_errors=True)
    checkpoint.write_case(out, case)
    return out


def resume_case(out_dir: str | Path, progress: bool = True) -> dict:
    """Goes on with the run in `out_dir` from its newest checkpoint (a run that was killed,
    interrupted, or stopped by a full disk) to its end; returns the summary. The time series
    and frames written after that checkpoint are dropped and written again, so the run ends as
    it would have without the interruption, bit for bit."""
    out = Path(out_dir)
    case = checkpoint.read_case(out)
    state = checkpoint.newest(out, case)
    (out / "summary.json").unlink(missing_ok=True)
    return _guarded(case, out, progress, state)


def _guarded(case: Case, out: Path, progress: bool, state: dict | None, stop_at: int | None = None) -> dict | None:
    """Runs (to the end, or to `stop_at`), keeping `status.json` true to what happened."""
    status = out / "status.json"
    write_json(status, {"status": "running", "case": case.source, "model": case.numerics.model, **_whoami()})
    try:
        summary = _Run(case, out, state, stop_at, progress).loop(progress)
    except Interrupted as exc:
        write_json(
            status, {"status": "interrupted", "case": case.source, "model": case.numerics.model, "reason": str(exc), "step": exc.step}
        )
        raise
    except BlowUp as exc:
        write_json(
            status, {"status": "failed", "case": case.source, "model": case.numerics.model, "reason": exc.args[0], "blow_up": exc.args[1]}
        )
        raise
    except OSError as exc:
        if exc.errno not in (errno.ENOSPC, errno.EFBIG, errno.EDQUOT):
            raise
        try:
            write_json(status, {"status": "failed", "case": case.source, "model": case.numerics.model, "reason": f"disk full: {exc}"})
        except OSError:
            pass  # the status says `running`; the checkpoints are intact
        raise DiskFull(f"no space left for the outputs in {out} ({exc.strerror})") from None
    except BaseException as exc:
        write_json(
            status, {"status": "failed", "case": case.source, "model": case.numerics.model, "reason": f"{type(exc).__name__}: {exc}"}
        )
        raise
    if summary is None:
        write_json(
            status,
            {
                "status": "paused",
                "case": case.source,
                "model": case.numerics.model,
                "step": stop_at,
                "reason": "spin-up done: goes on from its checkpoint",
            },
        )
        return None
    write_json(out / "summary.json", summary)
    write_json(status, {"status": "finished", "case": case.source, "model": case.numerics.model})
    return summary


class _Stop:
    """SIGINT and SIGTERM set a flag that the step loop reads between its calls into the core
    (so that it stops at a clean point), instead of raising wherever Python happens to be."""

    def __init__(self):
        self.signum: int | None = None
        self.previous: dict[int, object] = {}

    def __enter__(self) -> _Stop:
        if threading.current_thread() is threading.main_thread():
            for s in (signal.SIGINT, signal.SIGTERM):
                self.previous[s] = signal.signal(s, self._handle)
        return self

    def _handle(self, signum: int, frame) -> None:
        self.signum = signum

    def __exit__(self, *exc) -> None:
        for s, handler in self.previous.items():
            signal.signal(s, handler)


class _Run:
    """One run's simulation and outputs, fresh or from a checkpoint's state."""

    def __init__(self, case: Case, out: Path, state: dict | None, stop_at: int | None = None, progress: bool = False):
        self.case, self.out = case, out
        o = case.output
        self.end = case.steps_for(case.case.end_time)
        self.stop_at = stop_at  # a step to stop at with a checkpoint (a shared spin-up's end)
        self.every_series, self.every_frame = case.steps_for(o.series_interval), case.steps_for(o.frame_interval)
        self.every_checkpoint = max(1, round(o.checkpoint_interval / o.series_interval)) * self.every_series
        columns = ["t", *o.columns()]
        blocks = [f"block{k}.csv" for k in range(len(case.all_blocks))]
        if state is None:
            self.sim = self._settled(progress)
            self.measure = Measurements(self.sim)
            self.profile = DepthProfile(self.sim, o.window(case.case.end_time)) if case.geometry.channel is not None else None
            self.frames = FrameWriter(out)
            self.series = SeriesWriter(out / "timeseries.csv", columns)
            self.blocks = [SeriesWriter(out / b, BLOCK_COLUMNS) for b in blocks]
            self.compute = 0.0
            self.outputs_done_at = None
        else:
            self.sim = Simulation.restore(case, state["core"])
            self.measure, self.profile = state["measure"], state["profile"]
            self.frames = FrameWriter(out, entries=state["frames"])
            sizes = state["sizes"]
            self.series = SeriesWriter(out / "timeseries.csv", columns, resume_at=sizes["timeseries.csv"])
            self.blocks = [SeriesWriter(out / b, BLOCK_COLUMNS, resume_at=sizes[b]) for b in blocks]
            self.compute = state["compute"]
            self.outputs_done_at = self.sim.steps if state["after_outputs"] else None

    def _settled(self, progress: bool) -> Simulation:
        """The case's simulation at t = 0, with a progress bar and `status.json` telling how far
        the water's settling before it has gone."""
        bars: list[tqdm] = []  # the bar, from the settling's first report (none for a case without one)

        def settling(done: int, total: int) -> None:
            if not bars:
                desc = f"{self.case.case.name}: settling the water"
                bars.append(tqdm(total=total, unit="step", disable=not progress, desc=desc, mininterval=0.5))
            bars[0].update(done - bars[0].n)
            write_json(
                self.out / "status.json",
                {
                    "status": "running",
                    "case": self.case.source,
                    "model": self.case.numerics.model,
                    "settling_step": done,
                    "settling_steps": total,
                    **_whoami(),
                },
            )

        try:
            return Simulation(self.case, settling)
        finally:
            for bar in bars:
                bar.close()

    def _outputs(self) -> None:
        sim = self.sim
        if sim.steps % self.every_series == 0 or sim.steps == self.end:
            self.series.write(self.measure(sim))
            for writer, body in zip(self.blocks, sim.bodies):
                writer.write({"t": sim.time, **body})
            if self.profile is not None:
                self.profile(sim)
        if sim.steps % self.every_frame == 0 or sim.steps == self.end:
            self.frames.write(sim)

    def _checkpoint(self, after_outputs: bool) -> None:
        writers = {"timeseries.csv": self.series, **{w.path.name: w for w in self.blocks}}
        checkpoint.write(
            self.out,
            self.case,
            self.sim.steps,
            {
                "core": self.sim.snapshot(),
                "measure": self.measure,
                "profile": self.profile,
                "frames": list(self.frames.entries),
                "sizes": {k: w.size() for k, w in writers.items()},
                "compute": self.compute,
                "after_outputs": after_outputs,
            },
        )

    def loop(self, progress: bool) -> dict | None:
        sim, end, started = self.sim, self.end, time.perf_counter()
        dt = self.case.numerics.time_step
        bar = tqdm(
            total=end,
            initial=sim.steps,
            unit="step",
            disable=not progress,
            desc=self.case.case.name,
            dynamic_ncols=True,
            mininterval=0.5,
            bar_format="{desc}: {percentage:3.0f}%|{bar}| {n_fmt}/{total_fmt} steps{postfix} [{elapsed}<{remaining}]",
        )
        try:
            with _Stop() as stop:
                while True:
                    if sim.steps != self.outputs_done_at:
                        self._outputs()
                    if sim.steps >= end:
                        break
                    if sim.steps == self.stop_at:
                        self._checkpoint(after_outputs=True)
                        return None
                    if sim.steps % self.every_checkpoint == 0 and sim.steps != self.outputs_done_at:
                        self._checkpoint(after_outputs=True)
                    target = min(
                        end,
                        (sim.steps // self.every_series + 1) * self.every_series,
                        (sim.steps // self.every_frame + 1) * self.every_frame,
                        self.stop_at if self.stop_at is not None and self.stop_at > sim.steps else end,
                    )
                    tick = time.perf_counter()
                    n = target - sim.steps
                    try:
                        sim.advance(n)
                    except BlowUp:
                        self.frames.write(sim)  # the state that blew up, to look at in ParaView
                        raise
                    self.compute += time.perf_counter() - tick
                    bar.set_postfix_str(
                        f"t = {sim.time:.3f} / {end * dt:.3f} s, {sim.steps / max(self.compute, 1e-9):,.0f} steps/s", refresh=False
                    )
                    bar.update(n)
                    write_json(
                        self.out / "status.json",
                        {
                            "status": "running",
                            "case": self.case.source,
                            "model": self.case.numerics.model,
                            "step": sim.steps,
                            "steps": end,
                            "t": sim.time,
                            **_whoami(),
                        },
                    )
                    if stop.signum is not None:
                        self._checkpoint(after_outputs=False)
                        self.frames.write_aside(sim, f"interrupted_{sim.steps:012d}.vtu")
                        raise Interrupted(stop.signum, sim.steps)
        finally:
            bar.close()
            for writer in (self.series, *self.blocks):
                writer.close()
        return self._finish(started)

    def _finish(self, started: float) -> dict:
        sim, case, out = self.sim, self.case, self.out
        if self.profile is not None:
            _write_profile(out / "depth_profile.csv", self.profile.rows())
        if case.all_blocks:
            _write_rows(
                out / "blocks.csv", ["block", "release_s", "first_motion_s", "travel_m", "peak_speed_m_s", "state"], block_report(case, out)
            )
        for name in case.output.plots:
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
            "compute_time_s": self.compute,
            "particle_steps_per_second": particles * sim.steps / self.compute if self.compute > 0 else None,
            "threads": _core.threads(),
            "courant_acoustic": sim.acoustic_courant,
            "courant_velocity_max": sim.velocity_courant,
            "max_speed_m_s": sim.max_speed,
            "stage_seconds": sim.stage_seconds(),
            "neighbor_sorts": sim.neighbor_sorts,
            "bodies_at_end": _summary_of_bodies(sim),
            "memory_bytes_core": sim.memory_bytes,
            "model": self.case.numerics.model,
            "version": __version__,
            "git_commit": _core.GIT_COMMIT,
            "python": platform.python_version(),
        }

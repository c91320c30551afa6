"""`emps sweep`: the runs of a sweep file as independent tasks, on this machine (a process pool,
one run per core) or on a Dask cluster; one folder per run under `runs/`, named by the hash of
its case; one table (`sweep.csv`, and `sweep.parquet` with pyarrow) and the summary plots.

Re-running a sweep keeps the runs that finished (by this build), goes on with those stopped
with a checkpoint, and runs the failed and missing ones again.
"""

from __future__ import annotations

import csv
import io
import json
import multiprocessing
import os
import shutil
import signal
import socket
import tarfile
import tempfile
import time
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor
from concurrent.futures import wait as wait_local
from pathlib import Path
from typing import Any

from tqdm import tqdm

from . import _core
from .checkpoint import FOLDER as CHECKPOINTS
from .output import write_json
from .quantities import collect
from .study import prior_state
from .sweepfile import Run, Sweep

FIXED_COLUMNS = ["run", "id", "model"]
MEMBER_COLUMNS = ["member", "seed"]
END_COLUMNS = ["status", "wall_s", "reason"]


def execute(parameters: dict, source: str, folder: str | None, commit: str) -> dict:
    """One run, in a worker (a process of the pool, or a Dask worker): a run that finished
    before in `folder` is kept, one stopped with a checkpoint goes on from it, any other is run
    from the start. With `folder` None (no shared file system) the run goes into a temporary
    folder and comes back as a tar archive. Never raises: a failure is the returned reason."""
    os.environ.setdefault("RAYON_NUM_THREADS", "1")  # one core a run (read when the core's pool starts)
    from .case import parse_case
    from .run import resume_case, run_case

    if _core.GIT_COMMIT != commit:
        return {"status": "failed", "reason": f"this worker ({socket.gethostname()}) has emps build {_core.GIT_COMMIT}, the sweep {commit}"}
    case = parse_case(parameters, source)
    out = Path(folder) if folder is not None else Path(tempfile.mkdtemp(prefix="emps-run-"))
    try:
        state = prior_state(case, out)
        if state == "finished":
            summary = json.loads((out / "summary.json").read_text())
        elif state == "resumable":
            summary = resume_case(out, progress=False)
        else:
            summary = run_case(case, out, progress=False)
        result = {"status": "finished", "wall_s": summary["wall_time_s"]}
    except Exception as exc:  # a blow-up, a full disk, an interruption, the core's error: recorded
        status = json.loads((out / "status.json").read_text()) if (out / "status.json").exists() else {}
        result = {"status": status.get("status", "failed"), "reason": status.get("reason") or f"{type(exc).__name__}: {exc}"}
    if folder is None:
        result["archive"] = _archive(out)
        shutil.rmtree(out, ignore_errors=True)
    return result


def _archive(folder: Path) -> bytes:
    """The run's outputs as a gzipped tar (its checkpoints left out)."""
    buffer = io.BytesIO()
    with tarfile.open(fileobj=buffer, mode="w:gz") as tar:
        for path in sorted(folder.rglob("*")):
            if path.is_file() and CHECKPOINTS not in path.relative_to(folder).parts:
                tar.add(path, arcname=str(path.relative_to(folder)))
    return buffer.getvalue()


def _unpack(archive: bytes, folder: Path) -> None:
    """Puts a run's outputs sent back by a worker in place of `folder` (whole, or not at all)."""
    tmp = folder.with_name(folder.name + ".incoming")
    shutil.rmtree(tmp, ignore_errors=True)
    with tarfile.open(fileobj=io.BytesIO(archive), mode="r:gz") as tar:
        tar.extractall(tmp, filter="data")
    shutil.rmtree(folder, ignore_errors=True)
    tmp.rename(folder)


class _Pool:
    """This machine's cores: a process pool, one run per process."""

    def __init__(self, workers: int):
        self.pool = ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn"), initializer=_worker_init)
        self.where = f"{workers} local process{'es' if workers > 1 else ''}"
        self.workers, self.shared = workers, True

    def submit(self, *args):
        return self.pool.submit(execute, *args)

    def wait(self, futures, timeout: float):
        return wait_local(futures, timeout=timeout, return_when=FIRST_COMPLETED).done

    def running(self, futures) -> int:
        return min(self.workers, sum(f.running() for f in futures))  # a queued task counts as running

    def close(self) -> None:
        self.pool.shutdown(wait=True, cancel_futures=True)


def _worker_init() -> None:
    """A pool worker ignores SIGINT between runs (a run catches it, checkpoints and stops)."""
    os.environ["RAYON_NUM_THREADS"] = "1"
    signal.signal(signal.SIGINT, signal.SIG_IGN)


class _Dask:
    """A Dask cluster: each run a task (Dask reruns the tasks of a worker that died)."""

    def __init__(self, address: str, shared: bool):
        try:
            from distributed import Client
        except ImportError:
            raise RuntimeError("--scheduler needs Dask: pip install 'emps[dask]'") from None
        self.client = Client(address, timeout="20s")
        self.where = f"the Dask cluster at {address} ({len(self.client.scheduler_info()['workers'])} workers)"
        self.shared = shared

    def submit(self, *args):
        return self.client.submit(execute, *args, pure=False, retries=1)

    def wait(self, futures, timeout: float):
        from distributed import wait

        try:
            return wait(list(futures), timeout=timeout, return_when="FIRST_COMPLETED").done
        except TimeoutError:
            return set()

    def running(self, futures) -> int:
        keys = {f.key for f in futures}
        return sum(len(keys & set(v)) for v in self.client.processing().values())

    def close(self) -> None:
        self.client.close()


def row_of(sweep: Sweep, run: Run, folder: Path, result: dict) -> dict:
    """The table row of a run: its parameters, the collected quantities (from its outputs, if
    it finished), status, wall time and the reason of a failure."""
    row: dict[str, Any] = {"run": run.index, "id": run.run_id, "model": run.case.numerics.model, **_member_cells(run), **run.values}
    finished = result["status"] == "finished"
    if finished:
        s = sweep.spec.sweep
        row.update(collect(run.case, folder, s.collect, s.dx_at, s.block))
    else:
        row.update({c: None for c in sweep.columns})
    row.update(status=result["status"], wall_s=result.get("wall_s"), reason=result.get("reason"))
    return row


def write_table(sweep: Sweep, rows: dict[int, dict], out: Path) -> list[dict]:
    """`sweep.csv` (and `sweep.parquet` if pyarrow is installed), a row per run in run order;
    runs not yet done are `pending`. Written whole to a temporary file, then renamed."""
    columns = FIXED_COLUMNS + (MEMBER_COLUMNS if sweep.spec.ensemble else []) + sweep.parameters + sweep.columns + END_COLUMNS
    table = [
        rows.get(r.index)
        or {"run": r.index, "id": r.run_id, "model": r.case.numerics.model, **_member_cells(r), **r.values, "status": "pending"}
        for r in sweep.runs
    ]
    tmp = out / "sweep.csv.tmp"
    with open(tmp, "w", newline="", encoding="utf-8") as f:
        w = csv.DictWriter(f, fieldnames=columns)
        w.writeheader()
        for r in table:
            w.writerow({k: _cell(r.get(k)) for k in columns})
    tmp.replace(out / "sweep.csv")
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        return table
    data = {k: [_parquet_cell(r.get(k)) for r in table] for k in columns}
    pq.write_table(pa.table(data), out / "sweep.parquet.tmp")
    (out / "sweep.parquet.tmp").replace(out / "sweep.parquet")
    return table


def _member_cells(run: Run) -> dict[str, int]:
    """An ensemble member's columns: its index and its seed."""
    p = run.case.perturbation
    return {} if run.member is None or p is None else {"member": run.member, "seed": p.seed}


def ensemble_table(sweep: Sweep, table: list[dict], out: Path) -> list[dict]:
    """`ensemble.csv`: a row per combination of the varied parameters, the statistics of each
    collected quantity over its finished members (`emps.ensemble.summary_row`)."""
    from .ensemble import summary_columns, summary_row, write_csv

    groups: dict[str, list[dict]] = {}
    for r in sweep.runs:
        groups.setdefault(json.dumps(r.values, sort_keys=True), [])
    for row in table:
        values = {k: row[k] for k in sweep.parameters}
        groups.setdefault(json.dumps(values, sort_keys=True), []).append(row)
    summaries = []
    for key, rows in groups.items():
        finished = [r for r in rows if r["status"] == "finished"]
        summaries.append({**json.loads(key), **summary_row(finished, sweep.columns), "runs": len(rows)})
    write_csv(out / "ensemble.csv", summaries, sweep.parameters + ["runs"] + summary_columns(sweep.columns))
    return summaries


def _cell(v: Any) -> Any:
    if v is None:
        return ""
    return json.dumps(v) if isinstance(v, (list, dict)) else v


def _parquet_cell(v: Any) -> Any:
    return json.dumps(v) if isinstance(v, (list, dict)) else v


def _stop_local_runs(sweep: Sweep, out: Path) -> None:
    """Passes an interruption on to the runs going on in this machine's pool (their status
    names their process), so that each checkpoints and stops."""
    from .run import run_status

    for r in sweep.runs:
        status = run_status(out / "runs" / r.run_id)
        if status.get("status") == "running" and status.get("host") == socket.gethostname():
            try:
                os.kill(int(status["pid"]), signal.SIGINT)
            except (ProcessLookupError, PermissionError, ValueError, KeyError):
                pass


class SweepInterrupted(Exception):
    """Ctrl-C (SIGINT) or SIGTERM stopped the sweep; the table says which runs finished."""


def run_sweep(
    sweep: Sweep, out: str | Path, workers: int | None = None, scheduler: str | None = None, shared: bool = True, progress: bool = True
) -> list[dict]:
    """Runs the sweep's runs that are not finished and writes the table and the plots into
    `out`; returns the table's rows. `scheduler`: a Dask scheduler's address (else this
    machine's cores); `shared`: whether the Dask workers see `out` (else each run's outputs
    are sent back and written here)."""
    from .study_plots import sweep_heatmap, sweep_quantities

    out = Path(out).resolve()
    (out / "runs").mkdir(parents=True, exist_ok=True)
    started = time.perf_counter()
    rows: dict[int, dict] = {}
    pending: list[Run] = []
    for r in sweep.runs:
        folder = out / "runs" / r.run_id
        if prior_state(r.case, folder) == "finished":
            summary = json.loads((folder / "summary.json").read_text())
            rows[r.index] = row_of(sweep, r, folder, {"status": "finished", "wall_s": summary["wall_time_s"]})
        else:
            pending.append(r)
    write_table(sweep, rows, out)
    engine = _Dask(scheduler, shared) if scheduler else _Pool(workers or min(max(len(pending), 1), os.cpu_count() or 1))
    if progress:
        print(
            f"{sweep.spec.sweep.name}: {len(sweep.runs)} runs, {len(rows)} finished before (kept), {len(pending)} to run on {engine.where}",
            flush=True,
        )
    bar = tqdm(
        total=len(sweep.runs),
        initial=len(rows),
        unit="run",
        disable=not progress,
        dynamic_ncols=True,
        bar_format="{n_fmt}/{total_fmt} runs done, {desc} |{bar}| [{elapsed}<{remaining}]",
    )
    interrupted = False
    # SIGINT and SIGTERM stop the sweep as Ctrl-C does, also where SIGINT came in ignored (a
    # sweep started in the background by a script): its runs stop on it in any case.
    previous = {sig: signal.signal(sig, signal.default_int_handler) for sig in (signal.SIGINT, signal.SIGTERM)} if _main_thread() else {}
    try:
        futures = {
            engine.submit(
                r.case.model_dump(mode="json", exclude_none=True),
                r.case.source,
                str(out / "runs" / r.run_id) if engine.shared else None,
                _core.GIT_COMMIT,
            ): r
            for r in pending
        }
        waiting = set(futures)

        def record(done) -> None:
            for f in done:
                r = futures[f]
                result = f.result()
                folder = out / "runs" / r.run_id
                if "archive" in result:
                    _unpack(result.pop("archive"), folder)
                rows[r.index] = row_of(sweep, r, folder, result)
                bar.update(1)

        while waiting:
            done = engine.wait(waiting, timeout=0.5)
            record(done)
            waiting -= done
            if done:
                write_table(sweep, rows, out)
            failed = sum(row["status"] != "finished" for row in rows.values())
            bar.set_description_str(f"{engine.running(waiting)} running, {failed} failed", refresh=True)
    except KeyboardInterrupt:
        interrupted = True
        if isinstance(engine, _Pool):
            # The queued runs are dropped; the runs going on checkpoint and stop, and so does a run
            # a worker had already taken from the pool's queue when the interruption came.
            engine.pool.shutdown(wait=False, cancel_futures=True)
            while not all(f.done() for f in waiting):
                _stop_local_runs(sweep, out)
                wait_local(waiting, timeout=0.5)
            record({f for f in waiting if not f.cancelled()})
    finally:
        bar.close()
        for sig, handler in previous.items():
            signal.signal(sig, handler)
        engine.close()
    table = write_table(sweep, rows, out)
    if interrupted:
        raise SweepInterrupted(f"{sum(r['status'] == 'finished' for r in table)} of {len(table)} runs finished")
    done_rows = [r for r in table if r["status"] == "finished"]
    if sweep.spec.ensemble:
        from .study_plots import ensemble_quantities

        ensemble_quantities(sweep, ensemble_table(sweep, table, out), out / "ensemble_quantities.png")
    else:
        sweep_quantities(sweep, done_rows, out / "sweep_quantities.png")
    if sweep.heatmap:
        sweep_heatmap(sweep, done_rows, out / "sweep_heatmap.png")
    write_json(
        out / "sweep.json",
        {
            "sweep": sweep.file,
            "runs": len(table),
            "finished": len(done_rows),
            "failed": len(table) - len(done_rows),
            "wall_s": time.perf_counter() - started,
            "engine": engine.where,
            "git_commit": _core.GIT_COMMIT,
        },
    )
    return table


def _main_thread() -> bool:
    import threading

    return threading.current_thread() is threading.main_thread()

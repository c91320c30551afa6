"""`make bench` (second part): a sweep's speed-up on a Dask cluster. The laptop sweep
(`cases/sweep/laptop.toml`, 9 runs of the short channel with a block) run by `emps sweep` on one and on N
local processes (N the cores; one, the baseline) and by `emps sweep --scheduler` on a
`LocalCluster` of one and of N worker processes, each run on one thread. Prints the wall times and the
speed-ups against the baseline and writes `bench/cluster.json`. The same command takes a real
cluster's scheduler address (`dask scheduler` on one machine, `dask worker ADDRESS --nthreads 1`
on each of the others): a 2.5 mm study spread over several machines. Not a test: nothing here
asserts a time."""

from __future__ import annotations

import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
SWEEP = HERE.parent / "cases" / "sweep" / "laptop.toml"
EMPS = [sys.executable, "-m", "emps.cli"]


def timed_sweep(out: Path, *options: str) -> float:
    """Wall time, s, of `emps sweep` of the laptop sweep into `out` with `options`."""
    started = time.perf_counter()
    subprocess.run([*EMPS, "sweep", str(SWEEP), "--out", str(out), "--quiet", *options], check=True)
    return time.perf_counter() - started


def main() -> None:
    from distributed import LocalCluster

    cores = os.cpu_count() or 1
    os.environ["RAYON_NUM_THREADS"] = "1"  # each run on one thread, in the local processes and in the workers alike
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for n in sorted({1, cores}):
            wall = timed_sweep(Path(tmp) / f"local{n}", "--workers", str(n))
            rows.append({"how": f"emps sweep --workers {n} (local processes)", "workers": n, "wall_s": wall})
        for n in sorted({1, cores}):
            with LocalCluster(n_workers=n, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None) as cluster:
                wall = timed_sweep(Path(tmp) / f"dask{n}", "--scheduler", cluster.scheduler_address)
            how = f"emps sweep --scheduler (LocalCluster, {n} worker process{'es' if n > 1 else ''})"
            rows.append({"how": how, "workers": n, "wall_s": wall})
    base = rows[0]["wall_s"]
    print(f"{SWEEP.relative_to(HERE.parent)}: 9 runs, {platform.node()}, {cores} cores")
    for r in rows:
        r["speed_up"] = base / r["wall_s"]
        print(f"  {r['how']:<62} {r['wall_s']:7.1f} s   speed-up {r['speed_up']:.2f}")
    result = {"sweep": str(SWEEP.relative_to(HERE.parent)), "machine": platform.node(), "cores": cores, "rows": rows}
    (HERE / "cluster.json").write_text(json.dumps(result, indent=2) + "\n")


if __name__ == "__main__":  # Dask's worker processes are spawned: they import this file without running it
    main()

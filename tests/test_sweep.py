"""`emps sweep`: a 6-run sweep on this machine's process pool, the same sweep on a Dask cluster
started by the test on loopback (with and without a shared file system), with one of its
workers killed mid-sweep, interrupted and run again, with a run that blows up; and wrong sweep
files. Every comparison is bit for bit (the table's values as written, wall times aside)."""

from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

CASES = Path(__file__).resolve().parents[1] / "cases"
EMPS = [sys.executable, "-m", "emps.cli"]

# Six runs of the short channel with a block (1.6 s, released at 0.5 s; 8,000 steps, 2-3 s each
# on one core), a checkpoint every 0.2 s so that a run stopped mid-way has one to go on from.
SWEEP = f"""
[sweep]
name = "six"
base = "{CASES / "sweep" / "channel_block.toml"}"
collect = ["dx", "first_motion", "stick_slip_cycles", "peak_speed", "outflow"]
dx_at = [0.5, 1.0]

[fixed]
"case.end_time" = 1.6
"blocks[0].release_time" = 0.5
"output.checkpoint_interval" = 0.2

[vary]
"geometry.channel.discharge" = [0.005, 0.01, 0.02]
"blocks[0].static_friction" = [0.3, 0.6]
"""


def _sweep_file(tmp: Path, text: str = SWEEP, name: str = "sweep.toml") -> Path:
    path = tmp / name
    path.write_text(text)
    return path


def _emps(*args: str, **kw) -> subprocess.CompletedProcess:
    return subprocess.run([*EMPS, *args], capture_output=True, text=True, timeout=600, **kw)


def _table(out: Path) -> list[dict]:
    with open(out / "sweep.csv", newline="") as f:
        return list(csv.DictReader(f))


def _values(out: Path) -> list[dict]:
    """The table without the wall times (the one column that differs between two runs)."""
    return [{k: v for k, v in r.items() if k != "wall_s"} for r in _table(out)]


@pytest.fixture(scope="session")
def local(once):
    """The sweep on this machine, two processes: the reference of the other tests (run once)."""

    def sweep(folder: Path) -> None:
        folder.mkdir()
        r = _emps("sweep", str(_sweep_file(folder)), "--out", str(folder / "out"), "--workers", "2", "--quiet")
        assert r.returncode == 0, r.stderr

    return once("local_sweep", sweep) / "out"


def test_a_local_sweep_runs_every_combination_and_tabulates_it(local, tmp_path):
    rows = _table(local)
    assert len(rows) == 6 and {r["status"] for r in rows} == {"finished"}
    assert [(r["geometry.channel.discharge"], r["blocks[0].static_friction"]) for r in rows] == [
        (q, mu) for q in ("0.005", "0.01", "0.02") for mu in ("0.3", "0.6")
    ]
    assert len({r["id"] for r in rows}) == 6
    for r in rows:
        assert (local / "runs" / r["id"] / "summary.json").exists()
    assert (local / "sweep_quantities.png").stat().st_size > 10_000 and (local / "sweep_heatmap.png").stat().st_size > 10_000
    import pyarrow.parquet as pq

    parquet = pq.read_table(local / "sweep.parquet").to_pylist()
    assert [p["dx_1s"] for p in parquet] == [float(r["dx_1s"]) for r in rows]  # the same values, to the bit
    # The run for q = 0.01, μ = 0.6 is the case one would write by hand: its block moves exactly so.
    text = (CASES / "sweep" / "channel_block.toml").read_text()
    for old, new in [
        ("end_time = 3.0", "end_time = 1.6"),
        ("release_time = 1.0", "release_time = 0.5"),
        ("frame_interval = 0.5", "frame_interval = 0.5\ncheckpoint_interval = 0.2"),
    ]:
        assert old in text
        text = text.replace(old, new)
    (tmp_path / "by_hand.toml").write_text(text)
    r = _emps("run", str(tmp_path / "by_hand.toml"), "--out", str(tmp_path / "by_hand"), "--quiet")
    assert r.returncode == 0, r.stderr
    run = next(r for r in rows if r["geometry.channel.discharge"] == "0.01" and r["blocks[0].static_friction"] == "0.6")
    assert (tmp_path / "by_hand" / "block0.csv").read_bytes() == (local / "runs" / run["id"] / "block0.csv").read_bytes()
    # The quantities read off that block's series: ΔX is the series' dx one second after the release.
    from emps.output import read_series

    b = read_series(tmp_path / "by_hand" / "block0.csv")
    assert float(run["dx_1s"]) == b["dx"][abs(b["t"] - 1.5).argmin()]  # 1.5 s is a series sample


@pytest.fixture(scope="module")
def cluster():
    """A Dask cluster on loopback: a scheduler and two worker processes of one thread."""
    from distributed import LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None) as c:
        yield c.scheduler_address


@pytest.mark.parametrize("shared", [True, False], ids=["shared-fs", "no-shared-fs"])
def test_a_sweep_on_a_dask_cluster_gives_the_local_rows_bit_for_bit(local, cluster, tmp_path, shared):
    out = tmp_path / "out"
    r = _emps(
        "sweep", str(_sweep_file(tmp_path)), "--out", str(out), "--scheduler", cluster, "--quiet", *([] if shared else ["--no-shared-fs"])
    )
    assert r.returncode == 0, r.stderr
    assert _values(out) == _values(local)
    for row in _table(out):
        assert (out / "runs" / row["id"] / "block0.csv").read_bytes() == (local / "runs" / row["id"] / "block0.csv").read_bytes()


def _status(folder: Path) -> dict:
    try:
        return json.loads((folder / "status.json").read_text())
    except (OSError, ValueError):
        return {}


def _wait(condition, proc: subprocess.Popen, what: str, timeout: float = 120.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        found = condition()
        if found:
            return found
        assert proc.poll() is None, f"the sweep ended before {what}: {proc.communicate()}"
        time.sleep(0.05)
    raise AssertionError(f"timed out waiting for {what}")


def test_a_sweep_survives_a_killed_dask_worker_and_loses_no_row(local, tmp_path):
    sched = tmp_path / "scheduler.json"
    dask = str(Path(sys.executable).with_name("dask"))
    procs = [
        subprocess.Popen(
            [dask, "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard", "--scheduler-file", str(sched)],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
    ]
    try:
        _wait(lambda: sched.exists(), procs[0], "the scheduler", 60)
        address = json.loads(sched.read_text())["address"]
        workers = [
            subprocess.Popen(
                [dask, "worker", "--scheduler-file", str(sched), "--nthreads", "1", "--no-nanny", "--no-dashboard"],
                stdout=subprocess.DEVNULL,
                stderr=subprocess.DEVNULL,
            )
            for _ in range(2)
        ]
        procs += workers
        from distributed import Client

        with Client(address, timeout="30s") as client:
            client.wait_for_workers(2, timeout=60)
        out = tmp_path / "out"
        sweep = subprocess.Popen(
            [*EMPS, "sweep", str(_sweep_file(tmp_path)), "--out", str(out), "--scheduler", address, "--quiet"],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        victim = workers[0]

        def victim_mid_run():  # the first worker, past a checkpoint of a run
            for folder in (out / "runs").glob("*"):
                s = _status(folder)
                if s.get("status") == "running" and s.get("pid") == victim.pid and s.get("step", 0) > 1500:
                    return folder
            return None

        folder = _wait(victim_mid_run, sweep, "the first worker to be running a case")
        victim.send_signal(signal.SIGKILL)
        victim.wait()
        stdout, stderr = sweep.communicate(timeout=300)
        assert sweep.returncode == 0, stderr
        assert _values(out) == _values(local)  # every row, the killed run's too (rerun by Dask on the other worker)
        assert _status(folder)["status"] == "finished"
    finally:
        for p in procs:
            p.kill()
            p.wait()


def test_an_interrupted_sweep_run_again_keeps_its_finished_runs(local, tmp_path):
    out = tmp_path / "out"
    path = _sweep_file(tmp_path)
    sweep = subprocess.Popen(
        [*EMPS, "sweep", str(path), "--out", str(out), "--workers", "1", "--quiet"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )

    def two_done_third_past_a_checkpoint():
        rows = _table(out) if (out / "sweep.csv").exists() else []
        done = [r for r in rows if r["status"] == "finished"]
        running = [_status(f) for f in (out / "runs").glob("*")]
        return len(done) >= 2 and any(s.get("status") == "running" and s.get("step", 0) > 1500 for s in running)

    _wait(two_done_third_past_a_checkpoint, sweep, "two runs to finish")
    os.killpg(sweep.pid, signal.SIGINT)  # Ctrl-C: the sweep and its worker
    _, stderr = sweep.communicate(timeout=60)
    assert sweep.returncode == 130, stderr
    assert "run the same command again" in stderr and "Traceback" not in stderr
    rows = _table(out)
    finished = [r for r in rows if r["status"] == "finished"]
    assert 2 <= len(finished) < 6 and {r["status"] for r in rows} <= {"finished", "interrupted", "pending"}
    kept = {r["id"]: (out / "runs" / r["id"] / "summary.json").stat().st_mtime_ns for r in finished}
    stopped = [r for r in rows if r["status"] == "interrupted"]
    # The run going on, stopped with a checkpoint, and those its worker had taken from the
    # pool's queue, if it had (stopped where it stood).
    assert 1 <= len(stopped) <= 3 and all("SIGINT at step" in r["reason"] for r in stopped)
    r = _emps("sweep", str(path), "--out", str(out), "--workers", "2")
    assert r.returncode == 0, r.stderr
    assert f"{len(finished)} finished before (kept)" in r.stdout
    assert {i: (out / "runs" / i / "summary.json").stat().st_mtime_ns for i in kept} == kept  # not run again
    assert _values(out) == _values(local)  # the interrupted run went on from its checkpoint to the same end


def test_a_sweep_interrupted_alone_stops_the_run_its_worker_had_queued(tmp_path):
    """SIGINT to the sweep's process only (`kill -INT`, not the terminal's Ctrl-C to the group):
    the run going on stops with a checkpoint, and so does the one the worker had already taken
    from the pool's queue, rather than running to its end before the sweep exits."""
    out = tmp_path / "out"
    sweep = subprocess.Popen(
        [*EMPS, "sweep", str(_sweep_file(tmp_path)), "--out", str(out), "--workers", "1", "--quiet"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    _wait(lambda: any(_status(f).get("step", 0) > 1500 for f in (out / "runs").glob("*")), sweep, "the first run to pass a checkpoint")
    sweep.send_signal(signal.SIGINT)
    _, stderr = sweep.communicate(timeout=60)
    assert sweep.returncode == 130, stderr
    rows = _table(out)
    assert not [r for r in rows if r["status"] == "finished"], "a run went on to its end after the interruption"
    assert {r["status"] for r in rows} <= {"interrupted", "pending"} and len([f for f in (out / "runs").glob("*")]) <= 2


def test_a_run_that_blows_up_is_recorded_and_the_others_go_on(tmp_path):
    text = SWEEP.replace(
        """"geometry.channel.discharge" = [0.005, 0.01, 0.02]
"blocks[0].static_friction" = [0.3, 0.6]""",
        """"fluid.kinematic_viscosity" = [1e-6, 0.5]""",
    )  # ν Δt / l0² = 4 at 0.5 m²/s
    path, out = _sweep_file(tmp_path, text), tmp_path / "out"
    r = _emps("sweep", str(path), "--out", str(out), "--quiet")
    assert r.returncode == 3 and "Traceback" not in r.stderr
    rows = _table(out)
    assert [r["status"] for r in rows] == ["finished", "failed"]
    assert "blow-up at step" in rows[1]["reason"] and rows[1]["dx_1s"] == ""
    assert "run 1 (fluid.kinematic_viscosity = 0.5): failed: blow-up" in r.stderr
    summary = out / "runs" / rows[0]["id"] / "summary.json"
    before = summary.stat().st_mtime_ns
    r = _emps("sweep", str(path), "--out", str(out))
    assert "1 finished before (kept), 1 to run" in r.stdout  # the failed run is run again
    assert summary.stat().st_mtime_ns == before


BAD = {
    "unknown parameter": (
        '"blocks[0].static_friction" = [0.3, 0.6]',
        '"blocks[0].static_fricton" = [0.3, 0.6]',
        "vary.blocks[0].static_fricton",
        "'static_fricton' is not a key of the base case",
    ),
    "block index past the blocks": (
        '"blocks[0].static_friction"',
        '"blocks[3].static_friction"',
        "vary.blocks[3].static_friction",
        "1 entries",
    ),
    "not a key": ('"blocks[0].static_friction"', '"blocks..x"', "vary.blocks..x", "is not a case-file key"),
    "unknown quantity": ('"peak_speed"', '"top_speed"', "sweep.collect[3]", "peak_speed"),
    "empty range": ("[0.3, 0.6]", "{ first = 0.6, last = 0.3, step = 0.1 }", "vary.blocks[0].static_friction", "gives no value"),
    "negative step": ("[0.3, 0.6]", "{ first = 0.3, last = 0.6, step = -0.1 }", "vary.blocks[0].static_friction.step", "greater than 0"),
    "an invalid run": ("[0.3, 0.6]", "[0.1, 0.6]", "run 0", "must not exceed static_friction (0.1)"),
    "fixed and varied": (
        '"case.end_time" = 1.6',
        '"case.end_time" = 1.6\n"blocks[0].static_friction" = 0.5',
        "fixed.blocks[0].static_friction",
        "either fixed or varied",
    ),
    "both vary and runs": ("[vary]", '[[runs]]\n"case.end_time" = 1.0\n\n[vary]', "vary", "one of the two"),
    "missing base": ("channel_block.toml", "no_such_case.toml", "sweep.base", "does not exist"),
    "heat map of a fixed parameter": (
        "dx_at = [0.5, 1.0]",
        'dx_at = [0.5, 1.0]\n\n[plots]\nheatmap = ["case.end_time", "blocks[0].static_friction"]',
        "plots.heatmap",
        "two different varied parameters",
    ),
    "not TOML": ("[vary]", "[vary", "", "is not valid TOML"),
}


@pytest.mark.parametrize("name", list(BAD))
def test_a_wrong_sweep_file_is_refused_with_its_key_and_exit_code_2(tmp_path, name):
    old, new, key, allowed = BAD[name]
    assert old in SWEEP
    path = _sweep_file(tmp_path, SWEEP.replace(old, new, 1))
    r = _emps("sweep", str(path), "--out", str(tmp_path / "out"))
    assert r.returncode == 2, r.stderr
    line = r.stderr.strip()
    assert line.startswith(f"emps: error in sweep file {path}") and "Traceback" not in r.stderr
    assert (f"key '{key}'" in line) if key else True, line
    assert allowed in line, line
    assert not (tmp_path / "out").exists()

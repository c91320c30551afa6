"""Checkpoints and resume: a run killed with SIGKILL, stopped by SIGTERM or by a full
disk, and resumed with `emps resume`, ends bit for bit as the same run uninterrupted."""

from __future__ import annotations

import json
import os
import resource
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

import emps
from conftest import VALIDATION

EMPS = [sys.executable, "-m", "emps.cli"]


def _case(tmp_path: Path, l0: float = 0.005, series: float = 0.005, end: float = 0.4) -> Path:
    """The validation dam break, shortened, with a checkpoint every 0.05 s."""
    text = (VALIDATION / "dambreak" / "case.toml").read_text()
    text = text.replace("end_time = 1.0", f"end_time = {end}").replace("series_interval = 0.005", f"series_interval = {series}")
    if l0 != 0.005:
        text = text.replace("particle_spacing = 0.005", f"particle_spacing = {l0}").replace(
            "influence_radius = 0.0105", f"influence_radius = {2.1 * l0}"
        )
        text = text.replace("time_step = 5.0e-5", f"time_step = {5.0e-5 * l0 / 0.005}")
    text = text.replace("frame_interval = 0.05", "frame_interval = 0.05\ncheckpoint_interval = 0.05")
    path = tmp_path / f"case_{l0}_{series}.toml"
    path.write_text(text)
    return path


def _run(*args: str, **kw) -> subprocess.CompletedProcess:
    return subprocess.run([*EMPS, *args], capture_output=True, text=True, timeout=900, **kw)


def _start(*args: str, **kw) -> subprocess.Popen:
    return subprocess.Popen([*EMPS, *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kw)


def _wait_for_step(out: Path, step: int, proc: subprocess.Popen, timeout: float = 300) -> None:
    """Waits until the run in `out` reports a step past `step` (and has a checkpoint)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        assert proc.poll() is None, f"the run ended before step {step}: {proc.stderr.read()}"
        try:
            status = json.loads((out / "status.json").read_text())
        except (OSError, ValueError):
            status = {}
        if status.get("step", 0) > step and list((out / "checkpoints").glob("*.ckpt")):
            return
        time.sleep(0.05)
    raise AssertionError(f"no step past {step} within {timeout} s")


def _kill_after(case: Path, out: Path, step: int) -> None:
    """Runs `case` into `out` and kills it with SIGKILL once it is past `step` (with a checkpoint)."""
    proc = _start("run", str(case), "--out", str(out), "--quiet")
    _wait_for_step(out, step, proc)
    proc.send_signal(signal.SIGKILL)
    proc.wait()


def _outputs(out: Path) -> dict[str, bytes]:
    """Every output that must come out the same: time series (the blocks' too), depth profile,
    frame index, frames."""
    files = [
        out / "timeseries.csv",
        out / "frames.pvd",
        *sorted(out.glob("block*.csv")),
        *sorted(out.glob("depth_profile.csv")),
        *sorted((out / "frames").glob("*.vtu")),
    ]
    return {str(p.relative_to(out)): p.read_bytes() for p in files}


def _channel_case(tmp_path: Path) -> Path:
    """The short channel for 1.5 s, ending in an end sill, with a block released at 0.5 s: inflow,
    outflow over the sill, a sliding body, the discharge measurements and the depth profile, all
    carried across a checkpoint."""
    text = (VALIDATION / "short_channel" / "case.toml").read_text()
    text = (
        text.replace("end_time = 4.0", "end_time = 1.5")
        .replace("frame_interval = 0.25", "frame_interval = 0.25\ncheckpoint_interval = 0.25")
        .replace("sink_depth = 0.1", 'sink_depth = 0.1\noutlet = "sill"\nsill_height = 0.01\nsill_length = 0.05')
    )
    assert 'outlet = "sill"' in text
    text += (
        "\n[[blocks]]\nlength = 0.04\nheight = 0.03\ncentroid = [0.3, 0.015]\nstatic_friction = 0.2\n"
        "kinetic_friction = 0.1\nrelease_time = 0.5\n"
    )
    path = tmp_path / "channel.toml"
    path.write_text(text)
    return path


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("reference")
    case = _case(tmp)
    out = tmp / "out"
    r = _run("run", str(case), "--out", str(out), "--quiet")
    assert r.returncode == 0, r.stderr
    return case, _outputs(out)


def test_a_run_killed_with_sigkill_and_resumed_ends_bit_for_bit_as_uninterrupted(reference, tmp_path):
    case, expected = reference
    out = tmp_path / "out"
    _kill_after(case, out, 2500)  # past the checkpoint of step 2000 (0.1 s)
    status = json.loads((out / "status.json").read_text())
    assert status["status"] == "running" and not (out / "summary.json").exists()  # it looks unfinished
    from emps.run import run_status

    assert run_status(out)["status"] == "killed"  # its process is gone
    assert len(list((out / "checkpoints").glob("*.ckpt"))) <= 2  # the last two kept
    r = _run("resume", str(out), "--quiet")
    assert r.returncode == 0, r.stderr
    assert json.loads((out / "status.json").read_text())["status"] == "finished"
    got = _outputs(out)
    assert got.keys() == expected.keys()
    assert [k for k in got if got[k] != expected[k]] == []


def test_a_channel_with_a_block_killed_and_resumed_ends_bit_for_bit_as_uninterrupted(tmp_path):
    case = _channel_case(tmp_path)
    ref = tmp_path / "ref"
    r = _run("run", str(case), "--out", str(ref), "--quiet")
    assert r.returncode == 0, r.stderr
    out = tmp_path / "out"
    _kill_after(case, out, 4000)  # past the release (step 2500) and a checkpoint after it
    r = _run("resume", str(out), "--quiet")
    assert r.returncode == 0, r.stderr
    got, expected = _outputs(out), _outputs(ref)
    assert "block0.csv" in got and "depth_profile.csv" in got
    assert got.keys() == expected.keys() and [k for k in got if got[k] != expected[k]] == []
    assert (
        json.loads((out / "summary.json").read_text())["bodies_at_end"] == json.loads((ref / "summary.json").read_text())["bodies_at_end"]
    )


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT])
def test_a_signal_writes_a_checkpoint_and_a_frame_and_resume_goes_on(reference, tmp_path, sig):
    case, expected = reference
    out = tmp_path / "out"
    proc = _start("run", str(case), "--out", str(out), "--quiet")
    _wait_for_step(out, 3000, proc)
    t0 = time.monotonic()
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=60)
    assert time.monotonic() - t0 < 10, "it should stop promptly"
    assert proc.returncode == 128 + sig
    assert "Traceback" not in err and f"emps resume {out}" in err
    status = json.loads((out / "status.json").read_text())
    assert status["status"] == "interrupted"
    step = status["step"]
    assert (out / "checkpoints" / f"step_{step:012d}.ckpt").exists()
    assert (out / "frames" / f"interrupted_{step:012d}.vtu").exists()
    r = _run("resume", str(out), "--quiet")
    assert r.returncode == 0, r.stderr
    got = _outputs(out)
    assert got.keys() == expected.keys() and all(got[k] == expected[k] for k in got)


def _no_big_files():
    # 120 kB a file, and a full disk reported as an error (EFBIG) rather than a signal.
    resource.setrlimit(resource.RLIMIT_FSIZE, (120_000, 120_000))
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)


def test_a_full_disk_stops_the_run_with_a_clear_message_and_its_checkpoint_intact(tmp_path):
    # A coarse dam break (10 mm particles: checkpoints of about 60 kB) whose time series, a row
    # every two steps, outgrows the 120 kB limit a third of the way through.
    case = _case(tmp_path, l0=0.01, series=2.0e-4, end=0.3)
    ref = tmp_path / "ref"
    assert _run("run", str(case), "--out", str(ref), "--quiet").returncode == 0
    out = tmp_path / "out"
    r = _run("run", str(case), "--out", str(out), "--quiet", preexec_fn=_no_big_files)
    assert r.returncode == 3, r.stderr
    assert "Traceback" not in r.stderr
    assert "no space left" in r.stderr and "checkpoint is intact" in r.stderr and f"emps resume {out}" in r.stderr
    assert json.loads((out / "status.json").read_text())["status"] == "failed"
    assert not (out / "summary.json").exists()
    assert not list((out / "checkpoints").glob("*.tmp"))
    # With the space back, the run goes on from its checkpoint to the same end.
    r = _run("resume", str(out), "--quiet")
    assert r.returncode == 0, r.stderr
    assert _outputs(out) == _outputs(ref)


def test_resume_refuses_a_folder_without_a_run_or_without_a_checkpoint(tmp_path):
    r = _run("resume", str(tmp_path))
    assert r.returncode == 2 and "not a run folder" in r.stderr and "Traceback" not in r.stderr
    case = emps.load_case(_case(tmp_path))
    (tmp_path / "case.json").write_text(json.dumps({"source": case.source, "parameters": case.model_dump(mode="json", exclude_none=True)}))
    r = _run("resume", str(tmp_path))
    assert r.returncode == 2 and "has no checkpoint" in r.stderr and "Traceback" not in r.stderr


def test_resume_refuses_a_checkpoint_of_another_case(reference, tmp_path):
    case, _ = reference
    out = tmp_path / "out"
    _kill_after(case, out, 1000)
    saved = json.loads((out / "case.json").read_text())
    saved["parameters"]["fluid"]["kinematic_viscosity"] = 2.0e-6
    (out / "case.json").write_text(json.dumps(saved))
    r = _run("resume", str(out))
    assert r.returncode == 2 and "another case" in r.stderr and "Traceback" not in r.stderr
    assert os.path.exists(out / "checkpoints")


def test_resume_refuses_a_checkpoint_of_another_build(reference, tmp_path):
    case, _ = reference
    out = tmp_path / "out"
    _kill_after(case, out, 1000)
    import pickle

    for path in (out / "checkpoints").glob("*.ckpt"):
        data = pickle.loads(path.read_bytes())
        data["build"] = "0000000"
        path.write_bytes(pickle.dumps(data))
    r = _run("resume", str(out))
    assert r.returncode == 2 and "another build" in r.stderr and "Traceback" not in r.stderr

"""What a study or a sweep reads off a finished run: a block's displacement, when it first
moved, how often it stopped again, its peak speed, and the outflow discharge. Every function
takes the run's outputs (`block<k>.csv`, `timeseries.csv`), never the simulation."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .case import Case
from .output import read_series

MIN_STOP = 0.1  # s: a block stuck for at least this long has stopped (shorter sticks are noise)
SETTLE = 1.0  # s after the water first reaches the overfall before the spin-up outflow is averaged
MOVING = ("sliding", "free")

# The quantities a sweep can collect, by the name its file gives: what each means.
QUANTITIES = {
    "dx": "streamwise displacement ΔX of the block at the times `dx_at` after its release, m",
    "first_motion": "time after the release at which the block first slides or lifts off, s",
    "stick_slip_cycles": f"times the block came to rest (stuck for {MIN_STOP} s or more) after it first moved",
    "peak_speed": "largest speed of the block after its release, m/s",
    "outflow": "mean discharge over the overfall after the release, m²/s",
    "left_at": "time after the release at which the block passed the end of the channel's bed (or was removed), s",
    "blocks_moved": "how many blocks travelled more than a particle spacing",
    "first_to_move": "the index of the block that moved first (its block<k>.csv)",
}


def release_time(case: Case, block: int = 0) -> float:
    return case.all_blocks[block].release_time if case.all_blocks else 0.0


def count_stops(t: np.ndarray, state: np.ndarray) -> int:
    """Times the block came to rest after it first moved: runs of `stuck` rows lasting at least
    MIN_STOP seconds, after the first `sliding` or `free` row."""
    moving = np.isin(state, MOVING)
    if not moving.any():
        return 0
    stuck = state == "stuck"
    stops, start = 0, None
    for k in range(int(np.argmax(moving)), len(state)):
        if stuck[k] and start is None:
            start = t[k]
        elif not stuck[k] and start is not None:
            stops += t[k] - start >= MIN_STOP
            start = None
    if start is not None:
        stops += t[-1] - start >= MIN_STOP
    return int(stops)


def spin_up_and_run_outflow(series: dict[str, np.ndarray], t0: float) -> tuple[float, float]:
    """Mean outflow discharge (m²/s) at the bed end over the established spin-up (from SETTLE
    seconds after the water first reached the overfall to the release at t0) and over the run
    after the release (NaN where a window is empty)."""
    t, q = series["t"], series["discharge_out"]
    arrived = np.nonzero(np.nan_to_num(q) > 0)[0]
    start = t[arrived[0]] + SETTLE if len(arrived) else np.inf
    spin = (t > start) & (t <= t0)
    run = t > t0
    mean = lambda m: float(np.nanmean(q[m])) if m.any() else float("nan")  # noqa: E731
    return mean(spin), mean(run)


def block_after_release(case: Case, out: Path, block: int = 0) -> dict[str, np.ndarray]:
    """The block's time series from its release on, with `t` counted from the release."""
    b = read_series(out / f"block{block}.csv")
    t0 = release_time(case, block)
    free = b["t"] >= t0
    return {**{k: v[free] for k, v in b.items()}, "t": b["t"][free] - t0}


def left_bed_at(case: Case, b: dict[str, np.ndarray]) -> float:
    """When the block of `b` (its series from the release, `block_after_release`) first stood
    past the end of the channel's bed, or was removed: s after its release, NaN if never."""
    channel = case.geometry.channel
    if channel is None:
        return math.nan
    theta = math.atan(channel.slope)
    s = b["x"] * math.cos(theta) - b["y"] * math.sin(theta)
    past = np.nonzero((s > channel.length) | (b["state"] == "gone"))[0]
    return float(b["t"][past[0]]) if len(past) else math.nan


def dx_column(seconds: float) -> str:
    """The table column of ΔX at `seconds` after the release: `dx_20s`, `dx_2.5s`."""
    return f"dx_{seconds:g}s"


def collect(case: Case, out: Path, names: list[str], dx_at: list[float], block: int = 0) -> dict[str, float | int]:
    """The named quantities of the finished run in `out`, as table columns (ΔX past the end
    of the run, and a first motion that never came, are NaN)."""
    row: dict[str, float | int] = {}
    b = block_after_release(case, out, block) if set(names) & {"dx", "first_motion", "stick_slip_cycles", "peak_speed", "left_at"} else None
    report = block_report(case, out) if set(names) & {"blocks_moved", "first_to_move"} else None
    for name in names:
        if name == "dx":
            for s in dx_at:
                row[dx_column(s)] = float(np.interp(s, b["t"], b["dx"])) if len(b["t"]) and s <= b["t"][-1] + 1e-9 else math.nan
        elif name == "first_motion":
            moved = np.nonzero(np.isin(b["state"], MOVING))[0]
            row["first_motion_s"] = float(b["t"][moved[0]]) if len(moved) else math.nan
        elif name == "stick_slip_cycles":
            row["stick_slip_cycles"] = count_stops(b["t"], b["state"])
        elif name == "peak_speed":
            row["peak_speed_m_s"] = float(np.hypot(b["vx"], b["vy"]).max()) if len(b["t"]) else math.nan
        elif name == "left_at":
            row["left_at_s"] = left_bed_at(case, b)
        elif name == "outflow":
            row["q_out_m2_s"] = spin_up_and_run_outflow(read_series(out / "timeseries.csv"), release_time(case, block))[1]
        elif name == "blocks_moved":
            row["blocks_moved"] = sum(abs(r["travel_m"]) > case.numerics.particle_spacing for r in report)
        elif name == "first_to_move":
            moved = [r for r in report if not math.isnan(r["first_motion_s"])]
            row["first_to_move"] = min(moved, key=lambda r: (r["first_motion_s"] + r["release_s"], r["block"]))["block"] if moved else -1
    return row


def block_report(case: Case, out: Path) -> list[dict]:
    """Per block of a finished run: when it first moved (s after its release; NaN if never), how
    far it travelled along the bed by the end (m), its peak speed (m/s) and its last state."""
    rows = []
    for k, block in enumerate(case.all_blocks):
        b = block_after_release(case, out, k)
        moved = np.nonzero(np.isin(b["state"], MOVING))[0]
        rows.append(
            {
                "block": k,
                "release_s": block.release_time,
                "first_motion_s": float(b["t"][moved[0]]) if len(moved) else math.nan,
                "travel_m": float(b["dx"][-1]) if len(b["t"]) else 0.0,
                "peak_speed_m_s": float(np.hypot(b["vx"], b["vy"]).max()) if len(b["t"]) else 0.0,
                "state": str(b["state"][-1]) if len(b["t"]) else "held",
            }
        )
    return rows


def columns(names: list[str], dx_at: list[float]) -> list[str]:
    """The table columns `collect` fills, in order."""
    out: list[str] = []
    for name in names:
        out += (
            [dx_column(s) for s in dx_at]
            if name == "dx"
            else [
                {
                    "first_motion": "first_motion_s",
                    "stick_slip_cycles": "stick_slip_cycles",
                    "peak_speed": "peak_speed_m_s",
                    "outflow": "q_out_m2_s",
                    "left_at": "left_at_s",
                    "blocks_moved": "blocks_moved",
                    "first_to_move": "first_to_move",
                }[name]
            ]
        )
    return out

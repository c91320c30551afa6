"""The drop-structure example end to end (`emps study` of a folder with a sweep.toml): the drop,
the apron of five blocks with the DEM contacts, two discharges; per run the blocks' table, the
final state and the animation; no block through the bed or through another. And the drop with a
tailwater: the sill's tailwater holds the jump on the apron."""

from __future__ import annotations

import csv
import subprocess
import sys

import numpy as np

import emps
from conftest import CASES
from emps.output import read_series

SWEEP = f"""
[sweep]
name = "drop_short"
base = "{CASES / "drop" / "drop.toml"}"
collect = ["blocks_moved", "first_to_move", "outflow"]

[fixed]
"case.end_time" = 2.5
"block_rows[0].release_time" = 1.5
"output.frame_interval" = 0.25

[vary]
"geometry.channel.discharge" = [0.02, 0.06]
"""


def test_the_drop_study_runs_end_to_end(tmp_path, results):
    folder = tmp_path / "drop"
    folder.mkdir()
    (folder / "sweep.toml").write_text(SWEEP)
    out = results / "drop_short"
    r = subprocess.run(
        [sys.executable, "-m", "emps.cli", "study", str(folder), "--out", str(out)], capture_output=True, text=True, timeout=600
    )
    assert r.returncode == 0, r.stderr
    with open(out / "sweep.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert [row["status"] for row in rows] == ["finished", "finished"]
    for row in rows:
        run = out / "runs" / row["id"]
        with open(run / "blocks.csv", newline="") as f:
            blocks = list(csv.DictReader(f))
        assert [int(b["block"]) for b in blocks] == [0, 1, 2, 3, 4]
        assert (run / "final_state.png").stat().st_size > 20_000
        gif = (run / "washout.gif").read_bytes()
        assert gif[:6] == b"GIF89a" and gif.count(b"\x21\xf9\x04") >= 10  # one graphic-control block a frame: 11 frames
        # The outflow over the end is the inflow's within 25 % after a 1.5 s spin-up (the pool on
        # the apron is still filling and draining).
        assert abs(float(row["q_out_m2_s"]) / float(row["geometry.channel.discharge"]) - 1) < 0.25, row
        for k in range(5):
            s = read_series(run / f"block{k}.csv")
            there = s["state"] != "gone"
            on_apron = there & (s["x"] < 0.7)
            # Resting on the apron (y = -0.1 m) or above it: no block sinks through the bed.
            assert np.all(s["y"][on_apron] - 0.01 > -0.1 - 0.0025), (row["id"], k, s["y"][on_apron].min())
            assert set(s["state"][s["t"] < 1.5]) == {"held"}
        xs = [read_series(run / f"block{k}.csv")["x"] for k in range(5)]
        for a, b in zip(xs, xs[1:]):
            there = np.isfinite(a) & np.isfinite(b)
            assert np.all(b[there] - a[there] > 0.04 - 0.005)  # in order, never through each other


def test_a_tailwater_above_the_sequent_depth_holds_the_jump_on_the_apron():
    """`cases/drop/tailwater.toml` (the sill 0.07 m over the degraded bed, q = 0.02 m²/s over a
    0.1 m drop) over its 2 s spin-up: the tailwater the sill holds stands on the apron at least
    at the sequent depth of the jet that falls from the crest, so that the jump stays on the apron
    (at the jet's foot, drowned when the tailwater is higher) and cannot be swept off it as a
    supercritical sheet. The sequent depth from Rand's relations for a vertical drop (Rand 1955,
    Flow geometry at straight drop spillways, Proc. ASCE 81(791)): 1.66 Δz D^0.27, D = q² / (g
    Δz³), 70 mm here; the tailwater in the mean surface over the apron's last 0.1 m and the spin-up's
    last 0.5 s (86 mm at the commit that added this test; 69 mm with the sill at 0.05 m, where the
    jump runs off the apron, cases/drop/README.md)."""
    case = emps.load_case(CASES / "drop" / "tailwater.toml")
    data = case.model_dump(mode="json", exclude_none=True)
    data["case"]["end_time"] = 2.0
    case = emps.parse_case(data, case.source)
    c, l0, g = case.geometry.channel, case.numerics.particle_spacing, 9.81
    foot, end, apron = c.profile[1][0], c.profile[3][0], c.profile[2][1]
    drop = c.profile[0][1] - apron
    d = c.discharge**2 / (g * drop**3)
    sequent = 1.66 * drop * d**0.27
    sim = emps.Simulation(case)
    columns = np.arange(foot, end, l0)
    tops = []
    for t in np.arange(1.5, 2.0 + 1e-9, 0.05):
        sim.run_until(t)
        xy = sim.positions[sim.kinds == emps.FLUID]
        k = np.floor((xy[:, 0] - foot) / l0).astype(int)
        inside = (k >= 0) & (k < len(columns))
        top = np.full(len(columns), -np.inf)
        np.maximum.at(top, k[inside], xy[inside, 1])
        tops.append(top + 0.5 * l0)
    depth = np.mean(tops, axis=0) - apron
    last = columns + 0.5 * l0 > end - 0.1
    assert depth[last].mean() >= sequent, (
        f"tailwater {depth[last].mean() * 1e3:.1f} mm over the apron's end, sequent depth {sequent * 1e3:.1f} mm"
    )

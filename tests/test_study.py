"""The paper's study end to end, in its --quick version: four cases in parallel processes, the
held-then-released block, Fig. 1, Fig. 2 and the table."""

from __future__ import annotations

import csv
import json
import shutil

import numpy as np
import pytest

import emps
from conftest import CASES
from emps.output import read_series
from emps.study import COLUMNS, quick_version, run_study


@pytest.fixture(scope="session")
def quick_study(once) -> tuple:
    """The quick study, run once for the tests that read it, and its rows."""
    out = once("paper_quick", lambda folder: run_study(CASES / "paper", folder, quick=True, progress=False))
    return out, json.loads((out / "study.json").read_text())["rows"]


def test_quick_study_writes_the_figures_and_the_table(quick_study):
    out, rows = quick_study
    names = [f"case{k}" for k in range(1, 5)]
    assert [r["case"] for r in rows] == names
    for n in names:
        assert (out / f"fig1_{n}.png").stat().st_size > 20_000
        assert (out / n / "summary.json").exists() and (out / n / "frames.pvd").exists()
    assert (out / "fig2_displacement.png").stat().st_size > 20_000
    with open(out / "study.csv", newline="") as f:
        table = list(csv.DictReader(f))
    assert list(table[0]) == COLUMNS and [r["case"] for r in table] == names
    assert (out / "study.md").read_text().count("\n") == 6

    for n, row in zip(names, rows):
        case = quick_version(emps.load_case(CASES / "paper" / f"{n}.toml"))
        b = read_series(out / n / "block0.csv")
        release = case.blocks[0].release_time
        # Held for the spin-up: not a particle's width of motion, and its force recorded.
        held = b["t"] < release - 1e-9
        assert set(b["state"][held]) == {"held"}
        assert np.ptp(b["x"][held]) == 0 and np.ptp(b["y"][held]) == 0
        assert np.abs(b["fx"][held][-10:]).max() > 0
        assert "held" not in set(b["state"][~held][1:])
        # Particles in minus out is the change in the count, exactly (the quick run is too short
        # for the outflow to settle at q_in: that is checked on the short channel and the study).
        s = read_series(out / n / "timeseries.csv")
        np.testing.assert_array_equal(s["particles"], s["particles"][0] + s["created"] - s["removed"])
        assert row["peak_speed"] < 2.0, row
    # The paper's orderings, which the quick run already shows: more discharge moves the block
    # further (CASE3 > CASE1, CASE4 > CASE2), and so does less friction (CASE2 > CASE1,
    # CASE4 > CASE3).
    dx = {r["case"]: r["dx_20s"] for r in rows}
    assert dx["case3"] > dx["case1"] and dx["case4"] > dx["case2"], dx
    assert dx["case2"] > dx["case1"] and dx["case4"] > dx["case3"], dx


def test_cases_that_share_a_spin_up_run_it_once_and_end_as_their_own_runs(quick_study, tmp_path):
    # CASE2 and CASE4 differ from CASE1 and CASE3 in the block's friction only: the study runs
    # each spin-up once and starts the other case from its state at the release. Each forked
    # case ends with the outputs of its own run from the start, byte for byte.
    from emps.run import run_case
    from emps.study import shared_spin_ups

    cases = [quick_version(emps.load_case(CASES / "paper" / f"case{k}.toml")) for k in range(1, 5)]
    assert shared_spin_ups(cases) == [[0, 1], [2, 3]]
    out = quick_study[0]
    own = tmp_path / "case4"
    run_case(cases[3], own, progress=False)
    written = sorted(str(f.relative_to(own)) for f in own.rglob("*") if f.is_file() and "checkpoints" not in f.parts)
    assert {"timeseries.csv", "block0.csv", "depth_profile.csv", "frames.pvd"} <= set(written)
    for name in written:
        if name not in ("summary.json", "status.json", "case.json"):
            assert (out / "case4" / name).read_bytes() == (own / name).read_bytes(), name
    forked = json.loads((out / "case4" / "summary.json").read_text())
    assert forked["bodies_at_end"] == json.loads((own / "summary.json").read_text())["bodies_at_end"]
    assert forked["parameters"]["blocks"][0]["static_friction"] == 0.4


def test_a_study_run_again_keeps_finished_cases_and_goes_on_with_stopped_ones(quick_study, tmp_path):
    out = tmp_path / "paper_quick"
    shutil.copytree(quick_study[0], out)
    before = {n: (out / n / "timeseries.csv").read_bytes() for n in ("case2", "case3")}
    kept = (out / "case1" / "summary.json").read_bytes()
    # case2 looks stopped (no summary, a checkpoint to go on from), case3 has lost its case.json
    # (so nothing of it can be trusted); case1 and case4 finished.
    (out / "case2" / "summary.json").unlink()
    (out / "case2" / "status.json").write_text('{"status": "running"}')
    (out / "case3" / "case.json").unlink()
    from emps.study import prior_state

    cases = {n: quick_version(emps.load_case(CASES / "paper" / f"{n}.toml")) for n in ("case1", "case2", "case3")}
    assert [prior_state(cases[n], out / n) for n in cases] == ["finished", "resumable", "new"]
    rows = run_study(CASES / "paper", out, quick=True, progress=False)
    assert (out / "case1" / "summary.json").read_bytes() == kept  # not run again
    for n in ("case2", "case3"):
        assert json.loads((out / n / "status.json").read_text())["status"] == "finished"
        assert (out / n / "timeseries.csv").read_bytes() == before[n]  # the same, bit for bit
    assert [r["case"] for r in rows] == ["case1", "case2", "case3", "case4"]


def test_a_refined_study_case_keeps_its_courant_numbers_and_geometry():
    """`emps study --refine 2`: the paper's case at l0 / 2 with re, the collision distance and
    Δt halved (c Δt / l0 kept), the geometry and the blocks as written (whole numbers of the
    finer spacing)."""
    from emps.study import study_case

    case, fine = emps.load_case(CASES / "paper" / "case1.toml"), study_case(CASES / "paper" / "case1.toml", refine=2)
    n, m = case.numerics, fine.numerics
    assert (m.particle_spacing, m.re, m.collision, m.time_step) == (n.particle_spacing / 2, n.re / 2, n.collision / 2, n.time_step / 2)
    assert fine.acoustic_courant == case.acoustic_courant
    assert fine.geometry == case.geometry and fine.blocks == case.blocks and fine.case.end_time == case.case.end_time
    for side in (fine.blocks[0].length, fine.blocks[0].height):
        assert abs(side / m.particle_spacing - round(side / m.particle_spacing)) < 1e-9

"""Ensembles: a sweep's `[ensemble]` and `emps study --ensemble` on short cases. The members
differ, a member is reproduced bit for bit from its seed, and the statistics written are those of
the members (checked against Python's `statistics`, an implementation of their own); the
probabilities' intervals against Newcombe's published Wilson intervals; bad input refused."""

from __future__ import annotations

import csv
import math
import statistics
import subprocess
import sys
from pathlib import Path

import pytest

import emps
from emps.ensemble import member, wilson
from emps.run import run_case
from emps.sweepfile import load_sweep

CASES = Path(__file__).resolve().parents[1] / "cases"
EMPS = [sys.executable, "-m", "emps.cli"]

# The short channel with a block (1.6 s, released at 0.5 s; 8,000 steps, 2-3 s a run on one
# core) at two discharges, three members each.
SWEEP = f"""
[sweep]
name = "members"
base = "{CASES / "sweep" / "channel_block.toml"}"
collect = ["dx", "first_motion", "peak_speed", "left_at"]
dx_at = [1.0]

[fixed]
"case.end_time" = 1.6
"blocks[0].release_time" = 0.5

[vary]
"geometry.channel.discharge" = [0.005, 0.02]

[ensemble]
members = 3
seed = 11
"""


def _emps(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([*EMPS, *args], capture_output=True, text=True, timeout=600)


def _table(path: Path) -> list[dict]:
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


@pytest.fixture(scope="module")
def ensemble(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("ensemble")
    path, out = tmp / "sweep.toml", tmp / "out"
    path.write_text(SWEEP)
    r = _emps("sweep", str(path), "--out", str(out), "--quiet")
    assert r.returncode == 0, r.stderr
    return load_sweep(path), out


def test_the_members_differ(ensemble):
    sweep, out = ensemble
    rows = _table(out / "sweep.csv")
    assert [int(r["seed"]) for r in rows] == [11, 12, 13, 11, 12, 13] and [r["member"] for r in rows] == ["0", "1", "2"] * 2
    for q in ("0.005", "0.02"):
        members = [r for r in rows if r["geometry.channel.discharge"] == q]
        series = {(out / "runs" / r["id"] / "block0.csv").read_bytes() for r in members}
        assert len(series) == 3, f"q = {q}: the members' block histories are not all different"
        assert len({r["peak_speed_m_s"] for r in members}) == 3


def test_a_member_is_its_seeds_bit_for_bit(ensemble, tmp_path):
    sweep, out = ensemble
    run = sweep.runs[4]  # q = 0.02, member 1
    case = emps.parse_case(sweep.runs[3].case.model_dump(mode="json", exclude_none=True), run.case.source)
    again = member(case, 12)  # member 1 of seed 11 made from member 0's case: the seed alone decides
    assert again.model_dump() == run.case.model_dump()
    run_case(again, tmp_path / "again", progress=False)
    for name in ("block0.csv", "timeseries.csv"):
        assert (tmp_path / "again" / name).read_bytes() == (out / "runs" / run.run_id / name).read_bytes(), name


def test_the_statistics_are_the_members(ensemble):
    sweep, out = ensemble
    rows, summary = _table(out / "sweep.csv"), _table(out / "ensemble.csv")
    assert [s["geometry.channel.discharge"] for s in summary] == ["0.005", "0.02"]
    for s in summary:
        members = [r for r in rows if r["geometry.channel.discharge"] == s["geometry.channel.discharge"]]
        assert int(s["members"]) == 3
        for column in ("dx_1s", "peak_speed_m_s"):
            v = [float(r[column]) for r in members]
            deciles = statistics.quantiles(v, n=10, method="inclusive")
            expected = {"mean": statistics.fmean(v), "std": statistics.stdev(v), "q50": statistics.median(v)}
            expected |= {"q10": deciles[0], "q90": deciles[8]}
            for name, value in expected.items():
                assert float(s[f"{column}_{name}"]) == pytest.approx(value, rel=1e-12, abs=1e-15), f"{column}_{name}"
        moved = sum(r["first_motion_s"] not in ("", "nan") for r in members)
        assert float(s["p_moved"]) == pytest.approx(moved / 3)
        assert (float(s["p_moved_lo"]), float(s["p_moved_hi"])) == pytest.approx(wilson(moved, 3)[1:])
    assert (out / "ensemble_quantities.png").stat().st_size > 10_000


@pytest.mark.parametrize(
    ("k", "n", "low", "high"),
    [(81, 263, 0.2553, 0.3662), (15, 148, 0.0624, 0.1605), (0, 20, 0.0, 0.1611), (1, 29, 0.0061, 0.1718)],
)
def test_the_wilson_interval_is_newcombes(k, n, low, high):
    # Newcombe 1998 (Statistics in Medicine 17, 857–872), Table II, method 3 (the score interval
    # without continuity correction), 95 %: tabulated to four decimals.
    _, lo, hi = wilson(k, n, z=1.959963984540054)
    assert (round(lo, 4), round(hi, 4)) == (low, high)


def test_the_ensemble_study_of_a_quick_case(tmp_path):
    folder, out = tmp_path / "cases", tmp_path / "out"
    folder.mkdir()
    (folder / "case2.toml").write_text((CASES / "paper" / "case2.toml").read_text())
    r = _emps("study", str(folder), "--quick", "--ensemble", "2", "--seed", "5", "--out", str(out))
    assert r.returncode == 0, r.stderr
    members = _table(out / "sweep.csv")
    assert [int(m["seed"]) for m in members] == [5, 6] and {m["status"] for m in members} == {"finished"}
    (row,) = _table(out / "study.csv")
    dx = [float(m["dx_3s"]) for m in members]
    assert dx[0] != dx[1]
    assert float(row["dx_20s_mean"]) == pytest.approx(statistics.fmean(dx), rel=1e-12)
    assert float(row["dx_20s_q50"]) == pytest.approx(statistics.median(dx), rel=1e-12)
    assert float(row["stops_mean"]) == pytest.approx(statistics.fmean(float(m["stick_slip_cycles"]) for m in members))
    for fig in ("fig2_displacement.png", "fig2_members_dx.png", "fig1_case2.png"):
        assert (out / fig).stat().st_size > 10_000, fig
    assert "2 members a case (seeds 5 to 6" in (out / "study.md").read_text()
    again = _emps("study", str(folder), "--quick", "--ensemble", "2", "--seed", "5", "--out", str(out))
    assert again.returncode == 0 and "2 finished before (kept)" in again.stdout
    # cases/paper/convergence.py reads a study's members back: its row is theirs.
    conv = subprocess.run(
        [sys.executable, str(CASES / "paper" / "convergence.py"), str(out), "--out", str(tmp_path)], capture_output=True, text=True
    )
    assert conv.returncode == 0, conv.stderr
    (line,) = [r for r in conv.stdout.splitlines() if r.startswith("| CASE2 |")]
    cells = [c.strip() for c in line.strip("|").split("|")]
    assert cells[4:6] == ["2", f"{statistics.median(dx):.3f} ({min(dx):.3f}–{max(dx):.3f}) m"]
    assert (tmp_path / "convergence.png").stat().st_size > 10_000


@pytest.mark.parametrize(
    ("text", "where"),
    [
        ("[ensemble]\nmembers = 1\n", "ensemble.members"),
        ("[ensemble]\nmembers = 4\namplitude = 0.5\n", "ensemble.amplitude"),
        ('[ensemble]\nmembers = "4"\n', "ensemble.members"),
        ("[ensemble]\nmembers = 4\nseeds = 2\n", "ensemble.seeds"),
    ],
)
def test_a_wrong_ensemble_is_refused_with_its_key(tmp_path, text, where):
    path = tmp_path / "sweep.toml"
    path.write_text(SWEEP.split("[ensemble]")[0] + text)
    r = _emps("sweep", str(path), "--out", str(tmp_path / "out"))
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert str(path) in r.stderr and where in r.stderr, r.stderr


def test_a_wrong_perturbation_is_refused_with_its_key(tmp_path):
    path = tmp_path / "case.toml"
    path.write_text((CASES / "sweep" / "channel_block.toml").read_text() + "\n[perturbation]\nseed = 3\namplitude = 0.5\n")
    r = _emps("run", str(path))
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert "perturbation.amplitude" in r.stderr and "0.5" in r.stderr, r.stderr


@pytest.mark.parametrize("flag", [["--seed", "3"], ["--amplitude", "0.01"], ["--scheduler", "tcp://127.0.0.1:1"]])
def test_an_ensemble_option_without_an_ensemble_is_refused(tmp_path, flag):
    r = _emps("study", str(CASES / "paper"), "--out", str(tmp_path / "out"), *flag)
    assert r.returncode == 2 and "give --ensemble N" in r.stderr and "Traceback" not in r.stderr


def test_the_critical_discharge_brackets_the_members_motion(tmp_path):
    # cases/sweep/critical_discharge.py on a sweep folder written by hand: at μ = 0.6 no member
    # slides at q = 0.01, one of two at 0.02 (going 3 mm, under l0 = 5 mm), both at 0.03
    # (beyond l0); at μ = 0.4 every member slides beyond l0 at every q.
    members = {
        (0.6, 0.01): [(math.nan, 0.0), (math.nan, 1e-5)],
        (0.6, 0.02): [(0.5, 0.003), (math.nan, 0.0)],
        (0.6, 0.03): [(0.1, 0.2), (0.2, 0.3)],
        (0.4, 0.01): [(0.1, 0.9), (0.1, 1.0)],
        (0.4, 0.02): [(0.1, 1.0), (0.1, 1.0)],
    }
    head = ["run", "id", "geometry.channel.discharge", "blocks[0].static_friction", "blocks[0].kinetic_friction"]
    rows = [head + ["first_motion_s", "dx_4s", "status"]]
    for (mu, q), ms in members.items():
        for first, dx in ms:
            run_id = f"r{len(rows)}"
            (tmp_path / "runs" / run_id).mkdir(parents=True)
            (tmp_path / "runs" / run_id / "case.json").write_text('{"parameters": {"numerics": {"particle_spacing": 0.005}}}')
            rows.append([str(len(rows) - 1), run_id, str(q), str(mu), {0.6: "0.5", 0.4: "0.3"}[mu], str(first), str(dx), "finished"])
    with open(tmp_path / "sweep.csv", "w", newline="") as f:
        csv.writer(f).writerows(rows)
    r = subprocess.run([sys.executable, str(CASES / "sweep" / "critical_discharge.py"), str(tmp_path)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "| 0.6, 0.5 | 0.01 | 0.03 | 0.02 | 0.03 |" in r.stdout
    assert "| 0.4, 0.3 | — | 0.01 | — | 0.01 |" in r.stdout
    assert "| 0.6, 0.5 | 0.02 | 2 | 1.50 (0.00–3.00) mm | 0.50 [" in r.stdout
    assert (tmp_path / "critical_discharge.png").stat().st_size > 10_000

"""How the smaller discharge of the paper cases was chosen: CASE1 (μ = 0.6, μ' = 0.5) run at
several q_in; the paper saw the block slide and stop repeatedly and move about 0.35 m in 20 s.
Writes `scan_discharge.md` (the table) beside this file and prints it. Usage:

    .venv/bin/python cases/paper/scan_discharge.py 0.005 0.01 0.015 0.02 [--out results/scan]
"""

from __future__ import annotations

import argparse
import tomllib
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import tomli_w

HERE = Path(__file__).resolve().parent


def run(args: tuple[float, Path]) -> dict:
    import os

    os.environ["RAYON_NUM_THREADS"] = "1"
    from emps.case import load_case
    from emps.run import run_case
    from emps.study import analyse

    q, out = args
    data = tomllib.loads((HERE / "case1.toml").read_text())
    data["case"]["name"] = f"case1_q{q:g}"
    data["geometry"]["channel"]["discharge"] = q
    data["output"]["frame_interval"] = 4.0
    out.mkdir(parents=True, exist_ok=True)
    source = out / "case.toml"
    source.write_text(tomli_w.dumps(data))
    case = load_case(source)
    summary = run_case(case, out, progress=False)
    return analyse(case, out, summary)


def finished_rows(out: Path) -> list[dict]:
    """The table rows of every finished run under `out` (q*/ folders), by discharge."""
    import json

    from emps.case import load_case
    from emps.study import analyse

    rows = []
    for folder in sorted(out.glob("q*/")):
        if (folder / "summary.json").exists():
            summary = json.loads((folder / "summary.json").read_text())
            rows.append(analyse(load_case(folder / "case.toml"), folder, summary))
    return sorted(rows, key=lambda r: r["q_in"])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("discharges", nargs="*", type=float, help="q_in values to run, m²/s (none: only tabulate)")
    parser.add_argument("--out", type=Path, default=Path("results/scan"))
    parser.add_argument("--workers", type=int, default=2)
    a = parser.parse_args()
    jobs = [(q, a.out / f"q{q:g}") for q in a.discharges]
    import multiprocessing

    with ProcessPoolExecutor(a.workers, mp_context=multiprocessing.get_context("spawn")) as pool:
        list(pool.map(run, jobs))
    rows = finished_rows(a.out)
    lines = ["| q_in (m²/s) | ΔX(20 s) (m) | stops | peak speed (m/s) | left at (s) | wall (s) |", "|---|---|---|---|---|---|"]
    for r in rows:
        left = "" if r["left_at"] is None else f"{r['left_at']:.1f}"
        lines.append(f"| {r['q_in']:g} | {r['dx_20s']:.3f} | {r['stops']} | {r['peak_speed']:.3f} | {left} | {r['wall_s']:.0f} |")
    table = "\n".join(lines) + "\n"
    (HERE / "scan_discharge.md").write_text("CASE1 (μ = 0.6, μ' = 0.5) at several discharges, full resolution and duration, "
                                             "Δt = 1e-4 s (`cases/paper/scan_discharge.py`).\n\n" + table)
    print(table)


if __name__ == "__main__":
    main()

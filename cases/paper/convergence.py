"""The paper's study at two particle spacings, case by case: the output folders of
`emps study cases/paper --ensemble 8` (l0 = 5 mm) and `emps study cases/paper --refine 2
--ensemble 2` (l0 = 2.5 mm). Writes `convergence.md` (each case's members at each spacing, and
whether the paper's orderings and CASE1's stick-slip hold at both) and `convergence.png` (ΔX
against time after release, both spacings on each case's panel) into --out (default
results/paper_convergence), and prints the table.
Usage:

    .venv/bin/python cases/paper/convergence.py results/paper_ensemble results/paper_fine \
        [--out results/paper_convergence]
"""

from __future__ import annotations

import argparse
import csv
import json
import math
from pathlib import Path

import numpy as np

from emps.ensemble import band
from emps.figures import pyplot, save_png
from emps.output import read_series

#: The paper's orderings (model.md section 6) as (what, larger case, smaller case, column): more
#: discharge or less friction carries the block farther, or off the bed sooner.
ORDERINGS = [
    ("more discharge, farther (μ = 0.6)", "case3", "case1", "dx"),
    ("less friction, farther (q = 0.005)", "case2", "case1", "dx"),
    ("more discharge, off the bed sooner (μ = 0.4)", "case4", "case2", "left"),
    ("less friction, off the bed sooner (q = 0.008)", "case4", "case3", "left"),
]


def members(folder: Path) -> dict[str, list[dict]]:
    """The finished members of a study's output folder by case (`case1`, ...), each with its
    ΔX at the study's horizon (20 s after the release, or a quick study's end), stops, peak
    speed, when it left the bed (NaN: not by the horizon), its curve and its l0."""
    out: dict[str, list[dict]] = {}
    with open(folder / "sweep.csv", newline="", encoding="utf-8") as f:
        reader = csv.DictReader(f)
        dx_col = next(c for c in reader.fieldnames or [] if c.startswith("dx_"))
        horizon = float(dx_col[3:-1])
        for row in reader:
            if row["status"] != "finished":
                continue
            run = folder / "runs" / row["id"]
            # The run's parameters as it wrote them (not validated again: a run of an earlier
            # version keeps the keys it had).
            case = json.loads((run / "case.json").read_text(encoding="utf-8"))["parameters"]
            block = case["blocks"][0]
            b = read_series(run / "block0.csv")
            free = b["t"] >= block["release_time"]
            left = float(row["left_at_s"])
            out.setdefault(row["case"].split("_l0")[0], []).append(
                {
                    "l0": case["numerics"]["particle_spacing"],
                    "q": case["geometry"]["channel"]["discharge"],
                    "mu": (block["static_friction"], block["kinetic_friction"]),
                    "horizon": horizon,
                    "dx": float(row[dx_col]),
                    "stops": int(row["stick_slip_cycles"]),
                    "peak": float(row["peak_speed_m_s"]),
                    "left": left if left <= horizon + 1e-9 else math.nan,
                    "curve": (b["t"][free] - block["release_time"], b["dx"][free]),
                }
            )
    return out


def regime(ms: list[dict]) -> str:
    """The members' regime: all off the bed (some after stops), all stick-slip on it, or mixed."""
    off = sum(math.isfinite(m["left"]) for m in ms)
    stick = sum(not math.isfinite(m["left"]) and m["stops"] > 0 for m in ms)
    stopped = sum(m["stops"] > 0 for m in ms)
    if off == len(ms):
        return "slides off the bed" + (f" ({stopped} of {len(ms)} after stops)" if stopped else "")
    if stick == len(ms):
        return "stick-slip, on the bed"
    return f"{off} off the bed, {stick} stick-slip of {len(ms)}"


def ordering(spacing: dict[str, list[dict]], big: str, small: str, column: str) -> str:
    """Whether `big` beats `small` in every pair of members (ΔX larger, or off the bed sooner)."""
    a = [m[column] for m in spacing.get(big, [])]
    b = [m[column] for m in spacing.get(small, [])]
    if not a or not b:
        return "not run"
    if column == "left":
        a = [v if math.isfinite(v) else math.inf for v in a]
        b = [v if math.isfinite(v) else math.inf for v in b]
        holds, pairs = max(a) < min(b), sum(x < y for x in a for y in b)
    else:
        holds, pairs = min(a) > max(b), sum(x > y for x in a for y in b)
    return "holds in every pair" if holds else f"holds in {pairs} of {len(a) * len(b)} pairs"


def _span(values: list[float], fmt: str) -> str:
    finite = [v for v in values if math.isfinite(v)]
    if not finite:
        return "—"
    lo, hi = min(finite), max(finite)
    return format(lo, fmt) if lo == hi else f"{lo:{fmt}}–{hi:{fmt}}"


def table(studies: list[dict[str, list[dict]]]) -> str:
    horizon = next(iter(studies[0].values()))[0]["horizon"]
    head = ["case", "q_in (m²/s)", "μ, μ'", "l0 (mm)", "members", f"ΔX({horizon:g} s): median (range)", "stops: median (range)"]
    head += ["peak speed (m/s)", "off the bed", "when (s)", "regime"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for name in sorted(set().union(*studies)):
        for spacing in studies:
            ms = spacing.get(name)
            if not ms:
                continue
            m0 = ms[0]
            cells = [
                name.upper(),
                f"{m0['q']:g}",
                f"{m0['mu'][0]:g}, {m0['mu'][1]:g}",
                f"{1e3 * m0['l0']:g}",
                str(len(ms)),
                f"{np.median([m['dx'] for m in ms]):.3f} ({_span([m['dx'] for m in ms], '.3f')}) m",
                f"{np.median([m['stops'] for m in ms]):g} ({_span([m['stops'] for m in ms], 'g')})",
                _span([m["peak"] for m in ms], ".3f"),
                f"{sum(math.isfinite(m['left']) for m in ms)} of {len(ms)}",
                _span([m["left"] for m in ms], ".2f"),
                regime(ms),
            ]
            lines.append("| " + " | ".join(cells) + " |")
    lines += ["", "| ordering | " + " | ".join(f"l0 = {1e3 * _l0(s):g} mm" for s in studies) + " |"]
    lines.append("|---|" + "---|" * len(studies))
    for what, big, small, column in ORDERINGS:
        lines.append(
            f"| {what}: {big.upper()} over {small.upper()} | " + " | ".join(ordering(s, big, small, column) for s in studies) + " |"
        )
    return "\n".join(lines) + "\n"


def _l0(spacing: dict[str, list[dict]]) -> float:
    return next(iter(spacing.values()))[0]["l0"]


def figure(studies: list[dict[str, list[dict]]], path: Path) -> Path:
    """A panel a case: at each spacing the members' ΔX(t) thin, their median thick and their
    10-90 % band shaded."""
    plt = pyplot()
    names = sorted(set().union(*studies))
    fig, axes = plt.subplots(2, 2, figsize=(9.6, 6.4), sharex=True)
    for ax, name in zip(axes.flat, names):
        for spacing, color in zip(studies, ("C0", "C3", "C2")):
            ms = spacing.get(name)
            if not ms:
                continue
            grid, (lo, mid, hi) = band([m["curve"] for m in ms], ms[0]["horizon"], 0.02)
            ax.plot(grid, mid, color=color, lw=1.8, label=f"l0 = {1e3 * ms[0]['l0']:g} mm, {len(ms)} members")
            ax.fill_between(grid, lo, hi, color=color, alpha=0.2, lw=0)
            for t, y in (m["curve"] for m in ms):
                ax.plot(t, y, color=color, lw=0.4, alpha=0.6)
        m0 = next(s[name][0] for s in studies if s.get(name))
        ax.set_title(f"{name.upper()}: q = {m0['q']:g} m²/s, μ = {m0['mu'][0]:g}, μ' = {m0['mu'][1]:g}", fontsize=9)
        ax.set_xlim(0, m0["horizon"])
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="lower right")
    for ax in axes[-1]:
        ax.set_xlabel("time after release (s)")
    for ax in axes[:, 0]:
        ax.set_ylabel("ΔX (m)")
    fig.suptitle("The paper's four cases at two particle spacings (median, 10-90 % band, members)", fontsize=10)
    return save_png(fig, path, dpi=130)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("folders", nargs="+", type=Path, help="emps study output folders, coarsest first")
    parser.add_argument("--out", type=Path, default=Path("results/paper_convergence"))
    args = parser.parse_args()
    studies = [members(f) for f in args.folders]
    text = table(studies)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "convergence.md").write_text(text, encoding="utf-8")
    figure(studies, args.out / "convergence.png")
    print(text, end="")


if __name__ == "__main__":
    main()

"""The design answer of a critical-discharge sweep (`critical_discharge.toml`,
`critical_discharge_options.toml`): for each friction pair, against the discharge, the share of
members whose block moved, with its 90 % Wilson interval, in two senses: it slid at all (its
first motion) and it went farther than a particle spacing along the bed by the sweep's ΔX time;
and where each sense's critical discharge lies (the largest q at or under which no member moved,
the smallest from which every member did). Writes `critical_discharge.md` and `critical_discharge.png`
into --out (default: the sweep's folder) and prints the table. Usage:

    .venv/bin/python cases/sweep/critical_discharge.py results/critical_discharge_options [--out DIR]
"""

from __future__ import annotations

import argparse
import csv
import json
import math
from collections import defaultdict
from pathlib import Path

import numpy as np

from emps.ensemble import wilson
from emps.figures import pyplot, save_png

Q, MU, MU_K = "geometry.channel.discharge", "blocks[0].static_friction", "blocks[0].kinetic_friction"


def groups(folder: Path) -> tuple[dict[tuple[float, float], dict[float, list[dict]]], float, str]:
    """The finished members of the sweep in `folder` by friction pair and discharge, each with
    its first motion (s, NaN: never) and ΔX; the particle spacing (m) and the ΔX column."""
    out: dict[tuple[float, float], dict[float, list[dict]]] = defaultdict(lambda: defaultdict(list))
    l0 = math.nan
    with open(folder / "sweep.csv", newline="", encoding="utf-8") as f:
        reader = csv.DictReader(f)
        dx_col = next(c for c in reader.fieldnames or [] if c.startswith("dx_"))
        for row in reader:
            if row["status"] != "finished":
                continue
            case = json.loads((folder / "runs" / row["id"] / "case.json").read_text(encoding="utf-8"))["parameters"]
            l0 = case["numerics"]["particle_spacing"]
            pair = (float(row[MU]), float(row[MU_K]))
            out[pair][float(row[Q])].append({"first": float(row["first_motion_s"]), "dx": float(row[dx_col])})
    return out, l0, dx_col


def shares(members: list[dict], l0: float) -> dict[str, tuple[float, float, float]]:
    """The share of members that slid at all, and that went beyond l0, each with its interval."""
    n = len(members)
    return {
        "slid": wilson(sum(math.isfinite(m["first"]) for m in members), n),
        "beyond": wilson(sum(m["dx"] > l0 for m in members), n),
    }


def bracket(by_q: dict[float, list[dict]], l0: float, sense: str) -> tuple[str, str]:
    """Where the critical discharge of one sense lies: the largest q at or under which no member
    moved, and the smallest q from which every member did ("—": not within the sweep's range)."""
    p = {q: shares(ms, l0)[sense][0] for q, ms in sorted(by_q.items())}
    every = [q for q in p if all(p[r] == 1.0 for r in p if r >= q)]
    none = [q for q in p if all(p[r] == 0.0 for r in p if r <= q)]
    return (f"{max(none):g}" if none else "—", f"{min(every):g}" if every else "—")


def _length(values: list[float]) -> str:
    """Median (range) in mm, or in m where the median is over 0.1 m."""
    mid, lo, hi = float(np.median(values)), min(values), max(values)
    if abs(mid) > 0.1:
        return f"{mid:.3f} ({lo:.3f}–{hi:.3f}) m"
    mm = [round(1e3 * v, 2) + 0.0 for v in (mid, lo, hi)]  # + 0.0: no "-0.00"
    return f"{mm[0]:.2f} ({mm[1]:.2f}–{mm[2]:.2f}) mm"


def _after(dx_col: str) -> str:
    return f"{float(dx_col[3:-1]):g} s"


def table(data: dict, l0: float, dx_col: str) -> str:
    t = _after(dx_col)
    head = ["μ, μ'", "q_in (m²/s)", "members", f"ΔX({t}): median (range)", "slid: share [90 %]", f"beyond l0 in {t}: share [90 %]"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for pair, by_q in sorted(data.items()):
        for q, ms in sorted(by_q.items()):
            dx = [m["dx"] for m in ms]
            s = shares(ms, l0)
            cells = [
                f"{pair[0]:g}, {pair[1]:g}",
                f"{q:g}",
                str(len(ms)),
                _length(dx),
                *(f"{s[k][0]:.2f} [{s[k][1]:.2f}–{s[k][2]:.2f}]" for k in ("slid", "beyond")),
            ]
            lines.append("| " + " | ".join(cells) + " |")
    head = ["μ, μ'", "slid: none at q_in ≤", "slid: all from q_in", "beyond l0: none at q_in ≤", "beyond l0: all from q_in"]
    lines += ["", "| " + " | ".join(head) + " |"]
    lines.append("|---|---|---|---|---|")
    for pair, by_q in sorted(data.items()):
        cells = [f"{pair[0]:g}, {pair[1]:g}", *bracket(by_q, l0, "slid"), *bracket(by_q, l0, "beyond")]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def figure(data: dict, l0: float, dx_col: str, path: Path) -> Path:
    """Top: the share of members whose block went beyond l0 (filled) or slid at all (open)
    against q, each friction pair a colour, the 90 % intervals shaded. Bottom: each member's ΔX."""
    plt = pyplot()
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(6.4, 6.4), sharex=True)
    t = _after(dx_col)
    for (pair, by_q), color in zip(sorted(data.items()), ("C0", "C3", "C2", "C1")):
        qs = sorted(by_q)
        label = f"μ = {pair[0]:g}, μ' = {pair[1]:g}"
        for sense, style, what in (("beyond", "o-", f"beyond l0 in {t}"), ("slid", "s--", "slid at all")):
            p = np.array([shares(by_q[q], l0)[sense] for q in qs])
            filled = color if sense == "beyond" else "none"
            top.plot(qs, p[:, 0], style, color=color, mfc=filled, label=f"{label}: {what}")
            if sense == "beyond":
                top.fill_between(qs, p[:, 1], p[:, 2], color=color, alpha=0.15, lw=0)
        for q in qs:
            dx = [max(m["dx"], 1e-6) for m in by_q[q]]
            bottom.plot([q] * len(dx), dx, "o", color=color, ms=4, alpha=0.7)
        bottom.plot(qs, [max(float(np.median([m["dx"] for m in by_q[q]])), 1e-6) for q in qs], "-", color=color, label=label)
    bottom.axhline(l0, color="k", lw=0.8, ls=":", label=f"l0 = {1e3 * l0:g} mm")
    top.set_ylabel("share of members (90 % interval)")
    top.set_ylim(-0.03, 1.03)
    top.legend(fontsize=7, loc="center")
    top.grid(alpha=0.3)
    bottom.set_yscale("log")
    bottom.set_ylabel(f"ΔX({t}) along the bed (m; 1 µm where less)")
    bottom.set_xlabel("discharge q_in (m²/s)")
    bottom.legend(fontsize=7)
    bottom.grid(alpha=0.3, which="both")
    top.set_title("When does the block move? The probability against the discharge", fontsize=10)
    return save_png(fig, path, dpi=130)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("folder", type=Path, help="an emps sweep output folder of a critical-discharge sweep")
    parser.add_argument("--out", type=Path, default=None)
    args = parser.parse_args()
    out = args.out or args.folder
    data, l0, dx_col = groups(args.folder)
    text = table(data, l0, dx_col)
    out.mkdir(parents=True, exist_ok=True)
    (out / "critical_discharge.md").write_text(text, encoding="utf-8")
    figure(data, l0, dx_col, out / "critical_discharge.png")
    print(text, end="")


if __name__ == "__main__":
    main()

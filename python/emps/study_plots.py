"""Plots of many runs: a sweep's quantities against its parameters, its heat map over two of them,
and an ensemble's quantities with their spread."""

from __future__ import annotations

from pathlib import Path

from .ensemble import EVENTS
from .figures import pyplot, save_png


def _number(v) -> float:
    try:
        return float(v)
    except (TypeError, ValueError):
        return float("nan")


def _short(key: str) -> str:
    """`blocks[0].static_friction` -> `static_friction`: the last part of a parameter's key."""
    return key.rsplit(".", 1)[-1]


def sweep_quantities(sweep, rows: list[dict], out: Path) -> Path:
    """Each collected quantity (a row of panels) against each varied parameter (a column), one
    line per combination of the other parameters; the finished runs only."""
    plt = pyplot()
    params, quantities = sweep.parameters, sweep.columns
    fig, axes = plt.subplots(
        len(quantities), len(params), figsize=(3.6 * len(params) + 1.2, 2.4 * len(quantities) + 0.6), squeeze=False, layout="constrained"
    )
    for i, q in enumerate(quantities):
        for j, p in enumerate(params):
            ax, others = axes[i, j], [k for k in params if k != p]
            groups: dict[tuple, list[dict]] = {}
            for r in rows:
                groups.setdefault(tuple(str(r[k]) for k in others), []).append(r)
            for key, members in sorted(groups.items()):
                members.sort(key=lambda r: _number(r[p]))
                label = ", ".join(f"{_short(k)} = {v}" for k, v in zip(others, key)) or None
                ax.plot(
                    [_number(r[p]) for r in members],
                    [_number(r[q]) for r in members],
                    "o-",
                    ms=4,
                    lw=1,
                    label=label if len(groups) <= 8 else None,
                )
            ax.set_xlabel(p, fontsize=8)
            if j == 0:
                ax.set_ylabel(q, fontsize=8)
            ax.grid(alpha=0.3)
            if i == 0 and 1 < len(groups) <= 8:
                ax.legend(fontsize=7, loc="best")
    fig.suptitle(f"sweep {sweep.spec.sweep.name}: {len(rows)} finished runs", fontsize=10)
    if not rows:
        for ax in axes.flat:
            ax.text(0.5, 0.5, "no finished run", ha="center", va="center", transform=ax.transAxes)
    return save_png(fig, out)


def ensemble_quantities(sweep, summaries: list[dict], out: Path) -> Path:
    """Each collected quantity of an ensemble (a row of panels) against each varied parameter (a
    column): the members' median with their 10–90 % band, one line per combination of the other
    parameters; for the block's first motion and its leaving the bed, the probability of the event
    with its 90 % interval (Wilson's) instead."""
    import numpy as np

    plt = pyplot()
    # A parameter set by an earlier one (a pond's level given with each discharge, μ' with μ) gets
    # no column of its own, nor splits the lines of the one that sets it.
    params = [p for k, p in enumerate(sweep.parameters) if not any(_set_by(summaries, a, p) for a in sweep.parameters[:k])]
    quantities = sweep.columns
    fig, axes = plt.subplots(
        len(quantities), len(params), figsize=(3.6 * len(params) + 1.2, 2.4 * len(quantities) + 0.6), squeeze=False, layout="constrained"
    )
    for j, p in enumerate(params):
        values = [s[p] for s in summaries]
        numeric = all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values)
        ticks = {v: k for k, v in enumerate(dict.fromkeys(str(v) for v in values))}

        def at(v, numeric=numeric, ticks=ticks) -> float:
            return float(v) if numeric else float(ticks[str(v)])

        others = [k for k in params if k != p and not _set_by(summaries, p, k)]
        groups: dict[tuple, list[dict]] = {}
        for r in summaries:
            groups.setdefault(tuple(str(r[k]) for k in others), []).append(r)
        for i, q in enumerate(quantities):
            ax = axes[i, j]
            for key, rows in sorted(groups.items()):
                rows = sorted(rows, key=lambda r: at(r[p]))
                x = [at(r[p]) for r in rows]
                label = ", ".join(f"{_short(k)} = {v}" for k, v in zip(others, key)) or None
                if q in EVENTS:
                    e = EVENTS[q]
                    y, lo, hi = ([_number(r[f"{e}{c}"]) for r in rows] for c in ("", "_lo", "_hi"))
                    name = f"P({'moved' if e == 'p_moved' else 'left the bed'})"
                else:
                    y, lo, hi = ([_number(r[f"{q}_{c}"]) for r in rows] for c in ("q50", "q10", "q90"))
                    name = f"{q} (median, 10–90 %)"
                shown = label if len(groups) <= 8 else None
                if numeric:
                    line = ax.plot(x, y, "o-", ms=4, lw=1, label=shown)[0]
                    ax.fill_between(x, lo, hi, color=line.get_color(), alpha=0.2, lw=0)
                else:  # categories: the band as an error bar on each
                    below, above = np.subtract(y, lo), np.subtract(hi, y)
                    ax.errorbar(x, y, yerr=[below, above], fmt="o", ms=4, capsize=3, label=shown)
                if j == 0:
                    ax.set_ylabel(name, fontsize=8)
            if not numeric:
                ax.set_xticks(list(ticks.values()), list(ticks), fontsize=7)
            ax.set_xlabel(p, fontsize=8)
            ax.grid(alpha=0.3)
            if i == 0 and 1 < len(groups) <= 8:
                ax.legend(fontsize=7, loc="best")
    members = sweep.spec.ensemble.members
    fig.suptitle(f"sweep {sweep.spec.sweep.name}: {len(summaries)} combinations, {members} members each", fontsize=10)
    return save_png(fig, out)


def _set_by(rows: list[dict], a: str, b: str) -> bool:
    """Whether parameter `b` takes one value for each value of `a` over `rows`."""
    return len({(str(r[a]), str(r[b])) for r in rows}) == len({str(r[a]) for r in rows})


def sweep_heatmap(sweep, rows: list[dict], out: Path) -> Path:
    """The heat-map quantity over two varied parameters (a cell per pair of values; the mean
    over the other parameters where more vary; grey where no run finished), each cell labelled."""
    plt = pyplot()
    import numpy as np

    px, py = sweep.heatmap
    q = sweep.heatmap_quantity
    xs = sorted({_number(r[px]) for r in rows} | {_number(r.values[px]) for r in sweep.runs})
    ys = sorted({_number(r[py]) for r in rows} | {_number(r.values[py]) for r in sweep.runs})
    cells: dict[tuple[int, int], list[float]] = {}
    for r in rows:
        cells.setdefault((xs.index(_number(r[px])), ys.index(_number(r[py]))), []).append(_number(r[q]))
    grid = np.full((len(ys), len(xs)), np.nan)
    for (i, j), v in cells.items():
        grid[j, i] = np.nanmean(v) if np.isfinite(v).any() else np.nan
    fig, ax = plt.subplots(figsize=(1.0 * len(xs) + 3.0, 0.6 * len(ys) + 2.2), layout="constrained")
    cmap = plt.get_cmap("viridis").copy()
    cmap.set_bad("0.85")
    im = ax.imshow(np.ma.masked_invalid(grid), origin="lower", aspect="auto", cmap=cmap)
    if grid.size <= 400:
        for j in range(len(ys)):
            for i in range(len(xs)):
                if np.isfinite(grid[j, i]):
                    ax.text(i, j, f"{grid[j, i]:.3g}", ha="center", va="center", fontsize=7, color="w")
    ax.set_xticks(range(len(xs)), [f"{v:g}" for v in xs], fontsize=8, rotation=45 if len(xs) > 8 else 0)
    ax.set_yticks(range(len(ys)), [f"{v:g}" for v in ys], fontsize=8)
    ax.set_xlabel(px)
    ax.set_ylabel(py)
    fig.colorbar(im, ax=ax, label=q)
    averaged = [k for k in sweep.parameters if k not in (px, py)]
    ax.set_title(f"{q}" + (f" (mean over {', '.join(_short(k) for k in averaged)})" if averaged else ""), fontsize=9)
    return save_png(fig, out)

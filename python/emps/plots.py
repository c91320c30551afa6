"""Plots of a run (matplotlib, PNG or GIF): the registry :data:`PLOTS` is what a case's
`output.plots` may name."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from .case import Case


def pyplot():
    """matplotlib's pyplot on the Agg backend, imported when a plot is drawn (not when `emps`
    is imported: a third of a second that `emps check` and a case's validation need not pay)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot

    return matplotlib.pyplot


def flow_field(frame: Path, out: Path, title: str, zoom_half_width: float = 0.25) -> Path:
    """Particles of a VTU frame coloured by velocity magnitude (m/s), walls grey, rigid
    particles black, axes in metres: the whole domain (vertical scale exaggerated) and, if there
    is a block, a true-scale zoom around it. The colour scale stops at the 99.5th percentile of
    the water's speed, so that a few splashes do not wash it out."""
    plt = pyplot()
    import meshio
    import numpy as np

    m = meshio.read(frame)
    xy, kind = m.points[:, :2], m.point_data["kind"]
    speed = np.hypot(m.point_data["velocity"][:, 0], m.point_data["velocity"][:, 1])
    water, walls, rigid = (kind == 0) | (kind == 4), kind == 1, kind == 3
    vmax = float(np.percentile(speed[water], 99.5)) if water.any() else 1.0
    panels = 2 if rigid.any() else 1
    fig, axes = plt.subplots(panels, 1, figsize=(11, 2.6 * panels + 0.6), squeeze=False, layout="constrained")
    for k, ax in enumerate(axes[:, 0]):
        ax.scatter(xy[walls, 0], xy[walls, 1], s=1.5, c="0.6", marker="s", linewidths=0)
        sc = ax.scatter(xy[water, 0], xy[water, 1], s=2.5 if k == 0 else 9, c=speed[water], cmap="viridis", vmin=0, vmax=vmax, linewidths=0)
        ax.scatter(xy[rigid, 0], xy[rigid, 1], s=2.5 if k == 0 else 9, c="k", marker="s", linewidths=0)
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        fig.colorbar(sc, ax=ax, label="velocity (m/s)", pad=0.01, fraction=0.03)
        if k == 0:
            ax.set_title(title, fontsize=9)
            ax.set_ylim(xy[walls | water | rigid, 1].min() - 0.01, min(xy[water | rigid, 1].max() + 0.05, xy[walls, 1].max() + 0.01))
        else:
            centre = xy[rigid].mean(axis=0)
            ax.set_xlim(centre[0] - zoom_half_width, centre[0] + zoom_half_width)
            ax.set_ylim(centre[1] - 0.05, centre[1] + 0.08)
            ax.set_aspect("equal")
            ax.set_title("around the block, true scale", fontsize=9)
    tmp = out.with_name(out.stem + ".tmp.png")
    fig.savefig(tmp, dpi=140, bbox_inches="tight")
    plt.close(fig)
    tmp.replace(out)
    return out


def _save(fig, out: Path, dpi: int = 130) -> Path:
    plt = pyplot()
    tmp = out.with_name(out.stem + ".tmp.png")
    fig.savefig(tmp, dpi=dpi, bbox_inches="tight")
    plt.close(fig)
    tmp.replace(out)
    return out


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
    return _save(fig, out)


def ensemble_quantities(sweep, summaries: list[dict], out: Path) -> Path:
    """Each collected quantity of an ensemble (a row of panels) against each varied parameter (a
    column): the members' median with their 10–90 % band, one line per combination of the other
    parameters; for the block's first motion and its leaving the bed, the probability of the event
    with its 90 % interval (Wilson's) instead."""
    import numpy as np

    from .ensemble import EVENTS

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
    return _save(fig, out)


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
    return _save(fig, out)


def final_state(case: Case, out_dir: Path) -> Path:
    """The last frame of a run: `final_state.png` (as `flow_field`)."""
    from .output import read_frame_index

    t, last = read_frame_index(out_dir)[-1]
    return flow_field(last, out_dir / "final_state.png", f"{case.case.name}: t = {t:.2f} s (the end of the run)")


def washout(case: Case, out_dir: Path, fps: int = 10) -> Path:
    """An animation of the run's frames, `washout.gif`: the water coloured by speed (m/s), the
    walls grey, the blocks black, the time in the title; axes in metres, true scale."""
    plt = pyplot()
    import meshio
    import numpy as np
    from matplotlib.animation import FuncAnimation, PillowWriter

    from .output import read_frame_index

    frames = read_frame_index(out_dir)
    meshes = [(t, meshio.read(f)) for t, f in frames]
    first = meshes[0][1]
    walls = first.points[first.point_data["kind"] == 1, :2]
    speeds = [np.hypot(m.point_data["velocity"][:, 0], m.point_data["velocity"][:, 1]) for _, m in meshes]
    vmax = max(float(np.percentile(v, 99.5)) for v in speeds if len(v)) or 1.0
    lo, hi = walls.min(axis=0), walls.max(axis=0)
    fig, ax = plt.subplots(figsize=(10, 10 * (hi[1] - lo[1] + 0.05) / (hi[0] - lo[0] + 0.05) + 0.8), layout="constrained")

    def draw(k: int):
        ax.clear()
        t, m = meshes[k]
        xy, kind = m.points[:, :2], m.point_data["kind"]
        water, rigid = (kind == 0) | (kind == 4), kind == 3
        ax.scatter(walls[:, 0], walls[:, 1], s=1, c="0.6", marker="s", linewidths=0)
        ax.scatter(xy[water, 0], xy[water, 1], s=2.5, c=speeds[k][water], cmap="viridis", vmin=0, vmax=vmax, linewidths=0)
        ax.scatter(xy[rigid, 0], xy[rigid, 1], s=3, c="k", marker="s", linewidths=0)
        ax.set_xlim(lo[0] - 0.02, hi[0] + 0.02)
        ax.set_ylim(lo[1] - 0.02, hi[1] + 0.03)
        ax.set_aspect("equal")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        ax.set_title(f"{case.case.name}: t = {t:.2f} s (water coloured by speed, 0 to {vmax:.2f} m/s)", fontsize=9)

    path, tmp = out_dir / "washout.gif", out_dir / "washout.tmp.gif"
    FuncAnimation(fig, draw, frames=len(meshes)).save(tmp, writer=PillowWriter(fps=fps), dpi=80)
    plt.close(fig)
    tmp.replace(path)
    return path


@dataclass(frozen=True)
class Plot:
    """A plot a case can ask for: the function that draws it into a run's folder."""

    draw: Callable[[Case, Path], Path]


PLOTS: dict[str, Plot] = {
    "final_state": Plot(final_state),
    "washout": Plot(washout),
}

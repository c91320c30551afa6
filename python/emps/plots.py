"""Plots of a run (matplotlib, PNG or GIF): :data:`PLOTS` draws each name of the catalogue
(`catalogue.PLOTTED`, what a case's `output.plots` may name); :func:`flow_field` draws a frame."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from .case import Case
from .figures import pyplot
from .output import read_frame_index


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


def final_state(case: Case, out_dir: Path) -> Path:
    """The last frame of a run: `final_state.png` (as `flow_field`)."""

    t, last = read_frame_index(out_dir)[-1]
    return flow_field(last, out_dir / "final_state.png", f"{case.case.name}: t = {t:.2f} s (the end of the run)")


def washout(case: Case, out_dir: Path, fps: int = 10) -> Path:
    """An animation of the run's frames, `washout.gif`: the water coloured by speed (m/s), the
    walls grey, the blocks black, the time in the title; axes in metres, true scale."""
    plt = pyplot()
    import meshio
    import numpy as np
    from matplotlib.animation import FuncAnimation, PillowWriter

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


#: The function that draws each plot of the catalogue (`catalogue.PLOTTED`) into a run's folder.
PLOTS: dict[str, Callable[[Case, Path], Path]] = {
    "final_state": final_state,
    "washout": washout,
}

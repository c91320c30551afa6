"""Plots of a run (matplotlib, PNG), each named as a case's `output.plots` entry."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from .case import Case  # noqa: E402
from .output import read_series  # noqa: E402
from .references import compare_dambreak_front, dambreak_scales, martin_moyce_1952  # noqa: E402


def dambreak_front(case: Case, out_dir: Path) -> Path:
    """Surge front Z = x/a against T = t sqrt(2g/a), with Martin & Moyce (1952), n² = 2."""
    s = read_series(out_dir / "timeseries.csv")
    a, scale = dambreak_scales(case)
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    ax.plot(s["t"] * scale, s["front_x"] / a, "-", color="C0", label=f"emps E-MPS ({case.numerics.pressure_gradient} gradient)")
    markers = {2.25: "o", 1.125: "s"}
    for a_in, (T, Z) in martin_moyce_1952().items():
        ax.plot(T, Z, markers.get(a_in, "^"), mfc="none", color="k", label=f"Martin & Moyce 1952, a = {a_in:g} in")
    title = "Dam break, column of height 2a"
    try:
        cmp = compare_dambreak_front(case, s["t"], s["front_x"])
        title += f": largest difference up to T = 3.3 is {100 * cmp.largest:.1f} %"
    except ValueError:
        pass
    ax.set_xlabel(r"$T = t\,\sqrt{2g/a}$")
    ax.set_ylabel(r"$Z = x_{front}/a$")
    far_wall = (case.geometry.tank.x[1] - case.geometry.tank.x[0]) / a
    ax.axhline(far_wall, color="0.5", lw=0.8, ls="--")
    ax.text(0.1, far_wall, "far wall", va="bottom", fontsize=8, color="0.4")
    ax.set_xlim(0, min(far_wall, float(s["t"][-1] * scale)))
    ax.set_ylim(0.9, far_wall + 0.6)
    ax.grid(alpha=0.3)
    ax.legend(loc="upper left", fontsize=8)
    ax.set_title(title, fontsize=9)
    path = out_dir / "dambreak_front.png"
    tmp = out_dir / "dambreak_front.tmp.png"
    fig.savefig(tmp, dpi=130, bbox_inches="tight")
    plt.close(fig)
    tmp.replace(path)
    return path


def flow_field(frame: Path, out: Path, title: str, zoom_half_width: float = 0.25) -> Path:
    """Particles of a VTU frame coloured by velocity magnitude (m/s), walls grey, rigid
    particles black, axes in metres: the whole domain (vertical scale exaggerated) and, if there
    is a block, a true-scale zoom around it. The colour scale stops at the 99.5th percentile of
    the water's speed, so that a few splashes do not wash it out."""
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
        sc = ax.scatter(xy[water, 0], xy[water, 1], s=2.5 if k == 0 else 9, c=speed[water], cmap="viridis",
                        vmin=0, vmax=vmax, linewidths=0)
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


PLOTS = {"dambreak_front": dambreak_front}

"""matplotlib for every plot of the package: pyplot on the Agg backend, imported when a plot is
drawn, and a PNG written so that a half-written file never stands under its name."""

from __future__ import annotations

from pathlib import Path


def pyplot():
    """matplotlib's pyplot on the Agg backend, imported when a plot is drawn (not when `emps`
    is imported: a third of a second that `emps check` and a case's validation need not pay)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot

    return matplotlib.pyplot


def save_png(fig, out: Path, dpi: int = 130) -> Path:
    """`fig` written to `out` (through a temporary file beside it) and closed."""
    plt = pyplot()
    tmp = out.with_name(out.stem + ".tmp.png")
    fig.savefig(tmp, dpi=dpi, bbox_inches="tight")
    plt.close(fig)
    tmp.replace(out)
    return out

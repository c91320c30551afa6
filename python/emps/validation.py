"""Validation cases: one folder each under `validation/` (its case file, its reference data with
their provenance, a README citing the source and the reason for each tolerance, and `compare.py`).

A folder's `compare.py` has `run(out: Path, refinement: int = 1, ..., quick: bool = False) ->
Report`: it runs the case (at its particle spacing over `refinement`; with `quick`, the folder's
quick version, `case.toml` with its `quick.toml` over it) into `out`, compares the result with
the reference, writes its plot and a `report.json` there, and returns the checks.
`emps validate` (`emps.validate`) runs them and writes one report: every folder's quick version
in `make test`; `tests/test_validation.py` runs each case at the case's spacing and at half of it
(`make validate`); `python validation/<case>/compare.py [OUT] [REFINEMENT] [--quick]` runs one.
"""

from __future__ import annotations

import argparse
import csv
import importlib.util
import json
import math
import sys
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path
from types import ModuleType

import numpy as np

from .case import Case, parse_case
from .keys import read_toml
from .simulation import FLUID, Simulation
from .variants import overlaid


@dataclass(frozen=True)
class Check:
    """One comparison: what is measured, its value, the bound it must keep, and why that bound."""

    name: str
    value: float
    bound: float
    reason: str
    unit: str = ""
    #: "<": value below the bound; ">": above it.
    sense: str = "<"

    @property
    def passed(self) -> bool:
        if not math.isfinite(self.value):
            return False
        return bool(self.value < self.bound if self.sense == "<" else self.value > self.bound)

    def record(self) -> dict:
        """The check as `report.json` and `validated.json` keep it: its fields and whether it passed."""
        return {**asdict(self), "passed": self.passed}

    @staticmethod
    def that(name: str, holds: bool, reason: str) -> Check:
        """A check of a condition rather than of a number."""
        return Check(name, float(holds), 0.5, reason, "yes/no", ">")

    def line(self) -> str:
        mark = "pass" if self.passed else "FAIL"
        if self.unit == "yes/no":
            return f"{mark}  {self.name}: {'yes' if self.value > 0.5 else 'no'}"
        return f"{mark}  {self.name}: {self.value:.4g} {self.unit} (must be {self.sense} {self.bound:.4g})".replace("  (", " (")


@dataclass
class Report:
    """The checks of one validation case, its measured figures, and the files it wrote."""

    case: str
    checks: list[Check]
    figures: dict = field(default_factory=dict)
    files: list[Path] = field(default_factory=list)

    @property
    def passed(self) -> bool:
        return all(c.passed for c in self.checks)

    def failures(self) -> list[Check]:
        return [c for c in self.checks if not c.passed]

    def text(self) -> str:
        return "\n".join([f"{self.case}: {'passed' if self.passed else 'FAILED'}", *("  " + c.line() for c in self.checks)])

    def written(self, out: Path) -> Report:
        """The report, with `report.json` written in `out` (the checks, whether each passed, and
        the figures) and counted among its files."""
        checks = [c.record() for c in self.checks]
        path = out / "report.json"
        path.write_text(json.dumps({"case": self.case, "passed": self.passed, "checks": checks, "figures": self.figures}, indent=2))
        self.files.append(path)
        return self


def folder_case(folder: Path, quick: bool = False) -> Case:
    """A validation folder's case: its `case.toml`, or for the quick version that `make test` runs,
    `case.toml` with the keys of the folder's `quick.toml` over it (a coarser spacing, a shorter
    run: its comments say why it still tests what the case tests). A folder without `quick.toml`
    runs the same case in both."""
    path = folder / "case.toml"
    if not (quick and (folder / "quick.toml").is_file()):
        return parse_case(read_toml(path), str(path))
    over = folder / "quick.toml"
    return parse_case(overlaid(read_toml(path), read_toml(over)), f"{path} with {over}")


def has_quick_version(folder: Path) -> bool:
    """Whether a validation folder's quick version differs from its case (it has a `quick.toml`)."""
    return (folder / "quick.toml").is_file()


def surface_level(sim: Simulation, away_from: float, distance: float) -> float:
    """Free-surface height of the water farther than `distance` from x = `away_from`: the mean
    over columns one spacing wide of the highest fluid particle, plus half a spacing, m."""
    l0 = sim.case.numerics.particle_spacing
    xy = sim.positions[sim.kinds == FLUID]
    far = xy[np.abs(xy[:, 0] - away_from) > distance]
    column = np.floor(far[:, 0] / l0).astype(int)
    tops = [far[column == c, 1].max() for c in np.unique(column)]
    return float(np.mean(tops) + 0.5 * l0)


def window_means(t: np.ndarray, values: np.ndarray, starts: np.ndarray, width: float) -> np.ndarray:
    """The means of `values` over the windows [start, start + width) of `t` (NaN where a window
    holds no sample): a measured pressure's impact peaks scatter between repetitions, such means
    much less."""
    return np.array([values[(t >= a) & (t < a + width)].mean() if np.any((t >= a) & (t < a + width)) else np.nan for a in starts])


def saved_figure(fig, path: Path, dpi: int = 120) -> Path:
    """Writes a validation plot (its bounding box tight) and closes it; returns its path."""
    import matplotlib.pyplot as plt

    fig.savefig(path, dpi=dpi, bbox_inches="tight")
    plt.close(fig)
    return path


def held_block_forces(case: Case, since: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Times (s) and the net force (its weight included) on the case's first block, x and y,
    N/m, every 5 steps from `since` to the end of the case."""
    sim = Simulation(case)
    sim.run_until(since)
    t, fx, fy = [], [], []
    while sim.steps < case.steps_for(case.case.end_time):
        sim.advance(5)
        b = sim.bodies[0]
        t.append(sim.time)
        fx.append(b["fx"])
        fy.append(b["fy"])
    return np.array(t), np.array(fx), np.array(fy)


def reference_table(path: Path) -> dict[str, np.ndarray]:
    """A reference data file: CSV with `#` lines of provenance before its header, by column."""
    rows = list(csv.reader(line for line in path.read_text(encoding="utf-8").splitlines() if line.strip() and not line.startswith("#")))
    return {name: np.array([float(r[k]) for r in rows[1:]]) for k, name in enumerate(rows[0])}


def main(run: Callable[..., Report], folder: Path) -> None:
    """A `compare.py` run as a script: `python validation/<case>/compare.py [OUT] [REFINEMENT] [--quick]`
    (OUT by default `results/<case>_validation`); prints the checks, exits 1 if one fails."""
    parser = argparse.ArgumentParser(description=f"Run the validation case {folder.name} and compare it with its reference.")
    parser.add_argument("out", nargs="?", type=Path, default=Path("results") / f"{folder.name}_validation", help="output folder")
    parser.add_argument("refinement", nargs="?", type=int, default=1, help="divide the particle spacing by this")
    parser.add_argument("--quick", action="store_true", help="the quick version that `make test` runs (the folder's quick.toml)")
    args = parser.parse_args()
    report = run(args.out, args.refinement, quick=args.quick)
    print(report.text())
    sys.exit(0 if report.passed else 1)


def folders(root: Path) -> list[Path]:
    """The validation folders under `root` (each with a `compare.py`), by name."""
    return sorted(p.parent for p in root.glob("*/compare.py"))


def load(folder: Path) -> ModuleType:
    """A validation folder's `compare.py`, imported."""
    spec = importlib.util.spec_from_file_location(f"validation_{folder.name}", folder / "compare.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module

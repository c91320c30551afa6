"""Ensembles: N histories of one case, each member the case with its initial water moved by a
seeded displacement below the resolution (`[perturbation]`, docs/model.md eq. 11f), and the
statistics over the members: mean, standard deviation, the 10, 50 and 90 % quantiles, and the
probability of an event (the block moved, it left the bed) with its confidence interval.

Member m of an ensemble of seed S has the seed S + m in every run of a sweep (the same
perturbation of the same water, whatever the parameters: the runs' differences are then the
parameters', not the draws').
"""

from __future__ import annotations

import csv
import math
from pathlib import Path
from typing import Annotated

import numpy as np
from pydantic import Field

from .case import DEFAULT_AMPLITUDE, Case, parse_case
from .keys import Strict, key

QUANTILES = (0.1, 0.5, 0.9)
#: The two-sided 90 % normal quantile: the probabilities' intervals are 90 % Wilson intervals, as
#: the quantile band is 10–90 %.
Z90 = 1.6448536269514722


class EnsembleSection(Strict):
    members: Annotated[int, Field(ge=2, le=1000)] = key(doc="histories of each run, each its own seed")
    seed: Annotated[int, Field(ge=0, lt=2**62)] = key(0, doc="member m has the seed seed + m")
    amplitude: Annotated[float, Field(gt=0, le=0.1, allow_inf_nan=False)] = key(
        DEFAULT_AMPLITUDE, doc="each initial water particle moves by up to this along each axis, in particle spacings"
    )


def member(case: Case, seed: int, amplitude: float = DEFAULT_AMPLITUDE) -> Case:
    """`case` as the ensemble member of `seed`: its `[perturbation]` set (its name and the rest
    unchanged)."""
    data = case.model_dump(mode="json", exclude_none=True)
    data["perturbation"] = {"seed": seed, "amplitude": amplitude}
    return parse_case(data, case.source)


def statistics(values: list[float]) -> dict[str, float]:
    """Over the finite values: their count, mean, standard deviation (n − 1) and the 10, 50 and
    90 % quantiles (numpy's linear interpolation); NaN where there are too few."""
    v = np.asarray([x for x in values if x is not None and math.isfinite(x)], dtype=float)
    out = {"n": float(len(v)), "mean": float(v.mean()) if len(v) else math.nan, "std": float(v.std(ddof=1)) if len(v) > 1 else math.nan}
    for q in QUANTILES:
        out[f"q{round(100 * q)}"] = float(np.quantile(v, q)) if len(v) else math.nan
    return out


def wilson(k: int, n: int, z: float = Z90) -> tuple[float, float, float]:
    """The share k / n of members with an event and its Wilson score interval (Wilson 1927,
    J. Am. Stat. Assoc. 22, 209–212), which stays in [0, 1] and is not empty at k = 0 or n."""
    if n == 0:
        return math.nan, math.nan, math.nan
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z / (1 + z * z / n) * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return p, max(0.0, centre - half), min(1.0, centre + half)


#: The events whose probability an ensemble gives: the column that records them (NaN: never).
EVENTS = {"first_motion_s": "p_moved", "left_at_s": "p_left"}


def summary_row(rows: list[dict], columns: list[str]) -> dict[str, float]:
    """The statistics of each column over the finished members `rows`, and for each event
    column the probability of the event with its 90 % interval."""
    out: dict[str, float] = {"members": len(rows)}
    for c in columns:
        values = [_finite(r.get(c)) for r in rows]
        for name, v in statistics(values).items():
            if name != "n":
                out[f"{c}_{name}"] = v
        if c in EVENTS:
            p, lo, hi = wilson(sum(math.isfinite(v) for v in values), len(rows))
            out |= {EVENTS[c]: p, f"{EVENTS[c]}_lo": lo, f"{EVENTS[c]}_hi": hi}
    return out


def summary_columns(columns: list[str]) -> list[str]:
    """The columns `summary_row` fills, in order."""
    out = ["members"]
    for c in columns:
        out += [f"{c}_{s}" for s in ("mean", "std", *(f"q{round(100 * q)}" for q in QUANTILES))]
        if c in EVENTS:
            out += [EVENTS[c], f"{EVENTS[c]}_lo", f"{EVENTS[c]}_hi"]
    return out


def band(series: list[tuple[np.ndarray, np.ndarray]], horizon: float, step: float) -> tuple[np.ndarray, np.ndarray]:
    """The members' curves (t, y) on one grid from 0 to `horizon` by `step` (each interpolated,
    held at its last value past its end) and their 10, 50 and 90 % quantiles there: the grid and
    an array of shape (3, grid)."""
    grid = np.arange(0.0, horizon + 0.5 * step, step)
    curves = np.array([np.interp(grid, t, y) for t, y in series])
    return grid, np.quantile(curves, QUANTILES, axis=0)


def write_csv(path: Path, rows: list[dict], columns: list[str]) -> None:
    """A table whole, through a temporary file (never half written)."""
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "w", newline="", encoding="utf-8") as f:
        w = csv.DictWriter(f, fieldnames=columns, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow({k: "" if r.get(k) is None or (isinstance(r.get(k), float) and math.isnan(r[k])) else r[k] for k in columns})
    tmp.replace(path)


def _finite(v) -> float:
    try:
        return float(v)
    except (TypeError, ValueError):
        return math.nan

"""Sweep files (TOML): a base case, fixed changes to it, the parameters to vary (a full grid or
given combinations) and the quantities to collect; validated once into a :class:`Sweep`, whose
runs are whole cases, each validated as a case file would be.

A parameter is named by its key in the case file, as the case's error messages name it:
`geometry.channel.discharge`, `blocks[0].static_friction`, `case.end_time`.
"""

from __future__ import annotations

import copy
import hashlib
import itertools
import json
import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import Field

from .case import Case, parse_case
from .ensemble import EnsembleSection, member
from .keys import CaseError, PositiveFloat, Strict, as_written, read_toml, validated
from .quantities import QUANTITIES, columns

MAX_RUNS = 10_000
KEY = re.compile(r"^[A-Za-z_]\w*(\[\d+\])?(\.[A-Za-z_]\w*(\[\d+\])?)*$")
Finite = Annotated[float, Field(allow_inf_nan=False)]


class SweepError(CaseError):
    """A sweep file that cannot be run: which file, which key, which value, what is allowed."""

    what = "sweep file"


class Range(Strict):
    """Values `first, first + step, ...` up to `last` (included when the steps land on it)."""

    first: Finite
    last: Finite
    step: PositiveFloat

    def values(self) -> list[float]:
        n = math.floor((self.last - self.first) / self.step + 1e-9)
        return [round(self.first + k * self.step, 12) for k in range(max(n, -1) + 1)]


class SweepSection(Strict):
    name: str = Field(min_length=1, pattern=r"^[A-Za-z0-9_.-]+$")
    base: str = Field(min_length=1)  # the base case file, relative to the sweep file
    description: str = ""
    collect: list[Literal[tuple(QUANTITIES)]] = Field(min_length=1)  # type: ignore[valid-type]
    dx_at: list[PositiveFloat] = Field(default=[20.0], min_length=1)  # s after the release
    block: int = Field(default=0, ge=0)  # the block the quantities are of


class PlotsSection(Strict):
    heatmap: list[str] | None = Field(default=None, min_length=2, max_length=2)  # two varied parameters
    quantity: str | None = None  # the column the heat map shows (default: the first collected)


class SweepFile(Strict):
    sweep: SweepSection
    fixed: dict[str, Any] = {}  # changes to the base case, the same in every run
    vary: dict[str, Any] = {}  # a full grid: each a list of values or a Range
    runs: list[dict[str, Any]] = []  # or given combinations
    ensemble: EnsembleSection | None = None  # each combination run as that many members
    plots: PlotsSection = PlotsSection()


@dataclass(frozen=True)
class Run:
    index: int
    values: dict[str, Any]  # the varied parameters' values
    case: Case
    run_id: str  # hash of the case's resolved parameters: a run is found again by it
    member: int | None = None  # in an ensemble: the member (its seed is the ensemble's seed + member)


@dataclass(frozen=True)
class Sweep:
    file: str
    spec: SweepFile
    parameters: list[str]
    runs: list[Run]

    @property
    def columns(self) -> list[str]:
        """The collected quantities' table columns."""
        return columns(self.spec.sweep.collect, self.spec.sweep.dx_at)

    @property
    def heatmap(self) -> tuple[str, str] | None:
        """The two parameters of the heat map: as given, or the first two of a grid (given
        combinations need not cover one)."""
        if self.spec.plots.heatmap:
            return tuple(self.spec.plots.heatmap)
        return tuple(self.parameters[:2]) if self.spec.vary and len(self.parameters) >= 2 else None

    @property
    def heatmap_quantity(self) -> str:
        return self.spec.plots.quantity or self.columns[0]


def run_id(case: Case) -> str:
    """The first 16 hex digits of the SHA-256 of the case's resolved parameters."""
    text = json.dumps(case.model_dump(mode="json"), sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _steps(key: str) -> list[str | int]:
    """`blocks[0].static_friction` -> ['blocks', 0, 'static_friction']."""
    out: list[str | int] = []
    for part in key.split("."):
        name, _, index = part.partition("[")
        out.append(name)
        if index:
            out.append(int(index[:-1]))
    return out


def _set(data: dict, resolved: dict, key: str, value: Any, file: str, where: str) -> None:
    """Sets `key` in the case data (creating the tables the file left to their defaults); the
    key must name a value of the resolved base case."""
    if not KEY.match(key):
        raise SweepError(
            file,
            where,
            value,
            "is not a case-file key (write it as the case's errors do: geometry.channel.discharge, blocks[0].static_friction)",
        )
    steps = _steps(key)
    node, known = data, resolved
    for k, step in enumerate(steps):
        last = k == len(steps) - 1
        if isinstance(step, int):
            if not isinstance(known, list) or step >= len(known) or not isinstance(node, list):
                size = len(known) if isinstance(known, list) else 0
                raise SweepError(file, where, value, f"the base case has {size} entries here (indices 0 to {size - 1})")
        elif not isinstance(known, dict) or step not in known:
            allowed = ", ".join(known) if isinstance(known, dict) else "none (this is a value, not a table)"
            raise SweepError(file, where, value, f"'{step}' is not a key of the base case here; the keys are: {allowed}")
        if last:
            node[step] = value
        else:
            if isinstance(step, str) and step not in node:
                node[step] = [] if isinstance(known[step], list) else {}
            node, known = node[step], known[step]


def _values(given: Any, file: str, key: str) -> list[Any]:
    """The values of a varied parameter: a list as given, or a range's."""
    if isinstance(given, dict):
        try:
            values = validated(Range, given, file, SweepError).values()
        except SweepError as exc:
            raise SweepError(file, f"{key}.{exc.key}", exc.value, exc.allowed) from None
        if not values:
            raise SweepError(file, key, given, "gives no value (last is below first)")
        return values
    if not isinstance(given, list) or not given:
        raise SweepError(file, key, given, "a list of values, or a range { first = ..., last = ..., step = ... }")
    return given


def _combinations(spec: SweepFile, file: str) -> tuple[list[str], list[dict[str, Any]]]:
    if bool(spec.vary) == bool(spec.runs):
        raise SweepError(
            file, "vary", None, "give either [vary] (every combination of its values) or [[runs]] (given combinations), one of the two"
        )
    if spec.vary:
        keys = list(spec.vary)
        values = [_values(spec.vary[k], file, f"vary.{k}") for k in keys]
        count = math.prod(len(v) for v in values)
        if count > MAX_RUNS:
            raise SweepError(file, "vary", f"{count} runs", f"at most {MAX_RUNS:,} runs in one sweep")
        return keys, [dict(zip(keys, combo)) for combo in itertools.product(*values)]
    keys = list(spec.runs[0])
    for k, row in enumerate(spec.runs):
        if set(row) != set(keys):
            raise SweepError(file, f"runs[{k}]", row, f"every run gives the same keys as runs[0]: {', '.join(keys)}")
    if len(spec.runs) > MAX_RUNS:
        raise SweepError(file, "runs", f"{len(spec.runs)} runs", f"at most {MAX_RUNS:,} runs in one sweep")
    return keys, list(spec.runs)


def _run_case(base: dict, resolved: dict, fixed: dict, values: dict, spec: SweepFile, source: str, file: str, index: int) -> Case:
    data = copy.deepcopy(base)
    for key, value in fixed.items():
        _set(data, resolved, key, value, file, f"fixed.{key}")
    for key, value in values.items():
        _set(data, resolved, key, value, file, f"vary.{key}" if spec.vary else f"runs[{index}].{key}")
    s = spec.sweep
    if "outflow" in s.collect and "geometry" in data and "channel" in data["geometry"]:
        output = data.setdefault("output", {})
        measured = output.get("measurements", resolved["output"]["measurements"])
        if "discharge_out" not in measured:
            output["measurements"] = [*measured, "discharge_out"]  # the outflow is read off it
    shown = ", ".join(f"{k} = {v!r}" for k, v in values.items())
    try:
        case = parse_case(data, source)
    except CaseError as exc:
        raise SweepError(
            file, f"run {index}", shown, f"makes an invalid case: key '{exc.key}' = {as_written(exc.value)}: {exc.allowed}"
        ) from None
    needs_block = set(s.collect) - {"outflow"}
    if needs_block and s.block >= len(case.all_blocks):
        raise SweepError(
            file,
            "sweep.block",
            s.block,
            f"run {index} ({shown}) has {len(case.all_blocks)} blocks; {', '.join(sorted(needs_block))} need a block",
        )
    if "outflow" in s.collect and case.geometry.channel is None:
        raise SweepError(file, "sweep.collect", "outflow", "the outflow is that of a channel; the base case is a tank")
    return case


def load_sweep(path: str | Path) -> Sweep:
    """Reads and validates a sweep file and every case it makes."""
    file = str(path)
    data = read_toml(path, SweepError)
    spec: SweepFile = validated(SweepFile, data, file, SweepError)
    base_path = Path(path).parent / spec.sweep.base
    try:
        base_case = parse_case(read_toml(base_path), str(base_path))
    except CaseError as exc:
        raise SweepError(file, "sweep.base", spec.sweep.base, f"is not a valid case file: {exc}") from None
    base, resolved = read_toml(base_path), base_case.model_dump(mode="json")
    keys, combos = _combinations(spec, file)
    clash = set(keys) & set(spec.fixed)
    if clash:
        raise SweepError(file, f"fixed.{sorted(clash)[0]}", None, "is varied too; a parameter is either fixed or varied")
    runs, seen = [], {}
    ens = spec.ensemble
    for k, values in enumerate(combos):
        case = _run_case(base, resolved, spec.fixed, values, spec, str(base_path), file, k)
        rid = run_id(case)
        if rid in seen:
            raise SweepError(file, f"run {k}", values, f"is the same case as run {seen[rid]}")
        seen[rid] = k
        if ens is None:
            runs.append(Run(len(runs), values, case, rid))
            continue
        if len(combos) * ens.members > MAX_RUNS:
            raise SweepError(file, "ensemble.members", ens.members, f"at most {MAX_RUNS:,} runs in one sweep ({len(combos)} combinations)")
        for m in range(ens.members):
            each = member(case, ens.seed + m, ens.amplitude)
            runs.append(Run(len(runs), values, each, run_id(each), member=m))
    sweep = Sweep(file, spec, keys, runs)
    heat = spec.plots.heatmap
    if heat and (set(heat) - set(keys) or heat[0] == heat[1]):
        raise SweepError(file, "plots.heatmap", heat, f"two different varied parameters: {', '.join(keys)}")
    if spec.plots.quantity is not None and spec.plots.quantity not in sweep.columns:
        raise SweepError(file, "plots.quantity", spec.plots.quantity, f"one of the collected columns: {', '.join(sweep.columns)}")
    return sweep

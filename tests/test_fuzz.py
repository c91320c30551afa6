"""Property-based tests of the input boundary: random case files and random mutations of
valid ones never crash the process, hang, or raise anything but the documented errors; the Rust
core behind it never lets a panic through. The examples are derandomized, so that `make test` runs
the same 1,400 every time (45 other seeds were run by hand while this was written; they found an
inflow of 1e9 m²/s that filled the memory in one step, and a discharge whose square overflowed)."""

from __future__ import annotations

import math
from pathlib import Path

import tomli_w
import tomllib
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

import emps
from conftest import CASES, VALIDATION
from emps import _core
from emps.core_config import core_config

VALID = [
    *(VALIDATION / n / "case.toml" for n in ("dambreak", "resting_block", "short_channel")),
    CASES / "drop" / "drop.toml",
]  # a bed profile, rows of blocks, the DEM contacts
SMALL = 20_000  # particles: valid mutants up to this size are built and stepped

KEYS = [
    "case",
    "fluid",
    "numerics",
    "geometry",
    "tank",
    "channel",
    "water",
    "blocks",
    "output",
    "name",
    "end_time",
    "density",
    "sound_speed",
    "gravity",
    "particle_spacing",
    "influence_radius",
    "time_step",
    "x",
    "y",
    "length",
    "height",
    "centroid",
    "slope",
    "discharge",
    "measurements",
    "frame_interval",
    "series_interval",
    "level_surface",
    "profile",
    "block_rows",
    "contact",
    "model",
    "restitution",
    "count",
    "gap",
    "layers",
    "stagger",
    "first",
]
SCALARS = st.one_of(
    st.integers(-(10**6), 10**6),
    st.floats(allow_nan=True, allow_infinity=True),
    st.booleans(),
    st.text(max_size=12),
    st.sampled_from([0, -1, 1e-300, 1e300, 0.005, 0.0105, 1.0, "symmetric", "tank"]),
)
VALUES = st.recursive(
    SCALARS, lambda inner: st.one_of(st.lists(inner, max_size=4), st.dictionaries(st.sampled_from(KEYS), inner, max_size=4)), max_leaves=12
)


def _documented(call) -> object | None:
    """Runs `call`; returns its value, or None if it raised a documented error (CaseError)."""
    try:
        return call()
    except emps.CaseError as exc:
        event("case error")
        text = str(exc)
        assert text.startswith("error in case file ") and "\n" not in text.strip(), text
        return None


def _build_and_step(case: emps.Case) -> None:
    """A valid case that is small enough is built and stepped: nothing but a blow-up may stop it."""
    g, l0 = case.geometry, case.numerics.particle_spacing
    if g.tank is not None:
        area = (g.tank.x[1] - g.tank.x[0]) * (g.tank.y[1] - g.tank.y[0])
    else:
        area = (g.channel.length + 2 * g.channel.sink_depth) * (g.channel.back_wall_height + g.channel.sink_depth)
    if area / l0**2 > SMALL:
        event("valid, too large to step here")
        return
    event("valid, built and stepped")
    sim = emps.Simulation(case)
    try:
        sim.advance(3)
    except emps.BlowUp:
        pass
    assert sim.steps <= 3


@settings(max_examples=400, deadline=None, derandomize=True, database=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.dictionaries(st.sampled_from(KEYS), VALUES, max_size=6))
def test_random_case_files_give_only_case_errors(tmp_path_factory, data):
    path = tmp_path_factory.mktemp("fuzz") / "random.toml"
    try:
        path.write_text(tomli_w.dumps(data))
    except (TypeError, ValueError):  # not representable in TOML (e.g. a None): write it raw
        path.write_text(repr(data))
    case = _documented(lambda: emps.load_case(path))
    if case is not None:
        _build_and_step(case)


def _paths(data, prefix=()):
    """Every (path, value) of a parsed TOML document, tables and arrays included."""
    yield prefix, data
    items = data.items() if isinstance(data, dict) else enumerate(data) if isinstance(data, list) else ()
    for k, v in items:
        yield from _paths(v, prefix + (k,))


def _mutate(data, path, value):
    if not path:
        return value
    parent = data
    for k in path[:-1]:
        parent = parent[k]
    if value is _DELETE:
        del parent[path[-1]]
    else:
        parent[path[-1]] = value
    return data


_DELETE = object()


@settings(max_examples=700, deadline=None, derandomize=True, database=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.sampled_from(VALID), st.data())
def test_mutations_of_valid_cases_give_only_case_errors_or_valid_cases(source: Path, draw):
    data = tomllib.loads(source.read_text())
    for _ in range(draw.draw(st.integers(1, 3), label="mutations")):
        paths = [p for p, _ in _paths(data) if p]
        if not paths:
            break
        path = draw.draw(st.sampled_from(paths), label="path")
        old = _paths_value(data, path)
        near = [old * f for f in (-1, 0, 0.5, 2, 1e-3, 1e3)] if isinstance(old, (int, float)) and not isinstance(old, bool) else []
        value = draw.draw(st.one_of(st.sampled_from(near) if near else st.nothing(), VALUES, st.just(_DELETE)), label="value")
        data = _mutate(data, path, value)
    case = _documented(lambda: emps.parse_case(data, str(source)))
    if case is not None:
        _build_and_step(case)


def _paths_value(data, path):
    for k in path:
        data = data[k]
    return data


@settings(max_examples=300, deadline=None, derandomize=True, database=None)
@given(st.sampled_from(VALID), st.data())
def test_the_core_refuses_bad_configurations_without_a_panic(source: Path, draw):
    # Past the case file's validation: the core's own checks, at its boundary, raise ValueError
    # (or RuntimeError for a caught panic); nothing else may come out, and the process lives.
    config = core_config(emps.load_case(source))
    paths = [p for p, v in _paths(config) if p and not isinstance(v, (dict, list))]
    for _ in range(draw.draw(st.integers(1, 3), label="mutations")):
        path = draw.draw(st.sampled_from(paths), label="path")
        value = draw.draw(
            st.one_of(
                st.floats(allow_nan=True, allow_infinity=True), st.integers(-5, 5), st.sampled_from([0.0, -1.0, 1e-9, 1e9, math.nan])
            ),
            label="value",
        )
        config = _mutate(config, path, value)
    try:
        sim = _core.Simulation(config)
    except (ValueError, RuntimeError) as exc:
        assert "panicked" not in str(exc)
        return
    if len(sim) <= SMALL:
        try:
            sim.advance(2)
        except _core.BlowUp:
            pass

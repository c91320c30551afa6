"""The named numerical models (`numerics.model`): a case that names none runs emps's, each key it
leaves out takes its model's value and one it sets overrides it, the values that follow from the
case are derived (each block's slip-filter time from the water over it), `emps check` says where
each value came from, and every output names the model."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

import emps
from conftest import CASES, VALIDATION
from emps.case_models import DEFAULT, NUMERICAL_MODELS
from emps.check import numerical_keys
from emps.core_config import core_config
from emps.derived import slip_filter_time, water_depth
from emps.run import run_case

TANK = {
    "case": {"name": "tank", "end_time": 0.01},
    "geometry": {"tank": {"x": [0.0, 0.2], "y": [0.0, 0.2]}, "water": [{"x": [0.0, 0.2], "y": [0.0, 0.1]}]},
    "blocks": [{"length": 0.04, "height": 0.02, "centroid": [0.1, 0.01], "release_time": 0.5}],
}


def _with(numerics: dict | None = None, **tables) -> dict:
    return {**TANK, "numerics": numerics or {}, **tables}


def test_a_case_that_names_no_model_runs_the_default_one_with_every_value_of_it():
    case = emps.parse_case(TANK)
    assert case.numerics.model == DEFAULT == "emps"
    for table, values in NUMERICAL_MODELS["emps"].items():
        for key, value in values.items():
            assert getattr(getattr(case, table), key) == value, (table, key)


@pytest.mark.parametrize("model", list(NUMERICAL_MODELS))
def test_a_named_model_gives_its_values_and_a_key_set_overrides_it(model):
    case = emps.parse_case(_with({"model": model}))
    for table, values in NUMERICAL_MODELS[model].items():
        for key, value in values.items():
            assert getattr(getattr(case, table), key) == value, (model, table, key)
    over = emps.parse_case(_with({"model": model, "artificial_viscosity": 0.01, "initial_state": "level"}))
    assert over.numerics.artificial_viscosity == 0.01 and over.numerics.initial_state == "level"
    assert over.numerics.weight == NUMERICAL_MODELS[model]["numerics"]["weight"]


def test_an_unknown_model_is_refused_with_its_key():
    with pytest.raises(emps.CaseError) as refused:
        emps.parse_case(_with({"model": "sph"}), "c.toml")
    assert refused.value.key == "numerics.model" and "'emps'" in str(refused.value) and "'paper'" in str(refused.value)


def test_the_slip_filter_time_is_the_sound_s_round_trip_over_the_water_column_of_each_block():
    """τ = 2 H / c (docs/model.md section 6), H the water column's depth where the block stands:
    0.1 m of water over the tank's bottom at c = 10 m/s is 0.02 s, for a block on the bottom and
    for one set higher in the column alike; 0.06 m over the bottom of a second pool, 0.012 s; none
    with the paper's model; a value the case sets is kept."""
    two = {
        **TANK,
        "geometry": {**TANK["geometry"], "water": [{"x": [0.0, 0.12], "y": [0.0, 0.1]}, {"x": [0.12, 0.2], "y": [0.0, 0.06]}]},
        "blocks": [TANK["blocks"][0], {**TANK["blocks"][0], "centroid": [0.1, 0.05]}, {**TANK["blocks"][0], "centroid": [0.16, 0.01]}],
    }
    case = emps.parse_case(two)
    assert [round(water_depth(case, b), 12) for b in case.all_blocks] == [0.1, 0.1, 0.06]
    assert [round(slip_filter_time(case, b), 12) for b in case.all_blocks] == [0.02, 0.02, 0.012]
    assert [b["slip_filter_time"] for b in core_config(case)["blocks"]] == pytest.approx([0.02, 0.02, 0.012])
    paper = emps.parse_case({**two, "numerics": {"model": "paper"}})
    assert [slip_filter_time(paper, b) for b in paper.all_blocks] == [0.0, 0.0, 0.0]
    typed = emps.parse_case({**TANK, "blocks": [{**TANK["blocks"][0], "slip_filter_time": 0.05}]})
    assert slip_filter_time(typed, typed.all_blocks[0]) == 0.05


def test_the_derived_slip_filter_times_of_the_block_cases_by_hand():
    """2 H / c at c = 10 m/s: incline_friction H = 0.15 m of water over the bed, sinking_block
    0.42 m (released at the surface, it comes to rest on the bed under that column);
    channel_friction's pool is level through the sill's crest, 0.215 m over the bed at s = 0.55 m,
    so at its block, s = 0.38 m on the bed of slope 0.4, it stands 0.215 − 0.4 × 0.17 = 0.147 m
    deep (the case typed 0.03 s, for H rounded to 0.15 m)."""
    for folder, tau in (("incline_friction", 0.03), ("channel_friction", 0.0294), ("sinking_block", 0.084)):
        case = emps.load_case(VALIDATION / folder / "case.toml")
        assert slip_filter_time(case, case.all_blocks[0]) == pytest.approx(tau, abs=1e-9), folder


def test_check_says_where_each_value_came_from():
    case = emps.parse_case(_with({"artificial_viscosity": 0.01}), "c.toml")
    origin = {key: how for key, _, how in numerical_keys(case)}
    assert origin["numerics.model"] == "the default"
    assert origin["numerics.artificial_viscosity"] == "the case file"
    assert origin["numerics.weight"] == "model 'emps'"
    assert origin["numerics.influence_radius"].startswith("derived")
    assert origin["blocks[0].slip_filter_time"].startswith("derived: 2 H / c")
    r = subprocess.run(
        [sys.executable, "-m", "emps.cli", "check", str(CASES / "paper" / "case1.toml")], capture_output=True, text=True, timeout=600
    )
    assert r.returncode == 0, r.stderr
    assert 'numerics.model                = "paper"                the case file' in r.stdout, r.stdout


def test_a_run_names_its_model_in_its_status_and_summary(tmp_path):
    for model in NUMERICAL_MODELS:
        out = tmp_path / model
        run_case(emps.parse_case(_with({"model": model, "particle_spacing": 0.01, "time_step": 4e-4})), out, progress=False)
        assert json.loads((out / "status.json").read_text())["model"] == model
        assert json.loads((out / "summary.json").read_text())["model"] == model

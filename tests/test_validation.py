"""The validation cases, one folder each under `validation/`, at their spacing and at half of it,
and the full sets (`make validate`): each runs its case, compares it with its reference (analytic,
or measured data with provenance) and must pass every check; the reason for each bound is written
beside it in the folder's `compare.py` and README. Their quick versions run in `make test` as
`emps validate --quick` (tests/test_validate.py). Plots and `report.json` go to
`results/validation/<case>/`, `<case>_l0_over_2/` and `<case>_full/`."""

from __future__ import annotations

import pytest
import tomllib

from conftest import VALIDATION
from emps import validation

FOLDERS = validation.folders(VALIDATION)

#: Cases known to fail at a resolution, with what was measured: the run still goes, and the test
#: fails the day the case passes (strict), so that the mark goes with the fix.
KNOWN_FAILURES = {
    ("dambreak", 2): "at l0/2 the front leads Table 2 by up to 19.2 % (at T = 1.43; 14.7 % at l0) and the residual height "
    "stays 0.022 off Table 6 (the bound shrinks to 0.017 with the spacing): the front's early lead grows with "
    "resolution, so it is no discretisation error; the comparison is to be made on the front's speed and with the "
    "gate's opening time (see validation/dambreak/README.md)",
    ("lobovsky", 2): "at l0/2 the levels at H1–H4 are 0.014, 0.019, 0.016, 0.019 H off on average up to T = 6 against "
    "a bound of 2 l0 / H = 0.017 (0.013–0.022 H at l0, bound 0.033): the error hardly falls with the spacing, the model's "
    "column draining ahead of the measured one as the dam break's front leads (the gate's opening; see "
    "validation/lobovsky/README.md)",
    ("buchner", 1): "the pressure 0.16 m up the far wall reaches 0.1 ρ g H 13 % late and its window means over T = 3–5.5 are "
    "up to 0.33 ρ g H under the measured ones (bounds 5 % and 0.1 ρ g H; see validation/buchner/README.md)",
    ("buchner", 2): "at l0/2 the pressure 0.16 m up the far wall reaches 0.1 ρ g H 11 % late and its window means are up "
    "to 0.37 ρ g H under the measured ones, more than at l0 (see validation/buchner/README.md)",
}


def test_every_validation_folder_is_complete():
    assert {f.name for f in FOLDERS} >= {
        "dambreak",
        "still_water",
        "floating_block",
        "resting_block",
        "short_channel",
        "block_noise",
        "rising_block",
        "uplift",
        "lattice_potential",
        "sinking_block",
        "incline_friction",
        "channel_friction",
        "hydraulic_jump",
        "channel_regimes",
        "lobovsky",
        "standing_wave",
        "buchner",
    }
    for folder in FOLDERS:
        for part in ("case.toml", "README.md", "compare.py"):
            assert (folder / part).is_file(), f"{folder.name} has no {part}"


def _leaves(table: dict, prefix: str = ""):
    """(dotted key, value) of every value of a TOML table that is not itself a table; an array of
    tables counts by entry (`blocks[0].centroid`)."""
    for key, value in table.items():
        if isinstance(value, dict):
            yield from _leaves(value, f"{prefix}{key}.")
        elif isinstance(value, list) and value and all(isinstance(v, dict) for v in value):
            for k, v in enumerate(value):
                yield from _leaves(v, f"{prefix}{key}[{k}].")
        else:
            yield f"{prefix}{key}", value


@pytest.mark.parametrize("folder", [f for f in FOLDERS if validation.has_quick_version(f)], ids=lambda f: f.name)
def test_a_quick_version_is_a_valid_case_and_each_of_its_keys_changes_the_case(folder):
    base = dict(_leaves(validation.folder_case(folder).model_dump(mode="json", exclude_none=True)))
    quick = dict(_leaves(validation.folder_case(folder, quick=True).model_dump(mode="json", exclude_none=True)))
    over = dict(_leaves(tomllib.loads((folder / "quick.toml").read_text())))
    assert over, "an empty quick.toml"
    for key, value in over.items():
        assert quick[key] == value, f"{key} of quick.toml is not in the quick version"
        assert base.get(key) != value, f"{key} = {value!r} of quick.toml is the case's own"
    assert {k for k in quick if quick[k] != base.get(k)} == set(over), "the quick version differs from its case in other keys"


RESOLUTIONS = [pytest.param(1, id="l0"), pytest.param(2, id="l0/2")]


@pytest.mark.slow
@pytest.mark.parametrize("resolution", RESOLUTIONS)
@pytest.mark.parametrize("folder", FOLDERS, ids=lambda f: f.name)
def test_the_case_matches_its_reference(folder, resolution, results, request):
    """The case at its spacing and at half of it: the same bounds, those in spacings tighter at
    the finer spacing."""
    if resolution == 1 and not validation.has_quick_version(folder):
        pytest.skip("the quick version, in make test, is the case itself")
    known = KNOWN_FAILURES.get((folder.name, resolution))
    if known:
        request.applymarker(pytest.mark.xfail(reason=known, strict=True))
    name = folder.name if resolution == 1 else f"{folder.name}_l0_over_{resolution}"
    out = results / "validation" / name
    report = validation.load(folder).run(out, resolution)
    print(report.text())
    assert report.checks, "a validation case with no check"
    assert report.passed, "\n".join(c.line() + "\n    (" + c.reason + ")" for c in report.failures())
    assert (out / "report.json").is_file() and all(p.is_file() for p in report.files)


#: Folders whose `compare.py` has a set of runs beyond its quick one (`FULL`), run at l0 by `make validate`.
FULL_SETS = ["incline_friction", "channel_friction", "rising_block", "sinking_block", "hydraulic_jump", "channel_regimes"]


@pytest.mark.slow
@pytest.mark.parametrize("name", FULL_SETS)
def test_the_full_set_matches_its_reference(name, results, request):
    known = KNOWN_FAILURES.get((name, "full"))
    if known:
        request.applymarker(pytest.mark.xfail(reason=known, strict=True))
    module = validation.load(VALIDATION / name)
    report = module.run(results / "validation" / f"{name}_full", 1, module.FULL)
    print(report.text())
    assert report.passed, "\n".join(c.line() + "\n    (" + c.reason + ")" for c in report.failures())

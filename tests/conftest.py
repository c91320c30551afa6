"""Shared helpers: the repository's folders and a place for each test's comparison plot."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import pytest
import tomllib
from filelock import FileLock

import emps

ROOT = Path(__file__).resolve().parents[1]
CASES = ROOT / "cases"
VALIDATION = ROOT / "validation"
RESULTS = ROOT / "results"


@pytest.fixture
def results() -> Path:
    """`results/` at the repository root, where validation tests write their plots."""
    RESULTS.mkdir(exist_ok=True)
    return RESULTS


@pytest.fixture(scope="session")
def once(tmp_path_factory, worker_id) -> Callable[[str, Callable[[Path], None]], Path]:
    """`once(name, make)`: the folder `name` that `make(folder)` fills, made once for the whole test
    run by whichever test process asks first (the others wait on its lock), for outputs that
    several tests read. The processes of `-n` share the parent of their temporary folders."""
    base = tmp_path_factory.getbasetemp()
    shared = base if worker_id == "master" else base.parent

    def made(name: str, make: Callable[[Path], None]) -> Path:
        folder = shared / name
        with FileLock(str(shared / f"{name}.lock")):
            if not (shared / f"{name}.done").exists():
                make(folder)
                (shared / f"{name}.done").touch()
        return folder

    return made


def case_with(path: Path, **changes: dict) -> emps.Case:
    """A shipped case with some sections' keys replaced: `case_with(p, case={"end_time": 0.1})`."""
    data = tomllib.loads(path.read_text())
    for section, values in changes.items():
        data.setdefault(section, {}).update(values)
    return emps.parse_case(data, str(path))


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """The long runs first (the quick validation, `make test`'s longest; the validation cases of
    `make validate`, the rising block's the longest), so that the processes of `-n auto --dist
    worksteal` do not end on one of them while the other has nothing left to do (an idle process
    takes over the other's pending tests)."""

    def rank(item: pytest.Item) -> int:
        if item.name == "test_the_quick_validation_passes_and_writes_one_report":
            return 0
        if item.path.name != "test_validation.py":
            return 2
        return 0 if "rising_block" in item.nodeid else 1

    items.sort(key=rank)

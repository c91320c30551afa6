"""A value of the wrong type is refused with its key, never coerced. Generated from the schema: every
key of every shipped case and sweep file is given a value of each wrong type (a boolean, a string,
an array, a table, a number where text is asked, an array of the wrong length or element type),
and each must be refused with its own key named. A key added to the schema later is covered
without editing this test."""

from __future__ import annotations

import shutil
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
import tomli_w
import tomllib

import emps
from conftest import CASES, ROOT
from emps import reference
from emps.sweepfile import SweepFile, load_sweep

SHIPPED = sorted([*CASES.rglob("*.toml"), *(ROOT / "validation").rglob("*.toml")])
#: The case files (a validation folder's `quick.toml` is keys over its case, checked with it:
#: tests/test_validation.py).
CASE_FILES = [p for p in SHIPPED if "case" in tomllib.loads(p.read_text()) and p.name != "quick.toml"]
SWEEP_FILES = [p for p in SHIPPED if "sweep" in tomllib.loads(p.read_text())]


def _node(raw: dict, defs: dict) -> dict:
    node, _ = reference._optional(raw)
    return reference._resolve(node, defs)


def wrong_values(node: dict, defs: dict) -> list[Any]:
    """Values of every wrong type for a key of schema `node`."""
    kind = node.get("type")
    if "enum" in node or "const" in node or kind == "string":
        return [1, 1.5, True, ["text"], {"v": "text"}]
    if kind == "number":
        return [True, "1.0", [1.0], {"v": 1.0}]
    if kind == "integer":
        return [True, "3", 3.5, [3], {"v": 3}]
    if kind == "boolean":
        return [1, "true", [True], {"v": True}]
    if kind == "array":
        items = _node(node.get("items", {}), defs)
        good = {"number": 1.0, "integer": 1, "boolean": True, "string": "text", "array": [1.0, 1.0]}.get(
            items.get("type"), items.get("enum", ["x"])[0] if "enum" in items else 1.0
        )
        out: list[Any] = [1.0, True, "text", {"v": good}]
        out += [[w] for w in wrong_values(items, defs)[:2]]  # a wrong element
        if node.get("minItems") and node.get("minItems") == node.get("maxItems"):
            out += [[good] * (node["minItems"] - 1), [good] * (node["minItems"] + 1)]  # a wrong length
        return out
    raise AssertionError(f"no wrong values for a key of schema {node}")


def leaves(data: dict, node: dict, defs: dict, path: str = "") -> Iterator[tuple[str, tuple, dict]]:
    """(key as the errors name it, where it is in `data`, its schema) for every value in `data`."""
    for key, value in data.items():
        raw = node["properties"][key]
        sub = _node(raw, defs)
        name = f"{path}.{key}" if path else key
        if "properties" in sub and isinstance(value, dict):
            for k, loc, n in leaves(value, sub, defs, name):
                yield k, (key, *loc), n
        elif sub.get("type") == "array" and "properties" in _node(sub.get("items", {}), defs) and isinstance(value, list):
            for i, item in enumerate(value):
                for k, loc, n in leaves(item, _node(sub["items"], defs), defs, f"{name}[{i}]"):
                    yield k, (key, i, *loc), n
        elif "properties" not in sub and "object" in (sub.get("type"), _node(sub.get("items", {}), defs).get("type")):
            continue  # a sweep's fixed, vary and runs: case keys, checked below by theirs
        else:
            yield name, (key,), sub


def replaced(data: dict, loc: tuple, value: Any) -> dict:
    out = tomllib.loads(tomli_w.dumps(data))
    node = out
    for step in loc[:-1]:
        node = node[step]
    node[loc[-1]] = value
    return out


def names_its_key(exc: emps.CaseError, key: str) -> bool:
    return exc.key == key or exc.key.startswith(key + "[") or exc.key.startswith(key + ".")


@pytest.mark.parametrize("path", CASE_FILES, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_key_of_a_shipped_case_refuses_every_wrong_type(path: Path):
    data = tomllib.loads(path.read_text())
    case_schema = reference.json_schema()
    defs = case_schema["$defs"]
    emps.parse_case(data, str(path))  # the file as shipped is valid
    checked = 0
    for key, loc, node in leaves(data, case_schema, defs):
        for wrong in wrong_values(node, defs):
            with pytest.raises(emps.CaseError) as refused:
                emps.parse_case(replaced(data, loc, wrong), str(path))
            assert names_its_key(refused.value, key), f"{key} = {wrong!r}: {refused.value}"
            assert str(path) in str(refused.value)
            checked += 1
    assert checked >= 20, f"only {checked} wrong values tried"


def _load_sweep(tmp_path: Path, source: Path, data: dict) -> None:
    """Loads the sweep `data` (of the file `source`) beside a copy of its base case."""
    base = source.parent / tomllib.loads(source.read_text())["sweep"]["base"]
    shutil.copy(base, tmp_path / base.name)
    if data["sweep"]["base"] == base.name or isinstance(data["sweep"]["base"], str):
        data = {**data, "sweep": {**data["sweep"], "base": base.name}}
    file = tmp_path / source.name
    file.write_text(tomli_w.dumps(data))
    load_sweep(file)


@pytest.mark.parametrize("path", SWEEP_FILES, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_key_of_a_shipped_sweep_refuses_every_wrong_type(path: Path, tmp_path: Path):
    data = tomllib.loads(path.read_text())
    sweep_schema = reference.json_schema(SweepFile)
    defs = sweep_schema["$defs"]
    checked = 0
    for key, loc, node in leaves(data, sweep_schema, defs):
        for wrong in wrong_values(node, defs):
            with pytest.raises(emps.CaseError) as refused:
                _load_sweep(tmp_path, path, replaced(data, loc, wrong))
            assert names_its_key(refused.value, key), f"{key} = {wrong!r}: {refused.value}"
            checked += 1
    # The case keys a sweep sets: a value of the wrong type makes its run's case invalid, and the
    # message names that case key; a range's bounds are the sweep's own keys.
    for table in ("fixed", "vary"):
        for case_key, value in data.get(table, {}).items():
            if isinstance(value, dict):
                for bound in value:
                    changed = replaced(data, (table, case_key, bound), True)
                    with pytest.raises(emps.CaseError) as refused:
                        _load_sweep(tmp_path, path, changed)
                    assert refused.value.key == f"{table}.{case_key}.{bound}", str(refused.value)
                    checked += 1
                continue
            example = value[0] if table == "vary" else value
            for wrong in wrong_values(_schema_of(example), {}):
                changed = replaced(data, (table, case_key), [wrong] if table == "vary" else wrong)
                with pytest.raises(emps.CaseError) as refused:
                    _load_sweep(tmp_path, path, changed)
                assert f"'{case_key}'" in str(refused.value), str(refused.value)
                checked += 1
    for case_key, value in (data.get("runs") or [{}])[0].items():
        for wrong in wrong_values(_schema_of(value), {}):
            with pytest.raises(emps.CaseError) as refused:
                _load_sweep(tmp_path, path, replaced(data, ("runs", 0, case_key), wrong))
            # An array's wrong element is named with its index (geometry.water[0].y[0]).
            assert f"'{case_key}'" in str(refused.value) or f"'{case_key}[" in str(refused.value), str(refused.value)
            checked += 1
    assert checked >= 10, f"only {checked} wrong values tried"


def _schema_of(value: Any) -> dict:
    """The schema of a key whose valid value `value` is: the type it has."""
    if isinstance(value, list):
        return {"type": "array", "items": _schema_of(value[0]) if value else {"type": "number"}}
    kinds = ((bool, "boolean"), (str, "string"), (int, "number"), (float, "number"))
    return {"type": next(name for kind, name in kinds if isinstance(value, kind))}

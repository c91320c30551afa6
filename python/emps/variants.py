"""Variants of a validated case, each validated again: the case at a finer spacing (the same
Courant numbers), with another contact model, or a case file's table with another's keys over it
(a validation folder's quick version, a sweep's combination)."""

from __future__ import annotations

from .case import Case, parse_case


def overlaid(base: dict, over: dict) -> dict:
    """`base` with the keys of `over` set: tables merged key by key, arrays of tables entry by entry
    (the first entry of `over` onto the first of `base`, and so on), every other value replaced."""
    merged = dict(base)
    for key, value in over.items():
        old = merged.get(key)
        if isinstance(value, dict) and isinstance(old, dict):
            merged[key] = overlaid(old, value)
        elif isinstance(value, list) and isinstance(old, list) and all(isinstance(v, dict) for v in value + old):
            merged[key] = [overlaid(o, v) for o, v in zip(old, value)] + old[len(value) :]
        else:
            merged[key] = value
    return merged


def refined(case: Case, refinement: int) -> Case:
    """`case` with its particle spacing divided by `refinement`, and with it the influence radius,
    the collision distance and the time step (the same Courant numbers): the same physics at a
    finer resolution."""
    if refinement == 1:
        return case
    data = case.model_dump(mode="json", exclude_none=True)
    n = data["numerics"]
    for key in ("particle_spacing", "influence_radius", "collision_distance", "time_step"):
        if key in n:
            n[key] = n[key] / refinement
    data["case"]["name"] = f"{case.case.name}_l0_over_{refinement}"
    return parse_case(data, case.source)


def with_contact_model(case: Case, model: str) -> Case:
    """`case` with the contact model `model` (`"paper"` or `"dem"`), its other contact keys kept."""
    if model == case.contact.model:
        return case
    data = case.model_dump(mode="json", exclude_none=True)
    data["contact"]["model"] = model
    return parse_case(data, case.source)

"""The key reference of `docs/reference/case.md` and the JSON Schemas in docs/ are generated from
the case schema: these fail when either is stale (regenerate with `emps schema`)."""

from __future__ import annotations

from conftest import ROOT
from emps import reference
from emps.sweepfile import SweepFile


def test_the_key_reference_page_holds_the_generated_one():
    text = (ROOT / "docs" / "reference" / "case.md").read_text()
    assert reference.generated_section(text) == reference.markdown(), (
        "docs/reference/case.md's case-file keys are stale: `emps schema --markdown`"
    )


def test_the_json_schemas_in_docs_are_the_generated_ones():
    assert (ROOT / "docs" / "case.schema.json").read_text() == reference.json_text(), "`emps schema > docs/case.schema.json`"
    assert (ROOT / "docs" / "sweep.schema.json").read_text() == reference.json_text(SweepFile), (
        "`emps schema --sweep > docs/sweep.schema.json`"
    )


def test_every_key_of_the_schema_has_a_description():
    for title, section in reference._sections(reference.json_schema()):
        for key, node in section["properties"].items():
            assert node.get("description"), f"{title} {key} has no description"

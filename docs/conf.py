"""Sphinx configuration of the emps documentation (`make docs` builds it into `docs/_build/html`).

Pages are Markdown (MyST). The case-file reference (`reference/case.md`) holds the key reference
generated from the case schema (`emps schema --markdown`; tests/test_schema.py fails while it is
stale), and the Python API reference is generated from the package's docstrings (autodoc).
"""

from __future__ import annotations

import emps

project = "emps"
author = "the emps developers"
release = emps.__version__
extensions = ["myst_parser", "sphinx.ext.autodoc"]
source_suffix = {".md": "markdown"}
root_doc = "index"
exclude_patterns = ["_build"]
html_theme = "furo"
html_title = f"emps {release}"
myst_heading_anchors = 3
autodoc_member_order = "bysource"
autodoc_typehints = "description"

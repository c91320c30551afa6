# emps: the two commands are `make paper` and `make test`; both bootstrap what they need.
SHELL := /bin/bash
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.emps-installed
SOURCES := $(shell find crates python -name '*.rs' -o -name '*.py' -o -name 'Cargo.toml') pyproject.toml Cargo.toml

.PHONY: all test lint test-rust test-python validate validation-report demo bench paper docs clean

all: $(STAMP)

$(PY):
	python3 -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip

# Build the Rust core in release mode and install the package (with the extras the tests use:
# test, dask, parquet, docs) into the venv.
$(STAMP): $(PY) $(SOURCES)
	$(PY) -m pip install --quiet "maturin>=1.7,<2"
	$(VENV)/bin/maturin build --release --quiet --out build/wheels
	$(PY) -m pip install --quiet --force-reinstall --no-deps build/wheels/emps-*.whl
	$(PY) -m pip install --quiet "$$(ls build/wheels/emps-*.whl | head -1)[test,dask,parquet,docs]"
	touch $(STAMP)

# Everything CI runs (`.ci/run`): the lints, the Rust unit tests and the Python suite (with
# `emps validate --quick`: the quick versions of the validation cases); `make validate` runs the
# long ones.
test: lint test-rust test-python

# Formatting, lints and the core's module layering (no import cycle).
lint: $(STAMP)
	cargo fmt --all --check
	cargo clippy --release --all-targets --quiet -- -D warnings
	$(VENV)/bin/ruff check --quiet .
	$(VENV)/bin/ruff format --check --quiet .
	$(PY) tools/module_deps.py
	$(PY) tools/project_words.py

test-rust:
	cargo test --release -p emps-core

# One test process per core, each simulation on one thread (a simulation's own threads are
# tested by tests/test_determinism.py, which runs a case on one and on two).
test-python: $(STAMP)
	RAYON_NUM_THREADS=1 $(PY) -m pytest -q -m "not slow" -n auto --dist worksteal --durations=15

# The validation cases at full length, at their spacing and at half of it, and the full sets
# (before a release): `emps validate` writes results/validation/report.md (resumable; exit 1
# while a case fails or an error grows from l0 to l0/2). `$(PY) -m pytest -m slow` runs the same with the known failures marked.
validate: $(STAMP)
	$(VENV)/bin/emps validate --out results/validation

# The last `make validate`'s report and the plots it shows into docs/validation/full (the
# documentation's copy, linked from the README); the runs' frames and series stay in results/.
validation-report:
	$(PY) tools/publish_report.py results/validation docs/validation/full

# The documentation site (Sphinx, MyST pages, the Furo theme) into docs/_build/html; warnings
# (a broken link, a page outside the contents) are errors. tests/test_docs.py builds it too.
docs: $(STAMP)
	$(VENV)/bin/sphinx-build -W --keep-going -q -b html docs docs/_build/html

demo: $(STAMP)
	$(VENV)/bin/emps run validation/dambreak/case.toml --out results/dambreak

bench: $(STAMP)
	$(PY) bench/bench.py
	$(PY) bench/cluster.py

# The paper's four-case study at full resolution and duration: figures and table in results/paper/.
paper: $(STAMP)
	$(VENV)/bin/emps study cases/paper --out results/paper

clean:
	rm -rf $(VENV) build target results docs/_build

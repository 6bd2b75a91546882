# The two commands: `make study` and `make test`. Both create .venv when missing and
# reinstall the project into it whenever pyproject.toml changed. `make docs` builds the documentation site.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
export MUJOCO_GL ?= egl
export MPLBACKEND ?= Agg
# Material for MkDocs prints a banner about its successor on every build; the build's own warnings still show.
export NO_MKDOCS_2_WARNING ?= 1

.PHONY: study test test-fast docs lint bench clean

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test,video,dask,docs]'
	touch $(STAMP)

study: $(STAMP)
	$(BIN)/mjws study --out renders
	$(BIN)/mjws place ur5e examples/cell/tasks.csv --scene examples/cell/cell.xml --z 0.75 \
		--region -0.35 0.45 -0.55 0.55 --plots renders/placement -o renders/placement/placement.json || test $$? -eq 1
	$(BIN)/python tools/gallery.py --renders renders

test: $(STAMP)
	$(BIN)/ruff check src tests benchmarks examples tools
	$(BIN)/ruff format --check src tests benchmarks examples tools
	$(BIN)/mypy
	$(BIN)/python -m pytest -q
	$(MAKE) --no-print-directory docs

# The documentation site (docs/, mkdocs.yml) into site/; any warning (a broken link, an unreadable docstring,
# a cross-reference to nothing) fails it.
docs: $(STAMP)
	$(BIN)/python -m mkdocs build --strict --site-dir site

# The edit loop: lint, types and the tests not marked slow (CI runs `make test`: everything, the docs build too).
test-fast: $(STAMP)
	$(BIN)/ruff check src tests benchmarks examples tools
	$(BIN)/ruff format --check src tests benchmarks examples tools
	$(BIN)/mypy
	$(BIN)/python -m pytest -q -m "not slow"

bench: $(STAMP)
	$(BIN)/python benchmarks/fk.py

clean:
	rm -rf $(VENV) build dist site .pytest_cache .mypy_cache .ruff_cache

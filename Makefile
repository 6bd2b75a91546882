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
# pytest workers (pytest-xdist): one per CPU by default; each runs its kernels on its share of the CPUs
# (tests/conftest.py). `make test TEST_WORKERS=0` runs the tests in this one process.
TEST_WORKERS ?= auto

.PHONY: study test test-fast docs lint bench clean

# The install: uv (from PyPI, into the venv) installs the project and its extras and compiles their bytecode on every
# CPU (from a fresh clone on the 2-core AMD EPYC Zen 3: pip 52 s, uv 25 s; docs/performance.md); where uv cannot
# be installed or fails, pip does it. `make INSTALLER=pip` uses pip only.
INSTALLER ?= uv
EXTRAS := .[test,video,dask,docs,view]

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	if [ "$(INSTALLER)" = uv ] && $(BIN)/python -m pip install --quiet 'uv>=0.5' \
		&& $(BIN)/uv pip install --quiet --python $(BIN)/python --compile-bytecode -e '$(EXTRAS)'; then :; else \
		$(BIN)/python -m pip install --quiet --upgrade pip && $(BIN)/python -m pip install --quiet -e '$(EXTRAS)'; fi
	touch $(STAMP)

study: $(STAMP)
	$(BIN)/mjws study --out renders
	$(BIN)/mjws place ur5e examples/cell/tasks.csv --scene examples/cell/cell.xml --z 0.75 \
		--region -0.35 0.45 -0.55 0.55 --plots renders/placement -o renders/placement/placement.json || test $$? -eq 1
	$(BIN)/mjws compare panda iiwa14 ur5e ur10e gen3 --out renders/compare
	$(BIN)/python tools/gallery.py --renders renders

# mypy (one CPU, ~15 s cold) runs beside pytest, its report printed after the tests': both must pass.
test: $(STAMP)
	$(BIN)/ruff check src tests benchmarks examples tools
	$(BIN)/ruff format --check src tests benchmarks examples tools
	@echo "$(BIN)/mypy (beside pytest) && $(BIN)/python -m pytest -q -n $(TEST_WORKERS) --dist loadgroup"
	@$(BIN)/mypy > $(VENV)/mypy.log 2>&1 & types=$$!; \
	$(BIN)/python -m pytest -q -n $(TEST_WORKERS) --dist loadgroup; tests=$$?; \
	wait $$types; typed=$$?; cat $(VENV)/mypy.log; \
	if [ $$typed -ne 0 ]; then echo "make test: mypy failed"; fi; \
	if [ $$tests -ne 0 ] || [ $$typed -ne 0 ]; then exit 1; fi

# The documentation site (docs/, mkdocs.yml) into site/; any warning (a broken link, an unreadable docstring,
# a cross-reference to nothing) fails it. `make test` builds it too, as one of its tests
# (tests/test_docs.py::test_the_site_builds_without_warnings: the same command, into a temporary folder).
docs: $(STAMP)
	$(BIN)/python -m mkdocs build --strict --site-dir site

# The edit loop, under a minute warm: lint, types and the tests neither slow nor heavy (tests/heavy.txt: the
# ones over a quarter of a second). CI runs `make test`: everything, the docs build (a test) too.
test-fast: $(STAMP)
	$(BIN)/ruff check src tests benchmarks examples tools
	$(BIN)/ruff format --check src tests benchmarks examples tools
	$(BIN)/mypy
	$(BIN)/python -m pytest -q -n $(TEST_WORKERS) --dist loadgroup -m "not slow and not heavy"

bench: $(STAMP)
	$(BIN)/python benchmarks/fk.py

clean:
	rm -rf $(VENV) build dist site .pytest_cache .mypy_cache .ruff_cache

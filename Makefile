# One entry point for people and CI. Every target sets up what it needs on a fresh machine.
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
OUT ?= reports/out

.PHONY: setup browser test test-fast lint docs warm paper readme bench clean

EXTRAS := study,test,dev,docs,ik-peers

# uv resolves and installs the same versions as pip in about a fifth of the time (~20 s
# instead of ~70 s on a fresh machine); pip takes over if uv cannot be had or fails.
# --native-tls: uv trusts the system's certificates, as pip does here.
$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	{ $(BIN)/pip install --quiet uv && \
	  $(BIN)/uv pip install --quiet --native-tls --python $(BIN)/python -e '.[$(EXTRAS)]' pip --upgrade-package pip; } || \
	{ $(BIN)/pip install --quiet --upgrade pip && $(BIN)/pip install --quiet -e '.[$(EXTRAS)]'; }
	touch $(STAMP)

setup: $(STAMP)

# Debian's Chromium for the replay browser test (root on CI; sudo elsewhere).
browser:
	@command -v chromium >/dev/null 2>&1 || { \
	  SUDO=$$( [ "$$(id -u)" = 0 ] || echo sudo ); \
	  $$SUDO apt-get update -qq && $$SUDO apt-get install -y -qq chromium >/dev/null; }

lint: setup
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	$(BIN)/mypy

# The documentation site into site/ (open site/index.html): warnings, broken links and anchors
# are errors (mkdocs.yml: strict, validation).
docs: setup
	NO_MKDOCS_2_WARNING=1 $(BIN)/mkdocs build --strict --clean --site-dir site

# The whole suite on every core (pytest-xdist), with the slowest tests listed at the end.
# loadgroup sends each worker one test at a time (the tests of one xdist_group together),
# in the order tests/conftest.py gives them.
# The browser install (mostly waiting on the package mirror), the lint, the docs build and the
# numba cache's warm-up run side by side first, each one's output kept whole.
JOBS ?= auto
DURATIONS ?= 30
test: setup
	$(MAKE) --no-print-directory --output-sync=target -j4 browser lint docs warm
	$(BIN)/python -m pytest -q -n $(JOBS) --dist loadgroup --no-loadscope-reorder --durations=$(DURATIONS)

# The inner loop: no lint, no closed-loop studies, no browser, no cold-compile test, no Dask
# cluster and no killed workers (make test runs them all).
test-fast: setup
	$(BIN)/python -m pytest -q -n $(JOBS) -m "not slow and not browser and not processes"

# numba's cache filled by two processes that compile different kernels (tests/warm_numba.py):
# on a fresh machine ~110 s, instead of the suite's workers compiling the same ones side by side.
warm: setup
	$(BIN)/python tests/warm_numba.py

paper: setup
	$(BIN)/cgactl study run paper --out $(OUT)

# The README's results section, docs/results/*.csv and docs/img/ from the full run in $(OUT)
# (finished cases are reused, so after `make paper` this only rebuilds the report).
readme: paper
	$(BIN)/python -m cgactl.reports.readme_results --out $(OUT)

bench: setup
	$(BIN)/pip install --quiet -e '.[bench]'
	for b in benchmarks/bench_*.py; do echo "== $$b"; $(BIN)/python $$b || exit 1; done

clean:
	rm -rf $(VENV) reports/out site .pytest_cache .mypy_cache .ruff_cache .hypothesis

# Two entry points: `make run` and `make test`. Both create .venv on first use.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
# the suite runs on every core (pytest-xdist), a test file per worker at a time so that the
# kernels a file compiles are compiled once, the longest files first (tests/conftest.py);
# PYTEST_WORKERS=0 runs it in one process
PYTEST_WORKERS ?= auto

.PHONY: run test bench clean

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test]'
	touch $(STAMP)

run: $(STAMP)
	$(BIN)/fsmrac run configs/challenge.yaml

test: $(STAMP)
	$(BIN)/python -m pytest -q -n $(PYTEST_WORKERS) --dist loadfile --no-loadscope-reorder
	$(BIN)/fsmrac batch configs/ci/*.yaml --junit results/junit.xml --out results/batch --no-progress

bench: $(STAMP)
	$(BIN)/python benchmarks/bench.py --suite

clean:
	rm -rf $(VENV) results/*/ .pytest_cache

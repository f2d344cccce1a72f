# Set-up and the two jobs of the README. Everything installs into .venv.
VENV ?= .venv
PYTHON ?= python3
BIN := $(VENV)/bin

.PHONY: run check-library test test-slow test-all lint bench docs clean

$(BIN)/.installed: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e ".[test,dev]"
	$(BIN)/python -m modcad.verify.precompile  # compile the statics kernels once, into numba's cache
	touch $@

## run: the design studio on http://127.0.0.1:8080 (designs you save go to workspace/)
run: $(BIN)/.installed
	$(BIN)/modcad studio --workspace workspace --port $(or $(PORT),8080)

## check-library: list the standard library, verify every design and behavior, render every design into renders/
check-library: $(BIN)/.installed
	$(BIN)/modcad library
	for name in $$($(BIN)/modcad library --names); do $(BIN)/modcad verify $$name --all-behaviors || exit 1; done
	$(BIN)/modcad render --all -o renders

## test: the default test suite (every test not marked slow; a few minutes on two cores)
test: $(BIN)/.installed
	$(BIN)/python -m pytest -m "not slow"

## test-slow: the tests marked slow (the command line, a browser, long simulations); CI runs them after `test`
test-slow: $(BIN)/.installed
	$(BIN)/python -m pytest -m slow

## test-all: every test
test-all: $(BIN)/.installed
	$(BIN)/python -m pytest

lint: $(BIN)/.installed
	$(BIN)/ruff check src tests benchmarks examples
	$(BIN)/mypy src

bench: $(BIN)/.installed
	for script in benchmarks/*.py; do echo "== $$script"; $(BIN)/python $$script; done

## docs: the library pictures shown in the README
docs: $(BIN)/.installed
	$(BIN)/modcad render --all -o docs/library

clean:
	rm -rf $(VENV) renders .pytest_cache test-output

# Two entry points: `make demo` and `make test`. Both build .venv on a fresh machine.
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
export MPLBACKEND := Agg

.PHONY: demo test lint typecheck pytest docs bench clean

$(BIN)/python:
	$(PY) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade "pip>=25.1"

# Runtime install: the library with its plotting, CLI and simulator extras.
$(VENV)/.demo-stamp: $(BIN)/python pyproject.toml
	$(BIN)/pip install -q -e ".[plot,cli,sim]"
	touch $@

# Development install: every extra plus the dev dependency group (linters, test tools, cross-check packages).
$(VENV)/.dev-stamp: $(BIN)/python pyproject.toml
	$(BIN)/pip install -q -e ".[testing,plot,cli,sim,perception,distributed,gym,knots,docs]" --group dev
	touch $@

demo: $(VENV)/.demo-stamp
	$(BIN)/python -m knotgraph demo --output demo-output

lint: $(VENV)/.dev-stamp
	$(BIN)/ruff check src tests benchmarks examples docs
	$(BIN)/ruff format --check src tests benchmarks examples docs

typecheck: $(VENV)/.dev-stamp
	$(BIN)/mypy src

pytest: $(VENV)/.dev-stamp
	$(BIN)/python -m pytest

docs: $(VENV)/.dev-stamp
	$(BIN)/sphinx-build -W --keep-going -q -b html docs docs/_build/html

test: lint typecheck pytest docs

bench: $(VENV)/.dev-stamp
	$(BIN)/python benchmarks/bench_polylines.py
	$(BIN)/python benchmarks/bench_planner.py

clean:
	rm -rf $(VENV) docs/_build docs/auto_examples docs/gen_modules demo-output

# The two commands of the README's Quick start, and a few more.
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: setup run test lint bench clean

$(STAMP): pyproject.toml
	$(PY) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e '.[dev]'
	touch $(STAMP)

setup: $(STAMP)

## Set up and run the main job: the simulated robot drives the default maze (lab3).
run: $(STAMP)
	$(BIN)/python -m mazebot_lab

## Set up and run the checks: lint, types, tests.
test: $(STAMP)
	$(BIN)/ruff check mazebot_lab hydra_plugins tests benchmarks calibration notebooks
	$(BIN)/mypy
	$(BIN)/pytest

lint: $(STAMP)
	$(BIN)/ruff check mazebot_lab hydra_plugins tests benchmarks calibration notebooks
	$(BIN)/ruff format --check mazebot_lab tests benchmarks
	$(BIN)/mypy

bench: $(STAMP)
	for b in benchmarks/bench_*.py; do $(BIN)/python $$b || exit 1; done

clean:
	rm -rf $(VENV) build dist *.egg-info outputs multirun

# The two commands of the README's Quick start, and a few more.
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
# bash for PIPESTATUS: an install that fails stops make, though its output is filtered
SHELL := /bin/bash
STAMP := $(VENV)/.installed

.PHONY: setup run test lint bench clean

$(STAMP): pyproject.toml setup.py mazebot_lab/sim/_kernels.c
	@echo "setting up $(VENV): mazebot_lab and its dependencies (hydra, pymunk, pandas, mcap,"
	@echo "foxglove-sdk, jupyter, opencv, ... see pyproject.toml); the first time takes a minute or two"
	$(PY) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install -e '.[dev]' | grep --line-buffered -E '^(Collecting|Successfully installed)'; \
		test $${PIPESTATUS[0]} -eq 0
	@touch $(STAMP) && echo "$(VENV) is ready"

setup: $(STAMP)

## Set up and run the main job: the simulated robot drives the default maze (lab3).
run: $(STAMP)
	$(BIN)/python -m mazebot_lab

## Set up and run the checks: lint, types, tests (on up to 4 cores; pytest -rs names every
## skipped test and why).
test: $(STAMP)
	$(BIN)/ruff check mazebot_lab hydra_plugins tests benchmarks calibration notebooks
	$(BIN)/mypy
	$(BIN)/pytest -rs -n auto --maxprocesses 4

lint: $(STAMP)
	$(BIN)/ruff check mazebot_lab hydra_plugins tests benchmarks calibration notebooks
	$(BIN)/ruff format --check mazebot_lab tests benchmarks
	$(BIN)/mypy

## Every benchmark (about 10 minutes quiet), then the DESIGN section 6 targets in one table.
bench: $(STAMP)
	$(BIN)/python benchmarks/run_all.py

clean:
	rm -rf $(VENV) build dist *.egg-info outputs multirun

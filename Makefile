# vla: make setup | make test | make lint | make demo | make bench
SHELL := /bin/bash
VENV := .venv
PY := $(VENV)/bin/python
# Python 3.12 is required (lerobot 0.6.1): the first interpreter that really is 3.12.
PYTHON ?= $(shell for p in python3.12 $$HOME/.pyenv/versions/3.12*/bin/python3.12 /usr/bin/python3.12 /usr/local/bin/python3.12; do \
	$$p -c 'import sys; assert sys.version_info[:2] == (3, 12)' >/dev/null 2>&1 && { echo $$p; break; }; done)
MENAGERIE_ROOT ?= $(shell [ -d ../shared/menagerie ] && cd ../shared/menagerie && pwd)
export MENAGERIE_ROOT
export MUJOCO_GL ?= egl
export LP_NUM_THREADS ?= 0
export HF_HUB_OFFLINE ?= 1
export WANDB_MODE ?= offline
PYTEST_ARGS ?= -n 2 --durations=15

.PHONY: setup test lint demo bench clean

$(VENV)/.installed: pyproject.toml constraints.txt
	@test -n "$(PYTHON)" || { echo "error: Python 3.12 not found: install python3.12 or pass PYTHON=/path/to/python3.12"; exit 2; }
	@test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -c constraints.txt -e '.[dev]'
	@touch $@

setup: $(VENV)/.installed

test: setup
	$(PY) -m pytest $(PYTEST_ARGS)

# The whole pipeline at CPU scale (configs/experiment/demo.yaml); a rerun reuses finished stages.
demo: setup
	$(VENV)/bin/vla pipeline experiment=demo

# Every performance number side by side (scripts/bench.py, short mode: under 15 min here) -> bench/results.md
bench: setup
	$(PY) scripts/bench.py $(BENCH_ARGS)

lint: setup
	$(VENV)/bin/ruff check vla tests scripts
	$(VENV)/bin/ruff format --check vla tests scripts

clean:
	rm -rf $(VENV) .pytest_cache

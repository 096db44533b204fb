# perchpipe: set-up and everyday commands. Two commands do all of the set-up:
#   make reproduce   create .venv if missing, install the pinned deps and perchpipe, run the workflow
#   make test        same environment, then the test suite
# The environment step is idempotent: a stamp file in .venv records the install, and it is redone
# only when requirements.lock or pyproject.toml changes (or .venv is deleted).

SHELL := /bin/bash
.DEFAULT_GOAL := help

PYTHON ?= $(shell command -v python3.11 2>/dev/null || command -v python3 2>/dev/null)
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.perchpipe-installed.stamp
JOBS ?= 2
# pip's own options (e.g. --quiet); pip is always told about the lock file as constraints
PIP_FLAGS ?= --disable-pip-version-check

.PHONY: help venv reproduce test bench lint report lock clean distclean

help:
	@echo "make reproduce  - set up .venv (if needed) and run the whole workflow (snakemake -j$(JOBS))"
	@echo "make test       - set up .venv (if needed) and run the test suite (pytest)"
	@echo "make bench      - run the benchmarks (bench/run.py)"
	@echo "make lint       - snakemake --lint"
	@echo "make report     - HTML report of all figures: results/report.html"
	@echo "make lock       - regenerate requirements.lock from the current .venv"
	@echo "make clean      - remove results/ and Snakemake's metadata (.snakemake/)"
	@echo "make distclean  - clean, and remove .venv too"

$(BIN)/python:
	@test -n "$(PYTHON)" || { echo "error: python3.11 (or python3 >= 3.11) not found on PATH" >&2; exit 1; }
	@$(PYTHON) -c 'import sys; sys.exit(0 if sys.version_info >= (3, 11) else 1)' || \
	  { echo "error: $(PYTHON) is Python < 3.11; perchpipe needs 3.11 or newer" >&2; exit 1; }
	$(PYTHON) -m venv $(VENV)

$(STAMP): $(BIN)/python requirements.lock pyproject.toml
	$(BIN)/python -m pip install $(PIP_FLAGS) -r requirements.lock
	$(BIN)/python -m pip install $(PIP_FLAGS) -c requirements.lock -e '.[test]'
	@touch $@

venv: $(STAMP)

reproduce: $(STAMP)
	$(BIN)/snakemake -j$(JOBS)

test: $(STAMP)
	$(BIN)/python -m pytest -q

bench: $(STAMP)
	$(BIN)/python bench/run.py

lint: $(STAMP)
	$(BIN)/snakemake --lint

report: $(STAMP)
	$(BIN)/snakemake --report results/report.html

# Pin the full resolved set of the current .venv (perchpipe itself excluded).
lock: $(BIN)/python
	@{ echo "# Exact pins of perchpipe's full dependency set (Python 3.11), used as pip constraints."; \
	   echo "# Regenerate with 'make lock' after changing dependencies in pyproject.toml."; \
	   $(BIN)/python -m pip freeze --exclude-editable | grep -v -i '^perchpipe[= @]'; } > requirements.lock.tmp
	@mv requirements.lock.tmp requirements.lock
	@echo "wrote requirements.lock"

clean:
	rm -rf results .snakemake .pytest_cache
	find . -path ./$(VENV) -prune -o -name __pycache__ -type d -prune -exec rm -rf {} +

distclean: clean
	rm -rf $(VENV) src/*.egg-info build

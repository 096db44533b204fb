# perchpipe: set-up and everyday commands. Two commands do all of the set-up:
#   make reproduce   create .venv if missing, install the pinned deps and perchpipe, run the workflow
#   make test        same environment, then the test suite
# The environment step is idempotent: a stamp file in .venv records the install, and it is redone
# only when requirements.lock or pyproject.toml changes (or .venv is deleted).
# perchpipe's version comes from git at install time (setuptools-scm): after new commits,
# `touch pyproject.toml && make venv` (or `make distclean`) to record the new one in the outputs.

SHELL := /bin/bash
comma := ,
.DEFAULT_GOAL := help

PYTHON ?= $(shell command -v python3.11 2>/dev/null || command -v python3 2>/dev/null)
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.perchpipe-installed.stamp
JOBS ?= 2
# pip's own options (e.g. --quiet); pip is always told about the lock file as constraints
PIP_FLAGS ?= --disable-pip-version-check
# the resolver that writes requirements.lock from pyproject.toml (make lock)
PIP_TOOLS := pip-tools==7.6.2
# the extras the lock covers and the environment installs
EXTRAS := test,lint

.PHONY: help venv reproduce test bench lint lint-snakemake-alone format report lock clean distclean

help:
	@echo "make reproduce  - set up .venv (if needed) and run the whole workflow (snakemake -j$(JOBS))"
	@echo "make test       - set up .venv (if needed) and run the test suite (pytest)"
	@echo "make bench      - run the benchmarks (bench/run.py)"
	@echo "make lint       - ruff check, ruff format --check, snakefmt --check, snakemake --lint"
	@echo "make format     - ruff check --fix, ruff format, snakefmt (rewrites files)"
	@echo "make lint-snakemake-alone - snakemake --lint in a throwaway venv with snakemake only"
	@echo "make report     - HTML report of all figures: results/report.html"
	@echo "make lock       - resolve pyproject.toml (extras $(EXTRAS)) into requirements.lock (pip-compile)"
	@echo "make clean      - remove results/ and Snakemake's metadata (.snakemake/)"
	@echo "make distclean  - clean, and remove .venv too"

$(BIN)/python:
	@test -n "$(PYTHON)" || { echo "error: python3.11 (or python3 >= 3.11) not found on PATH" >&2; exit 1; }
	@$(PYTHON) -c 'import sys; sys.exit(0 if sys.version_info >= (3, 11) else 1)' || \
	  { echo "error: $(PYTHON) is Python < 3.11; perchpipe needs 3.11 or newer" >&2; exit 1; }
	$(PYTHON) -m venv $(VENV)

$(STAMP): $(BIN)/python requirements.lock pyproject.toml
	$(BIN)/python -m pip install $(PIP_FLAGS) -r requirements.lock
	$(BIN)/python -m pip install $(PIP_FLAGS) -c requirements.lock -e '.[$(EXTRAS)]'
	@touch $@

venv: $(STAMP)

reproduce: $(STAMP)
	$(BIN)/snakemake -j$(JOBS)

test: $(STAMP)
	$(BIN)/python -m pytest -q

bench: $(STAMP)
	$(BIN)/python bench/run.py

# Every check runs; the target fails at the end if any of them failed. One line a finding;
# `make lint LINT_OUTPUT=full` shows each with its code (and the formatter's diff).
LINT_OUTPUT ?= concise
lint: $(STAMP)
	@status=0; \
	for cmd in "$(BIN)/ruff check --output-format $(LINT_OUTPUT) ." \
	           "$(BIN)/ruff format --check --output-format $(LINT_OUTPUT) ." \
	           "$(BIN)/snakefmt --check Snakefile workflow/" "$(BIN)/snakemake --lint"; do \
	  echo "+ $$cmd"; $$cmd || { echo "FAILED: $$cmd" >&2; status=1; }; \
	done; exit $$status

format: $(STAMP)
	$(BIN)/ruff check --fix --exit-zero .
	$(BIN)/ruff format .
	$(BIN)/snakefmt Snakefile workflow/

# snakemake --lint where only snakemake (the lock's version) is installed, none of the scientific
# stack: the workflow must parse without it. The venv is made in a temporary folder and removed.
lint-snakemake-alone:
	@test -n "$(PYTHON)" || { echo "error: python3.11 (or python3 >= 3.11) not found on PATH" >&2; exit 1; }
	@tmp=$$(mktemp -d) && trap 'rm -rf "$$tmp"' EXIT && \
	  $(PYTHON) -m venv "$$tmp/venv" && \
	  "$$tmp/venv/bin/python" -m pip install $(PIP_FLAGS) -c requirements.lock snakemake && \
	  echo "+ snakemake --lint (snakemake $$("$$tmp/venv/bin/snakemake" --version) alone)" && \
	  "$$tmp/venv/bin/snakemake" --lint

report: $(STAMP)
	$(BIN)/snakemake --report results/report.html

# Resolve pyproject.toml's dependencies and the extras $(EXTRAS) into exact pins (perchpipe itself
# excluded), with pip-compile run by .venv's Python 3.11. A pin already in requirements.lock is kept
# as long as it still satisfies pyproject.toml, so adding a dependency adds pins and changes none
# (the numerical results depend on them); `make lock LOCK_FLAGS=--upgrade` moves every pin to the
# newest release, `LOCK_FLAGS='--upgrade-package NAME'` one.
LOCK_FLAGS ?=
lock: $(BIN)/python
	$(BIN)/python -m pip install $(PIP_FLAGS) $(if $(wildcard requirements.lock),-c requirements.lock) '$(PIP_TOOLS)'
	CUSTOM_COMPILE_COMMAND='make lock' $(BIN)/pip-compile --quiet --strip-extras \
	  $(foreach e,$(subst $(comma), ,$(EXTRAS)),--extra $(e)) \
	  --no-emit-index-url --no-emit-find-links --no-emit-trusted-host \
	  $(LOCK_FLAGS) \
	  --output-file requirements.lock pyproject.toml
	@echo "wrote requirements.lock"

clean:
	rm -rf results .snakemake .pytest_cache
	find . -path ./$(VENV) -prune -o -name __pycache__ -type d -prune -exec rm -rf {} +

distclean: clean
	rm -rf $(VENV) src/*.egg-info build

# rimless — the pipeline: derivations/ → generated/ → codegen/ → generated/ → rimless/ → report/
# `make help` lists the targets. Every target creates .venv from requirements.lock on first use.

PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed
PARAMS ?= params/paper.toml

DERIVED  := generated/derived.json generated/equations.tex generated/errata.json
DERIVE_SRC := $(wildcard derivations/*.py) params/paper.toml

.DEFAULT_GOAL := help
.PHONY: help derive codegen lib verify figures report bench test regen clean

help:  ## list the targets
	@grep -E '^[a-z]+:.*## ' $(MAKEFILE_LIST) | sed 's/:.*## /\t/' | expand -t 10

$(STAMP): requirements.lock pyproject.toml
	@$(PYTHON) -c 'import sys; sys.exit(0 if sys.version_info[:2] == (3, 11) else "rimless needs Python 3.11; found " + sys.version.split()[0] + " (set PYTHON=python3.11)")'
	@$(PYTHON) -m venv --help >/dev/null 2>&1 || { echo "python3 -m venv is missing: apt-get install python3-venv"; exit 1; }
	$(PYTHON) -m venv $(VENV)
	$(VENV)/bin/pip install --quiet --disable-pip-version-check -r requirements.lock
	$(VENV)/bin/pip install --quiet --disable-pip-version-check --no-deps --no-build-isolation -e .
	@touch $@

# ---- 1. derive (SymPy) -------------------------------------------------------------------------
$(DERIVED) &: $(DERIVE_SRC) | $(STAMP)
	$(PY) -m derivations generated

derive: $(DERIVED)  ## derive every equation with SymPy → generated/{derived.json,equations.tex,errata.json}

# ---- stages still to come -----------------------------------------------------------------------
codegen lib verify figures report bench:
	@echo "make $@: this stage does not exist yet"; exit 1

test: $(DERIVED) | $(STAMP)  ## run the test suite
	$(PY) -m pytest -n 2 -q

regen: | $(STAMP)  ## rewrite every generated file from scratch
	$(PY) -m derivations generated

clean:  ## remove build outputs (keeps the committed generated/ and .venv)
	rm -rf build report/build .pytest_cache

# rimless — the pipeline: derivations/ → generated/ → codegen/ → generated/ → rimless/ → report/
# `make help` lists the targets. Every target creates .venv from requirements.lock on first use.

PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed
PARAMS ?= params/paper.toml
# Recipes read the parameter file's name from the environment ("$$PARAMS"), never spliced into
# the shell's text, so that no character of a file name is ever run.
export PARAMS

# generated/ is source, committed: only `make derive`, `make codegen` and `make regen` write it, and
# whether it is stale is decided by content (pipeline/freshness.py), never by file times (git keeps
# none). Every other target reads it as it is, after a one-line warning if it is stale.
FRESHNESS := $(PYTHON) -m pipeline.freshness
# The walkers: every folder of walkers/ with a walker.toml. `make derive WALKER=rimless_wheel`
# (codegen, regen alike) works on one; the default is all of them.
WALKERS := $(patsubst walkers/%/walker.toml,%,$(wildcard walkers/*/walker.toml))
WALKER ?= $(WALKERS)

# Variables a user sets (on the command line or in the environment) are checked by one rule
# before anything expands them: their text as given ($(value ...), unexpanded) must hold none of
# $ ` ' " ; & | < > \ or a newline, so that neither make ($(shell ...)) nor the shell runs any part
# of a file name. Spaces are allowed (WALKER is a list); recipes take PARAMS from the environment.
USER_VARIABLES := PYTHON VENV PARAMS WALKER PREFIX CMAKE_BUILD SYSTEM_CMAKE WHEEL_DIR SPHINXOPTS DOCS_OUT \
	ATLAS_POINTS ATLAS_DEADBEAT_POINTS BENCH LIB
define NEWLINE


endef
UNSAFE_CHARACTERS := $$ \ ` ' " ; & | < >
# (A variable's origin is "command line", "environment" or "environment override" when the user set it.)
USER_SET := $(foreach v,$(sort $(USER_VARIABLES) $(.VARIABLES)),$(if $(filter command,$(origin $(v))),$(v),\
  $(if $(and $(filter $(v),$(USER_VARIABLES)),$(filter environment,$(origin $(v)))),$(v))))
$(foreach v,$(USER_SET),\
  $(if $(or $(findstring $(NEWLINE),$(value $(v))),$(strip $(foreach c,$(UNSAFE_CHARACTERS),$(findstring $(c),$(value $(v)))))),\
    $(error $(v) holds a character that make or the shell would run ($$ ` ' " ; & | < > \ or a newline): refused)))

# Every report stage writes its output whole or not at all (pipeline/atomic.py); an output that is
# empty or truncated anyway (a writer killed before that, latexmk's PDF) is removed here, before
# make compares times, so that it is rebuilt instead of taken as up to date.
ifneq ($(wildcard report/build),)
$(shell $(PYTHON) -m pipeline.atomic remove-incomplete report/build >&2)
endif

.DEFAULT_GOAL := help
.PHONY: help derive codegen lib verify figures report bench test regen clean stale-warning
# A recipe that fails leaves no half-written target behind (a corrupt PDF, a truncated JSON).
.DELETE_ON_ERROR:

help:  ## list the targets
	@grep -E '^[a-z-]+:.*## ' $(MAKEFILE_LIST) | sed 's/:.*## /\t/' | expand -t 17

$(STAMP): requirements.lock
	@$(PYTHON) -c 'import sys; sys.exit(0 if sys.version_info[:2] >= (3, 11) else "rimless needs Python 3.11 or newer; found " + sys.version.split()[0] + " (set PYTHON=python3.12, say)")'
	@$(PYTHON) -m venv --help >/dev/null 2>&1 || { echo "python3 -m venv is missing: apt-get install python3-venv"; exit 1; }
	$(PYTHON) -m venv $(VENV)
	$(VENV)/bin/pip install --quiet --disable-pip-version-check -r requirements.lock
	@touch $@

# The package itself, installed editable by its build backend (scikit-build-core runs
# CMakeLists.txt): the library and the run-time data land in the package's rimless/_data/, found
# through importlib.resources exactly as in a wheel. Python sources are read from the checkout.
# It depends on the generated files only, never on the stages that write them.
INSTALLED := build/.installed
# The editable install maps each module's file, so a module added or removed needs a reinstall
# (about 2 s): build/.modules holds the list of rimless's Python files and changes only with it.
PACKAGE_LISTING := build/.modules
RIMLESS_SRC := $(shell find rimless -name '*.py' -not -path '*/_data/*')
HYBRID_SRC := $(wildcard rimless/hybrid/*.py)
$(PACKAGE_LISTING): FORCE
	@mkdir -p $(@D); find rimless -name '*.py' | LC_ALL=C sort > $@.new
	@if cmp -s $@.new $@; then rm $@.new; else mv $@.new $@; fi
FORCE:
.PHONY: FORCE
INSTALL_INPUTS := $(wildcard generated/*/c/* generated/*/casadi/*) params/paper.toml \
	CMakeLists.txt $(wildcard cmake/*) pyproject.toml rimless/_version.py rimless/_launcher.py $(PACKAGE_LISTING)
$(INSTALLED): $(INSTALL_INPUTS) | $(STAMP)
	$(VENV)/bin/pip install --quiet --disable-pip-version-check --no-build-isolation --no-deps -e .
	@mkdir -p $(@D); touch $@

stale-warning:
	@$(FRESHNESS) warn

# ---- 1. derive (SymPy) -------------------------------------------------------------------------
derive: | $(STAMP)  ## re-derive with SymPy each walker whose derivation changed → generated/<walker>/{derived.json,equations.tex,errata.json}
	@for w in $(WALKER); do \
	  if $(FRESHNESS) fresh derive $$w; then echo "generated/$$w/: the derivation's inputs are unchanged (make regen forces it)"; \
	  else echo "$(PY) -m derivations generated $$w"; $(PY) -m derivations generated $$w || exit 1; fi; done

# ---- 2. codegen (CasADi) -----------------------------------------------------------------------
codegen: derive | $(STAMP)  ## regenerate each walker's C library and .casadi files if their inputs changed → generated/<walker>/{c,casadi}/
	@for w in $(WALKER); do \
	  if $(FRESHNESS) fresh codegen $$w; then echo "generated/$$w/: codegen's inputs are unchanged (make regen forces it)"; \
	  else echo "$(PY) -m codegen.generate generated $$w"; $(PY) -m codegen.generate generated $$w || exit 1; fi; done

# `make report LIB= VENV=other/.venv` uses the package as it is installed in that venv, and
# installs nothing (the clean-copy test of `make test` reuses the checkout's installation so).
LIB := $(INSTALLED)
lib: stale-warning $(INSTALLED)  ## build and install the package (editable) with its C library from generated/ as it is

C_FLAGS_STRICT := -std=c99 -O2 -Wall -Wextra -Werror -pedantic
build/qbar: examples/c/qbar.c $(INSTALLED)
	$(CC) $(C_FLAGS_STRICT) -I$$($(PY) -c 'import rimless; print(rimless.include_dir())') -o $@ $< \
		-L$$($(PY) -c 'import rimless; print(rimless.library_path().parent)') -lrimless \
		-Wl,-rpath,$$($(PY) -c 'import rimless; print(rimless.library_path().parent)') -lm

# ---- C users: the same CMakeLists.txt, installed under PREFIX -----------------------------------
# The system's CMake when it is new enough; only without one, the cmake wheel (at the lock's
# version) alone in a small environment of its own: never the development .venv.
PREFIX ?= /usr/local
CMAKE_BUILD ?= build/cmake
CMAKE_MINIMUM := 3.21
SYSTEM_CMAKE ?= $(shell command -v cmake 2>/dev/null)
CMAKE_ENV := build/cmake-env
CMAKE_ENV_BIN := $(CMAKE_ENV)/bin/cmake
CMAKE := $(shell v=$$("$(SYSTEM_CMAKE)" --version 2>/dev/null | sed -n 's/^cmake version \([0-9.]*\).*/\1/p'); \
	[ -n "$$v" ] && printf '%s\n' $(CMAKE_MINIMUM) "$$v" | sort -V -C && echo "$(SYSTEM_CMAKE)" || echo "$(CMAKE_ENV_BIN)")
$(CMAKE_ENV_BIN):
	@$(PYTHON) -m venv --help >/dev/null 2>&1 || { echo "python3 -m venv is missing: apt-get install python3-venv"; exit 1; }
	@echo "no CMake >= $(CMAKE_MINIMUM) on PATH: installing the cmake wheel alone into $(CMAKE_ENV)"
	$(PYTHON) -m venv $(CMAKE_ENV)
	$(CMAKE_ENV)/bin/pip install --quiet --disable-pip-version-check "$$(grep '^cmake==' requirements.lock)"
.PHONY: install
install: stale-warning $(filter $(CMAKE_ENV_BIN),$(CMAKE))  ## install the C library, headers, pkg-config file and CMake package under PREFIX
	"$(CMAKE)" -S . -B "$(CMAKE_BUILD)" -DCMAKE_INSTALL_PREFIX="$(PREFIX)" -DCMAKE_BUILD_TYPE=Release >/dev/null
	"$(CMAKE)" --build "$(CMAKE_BUILD)" --parallel
	"$(CMAKE)" --install "$(CMAKE_BUILD)"

# ---- a distributable wheel ------------------------------------------------------------------------
# scikit-build-core builds it in the checkout's build tree (pyproject's build-dir, which `make lib`
# already compiled), then auditwheel repairs it into a manylinux wheel: it checks that the library
# needs nothing beyond the manylinux policy's system libraries and tags it so (patchelf comes from
# its PyPI wheel in the lock). The wheel is py3-none: the library is loaded with ctypes, not
# imported as an extension module, so one wheel serves every CPython from 3.11 on.
WHEEL_DIR ?= dist
.PHONY: wheel
wheel: stale-warning | $(STAMP)  ## a manylinux wheel → dist/ (scikit-build-core, then auditwheel repair)
	@rm -rf build/wheel-unrepaired
	$(VENV)/bin/pip wheel --quiet --disable-pip-version-check --no-build-isolation --no-deps -w build/wheel-unrepaired .
	PATH="$(abspath $(VENV))/bin:$$PATH" $(VENV)/bin/auditwheel repair --wheel-dir "$(WHEEL_DIR)" build/wheel-unrepaired/rimless-*.whl

# ---- parameters: copied into the build only when their content changes, so that
# `make report PARAMS=other.toml` rebuilds exactly what depends on them.
PARAMS_COPY := report/build/params.toml
$(PARAMS_COPY): FORCE | $(STAMP)
	@$(PY) -m report.check_params "$$PARAMS"
	@mkdir -p $(@D); cmp -s "$$PARAMS" $@ || { cp "$$PARAMS" $@.tmp && mv $@.tmp $@; }

# ---- 3. verify (CasADi integrator of the hybrid walker) ----------------------------------------
VERIFY_OUT := report/build/verification.json report/build/sweeps.json
$(VERIFY_OUT) &: $(LIB) $(RIMLESS_SRC) $(wildcard verify/*.py) $(wildcard generated/*/casadi/MANIFEST.json) $(PARAMS_COPY) | $(STAMP)
	$(PY) -m verify report/build --params "$$PARAMS"

verify: $(VERIFY_OUT)  ## verify C against mpmath and the hybrid simulator against the closed forms

# ---- benchmarks ---------------------------------------------------------------------------------
BENCH_OUT := report/build/bench.json
$(BENCH_OUT): $(LIB) $(wildcard bench/*.py bench/*.c) $(RIMLESS_SRC) | $(STAMP)
	$(PY) -m bench report/build

bench:  ## side-by-side benchmarks → report/build/bench.json (always re-measured)
	$(PY) -m bench report/build

# ---- documentation: the API reference and the example gallery (Sphinx) --------------------------
# Warnings are errors (`make docs SPHINXOPTS=` to see them all without failing); the gallery runs
# every examples/python/plot_*.py. Offline: no intersphinx, the default theme.
SPHINXOPTS ?= -W --keep-going
DOCS_OUT ?= docs/_build/html
.PHONY: docs
docs: $(LIB) | $(STAMP)  ## the API reference and example gallery (Sphinx) → docs/_build/html
	$(VENV)/bin/sphinx-build -b html -q $(SPHINXOPTS) docs "$(DOCS_OUT)"

# ---- 4. report (matplotlib figures, Jinja2 LaTeX, latexmk) --------------------------------------
ATLAS_FIGURES := atlas_multiplier atlas_deadbeat atlas_dimensionless
TWO_LEGGED_FIGURES := two_legged_eigenvalues two_legged_bifurcation
CHAOS_FIGURES := chaos_bifurcation chaos_basins
FIG_NAMES := schematic fig3 fig4 fig5 fig6 convergence effective_range return_map basin_map $(ATLAS_FIGURES) \
	posture_qbar posture_profile $(TWO_LEGGED_FIGURES) $(CHAOS_FIGURES)
FIGURES := $(FIG_NAMES:%=report/build/figures/%.pdf)
REPORT_COMMON := report/cli.py report/paths.py $(LIB) $(PARAMS_COPY)
report/build/figures/%.pdf: report/figures/%.py $(REPORT_COMMON) | $(STAMP)
	$(PY) -m report.figures.$* $@ --params "$$PARAMS"
report/build/figures/fig5.pdf report/build/figures/fig6.pdf: report/figures/sweep_plot.py report/build/sweeps.json
report/build/figures/fig4.pdf: $(HYBRID_SRC)
report/build/figures/convergence.pdf report/build/figures/effective_range.pdf: report/build/deadbeat.json

report/build/figures/effective_range.pdf report/build/figures/return_map.pdf \
	report/build/figures/basin_map.pdf: report/build/step_map.json

STEP_MAP_DATA := report/build/step_map.json
$(STEP_MAP_DATA): report/step_map_data.py rimless/analytic.py $(HYBRID_SRC) $(REPORT_COMMON) | $(STAMP)
	$(PY) -m report.step_map_data $@ --params "$$PARAMS"

# The stability atlas: grid points per axis of the multiplier maps and of the deadbeat maps
# (`make report ATLAS_POINTS=60 ATLAS_DEADBEAT_POINTS=30` for a quick draft).
ATLAS_POINTS ?= 400
ATLAS_DEADBEAT_POINTS ?= 200
ATLAS_DATA := report/build/atlas.json
# The grid sizes, rewritten only when they change (as the parameters' copy), so that a new size
# recomputes the atlas and the same size does not.
ATLAS_GRID := report/build/atlas_grid.txt
$(ATLAS_GRID): FORCE
	@mkdir -p $(@D); echo "$(ATLAS_POINTS) $(ATLAS_DEADBEAT_POINTS)" | cmp -s - $@ || echo "$(ATLAS_POINTS) $(ATLAS_DEADBEAT_POINTS)" > $@
$(ATLAS_DATA): report/atlas_data.py rimless/atlas.py rimless/analytic.py $(HYBRID_SRC) $(ATLAS_GRID) $(REPORT_COMMON) | $(STAMP)
	ATLAS_POINTS=$(ATLAS_POINTS) ATLAS_DEADBEAT_POINTS=$(ATLAS_DEADBEAT_POINTS) $(PY) -m report.atlas_data $@ --params "$$PARAMS"
$(ATLAS_FIGURES:%=report/build/figures/%.pdf): report/figures/atlas_plot.py $(ATLAS_DATA)

# The compass biped that holds its impact posture (issue #20): its section's data and figures.
POSTURE_DATA := report/build/posture.json
$(POSTURE_DATA): report/posture_data.py rimless/_posture.py rimless/_nstate.py rimless/_walkers.py rimless/design.py $(wildcard generated/compass_posture/casadi/*.casadi) \
		$(HYBRID_SRC) $(REPORT_COMMON) | $(STAMP)
	$(PY) -m report.posture_data $@ --params "$$PARAMS"
report/build/figures/posture_qbar.pdf report/build/figures/posture_profile.pdf: $(POSTURE_DATA)

# The two-legged walkers (issue #19): their gaits, maps over the slope and scaling-law fit, about
# 3 min on two processes. They do not read the rimless wheel's parameter file, so a new PARAMS
# does not recompute them.
TWO_LEGGED_DATA := report/build/two_legged.json
$(TWO_LEGGED_DATA): report/two_legged_data.py rimless/_slope_atlas.py rimless/_nstate.py rimless/_two_legged_route.py verify/two_legged_scipy.py \
		$(wildcard generated/simplest_walker/casadi/* generated/compass_gait/casadi/*) report/cli.py report/paths.py \
		$(LIB) | $(STAMP)
	$(PY) -m report.two_legged_data $@
$(TWO_LEGGED_FIGURES:%=report/build/figures/%.pdf): report/figures/two_legged_plot.py $(TWO_LEGGED_DATA)

# Chaos and basins (issue #29): the cascades, the diagram, where walking ends and two basins, about
# 1.5 min on the library's threads.
CHAOS_DATA := report/build/chaos.json
$(CHAOS_DATA): report/chaos_data.py rimless/chaos.py rimless/_batch.py \
		$(wildcard generated/simplest_walker/casadi/* generated/compass_gait/casadi/*) report/cli.py report/paths.py \
		$(LIB) | $(STAMP)
	$(PY) -m report.chaos_data $@
$(CHAOS_FIGURES:%=report/build/figures/%.pdf): report/chaos_data.py $(CHAOS_DATA)

DEADBEAT_DATA := report/build/deadbeat.json
$(DEADBEAT_DATA): report/deadbeat.py $(HYBRID_SRC) $(REPORT_COMMON) | $(STAMP)
	$(PY) -m report.deadbeat $@ --params "$$PARAMS"

DESIGN_DATA := report/build/design.json
$(DESIGN_DATA): report/design_data.py rimless/design.py $(HYBRID_SRC) $(REPORT_COMMON) | $(STAMP)
	$(PY) -m report.design_data $@ --params "$$PARAMS"

figures: $(FIGURES)  ## draw every figure → report/build/figures/

HEADLINE := report/build/headline.json
$(HEADLINE): report/headline.py $(HYBRID_SRC) $(REPORT_COMMON) | $(STAMP)
	$(PY) -m report.headline $@ --params "$$PARAMS"

# `make report BENCH=skip`: the report without its Performance section (the clean-copy test of
# `make test` builds it so; `make bench` measures the benchmarks on their own).
BENCH ?= measure
REPORT_BENCH := $(if $(filter skip,$(BENCH)),,$(BENCH_OUT))
report/build/report.tex: report/render.py $(wildcard report/templates/*.j2) $(HEADLINE) $(VERIFY_OUT) $(DEADBEAT_DATA) $(STEP_MAP_DATA) $(DESIGN_DATA) $(ATLAS_DATA) $(POSTURE_DATA) \
		$(TWO_LEGGED_DATA) $(CHAOS_DATA) $(REPORT_BENCH) $(wildcard generated/*/errata.json generated/*/equations.tex) $(PARAMS_COPY) | $(STAMP)
	RIMLESS_REPORT_BENCH=$(if $(REPORT_BENCH),measure,skip) $(PY) -m report.render $@ --params "$$PARAMS"

report/build/report.pdf: report/build/report.tex $(FIGURES) | tex
	cd report/build && latexmk -pdf -interaction=nonstopmode -halt-on-error -no-shell-escape -quiet report.tex >/dev/null \
		|| { rm -f report.pdf; echo "latexmk failed: see report/build/report.log"; exit 1; }
	@echo "built report/build/report.pdf"

report: stale-warning report/build/report.pdf  ## build the PDF report → report/build/report.pdf (PARAMS=file.toml)

TEX_PACKAGES := $(shell cat .ci/debian-packages.txt)
.PHONY: tex
tex:  ## check for latexmk and pdflatex; as root on Debian, install them
	@if command -v latexmk >/dev/null 2>&1 && command -v pdflatex >/dev/null 2>&1; then :; \
	elif [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then \
	  echo "installing TeX Live from Debian: $(TEX_PACKAGES)"; \
	  DEBIAN_FRONTEND=noninteractive apt-get update -qq && \
	  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends $(TEX_PACKAGES) >/dev/null; \
	else echo "make report needs latexmk and pdflatex: sudo apt-get install $(TEX_PACKAGES)"; exit 1; fi

# Two tiers of tests, both run by .ci/run. `make test` is the fast one, run after every change: lint,
# types, unit tests, numerics against the independent references, the C ABI, the CLI, hostile
# input and threads. It never derives, generates or builds the report (and needs no TeX).
# `make check-generated` is the second: every test marked `pipeline`, each of which reruns a stage
# (derive and codegen into a temporary folder, compared byte for byte with generated/; fresh-clone
# copies; the installs; the full report build), and every `broad` one (a property's broad random
# sample, of which the fast tier draws a few points).
PYTEST := $(PY) -m pytest -n 2 --dist loadgroup -q --durations=12
test: stale-warning $(INSTALLED) | $(STAMP)  ## the fast tier: lint, types and every test not marked pipeline (never regenerates)
	$(VENV)/bin/ruff check rimless
	$(VENV)/bin/mypy rimless
	$(PYTEST) -m "not pipeline and not broad"

.PHONY: check-generated
check-generated: stale-warning $(INSTALLED) tex | $(STAMP)  ## the second tier: re-derive and regenerate into a temporary folder, compare with generated/, build the report
	$(PYTEST) -m "pipeline or broad"

regen: | $(STAMP)  ## rewrite every generated file from scratch (WALKER=… for one walker), whatever freshness says
	$(PY) -m derivations generated $(WALKER)
	$(PY) -m codegen.generate generated $(WALKER)

clean:  ## remove build outputs (keeps the committed generated/ and .venv)
	rm -rf build report/build .pytest_cache

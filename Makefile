# frictionctl: the two commands a user needs are `make demo` and `make test`. Each installs what
# is missing (Debian packages via scripts/install-deps, Python packages into .venv), builds
# incrementally in build/ (one tree serves pip, ctest and the CLI), then runs.

PYTHON ?= python3
VENV   := .venv
VPY    := $(VENV)/bin/python
BUILD  := build
export PATH := $(CURDIR)/$(VENV)/bin:$(PATH)

# The Python packages the build and the tests need (the build runs without isolation so that
# build/ is reused between runs instead of being rebuilt from scratch).
PY_BUILD_DEPS := "scikit-build-core>=0.10" "pybind11>=2.12" "cmake>=3.20" ninja "numpy>=1.22"
PY_TEST_DEPS  := "pytest>=7" "scipy>=1.9" "matplotlib>=3.5" "pandas>=1.5" "tqdm>=4.60" "dask[distributed]>=2023.1"
# What `make bench` adds: the strongest Python peers (a numba right-hand side under numbalsoda's
# LSODA and DOP853, issue #17), from the package registry only. Same list as the `bench` extra.
PY_BENCH_DEPS := "numba>=0.59" "numbalsoda>=0.3"

PIP_BUILD_FLAGS := --no-build-isolation --no-deps \
  -C build-dir=$(BUILD) \
  -C cmake.define.FRICTIONCTL_BUILD_TESTS=ON \
  -C cmake.define.FRICTIONCTL_BUILD_BENCH=ON

.PHONY: all deps venv install demo test bench clean distclean

all: install

deps:
	@bash scripts/install-deps

$(VENV)/.ready: pyproject.toml | deps
	@test -x $(VPY) || { echo "creating $(VENV)"; $(PYTHON) -m venv $(VENV); }
	@echo "installing Python build and test packages into $(VENV)"
	@$(VPY) -m pip install -q --disable-pip-version-check --upgrade pip
	@$(VPY) -m pip install -q --disable-pip-version-check $(PY_BUILD_DEPS) $(PY_TEST_DEPS)
	@touch $@

venv: $(VENV)/.ready

# pip install builds the module, the CLI and the tests in build/ and installs the module and
# the CLI into .venv (so `frictionctl` is on PATH inside it).
install: deps venv
	@echo "building frictionctl in $(BUILD)/ and installing it into $(VENV)"
	@$(VPY) -m pip install -q --disable-pip-version-check $(PIP_BUILD_FLAGS) .

SCENARIOS := coulomb-mass pendulum induction-motor maglev

# The chapter's four examples: out/<scenario>.csv (trace), .json (parameters, solver, metrics)
# and .png (output and reference, tracking error, input).
demo: install
	@mkdir -p out
	@for s in $(SCENARIOS); do \
	  frictionctl run $$s --out out/$$s.csv || exit 1; \
	  frictionctl plot out/$$s.csv -o out/$$s.png || exit 1; \
	done

test: install
	ctest --test-dir $(BUILD) --output-on-failure -j2
	$(VPY) -m pytest -q

$(VENV)/.bench-ready: $(VENV)/.ready Makefile
	@echo "installing Python benchmark peers into $(VENV)"
	@$(VPY) -m pip install -q --disable-pip-version-check $(PY_BENCH_DEPS)
	@touch $@

# Benchmarks (not part of `make test`): builds bench/ too, runs every benchmark with its peers
# in the same run and writes the table into docs/benchmarks.md.
bench: install $(VENV)/.bench-ready
	$(VPY) bench/run_all.py
	$(VPY) bench/bench_motor_open_loop.py

clean:
	rm -rf $(BUILD) out

distclean: clean
	rm -rf $(VENV)

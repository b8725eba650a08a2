# tetherdyn: `make run` and `make test` work on a fresh machine with only python3.
# The virtual environment is made (and the package installed into it) on first use, and
# again whenever pyproject.toml changes.

PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.tetherdyn-installed

.PHONY: all run test test-slow test-fuzz bench validate clean distclean $(VENV)

all: test

# `make .venv`: create the venv and install the package with all its extras and the test tools,
# then compile the numba kernels once (`tetherdyn warm-up`, one line on what it does).
$(VENV): $(STAMP)

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --upgrade pip
	$(BIN)/python -m pip install -e '.[all,test]'
	$(BIN)/tetherdyn warm-up
	touch $@

run: $(STAMP)
	$(BIN)/tetherdyn study vhatb --out results/vhatb-study

test: $(STAMP)
	$(BIN)/ruff check src tests benchmarks
	$(BIN)/python -m pytest -q -n 2

test-slow: $(STAMP)
	$(BIN)/python -m pytest -q -n 2 -m slow

# Property-based fuzzing of the CLI inputs, long profile (`make test` runs the fast one).
test-fuzz: $(STAMP)
	TETHERDYN_FUZZ=long $(BIN)/python -m pytest -q -n 2 tests/cli/test_fuzz.py --hypothesis-show-statistics

bench: $(STAMP)
	$(BIN)/python benchmarks/run_all.py
	$(BIN)/python benchmarks/bench_sweep.py
	$(BIN)/python benchmarks/bench_turbulence.py
	$(BIN)/python benchmarks/bench_startup.py
	$(BIN)/python benchmarks/bench_silence.py

# tetherdyn and MoorDyn side by side on the peer cases (benchmarks/peers.py, one table).
# MoorDyn lives in its own .peers-venv, made here if missing; it is never a dependency of
# the package. Without it only our side runs, and the table says so.
PEERS_VENV := .peers-venv

.PHONY: bench-peers
bench-peers: $(STAMP)
	test -x $(PEERS_VENV)/bin/python || ($(PYTHON) -m venv $(PEERS_VENV) && $(PEERS_VENV)/bin/pip install moordyn numpy scipy) || echo "MoorDyn not installed: our side only"
	$(BIN)/python benchmarks/peers.py --peers-python $(PEERS_VENV)/bin/python

# All validation cases (fast and slow): figures into docs/validation/, and the results table
# of docs/validation.md rewritten between its marker lines.
validate: $(STAMP)
	$(BIN)/tetherdyn validate --plots docs/validation --markdown docs/validation.md

# Build and run products (keeps the venv; `make distclean` removes it too).
clean:
	rm -rf results build .pytest_cache src/*.egg-info
	find src tests benchmarks -type d -name __pycache__ -prune -exec rm -rf {} + 2>/dev/null || true

distclean: clean
	rm -rf $(VENV)

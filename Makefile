# anadyn — set-up and main jobs. Each target bootstraps .venv on a fresh machine.
PY      ?= python3
VENV    := .venv
BIN     := $(VENV)/bin
STAMP   := $(VENV)/.installed

# the test suite runs on every core (pytest-xdist), at most TEST_MAXWORKERS workers: each holds
# its own derivations and compiled libraries in memory (about 1-2 GiB)
TEST_WORKERS    ?= auto
TEST_MAXWORKERS ?= 4

.PHONY: demo test bench clean

$(STAMP): pyproject.toml
	$(PY) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip
	$(BIN)/pip install -q -e '.[test]'
	touch $(STAMP)

demo: $(STAMP)
	$(BIN)/anadyn derive telegin-fig1 --form all
	$(BIN)/anadyn verify telegin-fig1

test: $(STAMP)
	$(BIN)/ruff check anadyn tests bench docs examples
	$(BIN)/python -m pytest -n $(TEST_WORKERS) --maxprocesses $(TEST_MAXWORKERS) --dist worksteal

bench: $(STAMP)
	$(BIN)/pip install -q --prefer-binary -e '.[test,bench]'
	mkdir -p build/bench
	$(BIN)/python bench/machine.py --json > build/bench/machine.json
	$(BIN)/python bench/machine.py
	$(BIN)/python bench/derive_time.py
	$(BIN)/python bench/derive_scaling.py --json build/bench/derive_scaling.json
	$(BIN)/python bench/c_bench.py --json build/bench/c_bench.json
	$(BIN)/python bench/deriv_bench.py --json build/bench/deriv_bench.json
	$(BIN)/python bench/deriv_bench.py --iso --build build/deriv_bench_iso --json build/bench/deriv_bench_iso.json
	$(BIN)/python bench/registers_bench.py --json build/bench/registers_bench.json
	$(BIN)/python bench/numpy_bench.py
	$(BIN)/python bench/compile_bench.py
	$(BIN)/python bench/regressor_bench.py
	$(BIN)/python bench/sweep_bench.py --json build/bench/sweep_bench.json
	$(BIN)/python bench/taylor_bench.py --json build/bench/taylor_bench.json
	$(BIN)/python bench/jax_batch_bench.py --json build/bench/jax_batch_bench.json
	$(BIN)/python bench/general_ops_bench.py --json build/bench/general_ops_bench.json

clean:
	rm -rf $(VENV) build *.egg-info

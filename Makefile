# Two commands for a newcomer: `make demo` and `make test`. Both bootstrap what they need.
VENV ?= .venv
BIN := $(VENV)/bin
export OMP_NUM_THREADS ?= 1
export MKL_NUM_THREADS ?= 1
export OPENBLAS_NUM_THREADS ?= 1

.PHONY: setup demo test test-quick lint bench clean

setup:
	@bash scripts/bootstrap.sh

demo: setup
	$(BIN)/mantra demo

# The full suite (what CI runs): lint, type check, every test including sim and slow.
test: setup lint
	$(BIN)/python -m pytest -n 2 --dist loadfile -q

# The quick subset to run on every change.
test-quick: setup
	$(BIN)/python -m pytest -n 2 --dist loadfile -q -m "not sim and not slow"

lint: setup
	$(BIN)/ruff check framework plugins tests examples
	$(BIN)/mypy framework

clean:
	rm -rf $(VENV) build *.egg-info .pytest_cache .mypy_cache .ruff_cache

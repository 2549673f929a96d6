# The two commands of the README: `make demo` (set up, run the reference drill) and `make test`
# (set up, run every test). Set-up builds the Rust core into a Python virtualenv in .venv.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
SOURCES := pyproject.toml Cargo.toml Cargo.lock $(shell find crates python -name '*.rs' -o -name '*.py' -o -name '*.toml' 2>/dev/null)

.PHONY: setup demo test bench clean

$(BIN)/rockdrill: $(SOURCES)
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet ".[test]"
	touch $@

setup: $(BIN)/rockdrill

demo: setup
	$(BIN)/rockdrill simulate reference

test: setup
	cargo test --release --quiet -p rockdrill-core
	$(BIN)/python -m pytest -q tests

bench: setup
	$(BIN)/python benchmarks/engine.py

clean:
	rm -rf $(VENV) target

# The two commands of the README: `make demo` (set up, run the reference drill) and `make test`
# (set up, run every test). Set-up builds one wheel (the Rust core, and the FMU binary that
# `rockdrill export-fmu` zips: backend/rockdrill_backend.py) and installs it into the virtualenv
# .venv: the core alone for the demo, with every extra for the tests and the docs.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
WHEELS := $(VENV)/wheel
SOURCES := pyproject.toml Cargo.toml Cargo.lock LICENSE README.md $(wildcard backend/*.py) \
           $(shell find crates python -name '*.rs' -o -name '*.py' -o -name '*.toml' -o -name py.typed 2>/dev/null)
WHEEL = "$$(ls $(WHEELS)/rockdrill-*.whl)"

.PHONY: setup demo test docs bench clean paper-calibrated

$(WHEELS)/.built: $(SOURCES)
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	rm -rf $(WHEELS)
	$(BIN)/python -m pip wheel --quiet --no-deps . -w $(WHEELS)
	touch $@

# the core install: what the demo needs (the wheel is reinstalled whatever its version says)
$(VENV)/.core: $(WHEELS)/.built
	$(BIN)/python -m pip install --quiet $(WHEEL)
	$(BIN)/python -m pip install --quiet --no-deps --force-reinstall $(WHEEL)
	touch $@

# everything the tests use: every extra, pytest and FMPy
$(BIN)/rockdrill: $(WHEELS)/.built
	$(BIN)/python -m pip install --quiet $(WHEEL)"[test]"
	$(BIN)/python -m pip install --quiet --no-deps --force-reinstall $(WHEEL)
	touch $@ $(VENV)/.core

setup: $(BIN)/rockdrill

demo: $(VENV)/.core
	$(BIN)/rockdrill simulate reference

test: setup
	cargo test --release --quiet -p rockdrill-core -p rockdrill-fmu
	$(BIN)/python -m pytest -q tests

# the documentation site in site/ (static files; warnings are errors); its tutorials run as it builds
docs: setup
	$(BIN)/python -m pip install --quiet $(WHEEL)"[docs]"
	NO_MKDOCS_2_WARNING=1 MPLBACKEND=Agg $(BIN)/mkdocs build --strict

# the shipped `paper-calibrated` set, regenerated on the current model: the calibration to the
# paper's S_R table (docs: Calibration); then reinstalled so that the set is built in. The
# runs of an earlier model are removed first: the store keys runs by parameters, not by code
paper-calibrated: setup
	rm -rf runs/paper-calibration
	$(BIN)/rockdrill calibrate-metrics paper-sr --name paper-calibrated --out runs/paper-calibration \
	   --write-set python/rockdrill/data/paper-calibrated.toml
	$(MAKE) setup

bench: setup
	$(BIN)/python benchmarks/engine.py

clean:
	rm -rf $(VENV) target site docs/tutorials

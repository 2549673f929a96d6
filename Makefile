# The two commands of the README: `make demo` (set up, run the reference drill) and `make test`
# (set up, run every test). Set-up builds the Rust core into a Python virtualenv in .venv,
# and the FMU binary (crates/rockdrill-fmu) that `rockdrill export-fmu` zips.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
SOURCES := pyproject.toml Cargo.toml Cargo.lock $(shell find crates python -name '*.rs' -o -name '*.py' -o -name '*.toml' 2>/dev/null)

.PHONY: setup demo test docs bench clean paper-calibrated

$(BIN)/rockdrill: $(SOURCES)
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet ".[test]"
	# the FMU's binary is a second cdylib (a wheel holds one extension): built by cargo into the
	# target dir `make test` uses (its compiled dependencies are reused), copied into the package
	cargo build --release --quiet -p rockdrill-fmu
	cp "$$(cargo metadata --format-version 1 --no-deps | $(BIN)/python -c 'import json, sys; print(json.load(sys.stdin)["target_directory"])')/release/librockdrill_fmu.so" \
	   "$$($(BIN)/python -c 'import pathlib, rockdrill; print(pathlib.Path(rockdrill.__file__).parent)')/"
	touch $@

setup: $(BIN)/rockdrill

demo: setup
	$(BIN)/rockdrill simulate reference

test: setup
	cargo test --release --quiet -p rockdrill-core -p rockdrill-fmu
	$(BIN)/python -m pytest -q tests

# the shipped `paper-calibrated` set, regenerated on the current model: the calibration to the
# paper's S_R table (README "Calibration"); then reinstalled so that the set is built in. The
# runs of an earlier model are removed first: the store keys runs by parameters, not by code
paper-calibrated: setup
	rm -rf runs/paper-calibration
	$(BIN)/rockdrill calibrate-metrics paper-sr --name paper-calibrated --out runs/paper-calibration \
	   --write-set python/rockdrill/data/paper-calibrated.toml
	$(MAKE) setup

# the documentation site in site/ (static files; warnings are errors); its tutorials run as it builds
docs: setup
	$(BIN)/python -m pip install --quiet "mkdocs>=1.6,<2" "mkdocs-material>=9.5" "mkdocstrings[python]>=0.26" "mkdocs-gallery>=0.10"
	NO_MKDOCS_2_WARNING=1 MPLBACKEND=Agg $(BIN)/mkdocs build --strict

bench: setup
	$(BIN)/python benchmarks/engine.py

clean:
	rm -rf $(VENV) target site docs/tutorials

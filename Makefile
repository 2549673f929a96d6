# The two commands of the README: `make demo` (set up, run the reference drill) and `make test`
# (set up, run every test). Set-up builds one wheel (the Rust core, the FMU binary that
# `rockdrill export-fmu` zips and the explorer's site that `rockdrill explore` serves, with the
# core as WebAssembly: backend/rockdrill_backend.py) and installs it into the virtualenv .venv:
# the core alone for the demo, with every extra for the tests and the docs.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
WHEELS := $(VENV)/wheel
SOURCES := pyproject.toml Cargo.toml Cargo.lock LICENSE README.md $(wildcard backend/*.py) \
           $(shell find crates python -name '*.rs' -o -name '*.py' -o -name '*.toml' -o -name py.typed 2>/dev/null)
WHEEL = "$$(ls $(WHEELS)/rockdrill-*.whl)"
# the explorer page (web/) and the core as WebAssembly it runs (crates/rockdrill-wasm)
RUST_SOURCES := Cargo.toml Cargo.lock $(shell find crates -name '*.rs' -o -name Cargo.toml 2>/dev/null)
WEB_SOURCES := $(shell find web/src -name '*.js' 2>/dev/null) web/index.html web/style.css web/build.mjs web/package.json web/package-lock.json
# wasm-bindgen's CLI must be the version of the crate the lock file holds
WASM_BINDGEN := $(shell sed -n '/^name = "wasm-bindgen"$$/{n;s/^version = "\(.*\)"$$/\1/p;}' Cargo.lock)
TARGET_DIR = "$$(cargo metadata --format-version 1 --no-deps | $(PYTHON) -c 'import json, sys; print(json.load(sys.stdin)["target_directory"])')"

.PHONY: setup demo test test-other-python docs bench clean paper-calibrated

$(WHEELS)/.built: $(SOURCES) $(WEB_SOURCES)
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

# everything the tests use: every extra, pytest, FMPy and the docs tools (a stamp of its own: the
# core install makes bin/rockdrill too)
$(VENV)/.test: $(WHEELS)/.built
	$(BIN)/python -m pip install --quiet $(WHEEL)"[test]"
	$(BIN)/python -m pip install --quiet --no-deps --force-reinstall $(WHEEL)
	touch $@ $(VENV)/.core

setup: $(VENV)/.test

demo: $(VENV)/.core
	$(BIN)/rockdrill simulate reference

test: setup
	cargo test --release --quiet -p rockdrill-core -p rockdrill-fmu -p rockdrill-wasm
	$(BIN)/python -m pytest -q tests

# npm packages as the lock file pins them (installed again only when it changes)
web/node_modules/.package-lock.json: web/package.json web/package-lock.json
	cd web && npm ci --no-audit --no-fund --loglevel=error

# the explorer's static site in web/dist (a build product the wheel carries): the core built for
# wasm32 and wrapped by wasm-bindgen, the page bundled by esbuild (the toolchain pieces are
# installed once, then only checked; wasm-bindgen-cli without --locked: the lock file's
# webpki-roots is not on this registry)
web/dist/index.html: $(RUST_SOURCES) $(WEB_SOURCES) web/node_modules/.package-lock.json
	rustup target list --installed | grep -qx wasm32-unknown-unknown || rustup target add wasm32-unknown-unknown
	test "$$(wasm-bindgen --version 2>/dev/null)" = "wasm-bindgen $(WASM_BINDGEN)" || cargo install --quiet wasm-bindgen-cli --version "=$(WASM_BINDGEN)"
	cargo build --release --quiet --target wasm32-unknown-unknown -p rockdrill-wasm
	wasm-bindgen --target web --out-dir web/pkg $(TARGET_DIR)/wasm32-unknown-unknown/release/rockdrill_wasm.wasm
	cd web && node build.mjs

# the same wheel on another Python (OTHER_PYTHON, default the oldest supported, 3.10, where pyenv
# has it), in its own virtualenv with every extra: the tests of parameters, the API, the CLI, the
# physics' quick checks and the wheel's users' side (a subset: the whole suite runs on .venv's Python)
OTHER_PYTHON ?= $(firstword $(wildcard $(HOME)/.pyenv/versions/3.10*/bin/python) python3.10)
OTHER_VENV := .venv-other
OTHER_TESTS := tests/test_params.py tests/test_assignments.py tests/test_api.py tests/test_cli.py tests/test_inputs.py \
               tests/test_outputs.py tests/test_usability.py tests/test_docs.py tests/test_three_stage.py tests/test_reference_rhs.py
test-other-python: $(WHEELS)/.built
	test -x $(OTHER_VENV)/bin/python || $(OTHER_PYTHON) -m venv $(OTHER_VENV)
	$(OTHER_VENV)/bin/python -m pip install --quiet --upgrade pip
	$(OTHER_VENV)/bin/python -m pip install --quiet $(WHEEL)"[test]"
	$(OTHER_VENV)/bin/python -m pip install --quiet --no-deps --force-reinstall $(WHEEL)
	$(OTHER_VENV)/bin/python --version
	$(OTHER_VENV)/bin/python -m pytest -q $(OTHER_TESTS)

# the documentation site in site/ (static files; warnings are errors); its tutorials run as it builds
docs: setup
	$(BIN)/python -m pip install --quiet $(WHEEL)"[docs]"
	NO_MKDOCS_2_WARNING=1 MPLBACKEND=Agg $(BIN)/mkdocs build --strict

# the shipped `paper-calibrated` set, regenerated on the current model: the calibration to the
# paper's S_R table with its readings compared (docs: Calibration; every combination screened
# with 8 least-squares steps, the best continued to convergence); then reinstalled so that the
# set is built in. The runs of an earlier model are removed first: the store keys runs by
# parameters, not by code
paper-calibrated: setup
	rm -rf runs/paper-calibration
	$(BIN)/rockdrill calibrate-metrics paper-sr --name paper-calibrated --out runs/paper-calibration \
	   --screen-iterations 8 --write-set python/rockdrill/data/paper-calibrated.toml
	$(MAKE) setup
	$(BIN)/python -m rockdrill.studies.paper write-as-built python/rockdrill/data/paper-as-built.toml
	$(MAKE) setup

bench: setup
	$(BIN)/python benchmarks/engine.py

clean:
	rm -rf $(VENV) $(OTHER_VENV) target site docs/tutorials
	git clean -fXq tutorials  # what the docs build's run of the tutorials wrote there (ignored files only)

# The two commands of the README: `make demo` (set up, run the reference drill) and `make test`
# (set up, run every test). Set-up builds the Rust core into a Python virtualenv in .venv,
# the FMU binary (crates/rockdrill-fmu) that `rockdrill export-fmu` zips and the explorer's
# site (web/, with the core as WebAssembly: crates/rockdrill-wasm) that `rockdrill explore` serves.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
SOURCES := pyproject.toml Cargo.toml Cargo.lock $(shell find crates python -name '*.rs' -o -name '*.py' -o -name '*.toml' 2>/dev/null)
# the explorer page (web/) and the core as WebAssembly it runs (crates/rockdrill-wasm)
RUST_SOURCES := Cargo.toml Cargo.lock $(shell find crates -name '*.rs' -o -name Cargo.toml 2>/dev/null)
WEB_SOURCES := $(shell find web/src -name '*.js' 2>/dev/null) web/index.html web/style.css web/build.mjs
# wasm-bindgen's CLI must be the version of the crate the lock file holds
WASM_BINDGEN := $(shell sed -n '/^name = "wasm-bindgen"$$/{n;s/^version = "\(.*\)"$$/\1/p;}' Cargo.lock)
TARGET_DIR = "$$(cargo metadata --format-version 1 --no-deps | $(PYTHON) -c 'import json, sys; print(json.load(sys.stdin)["target_directory"])')"
PACKAGE_DIR = "$$($(BIN)/python -c 'import pathlib, rockdrill; print(pathlib.Path(rockdrill.__file__).parent)')"

.PHONY: setup demo test bench clean paper-calibrated

$(BIN)/rockdrill: $(SOURCES)
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet ".[test]"
	# the FMU's binary is a second cdylib (a wheel holds one extension): built by cargo into the
	# target dir `make test` uses (its compiled dependencies are reused), copied into the package
	cargo build --release --quiet -p rockdrill-fmu
	cp $(TARGET_DIR)/release/librockdrill_fmu.so $(PACKAGE_DIR)/
	touch $@

# the explorer's site, as `rockdrill explore` serves it from the package
$(VENV)/.explorer: $(BIN)/rockdrill web/dist/index.html
	rm -rf $(PACKAGE_DIR)/explorer_site && cp -r web/dist $(PACKAGE_DIR)/explorer_site
	touch $@

# npm packages as the lock file pins them (installed again only when it changes)
web/node_modules/.package-lock.json: web/package.json web/package-lock.json
	cd web && npm ci --no-audit --no-fund --loglevel=error

# the explorer's static site in web/dist: the core built for wasm32 and wrapped by wasm-bindgen,
# the page bundled by esbuild (the toolchain pieces are installed once, then only checked)
web/dist/index.html: $(RUST_SOURCES) $(WEB_SOURCES) web/node_modules/.package-lock.json
	rustup target list --installed | grep -qx wasm32-unknown-unknown || rustup target add wasm32-unknown-unknown
	test "$$(wasm-bindgen --version 2>/dev/null)" = "wasm-bindgen $(WASM_BINDGEN)" || cargo install --quiet wasm-bindgen-cli --version "=$(WASM_BINDGEN)"
	cargo build --release --quiet --target wasm32-unknown-unknown -p rockdrill-wasm
	wasm-bindgen --target web --out-dir web/pkg $(TARGET_DIR)/wasm32-unknown-unknown/release/rockdrill_wasm.wasm
	cd web && node build.mjs

setup: $(BIN)/rockdrill $(VENV)/.explorer

demo: setup
	$(BIN)/rockdrill simulate reference

test: setup
	cargo test --release --quiet -p rockdrill-core -p rockdrill-fmu -p rockdrill-wasm
	$(BIN)/python -m pytest -q tests

# the shipped `paper-calibrated` set, regenerated on the current model: the calibration to the
# paper's S_R table (README "Calibration"); then reinstalled so that the set is built in. The
# runs of an earlier model are removed first: the store keys runs by parameters, not by code
paper-calibrated: setup
	rm -rf runs/paper-calibration
	$(BIN)/rockdrill calibrate-metrics paper-sr --name paper-calibrated --out runs/paper-calibration \
	   --write-set python/rockdrill/data/paper-calibrated.toml
	$(MAKE) setup

bench: setup
	$(BIN)/python benchmarks/engine.py

clean:
	rm -rf $(VENV) target web/node_modules web/pkg web/dist

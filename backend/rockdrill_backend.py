"""The build backend: maturin, plus the build products a wheel must carry that maturin does not
build (it builds one extension module per wheel).

Each product is declared in pyproject.toml under [tool.rockdrill.build-products] as
  NAME = { command = [...], artifact = "PATH", dest = "PATH IN THE WHEEL" }
The command runs from the project root before the wheel is packed; `artifact` is the file or
folder it makes (`{target}` stands for cargo's target directory); `dest` is where it goes in the
wheel, e.g. "rockdrill/librockdrill_fmu.so". The wheel maturin builds is rewritten with the
products added (the `wheel` package writes its RECORD); an editable install gets them copied into
the package's source folder instead.

Why a wrapper: maturin packs one Rust crate's library and the Python sources (leaving out what
.gitignore lists, as built files are); a second library or a built web site needs a step of its
own, and a PEP 517 in-tree backend is where pip looks for one."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import maturin

if sys.version_info >= (3, 11):
    import tomllib
else:
    import tomli as tomllib

ROOT = Path(__file__).resolve().parents[1]
PYTHON_SOURCE = "python"


def _products() -> dict[str, dict]:
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())
    return config.get("tool", {}).get("rockdrill", {}).get("build-products", {})


def _cargo_target_dir() -> str:
    out = subprocess.run(["cargo", "metadata", "--format-version", "1", "--no-deps"], cwd=ROOT, check=True,
                         capture_output=True, text=True).stdout
    return json.loads(out)["target_directory"]


def build_products() -> list[tuple[Path, str]]:
    """Run every product's command; (artifact, destination in the wheel) for each."""
    made, target = [], None
    for name, product in _products().items():
        print(f"rockdrill build product {name}: {' '.join(product['command'])}", file=sys.stderr)
        subprocess.run(product["command"], cwd=ROOT, check=True)
        if "{target}" in product["artifact"] and target is None:
            target = _cargo_target_dir()
        artifact = ROOT / product["artifact"].format(target=target)
        if not artifact.exists():
            raise RuntimeError(f"build product {name}: {product['command']} did not make {artifact}")
        made.append((artifact, product["dest"]))
    return made


def _files(artifact: Path, dest: str):
    if artifact.is_dir():
        for f in sorted(p for p in artifact.rglob("*") if p.is_file()):
            yield f, f"{dest}/{f.relative_to(artifact).as_posix()}"
    else:
        yield artifact, dest


def _add_to_wheel(wheel: Path, products: list[tuple[Path, str]]) -> None:
    """Rewrite `wheel` with the products added (its RECORD written anew by WheelFile)."""
    from wheel.wheelfile import WheelFile

    added = {arc: f for artifact, dest in products for f, arc in _files(artifact, dest)}
    with tempfile.TemporaryDirectory() as tmp:
        rewritten = Path(tmp) / wheel.name
        with WheelFile(wheel) as src, WheelFile(rewritten, "w") as out:
            for info in src.infolist():
                if info.filename.endswith(".dist-info/RECORD") or info.filename in added:
                    continue
                out.writestr(info, src.read(info))
            for arc, f in added.items():
                out.write(f, arc)
        shutil.move(rewritten, wheel)


def build_wheel(wheel_directory, config_settings=None, metadata_directory=None):
    products = build_products()
    name = maturin.build_wheel(wheel_directory, config_settings, metadata_directory)
    _add_to_wheel(Path(wheel_directory) / name, products)
    return name


def build_editable(wheel_directory, config_settings=None, metadata_directory=None):
    for artifact, dest in build_products():
        for f, arc in _files(artifact, dest):
            target = ROOT / PYTHON_SOURCE / arc
            target.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(f, target)
    return maturin.build_editable(wheel_directory, config_settings, metadata_directory)


def get_requires_for_build_wheel(config_settings=None):
    return maturin.get_requires_for_build_wheel(config_settings)


def get_requires_for_build_editable(config_settings=None):
    return maturin.get_requires_for_build_editable(config_settings)


def get_requires_for_build_sdist(config_settings=None):
    return maturin.get_requires_for_build_sdist(config_settings)


def prepare_metadata_for_build_wheel(metadata_directory, config_settings=None):
    return maturin.prepare_metadata_for_build_wheel(metadata_directory, config_settings)


def prepare_metadata_for_build_editable(metadata_directory, config_settings=None):
    return maturin.prepare_metadata_for_build_editable(metadata_directory, config_settings)


def build_sdist(sdist_directory, config_settings=None):
    return maturin.build_sdist(sdist_directory, config_settings)

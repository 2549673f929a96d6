"""The wheel is complete: one file that, installed alone into a fresh virtualenv (its core
dependencies only), exports an FMU that FMPy validates, carries its licence and type marker, and
names the extra a command needs when its optional module is missing."""

import subprocess
import sys
import venv
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).parents[1]


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    built = sorted((ROOT / ".venv" / "wheel").glob("rockdrill-*.whl"))  # `make setup` builds it
    if built:
        return built[-1]
    out = tmp_path_factory.mktemp("wheel")
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--quiet", "--no-deps", str(ROOT), "-w", str(out)], check=True)
    return next(out.glob("rockdrill-*.whl"))


@pytest.fixture(scope="module")
def fresh(wheel, tmp_path_factory) -> Path:
    """bin/ of a virtualenv holding the wheel and its core dependencies, nothing else."""
    env = tmp_path_factory.mktemp("fresh") / "venv"
    venv.create(env, with_pip=True)
    subprocess.run([env / "bin" / "python", "-m", "pip", "install", "--quiet", str(wheel)], check=True)
    return env / "bin"


def test_the_wheel_carries_the_fmu_binary_the_licence_and_py_typed(wheel):
    names = zipfile.ZipFile(wheel).namelist()
    assert "rockdrill/librockdrill_fmu.so" in names and "rockdrill/_core.abi3.so" in names
    assert "rockdrill/py.typed" in names
    assert any(n.endswith(".dist-info/licenses/LICENSE") for n in names)
    record = next(n for n in names if n.endswith(".dist-info/RECORD"))
    assert "rockdrill/librockdrill_fmu.so,sha256=" in zipfile.ZipFile(wheel).read(record).decode()


def test_a_fresh_install_exports_an_fmu_fmpy_validates(fresh, tmp_path):
    fmpy_validation = pytest.importorskip("fmpy.validation")
    for fmi in ("2", "3"):
        fmu = tmp_path / f"drill{fmi}.fmu"
        run = subprocess.run([fresh / "rockdrill", "export-fmu", "reference", "--out", str(fmu), "--fmi", fmi],
                             capture_output=True, text=True)
        assert run.returncode == 0, run.stderr
        assert fmpy_validation.validate_fmu(str(fmu)) == []


def test_a_fresh_install_has_the_core_only_and_names_each_missing_extra(fresh, tmp_path):
    code = "import importlib.util as u; print([m for m in ('nptdms', 'distributed', 'SALib', 'pymoo', 'asammdf') if u.find_spec(m)])"
    assert subprocess.run([fresh / "python", "-c", code], capture_output=True, text=True).stdout.strip() == "[]"
    tdms = tmp_path / "rig.tdms"
    tdms.write_bytes(b"TDSm" + bytes(60))
    cases = [(["analyze", str(tdms)], "rig"),
             (["sensitivity", "--var", "S_R=26:31", "--method", "morris", "--duration", "0.1"], "studies"),
             (["sweep", "S_R=26,27", "--scheduler", "tcp://127.0.0.1:9", "--duration", "0.1"], "dask")]
    for args, extra in cases:
        run = subprocess.run([fresh / "rockdrill", *args], capture_output=True, text=True)
        assert run.returncode == 2, (args, run.stderr)
        lines = run.stderr.strip().splitlines()
        assert len(lines) == 1 and f"pip install 'rockdrill[{extra}]'" in lines[0], (args, run.stderr)
    run = subprocess.run([fresh / "rockdrill", "simulate", "--duration", "0.05", "--json"], capture_output=True, text=True)
    assert run.returncode == 0 and '"impact_velocity_m_s"' in run.stdout, run.stderr

"""Export a drill as a co-simulation FMU (FMI 2.0 or 3.0) for Linux x86-64.

The FMU's binary is the Rust library of `crates/rockdrill-fmu` (the core and its solver, no
Python at run time); the wheel carries it beside this module (a build product of
`backend/rockdrill_backend.py`). The library also
writes the FMU's `modelDescription.xml` and start-value resource, so variables, value
references and units are declared once, in Rust; this module only zips the files.
"""

from __future__ import annotations

import ctypes
import zipfile
from functools import lru_cache
from pathlib import Path

from .errors import ParameterError
from .files import as_option, atomic_write, check_output_file
from .params import ParameterSet

LIBRARY = "librockdrill_fmu.so"
MODEL_IDENTIFIER = "rockdrill"
# where each standard puts the Linux x86-64 binary
PLATFORM_DIR = {2: "linux64", 3: "x86_64-linux"}


class FmuLibraryMissing(RuntimeError):
    """The FMU binary has not been built into the package."""


def library_path() -> Path:
    path = Path(__file__).parent / LIBRARY
    if not path.is_file():
        raise FmuLibraryMissing(f"the FMU binary {path} is not installed: install rockdrill from its wheel (`pip install .` or `make setup` builds it with crates/rockdrill-fmu)")
    return path


@lru_cache(maxsize=1)
def _library() -> ctypes.CDLL:
    lib = ctypes.CDLL(str(library_path()))
    f = lib.rockdrill_fmu_export_file
    f.argtypes = [ctypes.c_char_p, ctypes.c_int, ctypes.POINTER(ctypes.c_double), ctypes.c_size_t, ctypes.c_char_p,
                  ctypes.c_char_p, ctypes.c_char_p, ctypes.c_size_t, ctypes.POINTER(ctypes.c_size_t)]
    f.restype = ctypes.c_int
    return lib


def _file(which: str, fmi: int, params: ParameterSet) -> str:
    """One file of the FMU, as the library writes it."""
    values = params.vector()
    array = (ctypes.c_double * len(values))(*values)
    args = [which.encode(), fmi, array, len(values), params.name.encode(), (params.title or params.name).encode()]
    needed = ctypes.c_size_t(0)
    _library().rockdrill_fmu_export_file(*args, None, 0, ctypes.byref(needed))
    buffer = ctypes.create_string_buffer(needed.value + 1)
    code = _library().rockdrill_fmu_export_file(*args, buffer, len(buffer), ctypes.byref(needed))
    text = buffer.value.decode()
    if code != 0:
        raise ParameterError("parameter set", params.name, text)
    return text


def export(params: ParameterSet, out: str | Path, fmi: int = 2) -> Path:
    """Writes the FMU of `params` to `out` (a .fmu file); returns its path."""
    if fmi not in PLATFORM_DIR:
        raise ParameterError("--fmi", fmi, "must be 2 or 3")
    out = Path(out)
    if out.suffix != ".fmu":
        raise ParameterError("--out", str(out), "must be a file ending in .fmu")
    check_output_file(out, "--out")
    files = {
        "modelDescription.xml": _file("modelDescription.xml", fmi, params),
        "resources/parameters.txt": _file("parameters.txt", fmi, params),
    }
    binary = f"binaries/{PLATFORM_DIR[fmi]}/{MODEL_IDENTIFIER}.so"
    library = library_path()

    def write_zip(f) -> None:
        with zipfile.ZipFile(f, "w", compression=zipfile.ZIP_DEFLATED) as zf:
            for name, text in files.items():
                zf.writestr(name, text)
            zf.write(library, binary)

    if not out.parent.is_dir():  # as every command's output: the folder must be there
        raise ParameterError("--out", str(out), f"cannot be written: the folder {out.parent} does not exist")
    with as_option("--out", out):
        atomic_write(out, write_zip)  # whole or not at all, never through a planted link, never onto a FIFO
    return out

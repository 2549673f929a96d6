"""The compiled peer: the NumPy reference model's equations in C (c_peer/model.c, a line-for-line
transcription as numba_model.py is; `check()` compares it with the NumPy model at random states,
in every combination of the readings it implements)
integrated by SUNDIALS CVODE (c_peer/driver.c: BDF, dense direct solver with CVODE's own
difference-quotient Jacobian, the same tolerances, the piston's events by CVODE's root finding).
Built here with the system's C compiler against Debian's libsundials-dev (`apt-get install
libsundials-dev`), into a cache folder keyed by the sources; loaded with ctypes. The hybrid run
between events is scipy_engine.hybrid, as for every peer.

Used by engine.py as `C-CVODE`."""

from __future__ import annotations

import ctypes
import hashlib
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np

from rockdrill.verification import numpy_model as nm

SOURCES = Path(__file__).with_name("c_peer")
CFLAGS = ["-O3", "-fPIC", "-shared", "-std=c11"]
LIBS = ["-lsundials_cvode", "-lsundials_nvecserial", "-lsundials_sunmatrixdense", "-lsundials_sunlinsoldense", "-lm"]
N = nm.N_STATES
EVENTS = {"impact": 0, "release": 1, "lift": 2}
# CVODE's counters summed over the segments (beside steps, RHS evaluations and Jacobians)
COUNTERS = ("setups", "error_test_failures", "newton_iterations", "newton_failures")


class PeerUnavailable(RuntimeError):
    """The C peer cannot be built here (no compiler, no SUNDIALS)."""


class Segment(ctypes.Structure):
    _fields_ = [("t_event", ctypes.c_double), ("x_max", ctypes.c_double), ("steps", ctypes.c_long),
                ("rhs_evaluations", ctypes.c_long), ("jacobians", ctypes.c_long), ("setups", ctypes.c_long),
                ("error_test_failures", ctypes.c_long), ("newton_iterations", ctypes.c_long), ("newton_failures", ctypes.c_long),
                ("status", ctypes.c_int)]


def build() -> Path:
    """The shared library, compiled if its sources changed since the last build."""
    files = sorted(SOURCES.glob("*.[ch]"))
    digest = hashlib.sha1(b"".join(f.read_bytes() for f in files) + " ".join(CFLAGS + LIBS).encode()).hexdigest()[:12]
    cache = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "rockdrill-bench"
    lib = cache / f"c_peer-{digest}.so"
    if lib.exists():
        return lib
    cc = os.environ.get("CC", "cc")
    if shutil.which(cc) is None:
        raise PeerUnavailable(f"C-CVODE: no C compiler ({cc}); install gcc, or set CC")
    if not Path("/usr/include/cvode/cvode.h").exists() and not os.environ.get("CPATH"):
        raise PeerUnavailable("C-CVODE: SUNDIALS' headers are missing: apt-get install libsundials-dev")
    cache.mkdir(parents=True, exist_ok=True)
    tmp = lib.with_suffix(f".{os.getpid()}.tmp")
    cmd = [cc, *CFLAGS, "-I", str(SOURCES), *[str(f) for f in files if f.suffix == ".c"], "-o", str(tmp), *LIBS]
    done = subprocess.run(cmd, capture_output=True, text=True)
    if done.returncode:
        raise PeerUnavailable(f"C-CVODE: the build failed ({' '.join(cmd)}):\n{done.stderr}")
    tmp.replace(lib)
    return lib


_lib = None


def library():
    global _lib
    if _lib is None:
        lib = ctypes.CDLL(str(build()))
        dp = ctypes.POINTER(ctypes.c_double)
        lib.peer_names.restype = ctypes.POINTER(ctypes.c_char_p)
        lib.peer_readings.restype = ctypes.POINTER(ctypes.c_char_p)
        lib.peer_new.restype = ctypes.c_void_p
        lib.peer_new.argtypes = [dp, ctypes.c_double, dp]
        lib.peer_segment.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_int, ctypes.c_double, ctypes.c_double, dp,
                                     ctypes.c_double, ctypes.POINTER(Segment)]
        lib.peer_free.argtypes = [ctypes.c_void_p]
        lib.peer_rates.argtypes = [dp, dp, ctypes.c_int, dp, dp]
        _lib = lib
    return _lib


def _strings(ptr) -> list[str]:
    out, i = [], 0
    while ptr[i] is not None:
        out.append(ptr[i].decode())
        i += 1
    return out


def readings() -> dict[str, set[str]]:
    """The named choices the C model implements: {choice parameter: its options}."""
    out: dict[str, set[str]] = {}
    for r in _strings(library().peer_readings()):
        name, option = r.split("=")
        out.setdefault(name, set()).add(option)
    return out


def params_array(values) -> np.ndarray:
    """The C Params struct's values for a parameter set: its parameters by name, then the
    model's constants as the NumPy model has them."""
    p = dict(values)
    names = _strings(library().peer_names())
    missing = [n for n in names if n not in p and not hasattr(nm, n)]
    if missing:
        raise SystemExit(f"C-CVODE: the parameter set has no {', '.join(missing)} (the C peer reads them)")
    return np.array([float(p[n]) if n in p else float(getattr(nm, n)) for n in names])


def _ptr(a: np.ndarray):
    return a.ctypes.data_as(ctypes.POINTER(ctypes.c_double))


def rates(pa: np.ndarray, y, free: bool) -> tuple[np.ndarray, np.ndarray]:
    y = np.ascontiguousarray(y, dtype=float)
    dydt, dlnp = np.empty(N), np.empty(8)
    library().peer_rates(_ptr(pa), _ptr(y), int(free), _ptr(dydt), _ptr(dlnp))
    return dydt, dlnp


def check(values, samples: int = 8, seed: int = 0) -> dict:
    """The C rates against the NumPy model's at random states near the initial one (both modes),
    in every combination of the readings it implements, as numba_model.check
    (scipy_engine.check_transcription)."""
    import scipy_engine

    def rates_for(drill):
        pa = params_array(drill)
        return lambda y, free: rates(pa, y, free)

    return scipy_engine.check_transcription(values, readings(), rates_for, samples, seed)


def run(params, duration: float, rtol: float, atol: float, max_wall: float = 3600.0) -> dict:
    """The hybrid run (scipy_engine.hybrid) with each smooth segment integrated by CVODE in C."""
    import scipy_engine

    lib = library()
    pa = params_array(params)
    a = np.ascontiguousarray(scipy_engine.tolerances(dict(params), atol))
    peer = lib.peer_new(_ptr(pa), rtol, _ptr(a))
    if not peer:
        raise SystemExit("C-CVODE: SUNDIALS could not create its context")
    out = Segment()
    totals = dict.fromkeys(COUNTERS, 0)

    def segment(free, t, ys, ev, _a):
        s = np.ascontiguousarray(ys, dtype=float).copy()
        lib.peer_segment(peer, int(free), EVENTS[ev.kind], float(ev.release), float(t), _ptr(s), float(duration), ctypes.byref(out))
        event = out.status == 1
        for k in COUNTERS:
            totals[k] += getattr(out, k)
        return {"event": event, "ok": out.status >= 0, "steps": out.steps, "nfev": out.rhs_evaluations,
                "jacobians": out.jacobians, "x_max": out.x_max, "t_event": out.t_event if event else None,
                "y_event": s if event else None}

    try:
        return {**scipy_engine.hybrid(params, duration, atol, segment, max_wall), **totals}
    finally:
        lib.peer_free(peer)

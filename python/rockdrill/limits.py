"""The memory budget: work that would not fit in memory (a sweep of 10^8 designs, a time series of
10^9 samples) is refused before it starts, with the estimate in the message, instead of ending
in a MemoryError after minutes.

The budget defaults to half of the machine's physical memory; `set_budget` (the CLI's
`--memory-budget`, e.g. "2 GB") or the ROCKDRILL_MEMORY_BUDGET environment variable changes it.
The estimates are per item, from measured peaks (see the constants), so they are approximate:
they guard against the orders of magnitude a typo makes, not against the last percent."""

from __future__ import annotations

import os

from .errors import ParameterError

# Peak memory per time-series value of `simulate(..., output_interval=...)`: the core's buffer
# (8 bytes), the DataFrame's columns built from it (8), which `Result.write` hands to pyarrow
# without a copy, and the encoded file's buffers. Measured (peak RSS above the interpreter's,
# 1.32e7 values: 0.3 s of the reference drill at 1 us): 16.4 bytes per value to run and tabulate,
# 17.2 with `write` (23 and 32 when the DataFrame was one block and the write copied it); 40
# leaves headroom.
BYTES_PER_SERIES_VALUE = 40
# Peak memory per design of a study: its task (changes, key), its row (about 40 metrics) and its
# line of the table. Measured 3.2 kB per design (10^5 designs of a one-parameter grid, rows and
# table); 8 kB leaves room for the store's copy of the rows and the Parquet writes.
BYTES_PER_DESIGN = 8_000
# Peak memory of reading a recording, per byte of its file, by format (`rig.read`, above the
# interpreter with its libraries; measured on one 0.6 s recording at 1 MHz, 5 channels, written
# by `generate.write`): CSV 8.9 (pandas' parser: 60 MB file, 536 MB), MAT v5 2.8, TDMS 3.6,
# MDF4 4.9, UFF 58b 4.3, and MAT v7.3 (HDF5, compressed 3.8 to 1) 12.7. A compressed file can
# hold more per byte than this one did; the estimate then reads low (the budget is a guard
# against orders of magnitude, see above).
BYTES_READ_PER_FILE_BYTE = {"csv": 12, "mat": 16, "tdms": 6, "mdf": 8, "uff": 6}
# Peak memory per value (one channel, one sample) of a recording in memory, added by its blow
# analysis (`rig.analyze`: filters, velocity, per-blow fits): measured 9 B (3.6e6 values, 32 MB).
BYTES_PER_ANALYSED_VALUE = 16
# Peak memory of one pool worker: measured 97 MB resident (47 MB its own) for a worker that
# imported a study's modules (pandas, pyarrow) and ran the reference drill for 3 s; 200 MB leaves
# room for a design's curves.
BYTES_PER_WORKER = 200_000_000

_budget: int | None = None


def machine_memory() -> int | None:
    try:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):
        return None


def default_budget() -> int:
    """Half the physical memory (4 GB where it cannot be read)."""
    total = machine_memory()
    return total // 2 if total else 4 * 1024**3


def parse_budget(text: object, option: str = "--memory-budget") -> int:
    """Bytes of "2 GB", "512 MiB", "1e9" (bytes) and the like."""
    from .units import to_si

    value = to_si(option, text, "byte", "byte", example="2 GB")
    if not value >= 1e6:
        raise ParameterError(option, text, "must be at least 1 MB")
    return _within_machine(option, text, int(value))


def _within_machine(option: str, text: object, value: int) -> int:
    """A budget above the physical memory would let work start that ends in an allocation failure."""
    total = machine_memory()
    if total and value > total:
        raise ParameterError(option, text, f"is more than this machine's memory ({size_text(total)}): work that needs it "
                             "would end in an allocation failure instead of a refusal")
    return value


def budget() -> int:
    if _budget is not None:
        return _budget
    env = os.environ.get("ROCKDRILL_MEMORY_BUDGET")
    return parse_budget(env, "ROCKDRILL_MEMORY_BUDGET") if env else default_budget()


def set_budget(value: int | str | None) -> None:
    """The budget for this process (None: back to the default)."""
    global _budget
    if value is None:
        _budget = None
    elif isinstance(value, int) and not isinstance(value, bool):
        if value < 1_000_000:
            raise ParameterError("memory budget", value, "must be at least 1 MB")
        _budget = _within_machine("memory budget", value, value)
    else:
        _budget = parse_budget(value)


def available_cores() -> int:
    """The cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0)) or 1
    except (AttributeError, OSError):
        return os.cpu_count() or 1


def check_workers(option: str, workers: int) -> int:
    """`workers` if a pool of that many fits this machine: at most its cores (more run no faster
    and each holds its own memory), and within the memory budget."""
    cores = available_cores()
    if workers > cores:
        raise ParameterError(option, workers, f"must be at most {cores}, the cores this process may use (more workers than "
                             "cores run no faster, and each takes memory)")
    check(option, workers, f"a pool of {workers} workers", workers * BYTES_PER_WORKER)
    return workers


def size_text(n: float) -> str:
    for unit, f in (("TB", 1e12), ("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if n >= f:
            return f"{n / f:.3g} {unit}"
    return f"{n:.0f} B"


def check(option: str, value: object, what: str, needed_bytes: float) -> None:
    """ParameterError if `what` would need more than the budget."""
    allowed = budget()
    if needed_bytes > allowed:
        raise ParameterError(option, value, f"{what} needs about {size_text(needed_bytes)} of memory, more than the "
                             f"budget of {size_text(allowed)} (--memory-budget or ROCKDRILL_MEMORY_BUDGET to change it)")


def check_designs(option: str, value: object, n: float) -> None:
    check(option, value, f"a study of {n:.4g} designs", n * BYTES_PER_DESIGN)


def check_series(option: str, value: object, samples: float, columns: int) -> None:
    check(option, value, f"a time series of {samples:.4g} samples x {columns} columns",
          samples * columns * BYTES_PER_SERIES_VALUE)


def check_recording_file(path, fmt: str, file_bytes: int) -> None:
    """Reading a recording file whose estimated need exceeds the budget is refused before it starts."""
    check("file", str(path), f"reading this {size_text(file_bytes)} {fmt.upper()} file",
          file_bytes * BYTES_READ_PER_FILE_BYTE.get(fmt, max(BYTES_READ_PER_FILE_BYTE.values())))


def recording_read_limit(fmt: str) -> int:
    """The largest file of format `fmt` the budget lets a reader take in (bytes)."""
    return int(budget() // BYTES_READ_PER_FILE_BYTE.get(fmt, max(BYTES_READ_PER_FILE_BYTE.values())))


def check_rig_work(source: str, values: int, model_samples: float = 0.0, model_columns: int = 0, model_what: str = "") -> None:
    """A recording's analysis (`values` = samples x channels) and, for a comparison or a fit, the
    model's run sampled like it (`model_samples` x `model_columns`), checked before either starts."""
    what = f"the analysis of its {values:.4g} values" + (f" and {model_what} ({model_samples:.4g} samples x {model_columns} "
                                                           "columns)" if model_samples else "")
    check("recording", source, what, values * BYTES_PER_ANALYSED_VALUE + model_samples * model_columns * BYTES_PER_SERIES_VALUE)

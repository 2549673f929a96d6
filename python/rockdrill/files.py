"""Writing output files so that nothing is lost, mixed or misdirected.

Every file is written under a unique temporary name in its folder (created exclusively, so never
through an existing file or symbolic link) and renamed over its final name, which replaces a link
there rather than writing through it; a reader sees the old file or the new one, never half of
one. A folder rockdrill creates inside an output (`<out>.d/rows`, say) must not be a symbolic link
it did not make. An output folder is locked while a run writes to it, so a second run into the
same folder is refused instead of mixing its files with the first's.

An output goes to a regular file or a new path: a FIFO, a device, a socket or a folder where a
file is to be written is refused, never replaced (a symbolic link is replaced, never followed).
A file that cannot be written (no space left, no permission) is one ParameterError naming it.
rockdrill removes only files it wrote: each output folder keeps a manifest of the files written
into it (`MANIFEST_NAME`), and a file is removed only if listed there and unchanged since.
"""

from __future__ import annotations

import json
import os
import stat
import tempfile
from contextlib import contextmanager, suppress
from pathlib import Path
from typing import BinaryIO, Callable, Iterator

from .errors import ParameterError

LOCK_NAME = ".rockdrill.lock"
MANIFEST_NAME = ".rockdrill-manifest.json"
# the name a write error carries until the command renames it after its option (`as_option`)
OUTPUT = "output file"


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


# a new file's mode, as open() would give it (mkstemp's temporary files are 0600)
FILE_MODE = 0o666 & ~_umask()


def check_output_file(path: str | Path, option: str = OUTPUT) -> Path:
    """`path` if a file may be written there: a new path, a regular file or a symbolic link (the
    write replaces the link, never follows it); anything else is refused, never replaced."""
    from .reading import kind

    path = Path(path)
    try:
        mode = os.lstat(path).st_mode
    except FileNotFoundError:
        return path
    except (OSError, ValueError) as e:
        raise ParameterError(option, str(path), f"cannot be written: {getattr(e, 'strerror', None) or e}") from None
    if not (stat.S_ISREG(mode) or stat.S_ISLNK(mode)):
        raise ParameterError(option, str(path), f"is a {kind(mode)}: an output goes to a regular file or a new path")
    return path


def write_error(path: str | Path, e: OSError, option: str = OUTPUT) -> ParameterError:
    return ParameterError(option, str(path), f"cannot be written: {e.strerror or e}")


def atomic_write(path: str | Path, data: bytes | str | Callable[[BinaryIO], None]) -> Path:
    """Writes `data` (or what `data(file)` writes) to `path` through a unique temporary file in
    the same folder."""
    path = check_output_file(path)
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    except OSError as e:
        raise write_error(path, e) from None
    try:
        with os.fdopen(fd, "wb") as f:
            if callable(data):
                data(f)
            else:
                f.write(data.encode("utf-8") if isinstance(data, str) else data)
            f.flush()
            os.fsync(f.fileno())
            os.fchmod(f.fileno(), FILE_MODE)
        check_output_file(path)  # nothing else took the name meanwhile
        os.replace(tmp, path)
    except BaseException as e:
        with suppress(OSError):
            os.unlink(tmp)
        if isinstance(e, OSError):
            raise write_error(path, e) from None
        raise
    return path


@contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """For a library that writes to a path of its own (scipy's savemat, asammdf, npTDMS, ...): a
    unique temporary path in the same folder, with `path`'s suffix (some libraries choose the
    format by it), renamed over `path` when the block ends without error and removed otherwise.
    It exists (empty, created exclusively) when the block starts."""
    path = check_output_file(path)
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=f".tmp{path.suffix}", dir=path.parent)
    except OSError as e:
        raise write_error(path, e) from None
    os.close(fd)
    try:
        yield Path(tmp)
        os.chmod(tmp, FILE_MODE)
        check_output_file(path)
        os.replace(tmp, path)
    except BaseException as e:
        with suppress(OSError):
            os.unlink(tmp)
        if isinstance(e, OSError):
            raise write_error(path, e) from None
        raise


@contextmanager
def as_option(option: str, path: str | Path) -> Iterator[None]:
    """An output that cannot be written (no space left, no permission, a FIFO in its place) is bad
    input naming the option the user typed: `--out = 'x.fmu': cannot be written: ...`."""
    try:
        yield
    except ParameterError as e:
        if e.name != OUTPUT:
            raise
        raise ParameterError(option, e.value, e.rule, e.source) from None
    except OSError as e:
        raise write_error(path, e, option) from None


class Manifest:
    """The files rockdrill wrote into an output folder, each with its size and modification time
    as written (`MANIFEST_NAME` in the folder). `remove` removes a file only if it is listed and
    unchanged since: a user's file of that name, or one edited since, stays."""

    def __init__(self, folder: str | Path):
        self.folder = Path(folder)
        self.path = self.folder / MANIFEST_NAME
        self.files = self._read()

    def _read(self) -> dict[str, list[int]]:
        from .reading import read_text

        try:
            files = json.loads(read_text(self.path, "manifest", limit=1_000_000)).get("files", {})
        except (ParameterError, ValueError, AttributeError):
            return {}  # none, or not one of ours: then nothing is ours to remove
        return {k: v for k, v in files.items() if isinstance(k, str) and "/" not in k and isinstance(v, list)}

    @staticmethod
    def _signature(st: os.stat_result) -> list[int]:
        return [st.st_size, st.st_mtime_ns, st.st_ino]

    def record(self, paths: list[Path]) -> None:
        for p in paths:
            p = Path(p)
            if p.parent.resolve() == self.folder.resolve():
                self.files[p.name] = self._signature(os.lstat(p))
        atomic_write(self.path, json.dumps({"written_by": "rockdrill", "files": self.files}, indent=1) + "\n")

    def remove(self, name: str) -> bool:
        """Removes `name` if rockdrill wrote it and it is unchanged since; True if it did."""
        path = self.folder / name
        try:
            st = os.lstat(path)
        except FileNotFoundError:
            self.files.pop(name, None)
            return False
        if not stat.S_ISREG(st.st_mode) or self.files.get(name) != self._signature(st):
            return False
        path.unlink()
        del self.files[name]
        return True


def write_figure(fig, path: str | Path, dpi: int = 100) -> Path:
    return atomic_write(path, lambda f: fig.savefig(f, format="png", dpi=dpi))


def write_parquet(df, path: str | Path, **kwargs) -> Path:
    return atomic_write(path, lambda f: df.to_parquet(f, **kwargs))


def write_series_parquet(df, path: str | Path, repeated: tuple[str, ...] = ()) -> Path:
    """A long table of floats (time series, gauge traces) as Parquet, without its index, its
    columns handed to pyarrow as they are (pandas' own conversion costs a quarter of the write
    even when it copies nothing). pyarrow's default tries a dictionary on every column and, for
    measured floats, gives up on it after most of the write's time; here only the columns in
    `repeated` (a few values many times, e.g. each blow's impact time) are dictionary-encoded, the
    other floats are byte-stream-split (their bytes grouped by significance, so that the
    compressor finds repeats) and compressed with snappy, the format's default codec, which every
    Parquet reader knows. For a 30 s run this takes a third of the default's time and three
    quarters of its space (benchmarks/writing.py). `df.attrs` is kept where pandas keeps it
    (`pandas.read_parquet` gives it back)."""
    import json

    import pyarrow as pa
    import pyarrow.parquet as pq

    table = pa.table({str(c): df[c].to_numpy() for c in df.columns})
    if df.attrs:
        table = table.replace_schema_metadata({"PANDAS_ATTRS": json.dumps(df.attrs)})
    encoding = {c: "BYTE_STREAM_SPLIT" for c, f in zip(table.column_names, table.schema)
                if c not in repeated and pa.types.is_floating(f.type)}
    return atomic_write(path, lambda f: pq.write_table(table, f, compression="snappy", use_dictionary=list(repeated),
                                                       column_encoding=encoding))


def write_csv(df, path: str | Path, **kwargs) -> Path:
    return atomic_write(path, lambda f: df.to_csv(f, **kwargs))


def output_dir(path: str | Path, option: str = "--out") -> Path:
    """The folder `path` (made if missing); the user's own link to a folder is followed."""
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise ParameterError(option, str(path), "is not a folder")
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise ParameterError(option, str(path), f"cannot be written: {e.strerror or e}") from None
    if not path.is_dir():
        raise ParameterError(option, str(path), "is not a folder")
    return path


def check_writable_dir(path: str | Path, option: str = "--out") -> Path:
    """ParameterError unless `path` is a folder that can be written, or can be made (its nearest
    existing ancestor is a writable folder); nothing is made, so bad input found later leaves
    nothing behind."""
    path = Path(path)
    if path.exists():
        if not path.is_dir():
            raise ParameterError(option, str(path), "is not a folder")
        if not os.access(path, os.W_OK | os.X_OK):
            raise ParameterError(option, str(path), "cannot be written: Permission denied")
        return path
    parent = next((a for a in path.absolute().parents if a.exists()), None)
    if parent is None or not parent.is_dir():
        raise ParameterError(option, str(path), f"cannot be written: {parent} is not a folder")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise ParameterError(option, str(path), f"cannot be written: {parent} is not writable")
    return path


def own_dir(path: str | Path, option: str = "--out") -> Path:
    """A folder rockdrill makes inside (or beside) an output: refused if something planted a
    symbolic link there."""
    path = Path(path)
    if path.is_symlink():
        raise ParameterError(option, str(path), "is a symbolic link rockdrill did not make; remove it or choose another output")
    return output_dir(path, option)


@contextmanager
def locked_output(path: str | Path, option: str = "--out") -> Iterator[Path]:
    """The output folder `path` (made if missing), locked while the block writes into it; an
    unwritable folder is bad input (ParameterError naming `option`)."""
    directory = output_dir(path, option)
    with OutputLock(directory, option), as_option(option, path):
        yield directory


class OutputLock:
    """An exclusive lock on an output folder for as long as a run writes there (released when the
    run ends, even by a kill: the kernel drops a dead process's locks). Its file is removed on
    release, so a finished output holds only what the run wrote; a killed run's file stays, free
    to take."""

    def __init__(self, directory: str | Path, option: str = "--out"):
        import fcntl

        self.path = Path(directory) / LOCK_NAME
        while True:
            try:
                self._fd = os.open(self.path, os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW, 0o644)
            except OSError as e:
                raise ParameterError(option, str(directory), f"cannot be locked for writing: {e.strerror or e}") from None
            try:
                fcntl.flock(self._fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                holder = os.pread(self._fd, 32, 0).decode(errors="replace").strip() or "?"
                os.close(self._fd)
                raise ParameterError(option, str(directory), f"is in use by another rockdrill run (pid {holder}); "
                                     "wait for it to end or choose another output") from None
            if self._is_the_file_at_path():
                break
            # the run that held it removed the file between our open and our lock: the lock is on
            # a file no other run can find, so take the one at the path now
            os.close(self._fd)
        os.ftruncate(self._fd, 0)
        os.pwrite(self._fd, str(os.getpid()).encode(), 0)

    def _is_the_file_at_path(self) -> bool:
        try:
            return os.path.samestat(os.fstat(self._fd), os.stat(self.path, follow_symlinks=False))
        except FileNotFoundError:
            return False

    def release(self) -> None:
        if self._fd is not None:
            # removed while still held, so no other run can have locked the file being removed
            try:
                os.unlink(self.path)
            except OSError:
                pass  # the output stays valid with the file left in it
            os.close(self._fd)  # closing drops the lock
            self._fd = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.release()

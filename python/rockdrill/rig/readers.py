"""Readers for what rigs write, through the well-kept libraries: CSV (pandas; the header's units
in any of the usual conventions, delimiter and decimal comma detected), MATLAB .mat v4/v5
(scipy.io) and v7.3 (pymatreader, HDF5) with structs and matrices, NI TDMS (npTDMS; groups,
either byte order), Universal File dataset 58/58b (pyuff; the LMS Testlab export) and ASAM MDF4
(asammdf, read raw; only linear, rational and tabular conversions, applied here: no formula from a
file is ever evaluated). Every reader returns a `Raw`: source channels
(values, unit if the file states one), the time base the format gives if any, and the source
channels it could not use with the reason; `read` picks the time, maps, converts and checks.
Anything unreadable ends in one ParameterError naming the file and the problem.

Source names in a channel map:
- CSV: the column name without its unit (`Time (s)` -> `Time`);
- MAT: the variable, `struct.field` (nested: `rig.p.front`) and `matrix[:, k]` for the columns
  of a tall 2-D matrix, `matrix[k, :]` for the rows of a wide one (k from 0);
- TDMS: `group/channel`, or the plain channel name when no other group has one of that name;
- UFF: the function's id string (record 1, id1) exactly, whatever characters it holds;
- MDF: the channel name."""

from __future__ import annotations

import csv
import io
import re
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import ParameterError
from ..limits import check_recording_file, recording_read_limit
from ..reading import check_input, read_bytes
from .recording import ChannelMap, Recording, assemble

FORMATS = {".csv": "csv", ".txt": "csv", ".mat": "mat", ".tdms": "tdms", ".uff": "uff", ".unv": "uff", ".mf4": "mdf",
           ".mdf": "mdf"}
TIME_NAMES = ("time", "t", "zeit", "temps")  # taken as the time channel, any case, when the map names none present


@dataclass
class Raw:
    channels: dict[str, tuple[np.ndarray, str | None]]
    times: dict[str, tuple[np.ndarray, str]] = field(default_factory=dict)  # per channel, where the format gives one
    label: str = ""
    skipped: dict[str, str] = field(default_factory=dict)  # source name -> why it cannot be used


def read(path: str | Path, cmap: ChannelMap | None = None, allow_gaps: bool = False) -> Recording:
    p = Path(path)
    size = check_input(p, "file")  # a regular file (a FIFO would block, /dev/zero never end)
    fmt = FORMATS.get(p.suffix.lower())
    if fmt is None:
        raise ParameterError("file", str(p), f"has an unknown format '{p.suffix}': one of {', '.join(sorted(FORMATS))}")
    cmap = cmap or ChannelMap.default()
    check_recording_file(p, fmt, size)
    try:
        with _libraries_quiet():
            raw = _READERS[fmt](p)
        if not raw.channels:
            skipped = f" ({_listing(raw.skipped)})" if raw.skipped else ""
            raise ParameterError("file", str(p), f"holds no numeric channels{skipped}: empty, truncated or not a {fmt.upper()} file")
        time, time_unit = _time(raw, cmap, str(p))
        _one_time_base(raw, cmap, time, str(p))
    except (ParameterError, ModuleNotFoundError):  # a reader not installed: its extra is named (rockdrill.extras)
        raise
    except Exception as e:  # noqa: BLE001 - each library fails its own way on a bad file
        text = " ".join(str(e).split())  # one line, whatever the library wrote
        raise ParameterError("file", str(p), f"cannot be read as {fmt.upper()}: {type(e).__name__}: {text}") from None
    with np.errstate(over="ignore", invalid="ignore"):  # a damaged file's huge values become inf: refused as non-finite
        return assemble(str(p), fmt, time, raw.channels, cmap, raw.label, time_unit=time_unit, skipped=raw.skipped,
                        allow_gaps=allow_gaps)


@contextmanager
def _libraries_quiet():
    """The reading libraries' own log lines and warnings (npTDMS' "Unrecognised version number",
    asammdf's, scipy's) are not shown: what makes a file unusable ends in one ParameterError."""
    import logging
    import warnings

    before = logging.root.manager.disable
    logging.disable(logging.CRITICAL)  # every logger, whatever handler and level a library gave its own
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            yield
    finally:
        logging.disable(before)


def _listing(skipped: dict[str, str]) -> str:
    return "; ".join(f"'{k}' {v}" for k, v in list(skipped.items())[:6])


def _time(raw: Raw, cmap: ChannelMap, source: str):
    """(time values or None, the unit they are in): the map's time channel, else a channel named
    like time, else the time base the format gives the piston channel, else the map's rate. A
    rate is for a file without time: given for a file with its own, it is refused (it would
    replace the file's time base, and every duration read from it, without a word)."""
    own = _own_time(raw, cmap)
    if cmap.rate:
        if own is not None:
            what, _, (values, unit) = own
            t = np.asarray(values, dtype=float).ravel()
            span = np.ptp(t[np.isfinite(t)]) * _time_factor(cmap.time_unit or unit or "s", source) if np.isfinite(t).sum() > 1 else 0.0
            its_rate = f", {(len(t) - 1) / span:.6g} Hz" if span > 0 else ""
            raise ParameterError(cmap.rate_option, f"{cmap.rate:g} Hz", f"is for a file without a time channel, and {source} has "
                                 f"its own ({what}{its_rate}): leave out {cmap.rate_option}")
        return None, "s"
    if own is not None:
        _, channel, (values, unit) = own
        if channel is not None:
            raw.channels.pop(channel)
        return values, unit or "s"
    name = cmap.time_channel
    if name is not None and name in raw.skipped:
        raise ParameterError("file", source, f"time channel '{name}' {raw.skipped[name]}")
    raise ParameterError("file", source, f"has no time channel '{cmap.time_channel}' and gives no time base; its channels: "
                         f"{_names(raw.channels)} (name the time channel in the map's [time] channel, or give its rate)")


def _own_time(raw: Raw, cmap: ChannelMap):
    """The file's own time, if it has one: (what it is, the channel holding it or None for the
    format's time base, (values, unit)): the map's time channel, else the one channel named like
    time, else the time base the format gives the piston channel (or every channel alike)."""
    name = cmap.time_channel
    if name is None or (name not in raw.channels and name == "time"):
        found = [k for k in raw.channels if k.strip().lower() in TIME_NAMES]
        name = found[0] if len(found) == 1 else name
    if name is not None and name in raw.channels:
        return f"time channel '{name}'", name, raw.channels[name]
    piston = cmap.channels["piston_position"].source
    if piston in raw.times:
        return f"the time base of channel '{piston}'", None, raw.times[piston]
    if raw.times and len({len(t) for t, _ in raw.times.values()}) == 1:
        return "the time base of its channels", None, next(iter(raw.times.values()))
    return None


def _time_factor(unit: str, source: str) -> float:
    from .recording import factor

    return factor("time", unit, "s", source)


def _one_time_base(raw: Raw, cmap: ChannelMap, time, source: str) -> None:
    """Mapped channels with a time base of their own (MDF channel groups, TDMS waveforms, UFF
    functions) must share the one chosen, else the analysis would pair samples of different
    instants."""
    if time is None:
        return
    for name, spec in cmap.channels.items():
        own = raw.times.get(spec.source)
        if own is not None and len(own[0]) != len(time):
            raise ParameterError("file", source, f"channel '{spec.source}' (for {name}) has a time base of its own ({len(own[0])} "
                                 f"samples) unlike the time chosen ({len(time)} samples): record the channels on one raster, "
                                 "or resample them into one file")


def _names(chans) -> str:
    names = list(chans)
    return ", ".join(f"'{n}'" for n in names[:12]) + (f" ... ({len(names)} in all)" if len(names) > 12 else "")


# --- CSV ---------------------------------------------------------------------------------------

_UNIT_FORMS = (re.compile(r"^(.*?)\s*\[([^\]]*)\]$"), re.compile(r"^(.*?)\s*\(([^)]*)\)$"))
_SLASH = re.compile(r"^(.+?)\s*/\s*([^/\s][^/]*)$")
_NUMBER = re.compile(r"^\s*[-+]?(\d+([.,]\d*)?|[.,]\d+)([eE][-+]?\d+)?\s*$|^\s*[-+]?(nan|inf)\s*$", re.I)
_COMMA_DECIMAL = re.compile(r"^\s*[-+]?\d*,\d+([eE][-+]?\d+)?\s*$")
_DOT_DECIMAL = re.compile(r"^\s*[-+]?\d*\.\d+([eE][-+]?\d+)?\s*$")


def _is_unit(text: str) -> bool:
    from ..units import registry

    try:
        registry().parse_units(text)
        return True
    except Exception:  # noqa: BLE001 - pint raises several kinds for a non-unit
        return False


def split_header(header: str) -> tuple[str, str | None]:
    """`name [unit]`, `name (unit)` or `name/unit` -> (name, unit); a plain name -> (name, None).
    `name/unit` only when the part after the slash is a unit (so `P front/rear` stays a name)."""
    h = header.strip()
    for form in _UNIT_FORMS:
        m = form.match(h)
        if m and m.group(1):
            return m.group(1).strip(), _unit_or_none(m.group(2))
    m = _SLASH.match(h)
    if m and _is_unit(m.group(2).strip()):
        return m.group(1).strip(), _unit_or_none(m.group(2))
    return h, None


def _unit_or_none(u: str | None) -> str | None:
    u = (u or "").strip()
    return None if u in ("", "-", "1") else u


def _decode(p: Path) -> str:
    data = read_bytes(p, "file", recording_read_limit("csv"))
    for enc in ("utf-8-sig", "cp1252", "latin-1"):
        try:
            return data.decode(enc)
        except UnicodeDecodeError:
            continue
    raise ParameterError("file", str(p), "is not text")


def _delimiter(lines: list[str]) -> str:
    """The delimiter that splits the header and the first data lines into the same number (>= 2)
    of fields: tab, semicolon, comma or bar, in that order of preference."""
    for d in ("\t", ";", ",", "|"):
        counts = {len(row) for row in csv.reader(lines, delimiter=d)}
        if len(counts) == 1 and counts.pop() >= 2:
            return d
    return ","


def _whole_rows(p: Path, lines: list[str], d: str, fields: int) -> None:
    """ParameterError for a row with fewer fields than the header: a file cut mid-row (its last
    row), or a broken line. (A missing sample is an empty field, which keeps the count.)"""
    short = [i for i, ln in enumerate(lines) if ln.count(d) < fields - 1]  # quotes aside: checked below
    for i in short:
        n = len(next(csv.reader([lines[i]], delimiter=d)))
        if n < fields:
            where = "its last row" if i == len(lines) - 1 else f"row {i + 1}"
            raise ParameterError("file", str(p), f"{where} has {n} of the header's {fields} fields: "
                                 + ("cut mid-row (truncated)" if i == len(lines) - 1 else "a broken or cut line"))


def _csv(p: Path) -> Raw:
    import pandas as pd

    text = _decode(p)
    lines = [ln for ln in text.splitlines() if ln.strip()]
    if len(lines) < 2:
        raise ParameterError("file", str(p), "holds no data rows (a header at most)")
    d = _delimiter(lines[:40])
    head = list(csv.reader(lines[:3], delimiter=d))
    header = [h.strip() for h in head[0]]
    _whole_rows(p, lines, d, len(head[0]))
    units_row = len(head) > 2 and not any(_NUMBER.match(c) for c in head[1] if c.strip()) and any(
        _NUMBER.match(c) for c in head[2] if c.strip())
    sample = [c for row in csv.reader(lines[2 if units_row else 1:60], delimiter=d) for c in row]
    decimal = "," if d != "," and any(_COMMA_DECIMAL.match(c) for c in sample) and not any(_DOT_DECIMAL.match(c) for c in sample) else "."
    df = pd.read_csv(io.StringIO(text), sep=d, decimal=decimal, header=0, skiprows=[1] if units_row else None, dtype=str,
                     skipinitialspace=True, keep_default_na=False)
    # a CSV says it is generated by its name or by a `generated` column (rockdrill's writer adds one)
    raw = Raw({}, label="generated" if "generated" in p.name or "generated" in header else "")
    for k, col in enumerate(df.columns):
        name, unit = split_header(header[k] if k < len(header) else str(col))
        if units_row and k < len(head[1]) and _unit_or_none(head[1][k]) is not None:
            unit = _unit_or_none(head[1][k].strip("[]() "))
        cells = df[col].str.strip()
        if decimal == ",":
            cells = cells.str.replace(",", ".", regex=False)
        values = pd.to_numeric(cells.replace("", "nan"), errors="coerce").to_numpy(dtype=float)
        if not np.isfinite(values).any():
            raw.skipped[name] = "holds no numbers"
            continue
        if name in raw.channels:
            raw.skipped[name] = "names more than one column"
            del raw.channels[name]
            continue
        raw.channels[name] = (values, unit)
    return raw


# --- MAT ---------------------------------------------------------------------------------------


def _mat(p: Path) -> Raw:
    with open(p, "rb") as f:
        head = f.read(520)
    if b"MATLAB 7.3" in head[:128] or head[:8] == b"\x89HDF\r\n\x1a\n" or head[512:520] == b"\x89HDF\r\n\x1a\n":
        from pymatreader import read_mat

        data = read_mat(str(p))
    else:
        from scipy.io import loadmat

        try:
            data = loadmat(p, squeeze_me=True, simplify_cells=True)
        except NotImplementedError:  # a v7.3 file without the usual header text
            from pymatreader import read_mat

            data = read_mat(str(p))
    units = data.get("units") if isinstance(data.get("units"), dict) else {}
    raw = Raw({}, label=str(data.get("label", "")) if isinstance(data.get("label", ""), str) else "")
    for k, v in data.items():
        if k.startswith("__") or k in ("units", "label"):
            continue
        _flatten(k, v, raw, units)
    return raw


def _flatten(name: str, v, raw: Raw, units: dict) -> None:
    """Variables, struct fields (`a.b`, walked with a stack: structs may nest deeply) and matrix
    columns and rows (`m[:, k]`, `m[k, :]`)."""
    stack = [(name, v)]
    while stack:
        name, v = stack.pop()
        if isinstance(v, dict):
            stack.extend((f"{name}.{k}", sub) for k, sub in reversed(list(v.items())))
        else:
            _variable(name, v, raw, units)


def _variable(name: str, v, raw: Raw, units: dict) -> None:
    if isinstance(v, (list, tuple)):
        raw.skipped[name] = "is a cell or struct array (give its elements as variables or struct fields)"
        return
    a = np.asarray(v)
    if a.dtype.kind not in "iufb":
        if a.size > 1:
            raw.skipped[name] = f"holds {a.dtype} values, not numbers"
        return
    a = np.squeeze(a)
    unit = _unit_or_none(units.get(name)) if isinstance(units.get(name), str) else None
    if a.ndim == 1 and a.size > 1:
        raw.channels[name] = (a.astype(float), unit)
    elif a.ndim == 2:  # a recording matrix holds one channel per column (tall) or per row (wide)
        if a.shape[0] >= a.shape[1]:
            for k in range(a.shape[1]):
                raw.channels[f"{name}[:, {k}]"] = (a[:, k].astype(float), unit)
        if a.shape[1] >= a.shape[0]:
            for k in range(a.shape[0]):
                raw.channels[f"{name}[{k}, :]"] = (a[k, :].astype(float), unit)
    elif a.ndim > 2:
        raw.skipped[name] = f"has {a.ndim} dimensions"


# --- TDMS --------------------------------------------------------------------------------------


def _tdms(p: Path) -> Raw:
    from nptdms import TdmsFile

    f = TdmsFile.read(p)
    raw = Raw({}, label=str(f.properties.get("label", "")))
    plain: dict[str, list[str]] = {}
    for group in f.groups():
        for ch in group.channels():
            full = f"{group.name}/{ch.name}"
            data = ch[:]
            kind = np.asarray(data).dtype.kind
            if kind == "M":  # a timestamp channel: seconds from its first sample
                data = (np.asarray(data) - np.asarray(data)[0]) / np.timedelta64(1, "s")
                kind = "f"
            if kind not in "iufb":
                raw.skipped[full] = f"holds {np.asarray(data).dtype} values, not numbers"
                continue
            unit = _unit_or_none(ch.properties.get("unit_string"))
            raw.channels[full] = (np.asarray(data, dtype=float), unit)
            plain.setdefault(ch.name, []).append(full)
            if "wf_increment" in ch.properties:
                raw.times[full] = (ch.properties.get("wf_start_offset", 0.0) + np.arange(len(data)) * ch.properties["wf_increment"], "s")
    for name, fulls in plain.items():
        if len(fulls) == 1:
            raw.channels[name] = raw.channels[fulls[0]]
            if fulls[0] in raw.times:
                raw.times[name] = raw.times[fulls[0]]
        else:
            raw.skipped[name] = f"is in several groups ({', '.join(fulls)}): name one as GROUP/CHANNEL"
    return raw


# --- UFF ---------------------------------------------------------------------------------------


def _uff(p: Path) -> Raw:
    import pyuff

    with open(p, "rb") as f:  # a regular file (`read` checked it)
        f.seek(max(0, f.seek(0, 2) - 200))
        tail = f.read().rstrip()
    if not tail.endswith(b"-1") or tail[-6:].strip() != b"-1":
        raise ParameterError("file", str(p), "does not end with a dataset delimiter ('    -1'): truncated")
    u = pyuff.UFF(str(p))
    sets = u.read_sets() if u.get_n_sets() else []
    sets = sets if isinstance(sets, list) else [sets]
    raw = Raw({})
    for s in sets:
        if s.get("type") != 58:
            continue
        name = str(s.get("id1", "")).strip() or f"channel {len(raw.channels) + 1}"
        data = np.asarray(s["data"])
        if "num_pts" in s and len(data) != int(s["num_pts"]):
            raise ParameterError("file", str(p), f"function '{name}' declares {s['num_pts']} values but holds {len(data)}: truncated")
        if np.iscomplexobj(data):
            raw.skipped[name] = "holds complex values (a spectrum, not a time history)"
            continue
        if name in raw.channels:
            raw.skipped[name] = "names more than one function"
            del raw.channels[name]
            continue
        raw.channels[name] = (data.astype(float), _unit_or_none(str(s.get("ordinate_axis_units_lab", ""))))
        raw.times[name] = (np.asarray(s["x"], dtype=float), _unit_or_none(str(s.get("abscissa_axis_units_lab", ""))) or "s")
        if "generated" in str(s.get("id2", "")):
            raw.label = "generated"
    if not raw.channels and not raw.skipped:
        raise ParameterError("file", str(p), "has no dataset 58 (function data)")
    return raw


# --- MDF ---------------------------------------------------------------------------------------

# The MDF4 conversions (cc_type, ASAM MDF 4.x) rockdrill applies itself to the raw values. No
# conversion is ever left to asammdf: it evaluates an algebraic one's formula, text from the file,
# as code (numexpr, then sympy), and a text table may name a formula too. So every channel's
# conversion, its time channel's included, is taken off before asammdf reads a value.
_IDENTITY, _LINEAR, _RATIONAL, _ALGEBRAIC, _TABLE_INTERPOLATED, _TABLE, _RANGES = range(7)
_NUMERIC = {_IDENTITY, _LINEAR, _RATIONAL, _TABLE_INTERPOLATED, _TABLE, _RANGES}


def _conversion_refused(conversion) -> str | None:
    """Why a channel's conversion is not applied (None: it is one of ours)."""
    if conversion is None or conversion.conversion_type in _NUMERIC:
        return None
    if conversion.conversion_type == _ALGEBRAIC:
        formula = " ".join(str(getattr(conversion, "formula", "") or "").split())
        shown = formula if len(formula) <= 60 else formula[:57] + "..."
        return (f"has an algebraic conversion formula ('{shown}'): rockdrill evaluates no formula from a file; "
                "export the channel with a linear conversion or as physical values")
    return "has a value-to-text or text conversion: its values are not numbers"


def _converted(conversion, raw: np.ndarray) -> np.ndarray:
    """The physical values of `raw` under a numeric conversion (the formulas of the MDF 4 standard)."""
    x = raw.astype(float)
    kind = None if conversion is None else conversion.conversion_type
    if kind in (None, _IDENTITY):
        return x
    if kind == _LINEAR:
        return conversion.a * x + conversion.b
    if kind == _RATIONAL:
        p1, p2, p3, p4, p5, p6 = (float(getattr(conversion, f"P{k}")) for k in range(1, 7))
        with np.errstate(divide="ignore", invalid="ignore"):
            return (p1 * x * x + p2 * x + p3) / (p4 * x * x + p5 * x + p6)
    if kind in (_TABLE_INTERPOLATED, _TABLE):
        n = conversion.val_param_nr // 2
        pairs = sorted((float(conversion[f"raw_{k}"]), float(conversion[f"phys_{k}"])) for k in range(n))
        keys, values = np.array([a for a, _ in pairs]), np.array([b for _, b in pairs])
        if kind == _TABLE_INTERPOLATED:
            return np.interp(x, keys, values)
        # without interpolation: the value of the nearest key (the lower one on a tie)
        upper = np.clip(np.searchsorted(keys, x), 0, n - 1)
        lower = np.clip(upper - 1, 0, n - 1)
        return np.where(np.abs(x - keys[lower]) <= np.abs(x - keys[upper]), values[lower], values[upper])
    # value ranges: [lower, upper] for integers, [lower, upper) for floats; the default elsewhere
    n = (conversion.val_param_nr - 1) // 3
    out = np.full(x.shape, float(conversion.default))
    done = np.zeros(x.shape, bool)
    for k in range(n):
        lo, hi = float(conversion[f"lower_{k}"]), float(conversion[f"upper_{k}"])
        inside = ~done & (x >= lo) & ((x <= hi) if raw.dtype.kind in "iub" else (x < hi))
        out[inside] = float(conversion[f"phys_{k}"])
        done |= inside
    return out


def _open_mdf(p: Path):
    """asammdf's MDF of `p`. On a truncated file its half-made object would print a traceback
    from its `__del__` when collected (at exit, kept alive by the exception's frames): the
    error is re-raised as its text alone, after collecting that object quietly."""
    import gc
    import sys

    from asammdf import MDF

    try:
        return MDF(str(p))
    except Exception as e:  # noqa: BLE001 - asammdf fails in many ways on a bad file
        try:
            error = type(e)(*e.args)
        except Exception:  # noqa: BLE001 - an exception type that will not be remade from its args
            error = RuntimeError(f"{type(e).__name__}: {e}")
    hook = sys.unraisablehook
    sys.unraisablehook = lambda unraisable: None
    try:
        gc.collect()
    finally:
        sys.unraisablehook = hook
    raise error


def _mdf(p: Path) -> Raw:
    raw = Raw({})
    with _open_mdf(p) as mdf:
        names: dict[str, int] = {}
        conversions = {}
        for gi, group in enumerate(mdf.groups):
            for ci, ch in enumerate(group.channels):
                names[ch.name] = names.get(ch.name, 0) + 1
                conversions[gi, ci], ch.conversion = ch.conversion, None  # asammdf converts nothing
        for gi, group in enumerate(mdf.groups):
            master = mdf.masters_db.get(gi)
            time_refused = _conversion_refused(conversions.get((gi, master)))
            for ci, ch in enumerate(group.channels):
                if ci == master:
                    continue
                name = ch.name
                if names[name] > 1:
                    raw.skipped[name] = "is in several channel groups"
                    continue
                conversion = conversions[gi, ci]
                refused = _conversion_refused(conversion)
                if refused or time_refused:
                    raw.skipped[name] = refused or f"has a time channel that {time_refused}"
                    continue
                sig = mdf.get(name, group=gi, index=ci, raw=True)
                values = np.asarray(sig.samples)
                if values.dtype.kind not in "iufb" or values.ndim != 1:
                    raw.skipped[name] = f"is not numeric ({values.dtype} values)"
                    continue
                unit = (conversion.unit if conversion is not None and conversion.unit else None) or sig.unit or None
                raw.channels[name] = (_converted(conversion, values), unit)
                raw.times[name] = (_converted(conversions.get((gi, master)), np.asarray(sig.timestamps)), "s")
        raw.label = "generated" if "generated" in (mdf.header.comment or "") else ""
    return raw


_READERS = {"csv": _csv, "mat": _mat, "tdms": _tdms, "uff": _uff, "mdf": _mdf}

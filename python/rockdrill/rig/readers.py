"""Readers for what rigs write, through the well-kept libraries: CSV (pandas, `name [unit]`
headers), MATLAB .mat v5 (scipy.io) and v7.3 (pymatreader, HDF5), NI TDMS (npTDMS), Universal
File dataset 58/58b (pyuff; the LMS Testlab export) and ASAM MDF4 (asammdf). Every reader returns
raw channels (values, unit if the file states one) and a time base; `read` maps, converts and
checks them. Anything unreadable ends in one ParameterError naming the file and the problem."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from ..errors import ParameterError
from .recording import ChannelMap, Recording, assemble

FORMATS = {".csv": "csv", ".mat": "mat", ".tdms": "tdms", ".uff": "uff", ".unv": "uff", ".mf4": "mdf", ".mdf": "mdf"}
_HEADER = re.compile(r"^\s*(.*?)\s*\[(.*)\]\s*$")


def read(path: str | Path, cmap: ChannelMap | None = None) -> Recording:
    p = Path(path)
    if not p.exists():
        raise ParameterError("file", str(p), "does not exist")
    fmt = FORMATS.get(p.suffix.lower())
    if fmt is None:
        raise ParameterError("file", str(p), f"has an unknown format '{p.suffix}': one of {', '.join(sorted(FORMATS))}")
    cmap = cmap or ChannelMap.default()
    try:
        time, raw, label = _READERS[fmt](p, cmap)
        if not raw:
            raise ParameterError("file", str(p), f"holds no channels: empty, truncated or not a {fmt.upper()} file")
    except ParameterError:
        raise
    except Exception as e:  # noqa: BLE001 - each library fails its own way on a bad file
        raise ParameterError("file", str(p), f"cannot be read as {fmt.upper()}: {type(e).__name__}: {e}") from None
    return assemble(str(p), fmt, time, raw, cmap, label)


def _time_from(raw: dict, cmap: ChannelMap, source: str):
    if cmap.time_channel is None or not raw:
        return None
    if cmap.time_channel not in raw:
        if cmap.rate:
            return None
        raise ParameterError("file", source, f"has no time channel '{cmap.time_channel}' (give [time] channel or rate in the map)")
    return raw.pop(cmap.time_channel)[0]


def _csv(p: Path, cmap: ChannelMap):
    import pandas as pd

    df = pd.read_csv(p)
    raw = {}
    for col in df.columns:
        m = _HEADER.match(str(col))
        name, unit = (m.group(1), m.group(2).strip()) if m else (str(col).strip(), None)
        raw[name] = (pd.to_numeric(df[col], errors="coerce").to_numpy(), None if unit in (None, "-", "") else unit)
    label = "generated" if "generated" in p.name else ""
    return _time_from(raw, cmap, str(p)), raw, label


def _mat(p: Path, cmap: ChannelMap):
    try:
        from scipy.io import loadmat

        data = loadmat(p, squeeze_me=True, simplify_cells=True)
    except NotImplementedError:  # v7.3 is HDF5
        from pymatreader import read_mat

        data = read_mat(str(p))
    units = data.get("units") if isinstance(data.get("units"), dict) else {}
    raw = {k: (np.asarray(v, dtype=float), units.get(k)) for k, v in data.items()
           if not k.startswith("__") and k not in ("units", "label") and np.ndim(v) == 1 and np.size(v) > 1}
    label = str(data.get("label", ""))
    return _time_from(raw, cmap, str(p)), raw, label


def _tdms(p: Path, cmap: ChannelMap):
    from nptdms import TdmsFile

    f = TdmsFile.read(p)
    raw, time = {}, None
    for group in f.groups():
        for ch in group.channels():
            raw[ch.name] = (ch[:], ch.properties.get("unit_string"))
            if time is None and "wf_increment" in ch.properties and cmap.time_channel not in [c.name for c in group.channels()]:
                time = ch.properties.get("wf_start_offset", 0.0) + np.arange(len(ch)) * ch.properties["wf_increment"]
    label = str(f.properties.get("label", ""))
    t = _time_from(raw, cmap, str(p)) if cmap.time_channel in raw or time is None else time
    return t, raw, label


def _uff(p: Path, cmap: ChannelMap):
    import pyuff

    sets = pyuff.UFF(str(p)).read_sets()
    sets = sets if isinstance(sets, list) else [sets]
    raw, time = {}, None
    for s in sets:
        if s.get("type") != 58:
            continue
        name = s.get("id1", "").strip() or f"channel {len(raw) + 1}"
        unit = s.get("ordinate_axis_units_lab", "").strip() or None
        raw[name] = (np.asarray(s["data"], dtype=float), unit)
        if time is None:
            time = np.asarray(s["x"], dtype=float)
    if not raw:
        raise ParameterError("file", str(p), "has no dataset 58 (function data)")
    label = "generated" if any("generated" in str(s.get("id2", "")) for s in sets) else ""
    return (time if cmap.time_channel not in raw else raw.pop(cmap.time_channel)[0]), raw, label


def _mdf(p: Path, cmap: ChannelMap):
    from asammdf import MDF

    with MDF(str(p)) as mdf:
        raw, time = {}, None
        for group_index, group in enumerate(mdf.groups):
            for ch_index, ch in enumerate(group.channels):
                if ch.name in ("t", "time") and ch_index == 0:
                    continue
                sig = mdf.get(ch.name, group=group_index, index=ch_index)
                raw[sig.name] = (np.asarray(sig.samples, dtype=float), sig.unit or None)
                if time is None:
                    time = np.asarray(sig.timestamps, dtype=float)
        label = "generated" if "generated" in (mdf.header.comment or "") else ""
    return (time if cmap.time_channel not in raw else raw.pop(cmap.time_channel)[0]), raw, label


_READERS = {"csv": _csv, "mat": _mat, "tdms": _tdms, "uff": _uff, "mdf": _mdf}

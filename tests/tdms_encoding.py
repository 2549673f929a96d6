"""A minimal TDMS writer of either byte order, for the reader's tests: npTDMS writes only
little-endian files, while LabVIEW's older writers and some DAQ systems write big-endian ones
(the kTocBigEndian flag of the lead-in). Encoded from NI's published file format: a lead-in
(tag, ToC mask in little-endian, then version and offsets in the segment's order), the object
list with properties, then each channel's raw doubles."""

import struct

import numpy as np

TDS_DOUBLE, TDS_STRING = 10, 0x20
TOC_META, TOC_NEW_OBJECTS, TOC_RAW, TOC_BIG_ENDIAN = 1 << 1, 1 << 2, 1 << 3, 1 << 6


def _string(e, text):
    b = text.encode()
    return struct.pack(e + "L", len(b)) + b


def _properties(e, props):
    out = struct.pack(e + "L", len(props))
    for name, value in props.items():
        if isinstance(value, str):
            out += _string(e, name) + struct.pack(e + "L", TDS_STRING) + _string(e, value)
        else:
            out += _string(e, name) + struct.pack(e + "L", TDS_DOUBLE) + struct.pack(e + "d", float(value))
    return out


def tdms_bytes(groups: dict, big_endian: bool = True, properties: dict | None = None) -> bytes:
    """groups: {group: {channel: (values, {property: value})}} -> one segment of a TDMS file."""
    e = ">" if big_endian else "<"
    objects = [_string(e, "/") + struct.pack(e + "L", 0xFFFFFFFF) + _properties(e, properties or {})]
    data = b""
    for g, channels in groups.items():
        objects.append(_string(e, f"/'{g}'") + struct.pack(e + "L", 0xFFFFFFFF) + _properties(e, {}))
        for c, (values, props) in channels.items():
            v = np.asarray(values, dtype=e + "f8")
            objects.append(_string(e, f"/'{g}'/'{c}'") + struct.pack(e + "LLLQ", 20, TDS_DOUBLE, 1, len(v)) + _properties(e, props))
            data += v.tobytes()
    meta = struct.pack(e + "L", len(objects)) + b"".join(objects)
    toc = TOC_META | TOC_NEW_OBJECTS | TOC_RAW | (TOC_BIG_ENDIAN if big_endian else 0)
    return b"TDSm" + struct.pack("<l", toc) + struct.pack(e + "lQQ", 4713, len(meta) + len(data), len(meta)) + meta + data

"""Synthetic rig recordings: the simulator's curves degraded the way a rig degrades them
(sample rate, anti-alias filter, sensor noise and ADC quantisation, offset, time jitter, a few
missing samples), written in every supported format by the format's own library. Everything
made here is labelled "generated": in the files' metadata (a CSV's `generated` column), the Recording
and what the command prints. A file is written where it is asked for, under the name given."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..params import ParameterSet
from .recording import Recording

CHANNELS = {"piston_position": "piston_position", "front_pressure": "front_pressure",
            "rear_pressure": "rear_pressure", "signal_pressure": "control_pressure",
            "supply_pressure": "supply_pressure"}
# the rig's units as written in the files
FILE_UNITS = {"piston_position": ("mm", 1e3), "front_pressure": ("bar", 1e-5), "rear_pressure": ("bar", 1e-5),
              "signal_pressure": ("bar", 1e-5), "supply_pressure": ("bar", 1e-5)}


@dataclass(frozen=True)
class Degradation:
    """What the rig does to a signal. Defaults: a laser of 0.02 % accuracy on a 60 mm range,
    pressure transducers of 0.1 % on 40 MPa, 16-bit ADCs, 20 kHz with a 8 kHz anti-alias filter."""

    rate: float = 20_000.0
    anti_alias: float = 8_000.0
    position_noise: float = 0.0002 * 0.06  # m rms
    pressure_noise: float = 0.001 * 40e6  # Pa rms
    bits: int = 16
    position_range: float = 0.06
    pressure_range: float = 40e6
    position_offset: float = 1.5e-3  # the sensor's zero is not the impact point
    jitter: float = 0.02  # rms time jitter, fraction of a sample period
    missing: int = 3  # samples dropped (NaN) per channel
    seed: int = 0


def clean(params: ParameterSet, duration: float = 1.0, settle: float = 0.5, rate: float = 1e6) -> Recording:
    """The simulator's curves at `rate` (1 MHz: far above any rig) after `settle` seconds of
    start-up (labelled generated)."""
    from ..simulation import simulate

    r = simulate(params, duration=settle + duration, output_interval=1 / rate)
    s = r.series[r.series.time >= settle]
    chans = {k: s[c].to_numpy() for k, c in CHANNELS.items()}
    return Recording(s.time.to_numpy() - settle, chans, "simulator", "model", "generated", {"params": params.name})


def degrade(rec: Recording, d: Degradation = Degradation()) -> Recording:
    """A causal anti-alias filter (as a front end has: it delays as well as smooths), sampling
    with a jittered clock, noise, quantisation, an offset on the laser, missing samples."""
    from scipy.signal import butter, sosfilt

    rng = np.random.default_rng(d.seed)
    fs_in = rec.rate
    sos = butter(4, d.anti_alias, fs=fs_in, output="sos")
    t_out = np.arange(rec.time[0], rec.time[-1], 1 / d.rate)
    # sample instants of a clock with jitter
    t_sample = t_out + rng.normal(0.0, d.jitter / d.rate, len(t_out))
    chans = {}
    for name, x in rec.channels.items():
        y = np.interp(t_sample, rec.time, sosfilt(sos, x - x[0]) + x[0])
        if name == "piston_position":
            y = y + d.position_offset + rng.normal(0, d.position_noise, len(y))
            lsb = d.position_range / 2 ** d.bits
        else:
            y = y + rng.normal(0, d.pressure_noise, len(y))
            lsb = d.pressure_range / 2 ** d.bits
        y = np.round(y / lsb) * lsb
        drop = rng.choice(len(y), d.missing, replace=False)
        y[drop] = np.nan
        chans[name] = y
    return Recording(t_out - t_out[0], chans, rec.source, rec.format, "generated", {**rec.meta, "degradation": d.__dict__})


WRITTEN = (".csv", ".mat", ".tdms", ".uff", ".unv", ".mf4", ".mdf")  # the suffixes `write` knows


def write(rec: Recording, path: str | Path) -> Path:
    """Writes `rec` in the format of `path`'s suffix, in the rig's units (mm, bar): by the format's
    library into a unique temporary file, renamed over the final name (`files.atomic_path`)."""
    from ..files import atomic_path

    final = Path(path)
    suffix = final.suffix.lower()
    if suffix not in WRITTEN:
        raise ValueError(f"unknown format {suffix}")
    with atomic_path(final) as p:
        _write_as(rec, p, suffix)
    return final


def _write_as(rec: Recording, p: Path, suffix: str) -> None:
    data = {name: x * FILE_UNITS[name][1] for name, x in rec.channels.items()}
    units = {name: FILE_UNITS[name][0] for name in rec.channels}
    if suffix == ".csv":
        import pandas as pd

        df = pd.DataFrame({"time [s]": rec.time, **{f"{n} [{units[n]}]": v for n, v in data.items()}, "generated": 1})
        df.to_csv(p, index=False)
    elif suffix == ".mat":
        from scipy.io import savemat

        savemat(p, {"time": rec.time, **data, "units": {"time": "s", **units}, "label": "generated"})
    elif suffix == ".tdms":
        from nptdms import ChannelObject, GroupObject, RootObject, TdmsWriter

        dt = float(np.median(np.diff(rec.time)))
        with TdmsWriter(p) as w:
            w.write_segment([RootObject(properties={"label": "generated"}), GroupObject("rig")]
                            + [ChannelObject("rig", "time", rec.time, properties={"unit_string": "s"})]
                            + [ChannelObject("rig", n, v, properties={"unit_string": units[n], "wf_increment": dt})
                               for n, v in data.items()])
    elif suffix in (".uff", ".unv"):
        import pyuff

        p.unlink()  # pyuff appends ("add" mode) to a file it makes itself
        # a UFF function holds no missing values (pyuff writes NaN as 0): the recorder fills them
        data = {n: np.interp(rec.time, rec.time[np.isfinite(v)], v[np.isfinite(v)]) for n, v in data.items()}
        uff = pyuff.UFF(str(p))
        dt = float(np.median(np.diff(rec.time)))
        for k, (n, v) in enumerate(data.items()):
            ds = pyuff.prepare_58(binary=1, func_type=1, rsp_node=k + 1, rsp_dir=1, ref_node=0, ref_dir=0, data=v,
                                  x=rec.time, id1=n, id2="generated by rockdrill", abscissa_spacing=1, abscissa_min=0.0,
                                  abscissa_inc=dt, abscissa_spec_data_type=17, abscissa_axis_units_lab="s",
                                  ordinate_spec_data_type=0, ordinate_axis_units_lab=units[n],
                                  orddenom_spec_data_type=0, orddenom_len_unit_exp=0, orddenom_force_unit_exp=0,
                                  orddenom_temp_unit_exp=0, orddenom_axis_units_lab="", z_axis_spec_data_type=0,
                                  z_axis_len_unit_exp=0, z_axis_force_unit_exp=0, z_axis_temp_unit_exp=0,
                                  z_axis_axis_units_lab="", z_axis_value=0.0, ord_data_type=4)
            uff.write_sets(ds, mode="add")  # "overwrite" truncates binary 58b (pyuff 2.5.8)
    elif suffix in (".mf4", ".mdf"):
        from asammdf import MDF, Signal

        mdf = MDF(version="4.10")
        mdf.header.comment = "generated by rockdrill"
        mdf.append([Signal(v, rec.time, name=n, unit=units[n]) for n, v in data.items()])
        mdf.save(p, overwrite=True)
        mdf.close()


def write_mat73(rec: Recording, path: str | Path) -> Path:
    """MATLAB v7.3 (HDF5) through hdf5storage."""
    import hdf5storage

    from ..files import atomic_path

    final = Path(path)
    data = {name: x * FILE_UNITS[name][1] for name, x in rec.channels.items()}
    units = {"time": "s", **{name: FILE_UNITS[name][0] for name in rec.channels}}
    with atomic_path(final) as p:
        p.unlink()  # hdf5storage writes the MATLAB header only into a file it makes itself
        hdf5storage.savemat(str(p), {"time": rec.time, **data, "units": units, "label": "generated"}, format="7.3",
                            matlab_compatible=True)
    return final

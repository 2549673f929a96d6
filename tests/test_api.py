"""The Python API: results as tables, plots, failures reported as errors."""

import pickle

import matplotlib

matplotlib.use("Agg")

import pytest

import rockdrill as rd
from rockdrill import plots
from rockdrill.simulation import STOP_MIN_BLOWS


def test_result_tables_carry_units(reference_run):
    b = reference_run.blows
    assert b.attrs["units"]["impact_velocity"] == "m/s"
    assert len(b) > 100 and b["steady"].sum() == reference_run.metrics()["steady_blows"]
    s = reference_run.series
    assert s.attrs["units"]["front_pressure"] == "Pa"
    assert s["time"].iloc[-1] == pytest.approx(3.0, abs=2e-4)
    audit = reference_run.audit.table()
    assert {"hydraulic_input", "delivered_to_tool", "piston_fits", "residual"} <= set(audit["term"])


@pytest.mark.parametrize("draw", [
    lambda r, ax: plots.plot_displacement(r, "piston", ax),
    lambda r, ax: plots.plot_velocity(r, "piston", ax),
    lambda r, ax: plots.plot_displacement(r, "valve", ax),
    lambda r, ax: plots.plot_velocity(r, "valve", ax),
    lambda r, ax: plots.plot_pressures(r, ax),
    lambda r, ax: plots.plot_accumulator_flow(r, ax),
])
def test_plots_return_axes_with_data(reference_run, draw):
    import matplotlib.pyplot as plt

    ax = draw(reference_run, None)
    assert isinstance(ax, matplotlib.axes.Axes) and ax.lines
    n = len(ax.lines)
    draw(reference_run, ax)  # overlay on the same axes
    assert len(ax.lines) > n
    plt.close("all")


def test_no_series_means_a_clear_error_when_plotting(reference):
    r = rd.simulate(reference, duration=0.2, output_interval=None)
    assert r.series is None
    with pytest.raises(ValueError, match="output_interval"):
        plots.plot_pressures(r)


def test_step_limit_raises_simulation_error_with_time_and_state(reference):
    with pytest.raises(rd.SimulationError) as e:
        rd.simulate(reference, max_steps=200)
    assert 0 < e.value.time_s < 3.0
    assert set(e.value.state) >= {"piston_position", "front_pressure"}
    assert "step" in str(e.value).lower()


def test_wall_time_limit_raises_simulation_error(reference):
    with pytest.raises(rd.SimulationError, match="wall-time limit"):
        rd.simulate(reference, duration=60.0, max_wall_time=0.05, output_interval=None)


@pytest.mark.parametrize("kw, name", [
    (dict(duration=0), "duration"), (dict(duration="3"), "duration"), (dict(rtol=1.0), "rtol"),
    (dict(output_interval=-1e-4), "output_interval"), (dict(method="rk4"), "method"), (dict(valve="magic"), "valve"),
    (dict(max_steps=0), "max_steps"),
])
def test_bad_options_raise_parameter_error(reference, kw, name):
    with pytest.raises(rd.ParameterError) as e:
        rd.simulate(reference, **kw)
    assert e.value.name == name


def test_parameter_sets_pickle_for_workers(reference):
    again = pickle.loads(pickle.dumps(reference))
    assert again.vector() == reference.vector()


def test_progress_is_reported_and_can_stop_a_run(reference):
    seen = []
    rd.simulate(reference, duration=1.0, output_interval=None, progress=seen.append)
    assert seen and all(0 < t <= 1.0 for t in seen) and seen == sorted(seen)

    class Stop(Exception):
        pass

    def stop(t):
        raise Stop

    with pytest.raises(Stop):
        rd.simulate(reference, duration=1.0, output_interval=None, progress=stop)


def test_a_run_stopped_at_its_steady_state_says_so_and_matches_the_full_window(reference):
    full = rd.simulate(reference, duration=1.0, output_interval=None).metrics()
    stopped = rd.simulate(reference, duration=1.0, output_interval=None, stop_at_steady=True).metrics()
    assert stopped["stopped_at_steady"] and not full["stopped_at_steady"]
    assert stopped["blows"] < full["blows"] and stopped["simulated_s"] < 1.0 and stopped["steady_blows"] >= STOP_MIN_BLOWS
    for k in ("impact_velocity_m_s", "frequency_Hz", "stroke_mm"):
        assert stopped[k] == pytest.approx(full[k], rel=5e-3), k
    looser = rd.simulate(reference, duration=1.0, output_interval=None, stop_at_steady=True, steady_tolerance=2e-2).metrics()
    assert looser["blows"] <= stopped["blows"]
    # a stop's rule never met: the whole window runs, and its steady state is the window's rule's
    never = rd.simulate(reference, duration=1.0, output_interval=None, stop_at_steady=True, steady_tolerance=1e-9).metrics()
    assert not never["stopped_at_steady"] and never["simulated_s"] == pytest.approx(1.0)
    assert never["steady_state"] and never["impact_velocity_m_s"] == full["impact_velocity_m_s"]
    with pytest.raises(rd.ParameterError) as e:
        rd.simulate(reference, duration=0.1, stop_at_steady=True, steady_tolerance=1.5)
    assert e.value.name == "steady_tolerance"
    with pytest.raises(rd.ParameterError, match="integer of at least 2") as e:
        rd.simulate(reference, duration=0.1, stop_at_steady=True, steady_min_blows=1)
    with pytest.raises(rd.ParameterError, match="True or False") as e:
        rd.simulate(reference, duration=0.1, stop_at_steady="no")
    assert e.value.name == "stop_at_steady"


def test_the_time_series_is_written_as_parquet_unless_csv_is_asked(reference, tmp_path):
    import pandas as pd

    r = rd.simulate(reference, duration=0.05, output_interval=1e-3)
    names = {p.name for p in r.write(tmp_path / "a", plots=False)}
    assert "series.parquet" in names and "series.csv" not in names and {"blows.csv", "blows.parquet"} <= names
    names = {p.name for p in r.write(tmp_path / "b", plots=False, series_format="csv")}
    assert "series.csv" in names and "series.parquet" not in names
    csv = pd.read_csv(tmp_path / "b" / "series.csv")
    parquet = pd.read_parquet(tmp_path / "a" / "series.parquet")
    assert list(csv.columns) == list(parquet.columns) and len(csv) == len(parquet) == len(r.series)
    with pytest.raises(rd.ParameterError) as e:
        r.write(tmp_path / "c", plots=False, series_format="xlsx")
    assert e.value.name == "series_format"
    # a second write in the other format leaves no file of the first beside it
    names = {p.name for p in r.write(tmp_path / "b", plots=False)}
    assert (tmp_path / "b" / "series.parquet").exists() and not (tmp_path / "b" / "series.csv").exists()


def test_the_gauge_follows_the_series_format_and_its_files_agree(reference, tmp_path):
    import numpy as np
    import pandas as pd
    import pyarrow.parquet as pq

    r = rd.simulate(reference, duration=0.1, output_interval=1e-3, gauge=True)
    for fmt, files in {"parquet": {"gauge.parquet"}, "csv": {"gauge.csv"}, "both": {"gauge.csv", "gauge.parquet"}}.items():
        names = {p.name for p in r.write(tmp_path / fmt, plots=False, series_format=fmt)}
        assert {n for n in names if n.startswith("gauge")} == files, fmt
    # read exactly: pandas 3 does by default; pandas 2 (the newest on Python 3.10) with round_trip
    exact = {} if int(pd.__version__.split(".")[0]) >= 3 else {"float_precision": "round_trip"}
    csv = pd.read_csv(tmp_path / "both" / "gauge.csv", **exact)
    readers = {"pandas": pd.read_parquet(tmp_path / "both" / "gauge.parquet"),
               "pyarrow": pq.read_table(tmp_path / "both" / "gauge.parquet").to_pandas()}
    try:
        import polars

        readers["polars"] = polars.read_parquet(tmp_path / "both" / "gauge.parquet").to_pandas()
    except ImportError:
        pass
    assert "force [N]" in csv.columns and "primary [-]" in csv.columns and len(csv) == len(r.gauge) > 1000
    for reader, table in readers.items():
        assert list(table.columns) == list(csv.columns), reader
        assert table["primary [-]"].dtype == bool and table["primary [-]"].any(), reader
        for c in csv.columns:
            assert np.array_equal(table[c].to_numpy(), csv[c].to_numpy()), (reader, c)
    attrs = readers["pandas"].attrs
    assert attrs["units"]["force"] == "N" and attrs["gauge_position_m"] == r.gauge.attrs["gauge_position_m"]
    series = pd.read_parquet(tmp_path / "parquet" / "series.parquet")
    assert np.array_equal(series["front_pressure [Pa]"].to_numpy(), r.series["front_pressure"].to_numpy())


def test_steady_blows_counts_the_blows_averaged_with_or_without_a_steady_state(reference):
    m = rd.simulate(reference, duration=0.3, output_interval=None).metrics()
    # 0.3 s is start-up only: the last blows are averaged, and said to be
    assert not m["steady_state"] and m["steady_blows"] == 8 and "the summary averages the last blows" in m["warnings"][0]

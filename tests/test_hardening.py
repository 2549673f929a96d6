"""Faults and hostile input of the kinds a user does not forgive, each with its general rule:
outputs go to a regular file or a new path (a FIFO in their place stays a FIFO); rockdrill
removes only files it wrote; a full disk, a listener that never answers, an input that is a
FIFO or a device, a document nested thousands deep each end in one line; the options that size
work have limits; valid input that was refused (a chain of bases, a byte-order mark) is read."""

import os
import socket
import stat
import subprocess
import threading
from pathlib import Path

import numpy as np
import pytest

from cli_helpers import cli
from rockdrill.errors import ParameterError


@pytest.fixture(autouse=True)
def default_memory_budget():
    yield
    from rockdrill.limits import set_budget

    set_budget(None)


def one_line(code, out, err, expected=2, fragment=""):
    assert code == expected, (code, out, err)
    assert err.startswith("error: ") and err.strip().count("\n") == 0 and "Traceback" not in err, err
    assert fragment in err, err
    return err


def cli_within(capsys, seconds, *args):
    """`cli` in a thread, so that a hang fails the test after `seconds` instead of hanging the run."""
    result = {}
    thread = threading.Thread(target=lambda: result.update(r=cli(capsys, *args)), daemon=True)
    thread.start()
    thread.join(seconds)
    assert not thread.is_alive(), f"rockdrill {' '.join(map(str, args))} still runs after {seconds} s"
    return result["r"]


def is_fifo(path):
    return stat.S_ISFIFO(os.lstat(path).st_mode)


# ---------------------------------------------------------------- outputs


@pytest.mark.parametrize("command", [
    lambda f: ["export-fmu", "--out", f("drill.fmu")],
    lambda f: ["params", "--toml", "--out", f("drill.toml")],
    lambda f: ["generate-recording", f("r.generated.csv"), "--duration", "0.05"],
    lambda f: ["sweep", "S_R=26", "--duration", "0.05", "--executor", "serial", "--out", f("s.parquet")],
], ids=["export-fmu", "params", "generate-recording", "sweep"])
def test_an_output_onto_a_fifo_is_refused_and_the_fifo_stays(capsys, tmp_path, command):
    def fifo(name):
        os.mkfifo(tmp_path / name)
        return tmp_path / name

    args = command(fifo)
    err = one_line(*cli_within(capsys, 60, *args))
    assert "FIFO" in err or "not a study table" in err
    assert all(is_fifo(p) for p in tmp_path.iterdir() if p.suffix in (".fmu", ".toml", ".csv", ".parquet"))
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(p.name for p in tmp_path.iterdir() if is_fifo(p))


def test_a_fifo_in_an_output_folder_is_refused_not_replaced(capsys, tmp_path):
    out = tmp_path / "run"
    out.mkdir()
    os.mkfifo(out / "metrics.json")
    code, _, err = cli_within(capsys, 60, "simulate", "--duration", "0.05", "--out", out)
    last = err.strip().splitlines()[-1]  # after the run's own warnings (the run comes before its files)
    assert code == 2 and last.startswith("error: --out = ") and "FIFO" in last and "Traceback" not in err, err
    assert is_fifo(out / "metrics.json")


def test_a_users_files_in_out_are_never_removed_only_rockdrills_own(capsys, tmp_path):
    out = tmp_path / "run"
    out.mkdir()
    for name in ("series.csv", "gauge.csv", "notes.txt"):
        (out / name).write_text(f"my own {name}\n")
    code, _, err = cli(capsys, "simulate", "--duration", "0.05", "--out", out)
    assert code == 0, err
    for name in ("series.csv", "gauge.csv", "notes.txt"):
        assert (out / name).read_text() == f"my own {name}\n"
    assert (out / "series.parquet").is_file()
    # rockdrill's own CSV series (it overwrote the user's, as asked) is removed when the next run
    # writes Parquet, unless it was changed since
    import rockdrill as rd

    run = rd.simulate("reference", duration=0.05, output_interval=1e-4, gauge=True)
    run.write(out, plots=False, series_format="csv")
    with open(out / "gauge.csv", "a") as f:
        f.write("a line the user added\n")
    run.write(out, plots=False)
    assert not (out / "series.csv").exists() and (out / "gauge.csv").read_text().endswith("a line the user added\n")
    assert (out / "notes.txt").read_text() == "my own notes.txt\n"


@pytest.fixture
def full_disk(tmp_path):
    """A 48 kB tmpfs (12 pages): a disk that fills after a dozen small files."""
    d = tmp_path / "small"
    d.mkdir()
    if subprocess.run(["mount", "-t", "tmpfs", "-o", "size=48k", "tmpfs", str(d)], capture_output=True).returncode != 0:
        pytest.skip("cannot mount a small tmpfs here (needs root)")
    yield d
    subprocess.run(["umount", "-l", str(d)], check=True)


def test_a_full_disk_under_sweep_out_is_one_line_and_keeps_what_finished(capsys, full_disk):
    out = full_disk / "s.parquet"
    err = one_line(*cli(capsys, "sweep", "S_R=26:28:30", "--duration", "0.02", "--executor", "serial", "--no-progress", "--out", out),
                   fragment="No space left on device")
    assert "finished designs are kept" in err and "internal error" not in err
    kept = list((full_disk / "s.parquet.d" / "rows").glob("*.json"))
    assert kept and not list(full_disk.rglob("*.tmp"))  # no half-written file left


@pytest.mark.parametrize("args", [["params", "--toml", "--out", "{d}/p.toml"], ["export-fmu", "--out", "{d}/d.fmu"]])
def test_a_full_disk_under_any_output_is_one_line(capsys, full_disk, args):
    with open(full_disk / "filler", "wb") as f:  # leave it nearly full
        try:
            f.write(b"x" * 48_000)
        except OSError:
            pass
    one_line(*cli(capsys, *[a.format(d=full_disk) for a in args]), fragment="cannot be written")


def test_export_fmu_into_a_missing_folder_is_refused_as_every_output(capsys, tmp_path):
    one_line(*cli(capsys, "export-fmu", "--out", tmp_path / "no" / "such" / "d.fmu"), fragment="does not exist")
    assert list(tmp_path.iterdir()) == []


# ---------------------------------------------------------------- connections and limits


@pytest.fixture
def silent_listener():
    """A TCP port that accepts connections and never says a word."""
    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen(8)
    accepted = []

    def accept():
        while True:
            try:
                accepted.append(server.accept()[0])
            except OSError:
                return

    threading.Thread(target=accept, daemon=True).start()
    yield f"tcp://127.0.0.1:{server.getsockname()[1]}"
    server.close()
    for c in accepted:
        c.close()


def test_a_scheduler_that_never_answers_is_refused_within_its_time_limit(capsys, monkeypatch, silent_listener):
    from rockdrill.studies import executor

    monkeypatch.setattr(executor, "CONNECT_TIMEOUT_S", 1.0)
    one_line(*cli_within(capsys, 30, "sweep", "S_R=26,27", "--duration", "0.05", "--scheduler", silent_listener),
             fragment="no Dask scheduler answers there")


def test_workers_are_limited_to_the_cores_and_a_pool_to_its_items(capsys):
    from rockdrill.limits import available_cores
    from rockdrill.studies import PoolExecutor

    cores = available_cores()
    one_line(*cli(capsys, "sweep", "S_R=26,27", "--duration", "0.02", "--workers", cores + 1), fragment=f"at most {cores}")
    with PoolExecutor(cores) as ex:
        assert ex.map(_pid, [None]) and ex._size == 1  # one item, one worker
        pids = set(ex.map(_pid, range(4)))
    assert 1 <= len(pids) <= cores


def _pid(_):
    return os.getpid()


@pytest.mark.parametrize("budget", ["1 PB", "1e18"])
def test_a_memory_budget_above_the_machines_memory_is_refused(capsys, monkeypatch, budget):
    one_line(*cli(capsys, "simulate", "--duration", "0.01", "--memory-budget", budget), fragment="more than this machine's memory")
    monkeypatch.setenv("ROCKDRILL_MEMORY_BUDGET", budget)
    one_line(*cli(capsys, "simulate", "--duration", "0.01"), fragment="ROCKDRILL_MEMORY_BUDGET")


# ---------------------------------------------------------------- inputs


def _drill(path, text):
    path.write_text(text)
    return path


@pytest.mark.parametrize("special", ["fifo", "/dev/zero", "folder"])
def test_an_input_that_is_not_a_regular_file_is_refused_before_it_is_read(capsys, tmp_path, special):
    target = {"fifo": tmp_path / "base.toml", "/dev/zero": Path("/dev/zero"), "folder": tmp_path / "dir.toml"}[special]
    if special == "fifo":
        os.mkfifo(target)
    elif special == "folder":
        target.mkdir()
    drill = _drill(tmp_path / "drill.toml", f'base = "{target}"\n')
    one_line(*cli_within(capsys, 20, "params", drill), fragment="regular file" if special != "folder" else "folder")
    # the same rule for a recording and a channel map
    rec = tmp_path / "rec.csv"
    os.symlink(target, rec)
    one_line(*cli_within(capsys, 20, "analyze", rec))
    (tmp_path / "ok.csv").write_text("time,piston_position\n0,1\n")
    one_line(*cli_within(capsys, 20, "analyze", tmp_path / "ok.csv", "--map", target), fragment="map")


def test_deeply_nested_documents_are_one_line_not_a_recursion_error(capsys, tmp_path):
    inline = "x = " + "{a = " * 3000 + "1" + "}" * 3000
    tables = "[" + ".".join(["a"] * 3000) + "]\nvalue = 1"
    for k, body in enumerate((inline, tables, "[parameters]\n" + inline.replace("x", "S_R"))):
        drill = _drill(tmp_path / f"deep{k}.toml", 'base = "reference"\n' + body + "\n" if k != 1 else body + "\n")
        one_line(*cli(capsys, "params", drill), fragment="deep")
    one_line(*cli(capsys, "analyze", _drill(tmp_path / "r.csv", "time,x\n0,1\n"), "--map", _drill(tmp_path / "map.toml", inline)),
             fragment="deep")


def test_a_long_chain_of_bases_is_read_and_a_cycle_still_refused(capsys, tmp_path):
    _drill(tmp_path / "b0.toml", 'base = "reference"\n[parameters]\nS_R = "27 mm"\n')
    for k in range(1, 40):
        _drill(tmp_path / f"b{k}.toml", f'base = "b{k - 1}.toml"\n')
    code, out, err = cli(capsys, "params", tmp_path / "b39.toml", "--json")
    assert code == 0, err
    _drill(tmp_path / "c1.toml", 'base = "c2.toml"\n')
    _drill(tmp_path / "c2.toml", 'base = "c1.toml"\n')
    err = one_line(*cli(capsys, "params", tmp_path / "c1.toml"), fragment="names itself through")
    assert err.count("c1.toml -> ") == 1 and err.count("c2.toml -> ") == 1


def test_a_drill_file_or_map_saved_with_a_byte_order_mark_is_read(tmp_path):
    import rockdrill as rd
    from rockdrill.rig import ChannelMap

    drill = tmp_path / "bom.toml"
    drill.write_bytes(b'\xef\xbb\xbfbase = "reference"\n[parameters]\nS_R = "27 mm"\n')
    assert rd.load_params(drill)["return_signal_position_m"] == pytest.approx(0.027)
    m = tmp_path / "map.toml"
    m.write_bytes(b'\xef\xbb\xbf[channels.piston_position]\nsource = "Laser"\n')
    assert ChannelMap.load(m).channels["piston_position"].source == "Laser"


def test_a_base_that_is_not_a_parameter_set_is_refused_without_showing_it(capsys, tmp_path):
    secret = _drill(tmp_path / "secrets.toml", 'token = "s3cr3t"\n[parameters]\npassword = "hunter2"\n')
    (tmp_path / "d").mkdir()
    err = one_line(*cli(capsys, "params", _drill(tmp_path / "d" / "drill.toml", f'base = "../{secret.name}"\n')),
                   fragment="not a rockdrill parameter set")
    assert "s3cr3t" not in err and "token" not in err
    # a base that is a set with an unknown parameter: named, its value not shown
    _drill(tmp_path / "other.toml", 'base = "reference"\n[parameters]\npassword = "hunter2"\n')
    err = one_line(*cli(capsys, "params", _drill(tmp_path / "d" / "b.toml", 'base = "../other.toml"\n')), fragment="unknown parameter")
    assert "hunter2" not in err


def test_control_characters_in_a_name_are_refused_and_never_printed_raw(capsys, tmp_path):
    drill = _drill(tmp_path / "c.toml", 'name = "evil\\u001b[31mRED\\u0007"\nbase = "reference"\n')
    err = one_line(*cli(capsys, "simulate", drill, "--duration", "0.01"), fragment="terminal escapes")
    assert "\x1b" not in err and "\x07" not in err and "\\x1b" in err
    e = ParameterError("file", "a\x1b[2Jb\u009bc", "rule\nwith a line break")
    assert str(e).isprintable()


def test_a_csv_recording_cut_mid_row_is_refused_as_truncated(capsys, tmp_path):
    t = np.arange(400) / 1e4
    rows = "\n".join(f"{a:.6f},{25 * (1 - np.cos(2 * np.pi * 40 * a)):.4f},{100 + 50 * np.sin(2 * np.pi * 40 * a):.3f}" for a in t)
    whole = "time [s],piston_position [mm],front_pressure [bar]\n" + rows + "\n"
    cut = whole[: whole.rindex(",") - 2]  # the last row ends in its second field
    one_line(*cli(capsys, "analyze", _drill(tmp_path / "cut.csv", cut)), fragment="cut mid-row")
    broken = whole.replace("\n0.010000,", "\n0.010000\n", 1)
    one_line(*cli(capsys, "analyze", _drill(tmp_path / "broken.csv", broken)), fragment="row")


def test_library_log_lines_never_come_before_the_one_line_error(capsys, tmp_path):
    (tmp_path / "bad.tdms").write_bytes(b"TDSm" + b"\x00" * 60)
    one_line(*cli(capsys, "analyze", tmp_path / "bad.tdms"), fragment="cannot be read as TDMS")


# ---------------------------------------------------------------- option values


@pytest.mark.parametrize("spec, fragment", [("S_R=26.5,,28.5", "value 2 of 3 is empty"), ("S_R=26.5,28.5,", "value 3 of 3 is empty"),
                                            ("S_R=26:inf:3", "finite"), ("S_R=nan:30:2", "finite"),
                                            ("valve_topology=differential,", "option 2 of 2 is empty")])
@pytest.mark.filterwarnings("error")  # a library's warning (numpy's on inf) would be a second line on a terminal
def test_empty_list_items_and_infinite_ranges_are_refused_in_one_line(capsys, spec, fragment):
    err = one_line(*cli(capsys, "sweep", spec, "--duration", "0.02", "--executor", "serial"), fragment=fragment)
    assert repr(spec.split("=", 1)[1]) in err  # the value as typed


def test_a_blow_too_slow_for_its_energy_to_be_a_number_gives_n_a_not_an_internal_error(capsys):
    import json

    code, out, err = cli(capsys, "blow", "--velocity", "1e-300", "--json")
    assert code == 0, err
    m = json.loads(out)
    assert m["energy_balance_error"] is None and m["transfer_efficiency"] is None and m["impact_velocity_m_s"] == 1e-300

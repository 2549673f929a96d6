"""Parameter sets: the shipped reference, units, aliases, provenance and every kind of bad input."""

import math
import textwrap

import pytest

import rockdrill as rd
from rockdrill.errors import ParameterError
from rockdrill.params import option_name, specs

PAPER_TABLE = {  # symbol -> value in its display unit (the paper's parameter table)
    "Q": 140, "P_H": 6, "V_H": 208, "P_L": 1.5, "V_L": 208, "m_p": 11.5, "m_v": 0.5, "d0": 3,
    "d1": 83, "d2": 78, "d3": 81, "d4": 75, "l1": 47.5, "l2": 27, "l3": 81, "l4": 43,
    "h1": 0.01, "h2": 0.01, "h3": 0.01, "h4": 0.01, "d6": 37, "d7": 35, "l5": 6.1, "l6": 8, "l7": 5,
    "h5": 0.05, "d": 10, "l": 100, "C_d": 0.6, "rho": 850, "mu": 3.893e-2, "tau1": 0.209,
    "tau2": 0.261, "epsilon": 0.9, "K": 700, "f": 0.05, "Lambda": 0.1,
}


def test_reference_carries_every_paper_table_value(reference):
    t = reference.table().set_index("symbol")
    for sym, val in PAPER_TABLE.items():
        assert t.loc[sym, "value"] == pytest.approx(val, rel=1e-9), sym
        assert t.loc[sym, "provenance"] == "paper", sym


def test_every_value_has_provenance_and_assumptions_a_reason(reference):
    t = reference.table()
    assert len(t) == len(specs())
    for _, row in t.iterrows():
        if row["provenance"] != "paper":
            assert len(row["note"]) > 20, f"{row['name']} needs a reason and source"


def test_paper_design_positions(reference):
    assert reference["S_R"] == pytest.approx(0.0285)
    assert reference["S_max"] == pytest.approx(0.057)
    assert reference["stroke_signal_position_m"] == pytest.approx(0.008)


def test_replace_by_symbol_and_name_with_units(reference):
    p = reference.replace(S_R=30.5, P_H="7 MPa", relief_pressure_Pa="18e6", Q="120 L/min")
    assert p["return_signal_position_m"] == pytest.approx(0.0305)
    assert p["hp_precharge_Pa"] == pytest.approx(7e6)
    assert p["relief_pressure_Pa"] == pytest.approx(18e6)
    assert p["pump_flow_m3_s"] == pytest.approx(0.002)
    assert p.entries["return_signal_position_m"].provenance == "user"
    assert reference["S_R"] == pytest.approx(0.0285), "replace must not change the original"
    assert p.replace(S_max="6 cm")["max_stroke_m"] == pytest.approx(0.06)


def test_percent_for_dimensionless():
    p = rd.load_params().replace(entrained_air_fraction="0.5 %")
    assert p["entrained_air_fraction"] == pytest.approx(0.005)


@pytest.mark.parametrize(
    "change, name, fragment",
    [
        ({"S_Rr": 28}, "S_Rr", "unknown parameter; did you mean S_R"),
        ({"S_R": "28.5 kg"}, "return_signal_position_m", "not a length"),
        ({"P_H": "6 blorps"}, "hp_precharge_Pa", "unknown unit"),
        ({"S_R": "nan"}, "return_signal_position_m", "finite"),
        ({"S_R": float("inf")}, "return_signal_position_m", "finite"),
        ({"m_p": -1}, "piston_mass_kg", "must be in (0, 1000] kg"),
        ({"S_R": "56 mm"}, "return_signal_position_m", "inside the stroke"),
        ({"d2": "90 mm"}, "front_collar_diameter_m", "front chamber has an area"),
        ({"stroke_signal_position_m": "27 mm"}, "stroke_signal_position_m", "below return_signal_position_m"),
        ({"spool_overlap_m": "7 mm"}, "spool_overlap_m", "spool_stroke_m"),
        ({"epsilon": "abc"}, "eccentricity", "must be a number"),
        ({"epsilon": True}, "eccentricity", "must be a number"),
    ],
)
def test_bad_values_name_parameter_value_and_rule(reference, change, name, fragment):
    with pytest.raises(ParameterError) as e:
        reference.replace(change)
    assert e.value.name == name
    assert fragment in str(e.value)


def test_replace_errors_name_the_changes_as_given(reference):
    with pytest.raises(ParameterError, match=r"= '100 mm' \(in replace\(S_R=100\) on built-in 'reference'\): plus"):
        reference.replace(S_R=100)  # a cross-parameter rule: the changes, not the base set alone
    with pytest.raises(ParameterError, match=r"^FOO = 3 \(in replace\): unknown parameter"):
        reference.replace(FOO=3)
    with pytest.raises(ParameterError, match=r"\(in --set\): must be in \(0, 1000\] mm \(that is \(0, 1\] m\)"):
        reference.with_changes({"S_R": "-3"}, "--set")


def _write(tmp_path, body):
    f = tmp_path / "drill.toml"
    f.write_text(textwrap.dedent(body))
    return f


def test_file_missing_key_unknown_key_and_bad_toml(tmp_path, reference):
    text = (rd.params.resources.files("rockdrill.data") / "reference.toml").read_text()
    missing = text.replace("[parameters.piston_mass_kg]", "[ignored]", 1)
    with pytest.raises(ParameterError) as e:
        rd.load_params(_write(tmp_path, missing))
    assert "ignored" in str(e.value) or "piston_mass_kg" in str(e.value)
    no_mass = "\n".join(l for l in text.splitlines())  # noqa: E741
    start = no_mass.index("[parameters.piston_mass_kg]")
    end = no_mass.index("[parameters.front_collar_diameter_m]")
    with pytest.raises(ParameterError) as e:
        rd.load_params(_write(tmp_path, no_mass[:start] + no_mass[end:]))
    assert e.value.name == "piston_mass_kg" and "missing" in e.value.rule
    unknown = text + '\n[parameters.piston_colour]\nvalue = 1\nprovenance = "assumed"\n'
    with pytest.raises(ParameterError) as e:
        rd.load_params(_write(tmp_path, unknown))
    assert e.value.name == "piston_colour" and "unknown parameter" in e.value.rule
    typo = text.replace('provenance = "paper"\nnote = "rho"', 'provenence = "paper"', 1)
    with pytest.raises(ParameterError) as e:
        rd.load_params(_write(tmp_path, typo))
    assert "provenence" in str(e.value)
    with pytest.raises(ParameterError, match="not valid TOML"):
        rd.load_params(_write(tmp_path, "name = [unclosed"))
    with pytest.raises(ParameterError, match="does not exist"):
        rd.load_params(tmp_path / "nope.toml")
    with pytest.raises(ParameterError, match="neither a built-in set"):
        rd.load_params("no-such-drill")


def test_roundtrip_of_si_numbers(reference, tmp_path):
    lines = ['name = "si"']
    for n, e in reference.entries.items():
        value = f'"{option_name(n, e.value)}"' if specs()[n].options else repr(e.value)  # a choice by name
        lines += [f"[parameters.{n}]", f"value = {value}", 'provenance = "user"']
    p = rd.load_params(_write(tmp_path, "\n".join(lines)))
    assert p.vector() == reference.vector()
    assert all(math.isfinite(v) for v in p.vector())


def test_a_choice_parameter_is_given_by_name(reference, tmp_path):
    from rockdrill.design.export import write_toml
    from rockdrill.params import specs

    options = specs()["valve_topology"].options
    assert option_name("valve_topology", reference["valve_topology"]) in options
    for option in options:
        q = reference.replace(valve_topology=option)
        assert option_name("valve_topology", q["valve_topology"]) == option
        # written by name and read back
        assert rd.load_params(write_toml(q, tmp_path / f"{option}.toml"))["valve_topology"] == q["valve_topology"]
    for bad in ["no_such_valve", 1, True, "1"]:
        with pytest.raises(ParameterError) as e:
            reference.replace(valve_topology=bad)
        assert e.value.name == "valve_topology" and "must be one of" in e.value.rule
    assert f"| {option_name('valve_topology', reference['valve_topology'])} |" in reference.markdown()


def test_a_partial_file_names_a_base_and_gives_what_differs(tmp_path, reference):
    a = _write(tmp_path, """
        base = "reference"
        [parameters]
        S_R = "30.5 mm"
        [parameters.relief_pressure_Pa]
        value = "19 MPa"
        provenance = "assumed"
        note = "a stiffer relief valve"
        """)
    p = rd.load_params(a)
    assert p.name == "drill" and p.vector() == reference.replace(S_R="30.5 mm", relief_pressure_Pa="19 MPa").vector()
    assert p.entries["return_signal_position_m"].provenance == "user"
    assert p.entries["relief_pressure_Pa"].note == "a stiffer relief valve"
    assert p.entries["piston_mass_kg"] == reference.entries["piston_mass_kg"], "the rest comes from the base"
    (tmp_path / "sub").mkdir()
    b = tmp_path / "sub" / "b.toml"
    b.write_text('name = "b"\nbase = "../drill.toml"\nparameters = { S_max = 60 }\n')  # relative to b's folder
    q = rd.load_params(b)
    assert q["S_max"] == pytest.approx(0.06) and q["S_R"] == pytest.approx(0.0305)
    b.write_text('base = "b.toml"\n')
    with pytest.raises(ParameterError, match="names itself"):
        rd.load_params(b)
    b.write_text('base = "no-such-drill"\n')
    with pytest.raises(ParameterError, match="neither a built-in set"):
        rd.load_params(b)
    b.write_text('base = "reference"\nparameters = { S_R = 26, return_signal_position_m = 0.0305 }\n')
    with pytest.raises(ParameterError, match="given twice"):
        rd.load_params(b)
    b.write_text("parameters = { S_R = 26 }\n")
    with pytest.raises(ParameterError, match="or name a `base` set"):
        rd.load_params(b)


def test_params_toml_writes_a_complete_commented_loadable_file(tmp_path, reference, capsys):
    from rockdrill.cli import main

    other = [o for o in specs()["valve_topology"].options if o != option_name("valve_topology", reference["valve_topology"])]
    sets = ["--set", "S_R=30.5", "--set", "relief_pressure_Pa=19 MPa"] + (["--set", f"valve_topology={other[0]}"] if other else [])
    out = tmp_path / "full.toml"
    main(["params", "--toml", *sets, "--out", str(out)])
    text = out.read_text()
    assert "# S_R: " in text and "must be in" in text and "[parameters.piston_mass_kg]" in text
    assert all(f"[parameters.{n}]" in text for n in specs())
    p = rd.load_params(out)
    want = reference.replace(S_R=30.5, relief_pressure_Pa="19 MPa", **({"valve_topology": other[0]} if other else {}))
    assert p.vector() == pytest.approx(want.vector(), rel=1e-12)
    assert p.entries["piston_mass_kg"].provenance == "paper" and p.entries["return_signal_position_m"].provenance == "user"
    capsys.readouterr()
    main(["params", "--toml"])  # printed: the same file for the reference
    printed = capsys.readouterr().out
    assert rd.load_params(_write(tmp_path, printed)).vector() == pytest.approx(reference.vector(), rel=1e-12)


def test_the_cores_test_drill_is_the_shipped_reference(reference):
    # the Rust unit tests run on `params::test_drill()`; it must be the drill reference.toml describes
    from rockdrill import _core

    for (name, core), shipped in zip(zip(specs(), _core.test_drill()), reference.vector()):
        assert core == pytest.approx(shipped, rel=1e-12, abs=0), name


def test_the_built_in_unit_table_agrees_with_pint():
    import pint

    from rockdrill.units import KNOWN, to_si

    u = pint.UnitRegistry()
    for unit, (si_unit, factor) in KNOWN.items():
        for magnitude in (2.5, 140, 500, 208, 15, 0.01, 28.5):  # to the last bit, as pint converts them
            assert to_si("x", f"{magnitude} {unit}", si_unit) == u.Quantity(magnitude, unit).to(si_unit).magnitude, (magnitude, unit)
        assert factor == u.Quantity(1.0, unit).to(si_unit).magnitude, unit


def test_every_display_unit_and_shipped_unit_is_in_the_table():
    from rockdrill.units import KNOWN

    for s in specs().values():
        if s.display_unit and s.display_unit != s.unit:
            assert KNOWN.get(s.display_unit, ("",))[0] == s.unit, s.name
    text = (rd.params.resources.files("rockdrill.data") / "reference.toml").read_text()
    from rockdrill.params import tomllib  # tomli on Python 3.10

    for name, entry in tomllib.loads(text)["parameters"].items():
        parts = str(entry["value"]).split(None, 1)
        if len(parts) == 2 and not specs()[name].options:
            assert parts[1] in KNOWN, (name, entry["value"])


def test_the_shipped_set_loads_and_shows_without_pint_or_pydantic():
    """Start-up: pint's registry and pydantic's models are built only for what needs them (a unit
    the table does not know, a file with an error in it)."""
    import subprocess
    import sys

    code = ("import sys, rockdrill as rd; p = rd.load_params('reference'); p.to_toml(); "
            "p.replace(S_R='30 mm', Q='140 L/min'); print(sorted(m for m in ('pint', 'pydantic', 'pandas') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"
    code = "import sys, rockdrill as rd; rd.load_params('reference').replace(S_R='3.05 cm', m_p='11500 gram'); print('pint' in sys.modules)"
    assert subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.strip() == "True"


def test_a_bad_file_still_gets_pydantic_s_words(tmp_path):
    bad = 'base = "reference"\ntitle = 5\n'
    with pytest.raises(ParameterError) as e:
        rd.load_params(_write(tmp_path, bad))
    assert e.value.name == "title" and "valid string" in e.value.rule
    bad = 'base = "reference"\n[parameters.S_R]\nvalue = "28 mm"\nprovenance = "guessed"\n'
    with pytest.raises(ParameterError) as e:
        rd.load_params(_write(tmp_path, bad))
    assert e.value.name == "parameters.S_R.provenance" and "paper" in e.value.rule

"""`NAME=VALUE` and ranges: one unit rule for --set, sweep lists and ranges, --var, --free and
the Latin hypercube, and from Python with pint quantities."""

import pytest

from rockdrill.assignments import assignments, bounds, values
from rockdrill.errors import ParameterError
from rockdrill.params import convert, load
from rockdrill.rig.calibrate import Free
from rockdrill.studies import grid, latin_hypercube
from rockdrill.studies.optimize import Variable, parse_variables
from rockdrill.units import registry


def si(name, items):
    return [convert(name, v) for v in items]


def test_a_bare_number_is_in_the_names_unit_and_a_trailing_unit_applies_to_all():
    assert si("P_H", values("P_H", "6,7,8")) == pytest.approx([6e6, 7e6, 8e6])  # the symbol's display unit, MPa
    assert si("hp_precharge_Pa", values("hp_precharge_Pa", "6e6,7e6")) == pytest.approx([6e6, 7e6])  # SI under the name
    assert si("hp_precharge_Pa", values("hp_precharge_Pa", "6,7,8 MPa")) == pytest.approx([6e6, 7e6, 8e6])
    assert si("P_H", values("P_H", "60:80:3 bar")) == pytest.approx([6e6, 7e6, 8e6])
    assert si("P_H", values("P_H", "6 MPa,70 bar")) == pytest.approx([6e6, 7e6])  # a value's own unit is kept
    for spec in ("S_R=26:31", "S_R=2.6:3.1 cm", "S_R=0.026:0.031 m", "return_signal_position_m=0.026:0.031",
                 "return_signal_position_m=26:31 mm", "S_R=26 mm:3.1 cm"):
        name, text = spec.split("=")
        assert bounds(name, text, "test") == pytest.approx((0.026, 0.031)), spec


def test_a_unit_may_follow_its_number_without_a_space(reference):
    assert convert("wave_cell_length_m", "1mm") == pytest.approx(1e-3)
    assert convert("P_H", "6MPa") == pytest.approx(6e6)
    assert convert("S_R", "26mm") == pytest.approx(0.026)
    assert convert("S_R", "1e-3m") == pytest.approx(1e-3)  # the exponent belongs to the number
    assert convert("S_R", "2.65E+1mm") == pytest.approx(0.0265)
    assert convert("Q", "140L/min") == pytest.approx(140e-3 / 60)
    assert convert("entrained_air_fraction", "0.5%") == pytest.approx(0.005)
    assert reference.replace(assignments(["S_R=30.5mm"]))["S_R"] == pytest.approx(0.0305)
    assert si("S_R", values("S_R", "26mm,28mm")) == pytest.approx([0.026, 0.028])
    assert si("S_R", values("S_R", "2.6,2.8cm")) == pytest.approx([0.026, 0.028])  # a trailing unit for the bare ones
    assert si("P_H", values("P_H", "6:8:3MPa")) == pytest.approx([6e6, 7e6, 8e6])
    assert si("P_H", values("P_H", "6MPa,70bar")) == pytest.approx([6e6, 7e6])
    assert bounds("S_R", "26:31mm", "test") == pytest.approx((0.026, 0.031))
    assert bounds("S_R", "26mm:3.1cm", "test") == pytest.approx((0.026, 0.031))
    for text in ("28.5.3 mm", "1e-3.5m", "mm26", "1,5mm"):  # still not a number and a unit
        with pytest.raises(ParameterError, match="must be a number, optionally followed by a unit"):
            convert("S_R", text)


def test_every_command_reads_the_same_rule(reference):
    # --set
    changes = assignments(["S_R=2.95 cm", "P_H=70 bar"])
    p = reference.replace(changes)
    assert (p["S_R"], p["P_H"]) == pytest.approx((0.0295, 7e6))
    # --var of optimize and sensitivity: kept as bare numbers of the name (mm for S_R)
    v = Variable.parse("S_R=0.026:0.031 m")
    assert (v.name, v.lo, v.hi) == ("S_R", pytest.approx(26), pytest.approx(31))
    # --free of calibrate: SI; a trailing unit applies to both bounds (it once applied to HI only)
    f = Free.parse("S_R=0.026:0.031 m", reference)
    assert (f.name, f.lo, f.hi) == ("return_signal_position_m", pytest.approx(0.026), pytest.approx(0.031))
    # sweep --lhs: samples within the same bounds whichever way they are written
    for spec in ("S_R=26:31", "S_R=2.6:3.1 cm"):
        sr = [convert("S_R", d["S_R"]) for d in latin_hypercube([spec], 8, seed=1)]
        assert all(0.026 <= x <= 0.031 for x in sr), spec


def test_the_python_api_takes_numbers_and_pint_quantities(reference):
    ureg = registry()
    d = grid({"S_R": [26.5 * ureg.mm, "2.85 cm", 30.5], "P_H": "6:8:2"})
    assert len(d) == 6
    assert [convert("S_R", x["S_R"]) for x in d[::2]] == pytest.approx([0.0265, 0.0285, 0.0305])
    assert sorted({convert("P_H", x["P_H"]) for x in d}) == pytest.approx([6e6, 8e6])
    v = parse_variables({"P_H": (6 * ureg.MPa, 80 * ureg.bar)})[0]
    assert (v.lo, v.hi) == (pytest.approx(6), pytest.approx(8))
    ph = [convert("P_H", x["P_H"]) for x in latin_hypercube({"P_H": (6e6 * ureg.Pa, "8 MPa")}, 5)]
    assert all(6e6 <= x <= 8e6 for x in ph)
    assert load("reference").replace(S_R=2.9 * ureg.cm)["S_R"] == pytest.approx(0.029)


@pytest.mark.parametrize("call, fragment", [
    (lambda: assignments(["S_R"]), "NAME=VALUE"),
    (lambda: assignments(["=3"]), "needs a parameter name"),
    (lambda: assignments(["S_R=26", "return_signal_position_m=0.03"]), "given twice (also as S_R)"),
    (lambda: bounds("S_R", "26", "test"), "bounds are LO:HI"),
    (lambda: bounds("S_R", "31:26", "test"), "LO < HI"),
    (lambda: bounds("S_R", "nan:26", "test"), "finite"),
    (lambda: bounds("S_R", "26:31 kg", "test"), "not a length"),
    (lambda: bounds("valve_topology", "0:1", "test"), "choice parameter"),
    (lambda: values("P_H", "6:8", "test"), "LO:HI:N"),
    (lambda: values("P_H", "6,x", "test"), "must be a number"),
])
def test_bad_assignments_name_the_rule(call, fragment):
    with pytest.raises(ParameterError) as e:
        call()
    assert fragment in str(e.value)

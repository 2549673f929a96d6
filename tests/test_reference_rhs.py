"""The Rust right-hand side against the independent NumPy one, at random states covering every
regime (stops, cushions, cavitation, accumulator contacts, signal holes half open)."""

import numpy as np
import pytest

from rockdrill import _core
from rockdrill.verification import numpy_model

MM, MPA, ML = 1e-3, 1e6, 1e-6


N = numpy_model.N_STATES


def random_states(n, seed):
    rng = np.random.default_rng(seed)
    lo = np.array([-1 * MM, -9, -0.2 * MM, -5] + [-0.1 * MPA] * 8 + [0, -6e-3, 0, -6e-3, -8e-3, -8e-3])
    hi = np.array([58 * MM, 9, 6.2 * MM, 5] + [30 * MPA] * 5 + [10 * MPA] + [30 * MPA] * 2 + [190 * ML, 6e-3, 190 * ML, 6e-3, 8e-3, 8e-3])
    ys = lo + (hi - lo) * rng.random((n, N))
    # a sixth of the accumulator volumes on or near the screen (contact ramp ~3e-10 m^3), a sixth
    # drawn out of the pocket behind it down to its cavity (1e-10 to 1e-4 m^3 out), a sixth at
    # full stretch (187.2 mL; ramp ~1.4e-8 m^3) and beyond
    for col in (numpy_model.VH, numpy_model.VL):
        k = rng.random(n)
        near = k < 1 / 6
        ys[near, col] = rng.uniform(-1.5e-9, 1e-10, near.sum())
        deep = (k >= 1 / 6) & (k < 1 / 3)
        ys[deep, col] = -10 ** rng.uniform(-10, -4, deep.sum())
        full = k > 5 / 6
        ys[full, col] = 187.2 * ML + rng.uniform(-1e-10, 1e-7, full.sum())
    # a sixth of the piston positions within 0.1 mm of a control port's edge (28.5 or 8 mm)
    k = rng.random(n)
    near = k < 1 / 6
    ys[near, numpy_model.X] = np.where(rng.random(near.sum()) < 0.5, 28.5 * MM, 8 * MM) + rng.uniform(-0.1 * MM, 0.1 * MM, near.sum())
    return ys


@pytest.mark.parametrize("topology, passages", [("differential", "inertial"), ("double_pilot", "inertial"), ("differential", "none"),
                                                ("differential", "resistive")])
@pytest.mark.parametrize("mode", ["free", "resting"])
def test_rhs_and_powers_agree_to_1e9(reference, mode, topology, passages):
    drill = reference.replace(valve_topology=topology, passage_model=passages)
    values = drill.vector()
    p = dict(drill)
    for y in random_states(300, seed=7 if mode == "free" else 11):
        dy_rust, pw_rust = map(np.array, _core.evaluate(values, list(y), mode))
        dy_np, pw_np = numpy_model.evaluate(p, y, mode)
        np.testing.assert_allclose(dy_rust, dy_np, rtol=1e-9, atol=1e-300)
        np.testing.assert_allclose(pw_rust, pw_np, rtol=1e-9, atol=1e-9 * np.abs(pw_np).max())


def test_states_cover_the_regimes(reference):
    # the random states really do reach stops, cushions and contacts
    ys = random_states(300, 7)
    assert (ys[:, 0] > reference["max_stroke_m"]).any()
    assert (ys[:, 2] < 0).any() and (ys[:, 2] > reference["spool_stroke_m"]).any()
    assert (ys[:, numpy_model.VH] < 0).any() and (ys[:, numpy_model.VL] > 187.2 * ML).any()
    # ... and the pocket's cavity: pressures within 1 kPa of vacuum, and beyond the stop's ramp
    for col, which in ((numpy_model.VH, "hp"), (numpy_model.VL, "lp")):
        acc = numpy_model.Accumulator(reference[f"{which}_precharge_Pa"], reference[f"{which}_volume_m3"], 1.4, 0.1, 1e-6, 700e6,
                                      1e-3 * numpy_model.P_ATM, numpy_model.P_CAVITY, 1e7)
        pressures = np.array([acc.pressure(v) for v in ys[:, col]])
        assert (pressures < 1e3 - numpy_model.P_ATM).sum() > 10 and (ys[:, col] > 187.2 * ML + acc.stop.ramp).sum() > 10
    assert ((ys[:, 0] > reference["return_signal_position_m"]) & (ys[:, 0] < reference["return_signal_position_m"] + reference["signal_hole_diameter_m"])).any()
    # the control chamber's ports within 0.1 mm of opening, where edge, orifice and land all act
    for edge in (reference["return_signal_position_m"], reference["stroke_signal_position_m"]):
        assert (np.abs(ys[:, 0] - edge) < 0.1 * MM).any()


# every option of each loss reading, one at a time, and all the alternatives at once with
# parallel passages
READINGS = [
    {"passage_flow_law": "churchill"},
    {"passage_flow_law": "laminar"},
    {"piston_clamping_law": "sliding"},
    {"fit_shear_law": "concentric"},
    {"return_line_law": "laminar"},
    {"passage_flow_law": "churchill", "passage_count": 3, "piston_clamping_law": "sliding",
     "fit_shear_law": "concentric", "return_line_law": "laminar"},
    {"passage_model": "resistive", "passage_flow_law": "churchill"},
    {"passage_model": "resistive", "passage_flow_law": "laminar", "passage_count": 2},
]


@pytest.mark.parametrize("reading", READINGS, ids=lambda r: ",".join(f"{k}={v}" for k, v in r.items()))
def test_rhs_and_powers_agree_for_every_loss_reading(reference, reading):
    drill = reference.replace(**reading)
    values = drill.vector()
    p = dict(drill)
    for y in random_states(200, seed=13):
        dy_rust, pw_rust = map(np.array, _core.evaluate(values, list(y), "free"))
        dy_np, pw_np = numpy_model.evaluate(p, y, "free")
        np.testing.assert_allclose(dy_rust, dy_np, rtol=1e-9, atol=1e-300)
        np.testing.assert_allclose(pw_rust, pw_np, rtol=1e-9, atol=1e-9 * np.abs(pw_np).max())

"""The accumulators never hold oil below vacuum: on its screen a diaphragm's oil pocket follows the
chambers' oil law (stiff, then a cavity that only approaches vacuum), so no state the solver
reaches, on the reference drill or on random valid designs, has a negative absolute pressure,
and the energy audit still closes. (The law itself is tested over the diaphragm's whole travel
in crates/rockdrill-core/src/parts/accumulator_tests.rs.)"""

import numpy as np
import pytest

import rockdrill as rd

P_ATM = 101_325.0
COLUMNS = ("hp_accumulator_pressure", "lp_accumulator_pressure")
# designs that draw hard on their accumulators' lines: before the pocket law, such designs sent
# the oil side to -5 ... -41 MPa gauge within 0.3 s (10 of 12 designs of these ranges)
RANGES = {"P_H": (3, 12), "P_L": (0.5, 4), "hp_volume_m3": (100e-6, 400e-6), "lp_volume_m3": (100e-6, 400e-6),
          "acc_line_length_m": (0.02, 0.5), "acc_line_diameter_m": (6e-3, 20e-3), "S_R": (26, 31), "pump_flow_m3_s": (1.5e-3, 3e-3)}


def test_the_reference_drill_keeps_its_accumulators_above_vacuum(reference_run):
    s = reference_run.series
    for c in COLUMNS:
        assert s[c].min() > -P_ATM, (c, s[c].min())
    # the LP unit does sit on its screen and draws its pocket nearly to vacuum (to -99.7 kPa gauge)
    assert (s.lp_oil_volume < 0).any() and s.lp_accumulator_pressure.min() < -0.5 * P_ATM
    assert reference_run.audit.closure_error < 5e-3


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_random_designs_never_reach_negative_absolute_pressure_and_their_audit_closes(reference, seed):
    rng = np.random.default_rng(seed)
    changes = {k: float(rng.uniform(*v)) for k, v in RANGES.items()}
    r = rd.simulate(reference.replace(changes), duration=0.3, output_interval=2e-5)
    s = r.series
    for c in COLUMNS:
        assert s[c].min() > -P_ATM, (changes, c, s[c].min())
    assert r.audit_run.closure_error < 5e-3, changes

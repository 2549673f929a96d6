"""The constant-pressure three-stage model against numbers computed by hand (each in its test)."""

import pytest

from rockdrill.design.three_stage import forward
from rockdrill.errors import ParameterError

AF, AR, M, P0 = 6.322e-4, 7.351e-4, 11.5, 1.5e6


@pytest.mark.parametrize(
    "p, x_sw, v_b, a1, a2, v_m, s_mm, v_i, f, e, p_kw, q_lpm",
    [
        (14e6, 0.020, 0.0, 673.8, 812.5, 5.192, 36.59, 7.710, 42.04, 341.8, 14.37, 69.0),
        (14e6, 0.020, 1.5, 673.8, 812.5, 5.404, 37.97, 7.855, 44.82, 354.8, 15.90, 73.5),
        (16e6, 0.025, 0.0, 783.8, 940.3, 6.260, 45.84, 9.285, 40.46, 495.7, 20.05, 83.0),
    ],
)
def test_regression_values_of_section_e(p, x_sw, v_b, a1, a2, v_m, s_mm, v_i, f, e, p_kw, q_lpm):
    r = forward(M, AF, AR, p, P0, x_sw, rebound_velocity=v_b, contact_time=0.2e-3)
    for got, want in [(r.a1, a1), (r.a2, a2), (r.v_m, v_m), (r.stroke * 1e3, s_mm), (r.v_i, v_i),
                      (r.frequency, f), (r.energy, e), (r.power / 1e3, p_kw), (r.flow * 6e4, q_lpm)]:
        assert got == pytest.approx(want, rel=2e-3)


def test_alpha_identities_of_section_e():
    # with v_b = 0, no friction and a2b = a2, S/x_sw = (1 - alpha)^2 / (1 - 2 alpha), alpha = t3/T
    r = forward(M, AF, AR, 14e6, P0, 0.02)
    alpha = r.t3 / r.period
    assert r.stroke / 0.02 == pytest.approx((1 - alpha) ** 2 / (1 - 2 * alpha), rel=1e-9)
    assert r.v_m == pytest.approx(alpha / (1 - alpha) * r.v_i, rel=1e-9)
    assert r.a1 / r.a2 == pytest.approx(alpha ** 2 / (1 - 2 * alpha), rel=1e-9)


def test_no_drive_is_a_clear_error():
    with pytest.raises(ParameterError, match="return acceleration"):
        forward(M, AF, AR, 1e6, 3e6, 0.02)

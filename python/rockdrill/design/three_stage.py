"""Three-stage constant-pressure model ("M0"; docs/design.md, "The three-stage model"): supply and return pressures
constant, oil incompressible, valve reversal instantaneous at the switch point, constant
friction. The piston is a double integrator through return acceleration (valve in return
position), return braking and impact acceleration (valve in impact position)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import ParameterError


@dataclass(frozen=True)
class ThreeStage:
    a1: float  # return acceleration [m/s^2]
    a2b: float  # return braking deceleration [m/s^2]
    a2: float  # impact acceleration [m/s^2]
    v_m: float  # peak return velocity [m/s]
    stroke: float  # [m]
    v_i: float  # impact velocity [m/s]
    t1: float
    t2: float
    t3: float
    period: float
    frequency: float
    energy: float  # m v_i^2 / 2 [J]
    power: float  # energy * frequency [W]
    flow: float  # ideal supply flow (A_f + A_r) x_sw f [m^3/s]


def forward(mass: float, area_front: float, area_rear: float, p_supply: float, p_return: float, x_switch: float,
            rebound_velocity: float = 0.0, friction: float = 0.0, contact_time: float = 0.0,
            area_middle: float = 0.0) -> ThreeStage:
    """Stage kinematics (docs/design.md, "The three-stage model"). `area_middle` is the net forward-facing area
    of a middle groove at return pressure (0 in the classical model)."""
    f1 = p_supply * area_front - p_return * (area_rear + area_middle) - friction
    f_imp = p_supply * area_rear - p_return * (area_front - area_middle)
    a1 = f1 / mass
    a2b = (f_imp + friction) / mass
    a2 = (f_imp - friction) / mass
    for name, a in (("return acceleration", a1), ("impact acceleration", a2)):
        if a <= 0:
            raise ParameterError(name, a, "must be positive: the pressures cannot drive this stage")
    v_m = math.sqrt(rebound_velocity ** 2 + 2 * a1 * x_switch)
    stroke = x_switch + v_m ** 2 / (2 * a2b)
    v_i = math.sqrt(2 * a2 * stroke)
    t1 = (v_m - rebound_velocity) / a1
    t2 = v_m / a2b
    t3 = v_i / a2
    period = t1 + t2 + t3 + contact_time
    energy = 0.5 * mass * v_i ** 2
    f = 1 / period
    return ThreeStage(a1, a2b, a2, v_m, stroke, v_i, t1, t2, t3, period, f, energy, energy * f,
                      (area_front + area_rear) * x_switch * f)

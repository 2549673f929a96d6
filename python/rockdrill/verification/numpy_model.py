"""An independent implementation of the model's right-hand side in NumPy/Python, written from
the equations as docs/model/ states them, not from the Rust code.

It serves two purposes: the tests compare it with the Rust core at random states (to 1e-9
relative), and the benchmark integrates it with scipy's solve_ivp to measure the core against
the standard Python route. State vector and units are those of `rockdrill._core.layout()`
(SI, gauge pressures)."""

from __future__ import annotations

import math

import numpy as np

from .. import _core
from .accumulator import Accumulator, step01

P_ATM = 101_325.0
G = 9.80665
# The core's smoothing and modelling constants, read from it (not the equations: those are
# written here independently).
_CONSTANTS = _core.constants()
P_CAVITY = _CONSTANTS["cavity_pressure_Pa"]  # free air stops expanding isothermally below this absolute pressure
MIN_AIR = _CONSTANTS["min_air_fraction"]  # dissolved air always present
EDGE_SMOOTHING = _CONSTANTS["edge_smoothing_m"]  # metering edge opening smoothing (m)
RELIEF_CORNER = _CONSTANTS["relief_corner_Pa"]  # relief valve corner width (Pa)
CONTACT_RAMP_PRESSURE = _CONSTANTS["contact_ramp_pressure_Pa"]  # accumulator contact stiffness ramp (Pa)
CUSHION_CHAMFER = _CONSTANTS["cushion_chamfer"]  # cushion entry chamfer, fraction of the cushion travel
LIFT_THRESHOLD_N = _CONSTANTS["lift_threshold_N"]

X, V, Y, W, PS, PF, PR, PC1, PC2, PT, PA, PB, VH, QH, VL, QL, QA, QB = range(18)
N_STATES = 18
JET_CV = _CONSTANTS["jet_velocity_coefficient"]  # velocity coefficient of a metering edge's jet
SIGNAL_MIN_LAND = _CONSTANTS["signal_min_land_m"]  # shortest leaking land of a control-chamber signal port (m)


def smax0(x, eps):
    return 0.5 * (x + math.sqrt(x * x + eps * eps))


def smin(a, b, eps):
    return 0.5 * (a + b - math.sqrt((a - b) ** 2 + eps * eps))


def orifice(area, dp, p):
    nu = p["oil_viscosity_Pa_s"] / p["oil_density_kg_m3"]
    cd, rho = p["discharge_coefficient"], p["oil_density_kg_m3"]
    p_cr = 0.5 * rho * (p["orifice_critical_reynolds"] * nu / cd) ** 2 * math.pi / (4.0 * (area + 1e-18))
    p_tr = p_cr + p["orifice_min_transition_pressure_Pa"]
    return cd * area * math.sqrt(2.0 / rho) * dp / (dp * dp + p_tr * p_tr) ** 0.25


def slot(area, dp, width, p):
    """Orifice law for an annular slot of width `width`: hydraulic diameter 2 A / width."""
    nu = p["oil_viscosity_Pa_s"] / p["oil_density_kg_m3"]
    cd, rho = p["discharge_coefficient"], p["oil_density_kg_m3"]
    d_h = 2 * (area + 1e-18) / width
    p_tr = 0.5 * rho * (p["orifice_critical_reynolds"] * nu / (cd * d_h)) ** 2 + p["orifice_min_transition_pressure_Pa"]
    return cd * area * math.sqrt(2.0 / rho) * dp / (dp * dp + p_tr * p_tr) ** 0.25


def hole(s, d):
    r = d / 2
    if s <= 0:
        return 0.0
    if s >= d:
        return math.pi * r * r
    return r * r * math.acos((r - s) / r) - (r - s) * math.sqrt(2 * r * s - s * s)


class Annulus:
    def __init__(self, d, length, h, ecc, eccentric_shear=True):
        self.d, self.l, self.h, self.e = d, length, h, ecc
        self.e_shear = ecc if eccentric_shear else 0.0

    def leak(self, dp, u, mu):
        g = math.pi * self.d * self.h ** 3 * (1 + 1.5 * self.e ** 2) / (12 * mu * self.l)
        return g * dp + math.pi * self.d * self.h / 2 * u

    def shear(self, dp, u, mu):
        c = mu * math.pi * self.d * self.l / (self.h * math.sqrt(1 - self.e_shear ** 2))
        return math.pi * self.d * self.h / 2 * dp - c * u

    def clamp(self, dp, tau):
        return tau * self.l * self.d * math.sqrt(dp * dp + 1e8)

    def sliding_clamp(self, dp, u, tau, k_wedge, mu):
        """The lock over 1 + (wedge film load / lock)^2, the film's load K mu |u| l^2 d / h^2."""
        lock = self.clamp(dp, tau)
        wedge = k_wedge * mu * abs(u) * self.l ** 2 * self.d / self.h ** 2
        return lock / (1 + (wedge / lock) ** 2)


def passage_flow(dp, p):
    """The flow whose passage loss is dp (the loss is odd and increasing in the flow): Brent's
    method between zero and the laminar bound |dp| / (128 mu l / (pi d^4 n))."""
    from scipy.optimize import brentq

    if dp == 0:
        return 0.0
    r_lam = 128 * p["oil_viscosity_Pa_s"] * p["passage_length_m"] / (math.pi * p["passage_diameter_m"] ** 4 * p["passage_count"])
    hi = abs(dp) / r_lam
    g = lambda q: passage_loss(q, p) - abs(dp)  # noqa: E731
    q = hi if g(hi) >= 0 and g(hi) <= 1e-12 * abs(dp) else brentq(g, 0.0, hi * (1 + 1e-12), xtol=1e-16, rtol=1e-15, maxiter=200)
    return math.copysign(q, dp)


def churchill_darcy(re, rel_rough):
    """Churchill (1977): Darcy friction factor, laminar to turbulent."""
    a = (-2.457 * math.log((7 / re) ** 0.9 + 0.27 * rel_rough)) ** 16
    b = (37530 / re) ** 16
    return 8 * ((8 / re) ** 12 + (a + b) ** -1.5) ** (1 / 12)


def passage_loss(q, p):
    """Pressure lost in the valve-to-chamber passages at total flow q, by the set's flow law."""
    rho, mu = p["oil_density_kg_m3"], p["oil_viscosity_Pa_s"]
    d, length, n = p["passage_diameter_m"], p["passage_length_m"], p["passage_count"]
    q1 = q / n  # each of the n bores
    u = q1 / (math.pi / 4 * d ** 2)
    hagen_poiseuille = 128 * mu * length * q1 / (math.pi * d ** 4)
    law = p["passage_flow_law"]
    if law == 2:  # laminar: the slender-hole law alone
        return hagen_poiseuille
    minor = p["passage_minor_loss"] * rho / 2 * u * abs(u)
    if law == 1:  # churchill
        re = abs(u) * d * rho / mu
        if re == 0:
            return 0.0
        return churchill_darcy(re, p["passage_roughness_m"] / d) * length / d * rho / 2 * u * abs(u) + minor
    return p["passage_friction_factor"] * length / d * rho / 2 * u * abs(u) + minor + hagen_poiseuille


def hunt_crossley(depth, rate, k, c):
    """(force, dissipated power): k d (1 + c d'), never pulling (clamped at zero)."""
    if depth <= 0:
        return 0.0, 0.0
    force = k * depth * max(0.0, 1 + c * rate)
    return force, force * rate - k * depth * rate


def bulk_capacity(p_gauge, p):
    """p_abs / beta_e."""
    p_abs = p_gauge + P_ATM
    air = max(p["entrained_air_fraction"], MIN_AIR) * P_ATM
    return air / (p_abs + P_CAVITY) + p_abs / p["oil_bulk_modulus_Pa"]


def evaluate(p: dict, y, mode: str = "free"):
    """dy/dt (SI) and the 15 power terms at SI state `y`; `p` maps canonical names to SI."""
    dydt, powers, _ = evaluate_with_log_rates(p, y, mode)
    return dydt, powers


def evaluate_with_log_rates(p: dict, y, mode: str = "free"):
    """As `evaluate`, plus d ln(p_abs)/dt of the eight pressure nodes (finite even at vacuum)."""
    mu = p["oil_viscosity_Pa_s"]
    ecc = p["eccentricity"]
    rho, cd = p["oil_density_kg_m3"], p["discharge_coefficient"]
    differential = p["valve_topology"] == 0.0
    x, v = y[X], (y[V] if mode == "free" else 0.0)
    ys, w = y[Y], y[W]
    ps, pf, pr, pc1, pc2, pt, pa, pb = y[PS], y[PF], y[PR], y[PC1], y[PC2], y[PT], y[PA], y[PB]
    passages = p["passage_model"] != 1.0  # inertial (0) or resistive (2)
    inertial = p["passage_model"] == 0.0
    if not passages:  # the valve's edges open straight into the piston chambers
        pa, pb = pf, pr

    d1, d2, d3, d4 = (p["front_collar_diameter_m"], p["front_rod_diameter_m"], p["rear_collar_diameter_m"], p["rear_rod_diameter_m"])
    a_f = math.pi / 4 * (d1 ** 2 - d2 ** 2)
    a_r = math.pi / 4 * (d3 ** 2 - d4 ** 2)
    a_m = math.pi / 4 * (d1 ** 2 - d3 ** 2)

    # valve edges
    d6, d7 = p["spool_large_diameter_m"], p["spool_small_diameter_m"]
    stroke_v, lap = p["spool_stroke_m"], p["spool_overlap_m"]
    a_max = math.pi / 4 * p["valve_port_diameter_m"] ** 2

    def edge(s):
        return smin(math.pi * d6 * smax0(s, EDGE_SMOOTHING), a_max, a_max * 1e-3)

    half = (stroke_v - lap) / 2
    a_ret = edge(half - ys)
    a_imp = edge(ys - (stroke_v - half))
    # normal chamber (supply) to valve chamber P2 (front) / P4 (rear), and those to return
    width = math.pi * d6
    q_pa, q_at = slot(a_ret, ps - pa, width, p), slot(a_imp, pa - pt, width, p)
    q_pb, q_bt = slot(a_imp, ps - pb, width, p), slot(a_ret, pb - pt, width, p)

    # leakage between spool and body (clearance h5): Qu1 from the normal chamber over one l6
    # land on d6; Qu2 from the control chamber over its l7 land, whose end face is A1
    # (each pilot seals on d6 in the double-pilot valve)
    h5 = p["spool_clearance_m"]
    a1 = p["control_area_m2"]
    q_u1 = Annulus(d6, p["spool_land_length_m"], h5, ecc).leak(ps - pt, 0.0, mu)
    control_land = Annulus(math.sqrt(4 * a1 / math.pi) if differential else d6, p["control_land_length_m"], h5, ecc)
    q_u2 = control_land.leak(pc1 - pt, 0.0, mu)

    # signal ports
    d0, o_s = p["signal_hole_diameter_m"], p["signal_overlap_m"]
    if differential:
        # grooves in the rear collar's bore (diameter d3) joined to the control chamber by d0
        d3, h3 = p["rear_collar_diameter_m"], p["rear_collar_clearance_m"]
        a0 = math.pi * d0 ** 2 / 4

        def groove(s_open):
            e = math.pi * d3 * smax0(s_open, EDGE_SMOOTHING)
            return e * a0 / math.sqrt(e * e + a0 * a0)

        def land(length):
            return Annulus(d3, smax0(length, EDGE_SMOOTHING) + SIGNAL_MIN_LAND, h3, ecc).leak(1.0, 0.0, mu)

        open_feed = p["stroke_signal_position_m"] - x  # stroke signal: supply -> control
        open_drain = x - p["return_signal_position_m"]  # return signal: control -> return
        a_feed, a_drain = groove(open_feed), groove(open_drain)
        q_in1 = orifice(a_feed, ps - pc1, p) + land(-open_feed) * (ps - pc1)
        q_out1 = orifice(a_drain, pc1 - pt, p) + land(-open_drain) * (pc1 - pt)
        q_in2 = q_out2 = q_l2 = 0.0
        source1 = ps
    else:
        s_r = x - p["return_signal_position_m"]
        s_s = p["stroke_signal_position_m"] - x
        a_rp, a_rd = hole(s_r, d0), hole(-s_r - o_s, d0)
        a_sp, a_sd = hole(s_s, d0), hole(-s_s - o_s, d0)
        q_in1, q_out1 = orifice(a_rp, pf - pc1, p), orifice(a_rd, pc1 - pt, p)
        q_in2, q_out2 = orifice(a_sp, pr - pc2, p), orifice(a_sd, pc2 - pt, p)
        q_l2 = control_land.leak(pc2 - pt, 0.0, mu)
        source1 = pf

    # pump, relief, return line
    q_pump = p["pump_flow_m3_s"]
    q_rv = q_pump / p["relief_override_Pa"] * smax0(ps - p["relief_pressure_Pa"], RELIEF_CORNER)
    if p["return_line_law"] == 1:  # laminar: the drop in proportion to the flow
        q_ret = q_pump * (pt - p["return_back_pressure_Pa"]) / p["return_line_drop_Pa"]
    else:  # turbulent: an orifice passing the pump flow at the drop
        a_ret_line = q_pump / (p["discharge_coefficient"] * math.sqrt(2 * p["return_line_drop_Pa"] / p["oil_density_kg_m3"]))
        q_ret = orifice(a_ret_line, pt - p["return_back_pressure_Pa"], p)

    # piston fits, front to rear: (annulus, forward-end pressure, rear-end pressure)
    ecc_shear = p["fit_shear_law"] == 0  # eccentric: the shear takes 1/sqrt(1 - eps^2) too
    fits = [
        (Annulus(d2, p["front_rod_fit_length_m"], p["front_rod_clearance_m"], ecc, ecc_shear), 0.0, pf),
        (Annulus(d1, p["front_collar_length_m"], p["front_collar_clearance_m"], ecc, ecc_shear), pf, pt),
        (Annulus(d3, p["rear_collar_length_m"], p["rear_collar_clearance_m"], ecc, ecc_shear), pt, pr),
        (Annulus(d4, p["rear_rod_fit_length_m"], p["rear_rod_clearance_m"], ecc, ecc_shear), pr, 0.0),
    ]
    q_fit = [a.leak(hi - lo, v, mu) for a, hi, lo in fits]
    shear = sum(a.shear(hi - lo, v, mu) for a, hi, lo in fits)
    fit_loss = sum((hi - lo) * a.leak(hi - lo, v, mu) - a.shear(hi - lo, v, mu) * v for a, hi, lo in fits)
    sgn_v = math.tanh(v / p["friction_smoothing_velocity_m_s"])
    tau1 = p["piston_clamping_coefficient"]
    if p["piston_clamping_law"] == 1:  # sliding: the wedge film takes the lock over
        locks = [a.sliding_clamp(hi - lo, v, tau1, p["clamping_wedge_coefficient"], mu) for a, hi, lo in fits]
    else:  # static: the dwelling land's lock at all times
        locks = [a.clamp(hi - lo, tau1) for a, hi, lo in fits]
    clamp = p["friction_coefficient"] * sum(locks)
    f_clamp = -clamp * sgn_v

    def contact_pressure(pres):
        return p["seal_preload_pressure_Pa"] + p["seal_pressure_coefficient"] * smax0(pres, 1e3)

    seal_c = p["friction_coefficient"] * math.pi * p["seal_width_m"] * (d2 * contact_pressure(pf) + d4 * contact_pressure(pr))
    stribeck = 1 + (p["seal_breakaway_ratio"] - 1) * math.exp(-((v / p["stribeck_velocity_m_s"]) ** 2))
    f_seal = -seal_c * stribeck * sgn_v
    f_stop_mag, stop_loss = hunt_crossley(x - p["max_stroke_m"], v, p["rear_stop_stiffness_N_m"], p["rear_stop_damping_s_m"])
    f_grav = -p["piston_mass_kg"] * G * math.sin(math.radians(p["inclination_deg"]))
    f_press = pf * a_f - pr * a_r - pt * a_m
    f_piston = f_press + shear + f_seal + f_clamp - f_stop_mag + f_grav

    # spool
    a_v = math.pi / 4 * (d6 ** 2 - d7 ** 2)
    metering = Annulus(d6, p["spool_land_length_m"], h5, ecc, ecc_shear)  # one of the two metering lands
    sgn_w = math.tanh(w / p["friction_smoothing_velocity_m_s"])
    tau2 = p["valve_clamping_coefficient"]
    v_clamp = p["friction_coefficient"] * (metering.clamp(ps - pa, tau2) + metering.clamp(ps - pb, tau2))
    f_v_fric = 2 * metering.shear(0.0, w, mu) - v_clamp * sgn_w
    # steady flow forces, 2 C_d C_v cos(theta) A dp = C_v cos(theta) rho Q^2 / (C_d A), closing each edge
    k_flow = JET_CV * math.cos(math.radians(p["spool_jet_angle_deg"])) * rho / cd
    f_flow = k_flow * (q_pa ** 2 / a_ret + q_bt ** 2 / a_ret - q_at ** 2 / a_imp - q_pb ** 2 / a_imp)
    c_cush = a_v ** 2 * 12 * mu * p["cushion_land_length_m"] / (math.pi * d6 * p["cushion_clearance_m"] ** 3)
    l_c = p["cushion_length_m"]
    toward_top = (sgn_w + 1) / 2
    chamfer = CUSHION_CHAMFER * l_c
    engage = step01(l_c - ys, chamfer) * (1 - toward_top) + step01(ys - (stroke_v - l_c), chamfer) * toward_top
    f_cush = -c_cush * engage * w
    k_s, c_s = p["spool_stop_stiffness_N_m"], p["spool_stop_damping_s_m"]
    f_lo, loss_lo = hunt_crossley(-ys, -w, k_s, c_s)
    f_hi, loss_hi = hunt_crossley(ys - stroke_v, w, k_s, c_s)
    if differential:
        # normal chamber on A6 - A7 toward impact, control chamber A1 back, the rest of A1 vented
        f_press_v = ps * a_v - pc1 * a1 + pt * (a1 - a_v)
        vol_c1, vol_c2 = a1 * (stroke_v - ys), 0.0
        dvol = {"s": a_v * w, "c1": -a1 * w, "c2": 0.0, "t": (a1 - a_v) * w}
    else:
        f_press_v = a_v * (pc1 - pc2)
        vol_c1, vol_c2 = a_v * ys, a_v * (stroke_v - ys)
        dvol = {"s": 0.0, "c1": a_v * w, "c2": -a_v * w, "t": 0.0}
    f_spool = f_press_v + f_flow + f_v_fric + f_cush + f_lo - f_hi

    # accumulators and their lines
    dl, ll = p["acc_line_diameter_m"], p["acc_line_length_m"]
    a_line = math.pi / 4 * dl ** 2
    inertance = p["oil_density_kg_m3"] * ll / a_line
    kappa, minf = p["gas_polytropic_exponent"], p["acc_min_gas_fraction"]
    air = max(p["entrained_air_fraction"], MIN_AIR) * P_ATM
    hp, lp = (Accumulator(p[f"{k}_precharge_Pa"], p[f"{k}_volume_m3"], kappa, minf, p["acc_screen_volume_m3"], p["oil_bulk_modulus_Pa"],
                          air, P_CAVITY, inertance) for k in ("hp", "lp"))
    k_turb = (p["acc_line_friction_factor"] * ll / dl + p["acc_line_minor_loss"]) * p["oil_density_kg_m3"] / (2 * a_line ** 2)
    r_lam = 128 * mu * ll / (math.pi * dl ** 4)
    qh, ql = y[QH], y[QL]
    loss_h = k_turb * qh * abs(qh) + r_lam * qh + hp.damping(y[VH]) * qh
    loss_l = k_turb * ql * abs(ql) + r_lam * ql + lp.damping(y[VL]) * ql

    # passages P2 -> front chamber, P4 -> rear chamber, by the set's flow law (passage_loss)
    # (n bores of d x l in parallel: inertance rho l / (n A))
    i_pass = rho * p["passage_length_m"] / (p["passage_count"] * math.pi / 4 * p["passage_diameter_m"] ** 2)
    if inertial:
        qa, qb = y[QA], y[QB]
        loss_a, loss_b = passage_loss(qa, p), passage_loss(qb, p)
    elif passages:  # resistive: the flow whose loss is the pressure drop
        qa, qb = passage_flow(pa - pf, p), passage_flow(pb - pr, p)
        loss_a, loss_b = pa - pf, pb - pr
    else:
        qa, qb = q_pa - q_at, q_pb - q_bt
        loss_a = loss_b = 0.0

    # node balances: (pressure, net inflow, volume)
    vol_c0 = p["pilot_dead_volume_m3"]
    feed_from_supply = q_in1 if differential else 0.0
    feed_from_front = 0.0 if differential else q_in1
    vol_v = p["valve_chamber_volume_m3"]
    nodes = [
        (ps, q_pump - q_rv - qh - q_pa - q_pb - q_u1 - feed_from_supply - dvol["s"], p["supply_volume_m3"]),
        (pf, qa - feed_from_front + q_fit[0] - q_fit[1] - a_f * v, p["front_dead_volume_m3"] + a_f * x),
        (pr, qb - q_in2 + q_fit[2] - q_fit[3] + a_r * v, p["rear_dead_volume_m3"] + a_r * (p["max_stroke_m"] - x)),
        (pc1, q_in1 - q_out1 - q_u2 - dvol["c1"], vol_c0 + vol_c1),
        (pc2, q_in2 - q_out2 - q_l2 - dvol["c2"], vol_c0 + vol_c2),
        (pt, q_at + q_bt + q_out1 + q_out2 + q_u1 + q_u2 + q_l2 + q_fit[1] - q_fit[2] - ql - q_ret + a_m * v - dvol["t"],
         p["return_volume_m3"] - a_m * x),
        (pa, q_pa - q_at - qa, vol_v),
        (pb, q_pb - q_bt - qb, vol_v),
    ]
    dydt = np.zeros(N_STATES)
    if mode == "free":
        dydt[X] = v
        dydt[V] = f_piston / p["piston_mass_kg"]
    dydt[Y] = w
    dydt[W] = f_spool / p["spool_mass_kg"]
    dlnp = np.array([net / (vol * bulk_capacity(pres, p)) for pres, net, vol in nodes])
    if differential:
        dlnp[PC2 - PS] = 0.0  # no pilot 2
    if not passages:
        dlnp[PA - PS] = dlnp[PB - PS] = 0.0  # no valve chambers
    dydt[PS:PB + 1] = dlnp * (np.array([n[0] for n in nodes]) + P_ATM)
    dydt[VH], dydt[VL] = qh, ql
    dydt[QH] = (ps - hp.pressure(y[VH]) - loss_h) / inertance
    dydt[QL] = (pt - lp.pressure(y[VL]) - loss_l) / inertance
    if inertial:
        dydt[QA] = (pa - pf - loss_a) / i_pass
        dydt[QB] = (pb - pr - loss_b) / i_pass

    powers = np.array([
        ps * q_pump,
        ps * q_rv,
        (ps - pa) * q_pa + (pa - pt) * q_at + (ps - pb) * q_pb + (pb - pt) * q_bt - f_flow * w,
        (source1 - pc1) * q_in1 + (pc1 - pt) * q_out1 + (pr - pc2) * q_in2 + (pc2 - pt) * q_out2,
        fit_loss,
        -f_seal * v,
        -f_clamp * v,
        stop_loss,
        -f_v_fric * w,
        -f_cush * w + loss_lo + loss_hi,
        (ps - pt) * q_u1 + (pc1 - pt) * q_u2 + (pc2 - pt) * q_l2,
        loss_h * qh + loss_l * ql,
        pt * q_ret,
        loss_a * qa + loss_b * qb,
        sum(pres * net for pres, net, _ in nodes),
    ])
    return dydt, powers, dlnp


def lift_force(p: dict, y) -> float:
    """Net rearward pressure and gravity force on a piston at rest (N)."""
    d1, d2, d3, d4 = (p["front_collar_diameter_m"], p["front_rod_diameter_m"], p["rear_collar_diameter_m"], p["rear_rod_diameter_m"])
    a_f = math.pi / 4 * (d1 ** 2 - d2 ** 2)
    a_r = math.pi / 4 * (d3 ** 2 - d4 ** 2)
    a_m = math.pi / 4 * (d1 ** 2 - d3 ** 2)
    grav = -p["piston_mass_kg"] * G * math.sin(math.radians(p["inclination_deg"]))
    return y[PF] * a_f - y[PR] * a_r - y[PT] * a_m + grav


# ---------------------------------------------------------------- one blow as 1-D stress waves
# Written from docs/model/blow.md ("The laws of the waves", "One blow on its own"): cells of equal travel
# time, force waves a (toward the rock) and b (back), F = a + b, v = (a - b)/Z; welded joints
# F* = (2 Z2 a1 + 2 Z1 b2)/(Z1 + Z2); the unilateral striking face with its gap; the bilinear
# rock (trapezoidal while it loads, the end-of-step force while it unloads), its implicit
# equation solved here by bisection (the core solves it piece by piece in closed form).


def _cells(length, dx):
    return max(1, int(math.floor(length / dx + 0.5)))


def wave_bars(p: dict, classical: bool = False):
    """(cells, area) of every bar from the piston's rear face to the bit, and the piston's bar count."""
    rho, dx = p["steel_density_kg_m3"], p["wave_cell_length_m"]
    area = lambda d: math.pi / 4.0 * d * d  # noqa: E731
    shank = (_cells(p["shank_length_m"], dx), area(p["shank_diameter_m"]))
    if classical:
        n = _cells(p["piston_mass_kg"] / (rho * area(p["front_rod_diameter_m"])), dx)
        return [(n, p["piston_mass_kg"] / (rho * n * dx)), shank], 1
    front = [(_cells(p["rear_collar_length_m"], dx), area(p["rear_collar_diameter_m"])),
             (_cells(p["front_collar_length_m"], dx), area(p["front_collar_diameter_m"])),
             (_cells(p["piston_front_rod_length_m"], dx), area(p["front_rod_diameter_m"]))]
    rest = p["piston_mass_kg"] - sum(rho * a * n * dx for n, a in front)
    n4 = _cells(rest / (rho * area(p["rear_rod_diameter_m"])), dx)
    bars = [(n4, rest / (rho * n4 * dx))] + front + [shank]
    if p["rod_length_m"] > 0:
        if p["coupling_length_m"] > 0:
            bars.append((_cells(p["coupling_length_m"], dx), area(p["coupling_diameter_m"])))
        bars.append((_cells(p["rod_length_m"], dx), area(p["rod_diameter_m"])))
    return bars, 4


def _rock_force(u, u_max, k, gamma):
    if u >= u_max:
        return k * u
    return max(0.0, k * u_max - gamma * k * (u_max - u))


def blow(p: dict, v_i: float, classical: bool = False, max_window: float = 10e-3) -> dict:
    """One blow at v_i (m/s): the metrics of `rockdrill._core.blow` (SI) and the gauge trace."""
    rho, e_mod, dx = p["steel_density_kg_m3"], p["steel_youngs_modulus_Pa"], p["wave_cell_length_m"]
    c = math.sqrt(e_mod / rho)
    dt = dx / c
    bars, n_piston_bars = wave_bars(p, classical)
    area = np.concatenate([np.full(n, a) for n, a in bars])
    z = rho * c * area
    n = len(z)
    npc = sum(b[0] for b in bars[:n_piston_bars])
    shank = slice(npc, npc + bars[n_piston_bars][0])
    k, gamma = p["rock_stiffness_N_m"], p["rock_unloading_factor"]
    m_bit = 0.0 if classical else p["bit_mass_kg"]
    feed = 0.0 if classical else p["feed_force_N"]
    m_p = float(np.sum(area[:npc]) * rho * dx)
    m_s = float(np.sum(area[npc:]) * rho * dx)
    gauge = min(npc + int(math.floor(p["gauge_position_m"] / dx)), n - 1)

    a = np.zeros(n)
    b = np.zeros(n)
    a[:npc] = z[:npc] * v_i / 2.0
    b[:npc] = -z[:npc] * v_i / 2.0
    a[npc:] = b[npc:] = feed / 2.0
    gap, closed, f_contact = 0.0, True, 0.0
    u = u_max = feed / k
    u_start = u_max
    r, v_bit, work = feed, 0.0, 0.0
    t = 0.0
    peak_rock, peak_contact = r, 0.0
    peak_stress = max(0.0, float(np.max((a[shank] + b[shank]) / area[shank])))
    contact_time, secondary, opened_at, was_closed = 0.0, 0, None, True
    round_trip = 2.0 * (n - npc) * dx / c
    tol = 1e-9 * v_i
    times, fwd, bwd = [], [], []
    while True:
        times.append(t)
        fwd.append(a[gauge])
        bwd.append(b[gauge])
        na, nb = np.empty(n), np.empty(n)
        z1, z2, a1, b2 = z[:-1], z[1:], a[:-1], b[1:]
        f_star = (2 * z2 * a1 + 2 * z1 * b2) / (z1 + z2)
        na[1:] = f_star - b2
        nb[:-1] = f_star - a1
        na[0] = -b[0]
        # the striking face
        i = npc - 1
        zl, zr, al, br = z[i], z[i + 1], a[i], b[i + 1]
        f_c = (2 * zr * al + 2 * zl * br - zl * feed) / (zl + zr) if gap <= 0 else -1.0
        if gap <= 0 and f_c > 0:
            closed, f_contact, gap = True, f_c, 0.0
            nb[i] = f_c - al
            na[i + 1] = f_c + feed - br
        else:
            closed, f_contact = False, 0.0
            gap += ((feed - 2 * br) / zr - 2 * al / zl) * dt
            nb[i] = -al
            na[i + 1] = feed - br
        # the bit on the rock: c1 (u' - u) + Fr = rhs; Fr = (R + K u')/2 while loading beyond
        # u_max, Fr = R(u') (the force at the step's end) while unloading; bisection
        aN, zN = a[-1], z[-1]
        c1 = 2 * m_bit / dt**2 + zN / dt
        rhs = 2 * aN + 2 * m_bit * v_bit / dt
        loading = c1 * (u_max - u) + k * u_max <= rhs
        if loading:
            f_rock = lambda x: (r + k * x) / 2  # noqa: E731
            lo, hi = u_max, u_max + (rhs - c1 * (u_max - u)) / c1 + 1e-30
        else:
            f_rock = lambda x: _rock_force(x, u_max, k, gamma)  # noqa: E731
            lo, hi = u + (rhs - k * u_max) / c1 - 1e-30, u_max  # the rock pushes back at most K u_max
        g = lambda x: c1 * (x - u) + f_rock(x) - rhs  # noqa: E731
        for _ in range(400):
            mid = 0.5 * (lo + hi)
            if mid in (lo, hi):
                break
            if g(mid) > 0:
                hi = mid
            else:
                lo = mid
        u_new = lo if abs(g(lo)) <= abs(g(hi)) else hi
        fr = f_rock(u_new)
        r_new = k * u_new if loading else fr
        v_mean = (u_new - u) / dt
        work += fr * (u_new - u)
        v_bit = 2 * v_mean - v_bit if m_bit > 0 else v_mean
        u, u_max, r = u_new, max(u_max, u_new), r_new
        nb[-1] = 2 * aN - zN * v_mean - aN
        a, b = na, nb
        t += dt
        if closed and f_contact > 0:
            contact_time += dt
        if closed and not was_closed:
            secondary += 1
            opened_at = None
        if not closed and was_closed:
            opened_at = t
        was_closed = closed
        peak_rock = max(peak_rock, r)
        peak_contact = max(peak_contact, f_contact)
        peak_stress = max(peak_stress, float(np.max((a[shank] + b[shank]) / area[shank])))
        v_p = float(np.sum(a[:npc] - b[:npc])) * dt / m_p
        if opened_at is not None:
            v_s = (float(np.sum(a[npc:] - b[npc:])) * dt + m_bit * v_bit) / (m_s + m_bit)
            if t - opened_at >= round_trip and v_p <= tol and v_p <= v_s + tol:
                separated = True
                break
        if t >= max_window:
            separated = False
            break
    times.append(t)
    fwd.append(a[gauge])
    bwd.append(b[gauge])
    energy = 0.5 * m_p * v_i**2
    v_b = -v_p
    permanent = lambda um: um * (1 - 1 / gamma)  # noqa: E731
    return {
        "impact_energy_J": energy, "rebound_velocity_m_s": v_b, "energy_to_rock_J": work,
        "transfer_efficiency": work / energy, "transfer_efficiency_with_rebound": (work + 0.5 * m_p * max(v_b, 0.0) ** 2) / energy,
        "penetration_m": permanent(u_max) - permanent(u_start), "peak_rock_force_N": peak_rock,
        "peak_contact_force_N": peak_contact, "contact_time_s": contact_time, "peak_shank_stress_Pa": peak_stress,
        "secondary_impacts": secondary, "duration_s": t, "separated": separated,
        "gauge_time": np.array(times), "gauge_forward": np.array(fwd), "gauge_backward": np.array(bwd),
    }

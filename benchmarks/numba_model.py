"""The equations of rockdrill.verification.numpy_model (the independent NumPy reference the tests
compare the core with), compiled with numba: the right-hand side a careful Python user would
write for scipy or CVODE, with a compiled finite-difference Jacobian. A transcription, line for
line (the parameters as a namedtuple, the fits and nodes unrolled, the helper classes as
functions); `check()` compares it with the NumPy model at random states, in every combination
of the readings it implements (READINGS).

Used by engine.py (numba-LSODA, numba-CVODE); needs the `bench` extra (numba).
"""

from __future__ import annotations

import math
from collections import namedtuple

import numpy as np
from numba import njit

from rockdrill.verification import numpy_model as nm

P_ATM, G, P_CAVITY, MIN_AIR = nm.P_ATM, nm.G, nm.P_CAVITY, nm.MIN_AIR
EDGE_SMOOTHING, RELIEF_CORNER, CONTACT_RAMP_PRESSURE = nm.EDGE_SMOOTHING, nm.RELIEF_CORNER, nm.CONTACT_RAMP_PRESSURE
CUSHION_CHAMFER, JET_CV, SIGNAL_MIN_LAND = nm.CUSHION_CHAMFER, nm.JET_CV, nm.SIGNAL_MIN_LAND
X, V, Y, W, PS, PF, PR, PC1, PC2, PT, PA, PB, VH, QH, VL, QL, QA, QB = range(18)
# the named choices transcribed (the NumPy model's readings; the hybrid runner's blow is the
# restitution contact)
READINGS = {"valve_topology": {"differential", "double_pilot"}, "passage_model": {"inertial", "none", "resistive"},
            "passage_flow_law": {"constant", "churchill", "laminar"}, "piston_clamping_law": {"static", "sliding"},
            "fit_shear_law": {"eccentric", "concentric"}, "return_line_law": {"turbulent", "laminar"},
            "contact_model": {"restitution"}}
N_STATES = 18


def params(p) -> tuple:
    """A parameter set (name -> SI value) as the namedtuple the compiled functions take."""
    names = list(p)
    return namedtuple("Params", names)(*[float(p[n]) for n in names])


@njit(cache=True)
def smax0(x, eps):
    return 0.5 * (x + math.sqrt(x * x + eps * eps))


@njit(cache=True)
def smin(a, b, eps):
    return 0.5 * (a + b - math.sqrt((a - b) ** 2 + eps * eps))


@njit(cache=True)
def step01(x, width):
    if x <= 0:
        return 0.0
    if x >= width:
        return 1.0
    s = x / width
    return s * s * (3.0 - 2.0 * s)


@njit(cache=True)
def orifice(area, dp, p):
    nu = p.oil_viscosity_Pa_s / p.oil_density_kg_m3
    cd, rho = p.discharge_coefficient, p.oil_density_kg_m3
    p_cr = 0.5 * rho * (p.orifice_critical_reynolds * nu / cd) ** 2 * math.pi / (4.0 * (area + 1e-18))
    p_tr = p_cr + p.orifice_min_transition_pressure_Pa
    return cd * area * math.sqrt(2.0 / rho) * dp / (dp * dp + p_tr * p_tr) ** 0.25


@njit(cache=True)
def slot(area, dp, width, p):
    nu = p.oil_viscosity_Pa_s / p.oil_density_kg_m3
    cd, rho = p.discharge_coefficient, p.oil_density_kg_m3
    d_h = 2 * (area + 1e-18) / width
    p_tr = 0.5 * rho * (p.orifice_critical_reynolds * nu / (cd * d_h)) ** 2 + p.orifice_min_transition_pressure_Pa
    return cd * area * math.sqrt(2.0 / rho) * dp / (dp * dp + p_tr * p_tr) ** 0.25


@njit(cache=True)
def hole(s, d):
    r = d / 2
    if s <= 0:
        return 0.0
    if s >= d:
        return math.pi * r * r
    return r * r * math.acos((r - s) / r) - (r - s) * math.sqrt(2 * r * s - s * s)


# the Annulus of the NumPy model: diameter d, length l, clearance h, eccentricity e
@njit(cache=True)
def leak(d, l, h, e, dp, u, mu):  # noqa: E741
    g = math.pi * d * h ** 3 * (1 + 1.5 * e ** 2) / (12 * mu * l)
    return g * dp + math.pi * d * h / 2 * u


@njit(cache=True)
def shear(d, l, h, e_shear, dp, u, mu):  # noqa: E741
    """e_shear: the eccentricity the shear sees (zero for the concentric reading)."""
    c = mu * math.pi * d * l / (h * math.sqrt(1 - e_shear ** 2))
    return math.pi * d * h / 2 * dp - c * u


@njit(cache=True)
def clamp(d, l, dp, tau):  # noqa: E741
    return tau * l * d * math.sqrt(dp * dp + 1e8)


@njit(cache=True)
def sliding_clamp(d, l, h, dp, u, tau, k_wedge, mu):  # noqa: E741
    """The lock over 1 + (wedge film load / lock)^2, the film's load K mu |u| l^2 d / h^2."""
    lock = clamp(d, l, dp, tau)
    wedge = k_wedge * mu * abs(u) * l ** 2 * d / h ** 2
    return lock / (1 + (wedge / lock) ** 2)


@njit(cache=True)
def churchill_darcy(re, rel_rough):
    """Churchill (1977): the Darcy friction factor, laminar to turbulent, and its derivative in Re
    (for the resistive passage's Newton iteration)."""
    w = (7 / re) ** 0.9 + 0.27 * rel_rough
    c = -2.457 * math.log(w)
    a, b, lam = c ** 16, (37530 / re) ** 16, (8 / re) ** 12
    s = lam + (a + b) ** -1.5
    f = 8 * s ** (1 / 12)
    da = 16 * c ** 15 * (-2.457 / w) * (-0.9 * (7 / re) ** 0.9 / re)
    ds = -12 * lam / re - 1.5 * (a + b) ** -2.5 * (da - 16 * b / re)
    return f, f / (12 * s) * ds


@njit(cache=True)
def passage_laminar_resistance(p):
    """Hagen-Poiseuille resistance of the n bores in parallel: every flow law loses at least it."""
    return 128 * p.oil_viscosity_Pa_s * p.passage_length_m / (math.pi * p.passage_diameter_m ** 4 * p.passage_count)


@njit(cache=True)
def passage_loss(q, p):
    """(pressure lost in the valve-to-chamber passages at total flow q by the set's flow law,
    its derivative in q)."""
    rho, mu = p.oil_density_kg_m3, p.oil_viscosity_Pa_s
    d, length, n = p.passage_diameter_m, p.passage_length_m, p.passage_count
    q1 = q / n  # each of the n bores
    a1 = math.pi / 4 * d ** 2
    u = q1 / a1
    hagen_poiseuille = 128 * mu * length * q1 / (math.pi * d ** 4)
    r_lam = passage_laminar_resistance(p)
    law = p.passage_flow_law
    if law == 2:  # laminar: the slender-hole law alone
        return hagen_poiseuille, r_lam
    zeta = p.passage_minor_loss
    minor = zeta * rho / 2 * u * abs(u)
    if law == 1:  # churchill
        re = abs(u) * d * rho / mu
        if re == 0:
            return 0.0, r_lam
        f, df = churchill_darcy(re, p.passage_roughness_m / d)
        # d/du of f(Re) u|u| is |u| (Re f' + 2 f)
        slope = (length / d * rho / 2 * abs(u) * (re * df + 2 * f) + zeta * rho * abs(u)) / (n * a1)
        return f * length / d * rho / 2 * u * abs(u) + minor, slope
    lam_f = p.passage_friction_factor
    slope = (lam_f * length / d + zeta) * rho * abs(u) / (n * a1) + r_lam
    return lam_f * length / d * rho / 2 * u * abs(u) + minor + hagen_poiseuille, slope


@njit(cache=True)
def passage_flow(dp, p):
    """The flow whose passage loss is dp (a resistive passage). The loss is odd and increasing in
    the flow: Newton's iteration on the magnitude from the laminar bound |dp| / r, kept inside
    the bracket [0, |dp| / r] each iterate narrows (bisecting where Newton would leave it), as
    the core's Line::flow and the C peer do."""
    if dp == 0:
        return 0.0
    target = abs(dp)
    lo, hi = 0.0, target / passage_laminar_resistance(p)
    q = hi
    for _ in range(100):
        loss, slope = passage_loss(q, p)
        residual = loss - target
        if residual == 0:
            break
        if residual > 0:
            hi = q
        else:
            lo = q
        nxt = q - residual / slope
        if not (lo < nxt < hi):
            nxt = 0.5 * (lo + hi)
        step = abs(nxt - q)
        q = nxt
        if step <= 1e-15 * q:
            break
    return math.copysign(q, dp)


@njit(cache=True)
def hunt_crossley(depth, rate, k, c):
    if depth <= 0:
        return 0.0, 0.0
    force = k * depth * max(0.0, 1 + c * rate)
    return force, force * rate - k * depth * rate


# the Accumulator of the NumPy model (rockdrill.verification.accumulator), its pocket solved by
# Newton's method in ln q inside an expanding bracket (scipy's brentq does not compile)
@njit(cache=True)
def pocket_taken_in(u, volume, q_ref, beta, air):
    q = math.exp(u)
    log_ratio = u - math.log(q + P_CAVITY) - (math.log(q_ref) - math.log(q_ref + P_CAVITY))
    return volume * ((q - q_ref) / beta + air / P_CAVITY * log_ratio)


@njit(cache=True)
def pocket_pressure(inflow, volume, q_ref, beta, air):
    u0 = math.log(q_ref)
    lo, hi, step = u0 - 1.0, u0 + 1.0, 1.0
    while pocket_taken_in(hi, volume, q_ref, beta, air) < inflow:
        step *= 2
        hi = u0 + step
    step = 1.0
    while pocket_taken_in(lo, volume, q_ref, beta, air) > inflow:
        step *= 2
        lo = u0 - step
    u = 0.5 * (lo + hi)
    for _ in range(300):
        miss = pocket_taken_in(u, volume, q_ref, beta, air) - inflow
        if miss > 0:
            hi = u
        else:
            lo = u
        q = math.exp(u)
        rate = volume * (q / beta + air / (q + P_CAVITY))  # d(taken in)/du
        nxt = u - miss / rate
        if not (lo < nxt < hi):
            nxt = 0.5 * (lo + hi)
        if abs(nxt - u) <= 1e-15 * (1 + abs(u)):
            u = nxt
            break
        u = nxt
    return math.exp(u) - P_ATM


@njit(cache=True)
def contact(direction, start, g, pocket_volume, beta, air, inertance):
    """(ramp, stiffness, q_end, damping) of the screen (direction -1) or the stop (+1)."""
    ramp_pressure = min(CONTACT_RAMP_PRESSURE, 0.5 * (start + P_ATM))
    q_end = start + P_ATM + direction * ramp_pressure
    k = 1 / ((1 / beta + air / (q_end * (q_end + P_CAVITY))) * pocket_volume)
    return 2 * ramp_pressure / (k + g), k, q_end, 2 * math.sqrt(k * inertance)


@njit(cache=True)
def contact_pressure(e, direction, start, g, pocket_volume, beta, air, inertance):
    ramp, k, q_end, _ = contact(direction, start, g, pocket_volume, beta, air, inertance)
    if e <= ramp:
        return start + direction * (g * e + (k - g) * e * e / (2 * ramp))
    return pocket_pressure(direction * (e - ramp), pocket_volume, q_end, beta, air)


@njit(cache=True)
def acc_pressure_damping(oil, p0, v0, kappa, min_frac, screen_volume, beta, air, inertance):
    """(oil-side pressure, contact damping) of an accumulator."""
    vmax = v0 * (1 - min_frac)
    gas_min = v0 - vmax
    p_full = p0 * (v0 / gas_min) ** kappa
    g_seat, g_full = kappa * p0 / v0, kappa * p_full / gas_min
    seat_ramp, _, _, seat_damping = contact(-1.0, p0, g_seat, screen_volume, beta, air, inertance)
    full_ramp, _, _, full_damping = contact(1.0, p_full, g_full, vmax + screen_volume, beta, air, inertance)
    if oil < 0:
        pressure = contact_pressure(-oil, -1.0, p0, g_seat, screen_volume, beta, air, inertance)
    elif oil > vmax:
        pressure = contact_pressure(oil - vmax, 1.0, p_full, g_full, vmax + screen_volume, beta, air, inertance)
    else:
        pressure = p0 * (v0 / (v0 - oil)) ** kappa
    return pressure, step01(-oil, seat_ramp) * seat_damping + step01(oil - vmax, full_ramp) * full_damping


@njit(cache=True)
def bulk_capacity(p_gauge, p):
    p_abs = p_gauge + P_ATM
    air = max(p.entrained_air_fraction, MIN_AIR) * P_ATM
    return air / (p_abs + P_CAVITY) + p_abs / p.oil_bulk_modulus_Pa


@njit(cache=True)
def edge(s, d6, a_max):
    return smin(math.pi * d6 * smax0(s, EDGE_SMOOTHING), a_max, a_max * 1e-3)


@njit(cache=True)
def groove(s_open, d3, a0):
    e = math.pi * d3 * smax0(s_open, EDGE_SMOOTHING)
    return e * a0 / math.sqrt(e * e + a0 * a0)


@njit(cache=True)
def return_line(pt, p):
    """The return line's flow to the tank: laminar, the drop in proportion to the flow;
    turbulent, an orifice passing the pump flow at the drop."""
    q_pump = p.pump_flow_m3_s
    if p.return_line_law == 1:
        return q_pump * (pt - p.return_back_pressure_Pa) / p.return_line_drop_Pa
    a_ret_line = q_pump / (p.discharge_coefficient * math.sqrt(2 * p.return_line_drop_Pa / p.oil_density_kg_m3))
    return orifice(a_ret_line, pt - p.return_back_pressure_Pa, p)


@njit(cache=True)
def rates(p, y, free):
    """dy/dt (SI) and d ln(p_abs)/dt of the eight pressure nodes at SI state `y`
    (`free`: the piston moves; else it rests)."""
    mu = p.oil_viscosity_Pa_s
    ecc = p.eccentricity
    rho, cd = p.oil_density_kg_m3, p.discharge_coefficient
    differential = p.valve_topology == 0.0
    x = y[X]
    v = y[V] if free else 0.0
    ys, w = y[Y], y[W]
    ps, pf, pr, pc1, pc2, pt, pa, pb = y[PS], y[PF], y[PR], y[PC1], y[PC2], y[PT], y[PA], y[PB]
    passages = p.passage_model != 1.0  # inertial (0) or resistive (2)
    inertial = p.passage_model == 0.0
    if not passages:  # the valve's edges open straight into the piston chambers
        pa, pb = pf, pr

    d1, d2, d3, d4 = p.front_collar_diameter_m, p.front_rod_diameter_m, p.rear_collar_diameter_m, p.rear_rod_diameter_m
    a_f = math.pi / 4 * (d1 ** 2 - d2 ** 2)
    a_r = math.pi / 4 * (d3 ** 2 - d4 ** 2)
    a_m = math.pi / 4 * (d1 ** 2 - d3 ** 2)

    d6, d7 = p.spool_large_diameter_m, p.spool_small_diameter_m
    stroke_v, lap = p.spool_stroke_m, p.spool_overlap_m
    a_max = math.pi / 4 * p.valve_port_diameter_m ** 2
    half = (stroke_v - lap) / 2
    a_ret = edge(half - ys, d6, a_max)
    a_imp = edge(ys - (stroke_v - half), d6, a_max)
    width = math.pi * d6
    q_pa, q_at = slot(a_ret, ps - pa, width, p), slot(a_imp, pa - pt, width, p)
    q_pb, q_bt = slot(a_imp, ps - pb, width, p), slot(a_ret, pb - pt, width, p)

    h5 = p.spool_clearance_m
    a1 = p.control_area_m2
    q_u1 = leak(d6, p.spool_land_length_m, h5, ecc, ps - pt, 0.0, mu)
    d_control = math.sqrt(4 * a1 / math.pi) if differential else d6
    q_u2 = leak(d_control, p.control_land_length_m, h5, ecc, pc1 - pt, 0.0, mu)

    d0, o_s = p.signal_hole_diameter_m, p.signal_overlap_m
    if differential:
        h3 = p.rear_collar_clearance_m
        a0 = math.pi * d0 ** 2 / 4
        open_feed = p.stroke_signal_position_m - x
        open_drain = x - p.return_signal_position_m
        a_feed, a_drain = groove(open_feed, d3, a0), groove(open_drain, d3, a0)
        land_feed = leak(d3, smax0(-open_feed, EDGE_SMOOTHING) + SIGNAL_MIN_LAND, h3, ecc, 1.0, 0.0, mu)
        land_drain = leak(d3, smax0(-open_drain, EDGE_SMOOTHING) + SIGNAL_MIN_LAND, h3, ecc, 1.0, 0.0, mu)
        q_in1 = orifice(a_feed, ps - pc1, p) + land_feed * (ps - pc1)
        q_out1 = orifice(a_drain, pc1 - pt, p) + land_drain * (pc1 - pt)
        q_in2 = q_out2 = q_l2 = 0.0
        source1 = ps
    else:
        s_r = x - p.return_signal_position_m
        s_s = p.stroke_signal_position_m - x
        a_rp, a_rd = hole(s_r, d0), hole(-s_r - o_s, d0)
        a_sp, a_sd = hole(s_s, d0), hole(-s_s - o_s, d0)
        q_in1, q_out1 = orifice(a_rp, pf - pc1, p), orifice(a_rd, pc1 - pt, p)
        q_in2, q_out2 = orifice(a_sp, pr - pc2, p), orifice(a_sd, pc2 - pt, p)
        q_l2 = leak(d_control, p.control_land_length_m, h5, ecc, pc2 - pt, 0.0, mu)
        source1 = pf

    q_pump = p.pump_flow_m3_s
    q_rv = q_pump / p.relief_override_Pa * smax0(ps - p.relief_pressure_Pa, RELIEF_CORNER)
    q_ret = return_line(pt, p)

    # piston fits, front to rear (the NumPy model's list, unrolled)
    fd = (d2, d1, d3, d4)
    fl = (p.front_rod_fit_length_m, p.front_collar_length_m, p.rear_collar_length_m, p.rear_rod_fit_length_m)
    fh = (p.front_rod_clearance_m, p.front_collar_clearance_m, p.rear_collar_clearance_m, p.rear_rod_clearance_m)
    fdp = (0.0 - pf, pf - pt, pt - pr, pr - 0.0)
    ecc_shear = ecc if p.fit_shear_law == 0 else 0.0  # eccentric: the shear takes 1/sqrt(1 - eps^2) too
    tau1 = p.piston_clamping_coefficient
    q_fit = np.empty(4)
    shear_sum = 0.0
    clamp_sum = 0.0
    for k in range(4):
        q_fit[k] = leak(fd[k], fl[k], fh[k], ecc, fdp[k], v, mu)
        shear_sum += shear(fd[k], fl[k], fh[k], ecc_shear, fdp[k], v, mu)
        if p.piston_clamping_law == 1:  # sliding: the wedge film takes the lock over
            clamp_sum += sliding_clamp(fd[k], fl[k], fh[k], fdp[k], v, tau1, p.clamping_wedge_coefficient, mu)
        else:  # static: the dwelling land's lock at all times
            clamp_sum += clamp(fd[k], fl[k], fdp[k], tau1)
    sgn_v = math.tanh(v / p.friction_smoothing_velocity_m_s)
    f_clamp = -p.friction_coefficient * clamp_sum * sgn_v
    cp_f = p.seal_preload_pressure_Pa + p.seal_pressure_coefficient * smax0(pf, 1e3)
    cp_r = p.seal_preload_pressure_Pa + p.seal_pressure_coefficient * smax0(pr, 1e3)
    seal_c = p.friction_coefficient * math.pi * p.seal_width_m * (d2 * cp_f + d4 * cp_r)
    stribeck = 1 + (p.seal_breakaway_ratio - 1) * math.exp(-((v / p.stribeck_velocity_m_s) ** 2))
    f_seal = -seal_c * stribeck * sgn_v
    f_stop_mag, _ = hunt_crossley(x - p.max_stroke_m, v, p.rear_stop_stiffness_N_m, p.rear_stop_damping_s_m)
    f_grav = -p.piston_mass_kg * G * math.sin(math.radians(p.inclination_deg))
    f_press = pf * a_f - pr * a_r - pt * a_m
    f_piston = f_press + shear_sum + f_seal + f_clamp - f_stop_mag + f_grav

    a_v = math.pi / 4 * (d6 ** 2 - d7 ** 2)
    l6 = p.spool_land_length_m
    sgn_w = math.tanh(w / p.friction_smoothing_velocity_m_s)
    tau2 = p.valve_clamping_coefficient
    v_clamp = p.friction_coefficient * (clamp(d6, l6, ps - pa, tau2) + clamp(d6, l6, ps - pb, tau2))
    f_v_fric = 2 * shear(d6, l6, h5, ecc_shear, 0.0, w, mu) - v_clamp * sgn_w
    k_flow = JET_CV * math.cos(math.radians(p.spool_jet_angle_deg)) * rho / cd
    f_flow = k_flow * (q_pa ** 2 / a_ret + q_bt ** 2 / a_ret - q_at ** 2 / a_imp - q_pb ** 2 / a_imp)
    c_cush = a_v ** 2 * 12 * mu * p.cushion_land_length_m / (math.pi * d6 * p.cushion_clearance_m ** 3)
    l_c = p.cushion_length_m
    toward_top = (sgn_w + 1) / 2
    chamfer = CUSHION_CHAMFER * l_c
    engage = step01(l_c - ys, chamfer) * (1 - toward_top) + step01(ys - (stroke_v - l_c), chamfer) * toward_top
    f_cush = -c_cush * engage * w
    k_s, c_s = p.spool_stop_stiffness_N_m, p.spool_stop_damping_s_m
    f_lo, _ = hunt_crossley(-ys, -w, k_s, c_s)
    f_hi, _ = hunt_crossley(ys - stroke_v, w, k_s, c_s)
    if differential:
        f_press_v = ps * a_v - pc1 * a1 + pt * (a1 - a_v)
        vol_c1, vol_c2 = a1 * (stroke_v - ys), 0.0
        dvol_s, dvol_c1, dvol_c2, dvol_t = a_v * w, -a1 * w, 0.0, (a1 - a_v) * w
    else:
        f_press_v = a_v * (pc1 - pc2)
        vol_c1, vol_c2 = a_v * ys, a_v * (stroke_v - ys)
        dvol_s, dvol_c1, dvol_c2, dvol_t = 0.0, a_v * w, -a_v * w, 0.0
    f_spool = f_press_v + f_flow + f_v_fric + f_cush + f_lo - f_hi

    dl, ll = p.acc_line_diameter_m, p.acc_line_length_m
    a_line = math.pi / 4 * dl ** 2
    inertance = p.oil_density_kg_m3 * ll / a_line
    kappa, minf = p.gas_polytropic_exponent, p.acc_min_gas_fraction
    air = max(p.entrained_air_fraction, MIN_AIR) * P_ATM
    p_hp, damping_h = acc_pressure_damping(y[VH], p.hp_precharge_Pa, p.hp_volume_m3, kappa, minf, p.acc_screen_volume_m3,
                                           p.oil_bulk_modulus_Pa, air, inertance)
    p_lp, damping_l = acc_pressure_damping(y[VL], p.lp_precharge_Pa, p.lp_volume_m3, kappa, minf, p.acc_screen_volume_m3,
                                           p.oil_bulk_modulus_Pa, air, inertance)
    k_turb = (p.acc_line_friction_factor * ll / dl + p.acc_line_minor_loss) * p.oil_density_kg_m3 / (2 * a_line ** 2)
    r_lam = 128 * mu * ll / (math.pi * dl ** 4)
    qh, ql = y[QH], y[QL]
    loss_h = k_turb * qh * abs(qh) + r_lam * qh + damping_h * qh
    loss_l = k_turb * ql * abs(ql) + r_lam * ql + damping_l * ql

    # passages P2 -> front chamber, P4 -> rear chamber, by the set's flow law (n bores of d x l in
    # parallel: inertance rho l / (n A))
    i_pass = rho * p.passage_length_m / (p.passage_count * math.pi / 4 * p.passage_diameter_m ** 2)
    loss_a = loss_b = 0.0
    if inertial:
        qa, qb = y[QA], y[QB]
        loss_a = passage_loss(qa, p)[0]
        loss_b = passage_loss(qb, p)[0]
    elif passages:  # resistive: the flow whose loss is the pressure drop
        qa, qb = passage_flow(pa - pf, p), passage_flow(pb - pr, p)
    else:
        qa, qb = q_pa - q_at, q_pb - q_bt
        loss_a = loss_b = 0.0

    vol_c0 = p.pilot_dead_volume_m3
    feed_from_supply = q_in1 if differential else 0.0
    feed_from_front = 0.0 if differential else q_in1
    vol_v = p.valve_chamber_volume_m3
    pres = np.array([ps, pf, pr, pc1, pc2, pt, pa, pb])
    net = np.array([
        q_pump - q_rv - qh - q_pa - q_pb - q_u1 - feed_from_supply - dvol_s,
        qa - feed_from_front + q_fit[0] - q_fit[1] - a_f * v,
        qb - q_in2 + q_fit[2] - q_fit[3] + a_r * v,
        q_in1 - q_out1 - q_u2 - dvol_c1,
        q_in2 - q_out2 - q_l2 - dvol_c2,
        q_at + q_bt + q_out1 + q_out2 + q_u1 + q_u2 + q_l2 + q_fit[1] - q_fit[2] - ql - q_ret + a_m * v - dvol_t,
        q_pa - q_at - qa,
        q_pb - q_bt - qb,
    ])
    vol = np.array([
        p.supply_volume_m3, p.front_dead_volume_m3 + a_f * x, p.rear_dead_volume_m3 + a_r * (p.max_stroke_m - x),
        vol_c0 + vol_c1, vol_c0 + vol_c2, p.return_volume_m3 - a_m * x, vol_v, vol_v,
    ])
    dydt = np.zeros(N_STATES)
    if free:
        dydt[X] = v
        dydt[V] = f_piston / p.piston_mass_kg
    dydt[Y] = w
    dydt[W] = f_spool / p.spool_mass_kg
    dlnp = np.empty(8)
    for k in range(8):
        dlnp[k] = net[k] / (vol[k] * bulk_capacity(pres[k], p))
    if differential:
        dlnp[PC2 - PS] = 0.0
    if not passages:
        dlnp[PA - PS] = 0.0
        dlnp[PB - PS] = 0.0
    for k in range(8):
        dydt[PS + k] = dlnp[k] * (pres[k] + P_ATM)
    dydt[VH], dydt[VL] = qh, ql
    dydt[QH] = (ps - p_hp - loss_h) / inertance
    dydt[QL] = (pt - p_lp - loss_l) / inertance
    if inertial:
        dydt[QA] = (pa - pf - loss_a) / i_pass
        dydt[QB] = (pb - pr - loss_b) / i_pass
    return dydt, dlnp


# solver coordinates as in the core and scipy_engine: mm, m/s, mL, L/s, ln(p_abs / 1 MPa)
P_REF = 1e6
SCALES = np.zeros(N_STATES)
SCALES[X] = SCALES[Y] = 1e-3
SCALES[V] = SCALES[W] = 1.0
SCALES[VH] = SCALES[VL] = 1e-6
SCALES[QH] = SCALES[QL] = SCALES[QA] = SCALES[QB] = 1e-3


@njit(cache=True)
def to_si(s):
    y = s * SCALES
    for k in range(PS, PB + 1):
        y[k] = math.exp(s[k]) * P_REF - P_ATM
    return y


@njit(cache=True)
def rhs(s, p, free):
    """d(solver state)/dt: the right-hand side in the solver's coordinates."""
    dy, dlnp = rates(p, to_si(s), free)
    out = np.empty(N_STATES)
    for k in range(N_STATES):
        out[k] = dy[k] / SCALES[k] if SCALES[k] > 0 else 0.0
    for k in range(8):
        out[PS + k] = dlnp[k]
    return out


@njit(cache=True)
def jacobian(s, p, free):
    """Forward differences of `rhs`, column by column (what LSODA's and CVODE's own
    difference quotients do, here compiled)."""
    f0 = rhs(s, p, free)
    J = np.empty((N_STATES, N_STATES))
    eps = math.sqrt(2.220446049250313e-16)
    for j in range(N_STATES):
        h = eps * max(abs(s[j]), 1.0)
        sj = s.copy()
        sj[j] += h
        J[:, j] = (rhs(sj, p, free) - f0) / h
    return J


_compiled: dict = {}


def compiled(p):
    """(rhs(s, free), jacobian(s, free)) for the parameter set `p`, its values compiled in as
    constants: numba then checks the types of two arguments per call, not of a hundred fields
    (which cost 70 us a call, ten times the right-hand side itself)."""
    pt = params(dict(p))
    if pt not in _compiled:
        @njit
        def rhs_p(s, free):
            return rhs(s, pt, free)

        @njit
        def jac_p(s, free):
            return jacobian(s, pt, free)

        _compiled[pt] = (rhs_p, jac_p)
    return _compiled[pt]


def check(values, samples: int = 8, seed: int = 0) -> dict:
    """`rates` against the NumPy model at random states near the initial one (both modes), in
    every combination of the readings it implements: the transcription's test
    (scipy_engine.check_transcription)."""
    import scipy_engine

    def rates_for(drill):
        pt = params(dict(drill))
        return lambda y, free: rates(pt, y, free)

    return scipy_engine.check_transcription(values, READINGS, rates_for, samples, seed)

/* The equations of rockdrill.verification.numpy_model in C, line for line as
   benchmarks/numba_model.py has them: each component law one small function, the balances in
   peer_rates. c_cvode.check() compares it with the NumPy model at random states. */

#include <math.h>

#include "params.h"

#define PI 3.14159265358979323846

/* ------------------------------------------------------------------ smoothing */

static double smax0(double x, double eps) { return 0.5 * (x + sqrt(x * x + eps * eps)); }

static double smin(double a, double b, double eps) { return 0.5 * (a + b - sqrt((a - b) * (a - b) + eps * eps)); }

static double step01(double x, double width) {
    if (x <= 0) return 0.0;
    if (x >= width) return 1.0;
    double s = x / width;
    return s * s * (3.0 - 2.0 * s);
}

/* ------------------------------------------------------------------ laws */

/* orifice flow, regularised near zero pressure difference (critical Reynolds number) */
static double orifice(double area, double dp, const Params *p) {
    double nu = p->oil_viscosity_Pa_s / p->oil_density_kg_m3;
    double cd = p->discharge_coefficient, rho = p->oil_density_kg_m3;
    double r = p->orifice_critical_reynolds * nu / cd;
    double p_cr = 0.5 * rho * r * r * PI / (4.0 * (area + 1e-18));
    double p_tr = p_cr + p->orifice_min_transition_pressure_Pa;
    return cd * area * sqrt(2.0 / rho) * dp / pow(dp * dp + p_tr * p_tr, 0.25);
}

/* the orifice law for an annular slot of width `width`: hydraulic diameter 2 A / width */
static double slot(double area, double dp, double width, const Params *p) {
    double nu = p->oil_viscosity_Pa_s / p->oil_density_kg_m3;
    double cd = p->discharge_coefficient, rho = p->oil_density_kg_m3;
    double d_h = 2 * (area + 1e-18) / width;
    double r = p->orifice_critical_reynolds * nu / (cd * d_h);
    double p_tr = 0.5 * rho * r * r + p->orifice_min_transition_pressure_Pa;
    return cd * area * sqrt(2.0 / rho) * dp / pow(dp * dp + p_tr * p_tr, 0.25);
}

/* area of a round hole of diameter d uncovered by s */
static double hole(double s, double d) {
    double r = d / 2;
    if (s <= 0) return 0.0;
    if (s >= d) return PI * r * r;
    return r * r * acos((r - s) / r) - (r - s) * sqrt(2 * r * s - s * s);
}

/* an annular fit (diameter d, length l, clearance h, eccentricity e): leakage, shear force
   (e_shear: the eccentricity the shear sees, zero for the concentric reading), hydraulic
   clamping force while the land dwells (static) and once the moving land's wedge film carries
   the piston (sliding) */
static double leak(double d, double l, double h, double e, double dp, double u, double mu) {
    double g = PI * d * h * h * h * (1 + 1.5 * e * e) / (12 * mu * l);
    return g * dp + PI * d * h / 2 * u;
}

static double shear(double d, double l, double h, double e_shear, double dp, double u, double mu) {
    double c = mu * PI * d * l / (h * sqrt(1 - e_shear * e_shear));
    return PI * d * h / 2 * dp - c * u;
}

static double clamp_force(double d, double l, double dp, double tau) { return tau * l * d * sqrt(dp * dp + 1e8); }

/* the lock over 1 + (wedge film load / lock)^2, the film's load K mu |u| l^2 d / h^2 */
static double sliding_clamp(double d, double l, double h, double dp, double u, double tau, double k_wedge, double mu) {
    double lock = clamp_force(d, l, dp, tau);
    double wedge = k_wedge * mu * fabs(u) * l * l * d / (h * h);
    double r = wedge / lock;
    return lock / (1 + r * r);
}

/* Hunt-Crossley stop force for penetration `depth` at `rate`, never pulling */
static double hunt_crossley(double depth, double rate, double k, double c) {
    if (depth <= 0) return 0.0;
    double f = 1 + c * rate;
    return k * depth * (f > 0.0 ? f : 0.0);
}

/* the accumulator: contact pressure of its screen and full-stretch limit, oil-side pressure,
   contact engagement */
static double acc_contact(double d, double k, double dc) {
    if (d <= 0) return 0.0;
    if (d < dc) return k * d * d / (2 * dc);
    return k * (d - dc / 2);
}

static double acc_pressure(double oil, double p0, double v0, double kappa, double vmax, double k, double dc) {
    double gas = p0 * pow(v0 / (v0 - oil), kappa);
    return gas - acc_contact(-oil, k, dc) + acc_contact(oil - vmax, k, dc);
}

static double acc_engagement(double oil, double vmax, double dc) { return step01(-oil, dc) + step01(oil - vmax, dc); }

/* p_abs / beta_e: entrained air (isothermal down to the cavity pressure) and the oil */
static double bulk_capacity(double p_gauge, const Params *p) {
    double p_abs = p_gauge + p->P_ATM;
    double air = (p->entrained_air_fraction > p->MIN_AIR ? p->entrained_air_fraction : p->MIN_AIR) * p->P_ATM;
    return air / (p_abs + p->P_CAVITY) + p_abs / p->oil_bulk_modulus_Pa;
}

/* a metering edge's opening area (smoothed, limited by the port) and a signal groove's */
static double edge(double s, double d6, double a_max, const Params *p) {
    return smin(PI * d6 * smax0(s, p->EDGE_SMOOTHING), a_max, a_max * 1e-3);
}

static double groove(double s_open, double d3, double a0, const Params *p) {
    double e = PI * d3 * smax0(s_open, p->EDGE_SMOOTHING);
    return e * a0 / sqrt(e * e + a0 * a0);
}

/* Churchill (1977): the Darcy friction factor from the Reynolds number, laminar to turbulent;
   its derivative in Re in *slope (for the resistive passage's Newton iteration) */
static double churchill_darcy(double re, double rel_rough, double *slope) {
    double w = pow(7 / re, 0.9) + 0.27 * rel_rough;
    double c = -2.457 * log(w);
    double a = pow(c, 16), b = pow(37530 / re, 16), lam = pow(8 / re, 12);
    double s = lam + pow(a + b, -1.5);
    double f = 8 * pow(s, 1.0 / 12);
    double da = 16 * pow(c, 15) * (-2.457 / w) * (-0.9 * pow(7 / re, 0.9) / re);
    double ds = -12 * lam / re - 1.5 * pow(a + b, -2.5) * (da - 16 * b / re);
    *slope = f / (12 * s) * ds;
    return f;
}

/* Hagen-Poiseuille resistance of the n passage bores in parallel (Pa s/m^3): every flow law
   loses at least this drop */
static double passage_laminar_resistance(const Params *p) {
    return 128 * p->oil_viscosity_Pa_s * p->passage_length_m / (PI * pow(p->passage_diameter_m, 4) * p->passage_count);
}

/* the pressure lost in the valve-to-chamber passages at total flow q (n bores in parallel), by
   the set's flow law (constant, churchill, laminar); d loss / dq in *slope */
static double passage_loss(double q, const Params *p, double *slope) {
    double rho = p->oil_density_kg_m3, mu = p->oil_viscosity_Pa_s;
    double d = p->passage_diameter_m, l = p->passage_length_m, n = p->passage_count;
    double q1 = q / n, a1 = PI / 4 * d * d; /* each of the n bores */
    double u = q1 / a1;
    double hagen_poiseuille = 128 * mu * l * q1 / (PI * pow(d, 4));
    double r_lam = passage_laminar_resistance(p);
    if (p->passage_flow_law == 2) { /* laminar: the slender-hole law alone */
        *slope = r_lam;
        return hagen_poiseuille;
    }
    double zeta = p->passage_minor_loss;
    double minor = zeta * rho / 2 * u * fabs(u);
    if (p->passage_flow_law == 1) { /* churchill */
        double re = fabs(u) * d * rho / mu;
        if (re == 0) {
            *slope = r_lam;
            return 0.0;
        }
        double df, f = churchill_darcy(re, p->passage_roughness_m / d, &df);
        /* d/du of f(Re) u|u| is |u| (Re f' + 2 f) */
        *slope = (l / d * rho / 2 * fabs(u) * (re * df + 2 * f) + zeta * rho * fabs(u)) / (n * a1);
        return f * l / d * rho / 2 * u * fabs(u) + minor;
    }
    double lambda = p->passage_friction_factor;
    *slope = (lambda * l / d + zeta) * rho * fabs(u) / (n * a1) + r_lam;
    return lambda * l / d * rho / 2 * u * fabs(u) + minor + hagen_poiseuille;
}

/* the flow whose passage loss is dp (a resistive passage). The loss is odd and increasing in the
   flow: Newton's iteration on the magnitude from the laminar bound |dp| / r, kept inside the
   bracket [0, |dp| / r] that each iterate narrows (bisecting where Newton would leave it), as
   the core's Line::flow does */
static double passage_flow(double dp, const Params *p) {
    if (dp == 0) return 0.0;
    double target = fabs(dp);
    double lo = 0.0, hi = target / passage_laminar_resistance(p), q = hi;
    for (int k = 0; k < 100; k++) {
        double slope, residual = passage_loss(q, p, &slope) - target;
        if (residual == 0) break;
        if (residual > 0) hi = q;
        else lo = q;
        double next = q - residual / slope;
        if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
        double step = fabs(next - q);
        q = next;
        if (step <= 1e-15 * q) break;
    }
    return copysign(q, dp);
}

/* the return line's flow to the tank at return pressure pt: laminar, the drop in proportion to
   the flow; turbulent, an orifice passing the pump flow at the drop */
static double return_line(double pt, const Params *p) {
    double q_pump = p->pump_flow_m3_s;
    if (p->return_line_law == 1) return q_pump * (pt - p->return_back_pressure_Pa) / p->return_line_drop_Pa;
    double a_ret_line = q_pump / (p->discharge_coefficient * sqrt(2 * p->return_line_drop_Pa / p->oil_density_kg_m3));
    return orifice(a_ret_line, pt - p->return_back_pressure_Pa, p);
}

/* ------------------------------------------------------------------ the balances */

void peer_rates(const Params *p, const double *y, int free, double *dydt, double *dlnp) {
    double mu = p->oil_viscosity_Pa_s, ecc = p->eccentricity;
    double rho = p->oil_density_kg_m3, cd = p->discharge_coefficient;
    int differential = p->valve_topology == 0.0;
    double x = y[X], v = free ? y[V] : 0.0;
    double ys = y[Y], w = y[W];
    double ps = y[PS], pf = y[PF], pr = y[PR], pc1 = y[PC1], pc2 = y[PC2], pt = y[PT], pa = y[PA], pb = y[PB];
    int passages = p->passage_model != 1.0; /* inertial (0) or resistive (2) */
    int inertial = p->passage_model == 0.0;
    if (!passages) { /* the valve's edges open straight into the piston chambers */
        pa = pf;
        pb = pr;
    }

    double d1 = p->front_collar_diameter_m, d2 = p->front_rod_diameter_m, d3 = p->rear_collar_diameter_m, d4 = p->rear_rod_diameter_m;
    double a_f = PI / 4 * (d1 * d1 - d2 * d2);
    double a_r = PI / 4 * (d3 * d3 - d4 * d4);
    double a_m = PI / 4 * (d1 * d1 - d3 * d3);

    double d6 = p->spool_large_diameter_m, d7 = p->spool_small_diameter_m;
    double stroke_v = p->spool_stroke_m, lap = p->spool_overlap_m;
    double a_max = PI / 4 * p->valve_port_diameter_m * p->valve_port_diameter_m;
    double half = (stroke_v - lap) / 2;
    double a_ret = edge(half - ys, d6, a_max, p);
    double a_imp = edge(ys - (stroke_v - half), d6, a_max, p);
    double width = PI * d6;
    double q_pa = slot(a_ret, ps - pa, width, p), q_at = slot(a_imp, pa - pt, width, p);
    double q_pb = slot(a_imp, ps - pb, width, p), q_bt = slot(a_ret, pb - pt, width, p);

    double h5 = p->spool_clearance_m, a1 = p->control_area_m2;
    double q_u1 = leak(d6, p->spool_land_length_m, h5, ecc, ps - pt, 0.0, mu);
    double d_control = differential ? sqrt(4 * a1 / PI) : d6;
    double q_u2 = leak(d_control, p->control_land_length_m, h5, ecc, pc1 - pt, 0.0, mu);

    double d0 = p->signal_hole_diameter_m, o_s = p->signal_overlap_m;
    double q_in1, q_out1, q_in2, q_out2, q_l2;
    if (differential) {
        double h3 = p->rear_collar_clearance_m, a0 = PI * d0 * d0 / 4;
        double open_feed = p->stroke_signal_position_m - x, open_drain = x - p->return_signal_position_m;
        double a_feed = groove(open_feed, d3, a0, p), a_drain = groove(open_drain, d3, a0, p);
        double land_feed = leak(d3, smax0(-open_feed, p->EDGE_SMOOTHING) + p->SIGNAL_MIN_LAND, h3, ecc, 1.0, 0.0, mu);
        double land_drain = leak(d3, smax0(-open_drain, p->EDGE_SMOOTHING) + p->SIGNAL_MIN_LAND, h3, ecc, 1.0, 0.0, mu);
        q_in1 = orifice(a_feed, ps - pc1, p) + land_feed * (ps - pc1);
        q_out1 = orifice(a_drain, pc1 - pt, p) + land_drain * (pc1 - pt);
        q_in2 = q_out2 = q_l2 = 0.0;
    } else {
        double s_r = x - p->return_signal_position_m, s_s = p->stroke_signal_position_m - x;
        double a_rp = hole(s_r, d0), a_rd = hole(-s_r - o_s, d0);
        double a_sp = hole(s_s, d0), a_sd = hole(-s_s - o_s, d0);
        q_in1 = orifice(a_rp, pf - pc1, p);
        q_out1 = orifice(a_rd, pc1 - pt, p);
        q_in2 = orifice(a_sp, pr - pc2, p);
        q_out2 = orifice(a_sd, pc2 - pt, p);
        q_l2 = leak(d_control, p->control_land_length_m, h5, ecc, pc2 - pt, 0.0, mu);
    }

    double q_pump = p->pump_flow_m3_s;
    double q_rv = q_pump / p->relief_override_Pa * smax0(ps - p->relief_pressure_Pa, p->RELIEF_CORNER);
    double q_ret = return_line(pt, p);

    /* piston fits, front to rear */
    double fd[4] = {d2, d1, d3, d4};
    double fl[4] = {p->front_rod_fit_length_m, p->front_collar_length_m, p->rear_collar_length_m, p->rear_rod_fit_length_m};
    double fh[4] = {p->front_rod_clearance_m, p->front_collar_clearance_m, p->rear_collar_clearance_m, p->rear_rod_clearance_m};
    double fdp[4] = {0.0 - pf, pf - pt, pt - pr, pr - 0.0};
    double ecc_shear = p->fit_shear_law == 0 ? ecc : 0.0; /* eccentric: the shear takes 1/sqrt(1 - eps^2) too */
    double tau1 = p->piston_clamping_coefficient;
    double q_fit[4], shear_sum = 0.0, clamp_sum = 0.0;
    for (int k = 0; k < 4; k++) {
        q_fit[k] = leak(fd[k], fl[k], fh[k], ecc, fdp[k], v, mu);
        shear_sum += shear(fd[k], fl[k], fh[k], ecc_shear, fdp[k], v, mu);
        if (p->piston_clamping_law == 1) /* sliding: the wedge film takes the lock over */
            clamp_sum += sliding_clamp(fd[k], fl[k], fh[k], fdp[k], v, tau1, p->clamping_wedge_coefficient, mu);
        else /* static: the dwelling land's lock at all times */
            clamp_sum += clamp_force(fd[k], fl[k], fdp[k], tau1);
    }
    double sgn_v = tanh(v / p->friction_smoothing_velocity_m_s);
    double f_clamp = -p->friction_coefficient * clamp_sum * sgn_v;
    double cp_f = p->seal_preload_pressure_Pa + p->seal_pressure_coefficient * smax0(pf, 1e3);
    double cp_r = p->seal_preload_pressure_Pa + p->seal_pressure_coefficient * smax0(pr, 1e3);
    double seal_c = p->friction_coefficient * PI * p->seal_width_m * (d2 * cp_f + d4 * cp_r);
    double vs = v / p->stribeck_velocity_m_s;
    double stribeck = 1 + (p->seal_breakaway_ratio - 1) * exp(-(vs * vs));
    double f_seal = -seal_c * stribeck * sgn_v;
    double f_stop = hunt_crossley(x - p->max_stroke_m, v, p->rear_stop_stiffness_N_m, p->rear_stop_damping_s_m);
    double f_grav = -p->piston_mass_kg * p->G * sin(p->inclination_deg * PI / 180.0);
    double f_press = pf * a_f - pr * a_r - pt * a_m;
    double f_piston = f_press + shear_sum + f_seal + f_clamp - f_stop + f_grav;

    /* spool */
    double a_v = PI / 4 * (d6 * d6 - d7 * d7);
    double l6 = p->spool_land_length_m;
    double sgn_w = tanh(w / p->friction_smoothing_velocity_m_s);
    double tau2 = p->valve_clamping_coefficient;
    double v_clamp = p->friction_coefficient * (clamp_force(d6, l6, ps - pa, tau2) + clamp_force(d6, l6, ps - pb, tau2));
    double f_v_fric = 2 * shear(d6, l6, h5, ecc_shear, 0.0, w, mu) - v_clamp * sgn_w;
    double k_flow = p->JET_CV * cos(p->spool_jet_angle_deg * PI / 180.0) * rho / cd;
    double f_flow = k_flow * (q_pa * q_pa / a_ret + q_bt * q_bt / a_ret - q_at * q_at / a_imp - q_pb * q_pb / a_imp);
    double hc = p->cushion_clearance_m;
    double c_cush = a_v * a_v * 12 * mu * p->cushion_land_length_m / (PI * d6 * hc * hc * hc);
    double l_c = p->cushion_length_m;
    double toward_top = (sgn_w + 1) / 2;
    double chamfer = p->CUSHION_CHAMFER * l_c;
    double engage = step01(l_c - ys, chamfer) * (1 - toward_top) + step01(ys - (stroke_v - l_c), chamfer) * toward_top;
    double f_cush = -c_cush * engage * w;
    double k_s = p->spool_stop_stiffness_N_m, c_s = p->spool_stop_damping_s_m;
    double f_lo = hunt_crossley(-ys, -w, k_s, c_s), f_hi = hunt_crossley(ys - stroke_v, w, k_s, c_s);
    double f_press_v, vol_c1, vol_c2, dvol_s, dvol_c1, dvol_c2, dvol_t;
    if (differential) {
        f_press_v = ps * a_v - pc1 * a1 + pt * (a1 - a_v);
        vol_c1 = a1 * (stroke_v - ys);
        vol_c2 = 0.0;
        dvol_s = a_v * w;
        dvol_c1 = -a1 * w;
        dvol_c2 = 0.0;
        dvol_t = (a1 - a_v) * w;
    } else {
        f_press_v = a_v * (pc1 - pc2);
        vol_c1 = a_v * ys;
        vol_c2 = a_v * (stroke_v - ys);
        dvol_s = 0.0;
        dvol_c1 = a_v * w;
        dvol_c2 = -a_v * w;
        dvol_t = 0.0;
    }
    double f_spool = f_press_v + f_flow + f_v_fric + f_cush + f_lo - f_hi;

    /* accumulators and their lines */
    double k_screen = p->oil_bulk_modulus_Pa / p->acc_screen_volume_m3;
    double kappa = p->gas_polytropic_exponent, minf = p->acc_min_gas_fraction;
    double dc = 2 * p->CONTACT_RAMP_PRESSURE / k_screen;
    double hp_vmax = p->hp_volume_m3 * (1 - minf), lp_vmax = p->lp_volume_m3 * (1 - minf);
    double dl = p->acc_line_diameter_m, ll = p->acc_line_length_m;
    double a_line = PI / 4 * dl * dl;
    double inertance = p->oil_density_kg_m3 * ll / a_line;
    double k_turb = (p->acc_line_friction_factor * ll / dl + p->acc_line_minor_loss) * p->oil_density_kg_m3 / (2 * a_line * a_line);
    double r_lam = 128 * mu * ll / (PI * pow(dl, 4));
    double c_contact = 2 * sqrt(k_screen * inertance);
    double qh = y[QH], ql = y[QL];
    double loss_h = k_turb * qh * fabs(qh) + r_lam * qh + c_contact * acc_engagement(y[VH], hp_vmax, dc) * qh;
    double loss_l = k_turb * ql * fabs(ql) + r_lam * ql + c_contact * acc_engagement(y[VL], lp_vmax, dc) * ql;

    /* passages from the valve chambers to the piston chambers, by the set's flow law (n bores of
       d x l in parallel: inertance rho l / (n A)) */
    double i_pass = rho * p->passage_length_m / (p->passage_count * PI / 4 * p->passage_diameter_m * p->passage_diameter_m);
    double qa, qb, loss_a = 0.0, loss_b = 0.0, slope;
    if (inertial) {
        qa = y[QA];
        qb = y[QB];
        loss_a = passage_loss(qa, p, &slope);
        loss_b = passage_loss(qb, p, &slope);
    } else if (passages) { /* resistive: the flow whose loss is the pressure drop */
        qa = passage_flow(pa - pf, p);
        qb = passage_flow(pb - pr, p);
    } else {
        qa = q_pa - q_at;
        qb = q_pb - q_bt;
    }

    double vol_c0 = p->pilot_dead_volume_m3;
    double feed_from_supply = differential ? q_in1 : 0.0, feed_from_front = differential ? 0.0 : q_in1;
    double vol_v = p->valve_chamber_volume_m3;
    double pres[8] = {ps, pf, pr, pc1, pc2, pt, pa, pb};
    double net[8] = {
        q_pump - q_rv - qh - q_pa - q_pb - q_u1 - feed_from_supply - dvol_s,
        qa - feed_from_front + q_fit[0] - q_fit[1] - a_f * v,
        qb - q_in2 + q_fit[2] - q_fit[3] + a_r * v,
        q_in1 - q_out1 - q_u2 - dvol_c1,
        q_in2 - q_out2 - q_l2 - dvol_c2,
        q_at + q_bt + q_out1 + q_out2 + q_u1 + q_u2 + q_l2 + q_fit[1] - q_fit[2] - ql - q_ret + a_m * v - dvol_t,
        q_pa - q_at - qa,
        q_pb - q_bt - qb,
    };
    double vol[8] = {
        p->supply_volume_m3, p->front_dead_volume_m3 + a_f * x, p->rear_dead_volume_m3 + a_r * (p->max_stroke_m - x),
        vol_c0 + vol_c1, vol_c0 + vol_c2, p->return_volume_m3 - a_m * x, vol_v, vol_v,
    };
    for (int k = 0; k < N_STATES; k++) dydt[k] = 0.0;
    if (free) {
        dydt[X] = v;
        dydt[V] = f_piston / p->piston_mass_kg;
    }
    dydt[Y] = w;
    dydt[W] = f_spool / p->spool_mass_kg;
    for (int k = 0; k < 8; k++) dlnp[k] = net[k] / (vol[k] * bulk_capacity(pres[k], p));
    if (differential) dlnp[PC2 - PS] = 0.0;
    if (!passages) dlnp[PA - PS] = dlnp[PB - PS] = 0.0;
    for (int k = 0; k < 8; k++) dydt[PS + k] = dlnp[k] * (pres[k] + p->P_ATM);
    dydt[VH] = qh;
    dydt[VL] = ql;
    dydt[QH] = (ps - acc_pressure(y[VH], p->hp_precharge_Pa, p->hp_volume_m3, kappa, hp_vmax, k_screen, dc) - loss_h) / inertance;
    dydt[QL] = (pt - acc_pressure(y[VL], p->lp_precharge_Pa, p->lp_volume_m3, kappa, lp_vmax, k_screen, dc) - loss_l) / inertance;
    if (inertial) {
        dydt[QA] = (pa - pf - loss_a) / i_pass;
        dydt[QB] = (pb - pr - loss_b) / i_pass;
    }
}

/* ------------------------------------------------------------------ solver coordinates */

#define P_REF 1e6
/* mm, m/s, mm, m/s, eight log pressures, mL, L/s, mL, L/s, L/s, L/s */
static const double SCALES[N_STATES] = {1e-3, 1.0, 1e-3, 1.0, 0, 0, 0, 0, 0, 0, 0, 0, 1e-6, 1e-3, 1e-6, 1e-3, 1e-3, 1e-3};

void peer_to_si(const double *s, double *y, double p_atm) {
    for (int k = 0; k < N_STATES; k++) y[k] = s[k] * SCALES[k];
    for (int k = PS; k <= PB; k++) y[k] = exp(s[k]) * P_REF - p_atm;
}

void peer_rhs(const Params *p, const double *s, int free, double *out) {
    double y[N_STATES], dy[N_STATES], dlnp[8];
    peer_to_si(s, y, p->P_ATM);
    peer_rates(p, y, free, dy, dlnp);
    for (int k = 0; k < N_STATES; k++) out[k] = SCALES[k] > 0 ? dy[k] / SCALES[k] : 0.0;
    for (int k = 0; k < 8; k++) out[PS + k] = dlnp[k];
}

double peer_lift_force(const Params *p, const double *y) {
    double d1 = p->front_collar_diameter_m, d2 = p->front_rod_diameter_m, d3 = p->rear_collar_diameter_m, d4 = p->rear_rod_diameter_m;
    double a_f = PI / 4 * (d1 * d1 - d2 * d2), a_r = PI / 4 * (d3 * d3 - d4 * d4), a_m = PI / 4 * (d1 * d1 - d3 * d3);
    double grav = -p->piston_mass_kg * p->G * sin(p->inclination_deg * PI / 180.0);
    return y[PF] * a_f - y[PR] * a_r - y[PT] * a_m + grav;
}

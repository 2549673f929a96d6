/* The parameters the C peer reads, by their rockdrill names (SI), and the model's smoothing
   constants (named as in rockdrill.verification.numpy_model): one list, from which the struct
   and the names the Python side fills it by are made. */
#ifndef PEER_PARAMS_H
#define PEER_PARAMS_H

#define PEER_PARAMETERS(X) \
    X(acc_line_diameter_m) X(acc_line_friction_factor) X(acc_line_length_m) X(acc_line_minor_loss) \
    X(acc_min_gas_fraction) X(acc_screen_volume_m3) X(clamping_wedge_coefficient) X(control_area_m2) \
    X(control_land_length_m) X(cushion_clearance_m) X(cushion_land_length_m) X(cushion_length_m) \
    X(discharge_coefficient) X(eccentricity) X(entrained_air_fraction) X(fit_shear_law) \
    X(friction_coefficient) X(friction_smoothing_velocity_m_s) X(front_collar_clearance_m) \
    X(front_collar_diameter_m) X(front_collar_length_m) X(front_dead_volume_m3) X(front_rod_clearance_m) \
    X(front_rod_diameter_m) X(front_rod_fit_length_m) X(gas_polytropic_exponent) X(hp_precharge_Pa) \
    X(hp_volume_m3) X(inclination_deg) X(lp_precharge_Pa) X(lp_volume_m3) X(max_stroke_m) \
    X(oil_bulk_modulus_Pa) X(oil_density_kg_m3) X(oil_viscosity_Pa_s) X(orifice_critical_reynolds) \
    X(orifice_min_transition_pressure_Pa) X(passage_count) X(passage_diameter_m) X(passage_flow_law) \
    X(passage_friction_factor) X(passage_length_m) X(passage_minor_loss) X(passage_model) \
    X(passage_roughness_m) X(pilot_dead_volume_m3) X(piston_clamping_coefficient) X(piston_clamping_law) \
    X(piston_mass_kg) X(pump_flow_m3_s) X(rear_collar_clearance_m) X(rear_collar_diameter_m) \
    X(rear_collar_length_m) X(rear_dead_volume_m3) X(rear_rod_clearance_m) X(rear_rod_diameter_m) \
    X(rear_rod_fit_length_m) X(rear_stop_damping_s_m) X(rear_stop_stiffness_N_m) X(relief_override_Pa) \
    X(relief_pressure_Pa) X(return_back_pressure_Pa) X(return_line_drop_Pa) X(return_line_law) \
    X(return_signal_position_m) X(return_volume_m3) X(seal_breakaway_ratio) X(seal_preload_pressure_Pa) \
    X(seal_pressure_coefficient) X(seal_width_m) X(signal_hole_diameter_m) X(signal_overlap_m) \
    X(spool_clearance_m) X(spool_jet_angle_deg) X(spool_land_length_m) X(spool_large_diameter_m) \
    X(spool_mass_kg) X(spool_overlap_m) X(spool_small_diameter_m) X(spool_stop_damping_s_m) \
    X(spool_stop_stiffness_N_m) X(spool_stroke_m) X(stribeck_velocity_m_s) X(stroke_signal_position_m) \
    X(supply_volume_m3) X(valve_chamber_volume_m3) X(valve_clamping_coefficient) \
    X(valve_port_diameter_m) X(valve_topology)

#define PEER_CONSTANTS(X) \
    X(P_ATM) X(G) X(P_CAVITY) X(MIN_AIR) X(EDGE_SMOOTHING) X(RELIEF_CORNER) X(CONTACT_RAMP_PRESSURE) \
    X(CUSHION_CHAMFER) X(JET_CV) X(SIGNAL_MIN_LAND) X(LIFT_THRESHOLD_N)

typedef struct {
#define FIELD(name) double name;
    PEER_PARAMETERS(FIELD)
    PEER_CONSTANTS(FIELD)
#undef FIELD
} Params;

enum { X, V, Y, W, PS, PF, PR, PC1, PC2, PT, PA, PB, VH, QH, VL, QL, QA, QB, N_STATES };

/* dy/dt (SI) and d ln(p_abs)/dt of the eight pressure nodes at the SI state y */
void peer_rates(const Params *p, const double *y, int free, double *dydt, double *dlnp);
/* the same in the solver's coordinates (mm, m/s, mL, L/s, ln(p_abs / 1 MPa)) */
void peer_rhs(const Params *p, const double *s, int free, double *out);
/* the SI state of solver coordinates s */
void peer_to_si(const double *s, double *y, double p_atm);
/* net rearward pressure and gravity force on a piston at rest (N), at the SI state y */
double peer_lift_force(const Params *p, const double *y);

#endif

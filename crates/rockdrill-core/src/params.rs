//! The drill's parameters: one declaration gives the typed struct (SI values), the metadata
//! table every front end derives from (name, unit, paper symbol, range, meaning) and the
//! per-value range check. Cross-parameter (geometry) rules live in [`Params::validate`].

use crate::error::ParamError;

/// Metadata of one parameter. Values are SI; `display_unit` is what people read and type.
#[derive(Debug, Clone, Copy)]
pub struct ParamSpec {
    pub name: &'static str,
    /// SI unit of the stored value (pint syntax).
    pub unit: &'static str,
    /// Unit used for display and for bare numbers given under the paper symbol.
    pub display_unit: &'static str,
    /// The paper's symbol, or "" where the paper has none.
    pub symbol: &'static str,
    pub group: &'static str,
    pub min: f64,
    pub max: f64,
    /// true: the value must be strictly greater than `min`.
    pub min_exclusive: bool,
    pub description: &'static str,
    /// For a choice parameter, the names of its options; the value is the option's index.
    /// Empty for a number.
    pub options: &'static [&'static str],
    /// A count: the value must be a whole number.
    pub integer: bool,
}

impl ParamSpec {
    /// The range rule as people read it, e.g. "must be in (0, 1000] kg".
    pub fn rule(&self) -> String {
        if !self.options.is_empty() {
            return format!("must be one of {}", self.options.join(", "));
        }
        let lo = if self.min_exclusive { "(" } else { "[" };
        let whole = if self.integer { "a whole number " } else { "" };
        format!("must be {whole}in {lo}{}, {}] {}", fmt_num(self.min), fmt_num(self.max), self.unit)
    }

    pub fn check(&self, value: f64) -> Result<(), ParamError> {
        let below = if self.min_exclusive { value <= self.min } else { value < self.min };
        if !value.is_finite() {
            return Err(ParamError::new(self.name, value, "must be a finite number".into()));
        }
        let not_whole = (!self.options.is_empty() || self.integer) && value.fract() != 0.0;
        if below || value > self.max || not_whole {
            return Err(ParamError::new(self.name, value, self.rule()));
        }
        Ok(())
    }

    /// The option a choice parameter's value stands for.
    pub fn option(&self, value: f64) -> Option<&'static str> {
        self.options.get(value as usize).copied().filter(|_| value >= 0.0 && value.fract() == 0.0)
    }
}

fn fmt_num(x: f64) -> String {
    if x == 0.0 {
        "0".into()
    } else if x.abs() >= 1e4 || x.abs() < 1e-3 {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

macro_rules! parameters {
    ($( $group:literal {
        $( $field:ident : $unit:literal, $disp:literal, $sym:literal,
           $lo:tt $min:expr, $max:expr $(, [$($opt:literal),+])? $(, $int:ident)? ; $desc:literal )*
    } )*) => {
        /// All parameters of the drill model, SI units (the unit is the last part of each name).
        #[derive(Debug, Clone, PartialEq)]
        pub struct Params { $( $( pub $field: f64, )* )* }

        /// The metadata of every parameter, in declaration order.
        pub static SPECS: &[ParamSpec] = &[ $( $( ParamSpec {
            name: stringify!($field), unit: $unit, display_unit: $disp, symbol: $sym,
            group: $group, min: $min, max: $max, min_exclusive: parameters!(@excl $lo),
            description: $desc, options: &[$($($opt),+)?], integer: parameters!(@int $($int)?),
        }, )* )* ];

        impl Params {
            /// Values in the order of [`SPECS`] (the inverse of [`Params::from_slice`]).
            pub fn to_vec(&self) -> Vec<f64> { vec![ $( $( self.$field, )* )* ] }

            /// Builds from values in the order of [`SPECS`], checking each range and the geometry.
            pub fn from_slice(values: &[f64]) -> Result<Self, ParamError> {
                if values.len() != SPECS.len() {
                    return Err(ParamError::new("<parameter set>", values.len() as f64,
                        format!("must hold exactly {} values", SPECS.len())));
                }
                for (spec, &v) in SPECS.iter().zip(values) { spec.check(v)?; }
                let mut it = values.iter().copied();
                let p = Params { $( $( $field: it.next().unwrap(), )* )* };
                p.validate()?;
                Ok(p)
            }
        }
    };
    (@excl gt) => { true };
    (@excl ge) => { false };
    (@int integer) => { true };
    (@int) => { false };
}

parameters! {
"oil" {
    oil_density_kg_m3: "kg/m^3", "kg/m^3", "rho", gt 500.0, 1500.0; "Oil density"
    oil_viscosity_Pa_s: "Pa*s", "Pa*s", "mu", gt 0.0, 10.0; "Oil dynamic viscosity"
    oil_bulk_modulus_Pa: "Pa", "MPa", "K", gt 1e7, 1e12; "Effective bulk modulus of the oil (pure oil, hoses and walls)"
    entrained_air_fraction: "", "", "", ge 0.0, 0.2; "Free-air volume fraction at atmospheric pressure (collapses the bulk modulus near cavitation)"
    discharge_coefficient: "", "", "C_d", gt 0.05, 1.0; "Discharge coefficient of ports, signal holes and orifices"
    orifice_critical_reynolds: "", "", "", gt 0.0, 5000.0; "Reynolds number of the laminar-turbulent transition of the regularised orifice law"
    orifice_min_transition_pressure_Pa: "Pa", "kPa", "", gt 0.0, 1e6; "Lower bound of the orifice law's transition pressure (numerical floor)"
}
"supply" {
    pump_flow_m3_s: "m^3/s", "L/min", "Q", gt 0.0, 1.0; "Pump flow (constant-flow source)"
    relief_pressure_Pa: "Pa", "MPa", "", gt 1e5, 1e8; "Relief valve cracking pressure"
    relief_override_Pa: "Pa", "MPa", "", gt 1e3, 5e7; "Pressure rise above cracking at which the relief valve passes the full pump flow"
    supply_volume_m3: "m^3", "mL", "", gt 1e-7, 1.0; "Oil volume of the supply node (hose, passages, valve P port)"
    return_volume_m3: "m^3", "mL", "", gt 1e-7, 1.0; "Oil volume of the return node (passages, piston middle groove, valve T port)"
    return_line_drop_Pa: "Pa", "MPa", "", gt 1e2, 5e7; "Pressure drop of the return line to tank at the pump flow"
    return_line_law: "", "", "", ge 0.0, 1.0, ["turbulent", "laminar"]; "How the return line's drop grows with its flow: turbulent (as the flow squared, an orifice) or laminar (in proportion, a long hose in laminar flow)"
    return_back_pressure_Pa: "Pa", "MPa", "", ge 0.0, 5e7; "Back pressure at the end of the return line (tank and external drains are at 0 gauge)"
}
"accumulators" {
    hp_precharge_Pa: "Pa", "MPa", "P_H", gt 1e4, 1e8; "HP accumulator gas pre-charge"
    hp_volume_m3: "m^3", "mL", "V_H", gt 1e-7, 1.0; "HP accumulator gas volume at pre-charge"
    lp_precharge_Pa: "Pa", "MPa", "P_L", gt 1e4, 1e8; "LP (return) accumulator gas pre-charge"
    lp_volume_m3: "m^3", "mL", "V_L", gt 1e-7, 1.0; "LP accumulator gas volume at pre-charge"
    acc_line_diameter_m: "m", "mm", "", gt 1e-4, 0.2; "Bore of the accumulator connecting lines"
    acc_line_length_m: "m", "mm", "", gt 1e-4, 10.0; "Length of the accumulator connecting lines"
    acc_line_friction_factor: "", "", "", ge 0.0, 1.0; "Darcy friction factor of the accumulator lines"
    acc_line_minor_loss: "", "", "", ge 0.0, 20.0; "Minor-loss coefficient of the accumulator lines (entry + exit)"
    gas_polytropic_exponent: "", "", "", gt 1.0, 1.7; "Polytropic exponent of the nitrogen charge"
    acc_min_gas_fraction: "", "", "", gt 0.0, 0.9; "Smallest gas volume the diaphragm allows, as a fraction of the gas volume"
    acc_screen_volume_m3: "m^3", "mL", "", gt 1e-9, 1e-3; "Oil volume behind the diaphragm screen (stiffness of the diaphragm at rest)"
}
"piston" {
    piston_mass_kg: "kg", "kg", "m_p", gt 0.0, 1000.0; "Impact piston mass"
    front_collar_diameter_m: "m", "mm", "d1", gt 0.0, 1.0; "Front collar diameter (front chamber bore, fit with the cylinder body)"
    front_rod_diameter_m: "m", "mm", "d2", gt 0.0, 1.0; "Front rod diameter (fit with the front guide sleeve; striking end)"
    rear_collar_diameter_m: "m", "mm", "d3", gt 0.0, 1.0; "Rear collar diameter (rear chamber bore, fit with the cylinder body)"
    rear_rod_diameter_m: "m", "mm", "d4", gt 0.0, 1.0; "Rear rod diameter (fit with the rear guide sleeve)"
    front_collar_length_m: "m", "mm", "l1", gt 0.0, 1.0; "Length of the front collar fit"
    front_rod_fit_length_m: "m", "mm", "l2", gt 0.0, 1.0; "Length of the front rod fit"
    rear_collar_length_m: "m", "mm", "l3", gt 0.0, 1.0; "Length of the rear collar fit"
    rear_rod_fit_length_m: "m", "mm", "l4", gt 0.0, 1.0; "Length of the rear rod fit"
    front_collar_clearance_m: "m", "mm", "h1", gt 1e-7, 1e-3; "Radial clearance of the front collar fit"
    front_rod_clearance_m: "m", "mm", "h2", gt 1e-7, 1e-3; "Radial clearance of the front rod fit"
    rear_collar_clearance_m: "m", "mm", "h3", gt 1e-7, 1e-3; "Radial clearance of the rear collar fit"
    rear_rod_clearance_m: "m", "mm", "h4", gt 1e-7, 1e-3; "Radial clearance of the rear rod fit"
    eccentricity: "", "", "epsilon", ge 0.0, 0.99; "Relative eccentricity of the piston and spool fits"
    piston_clamping_coefficient: "", "", "tau1", ge 0.0, 0.3; "Hydraulic clamping coefficient of the piston fits (F = tau l d dp)"
    piston_clamping_law: "", "", "", ge 0.0, 1.0, ["static", "sliding"]; "Hydraulic clamping of the piston fits: static (the lock force tau l d |dp| on every fit at all times, the dwelling land's worst case) or sliding (the lock only while a fit slides slower than the speed at which its wedge film carries the lock force)"
    clamping_wedge_coefficient: "", "", "", ge 0.0, 10.0; "Load of a sliding fit's wedge film over mu v l^2 d / h^2 (sliding clamping law)"
    fit_shear_law: "", "", "", ge 0.0, 1.0, ["eccentric", "concentric"]; "Viscous shear of the piston and spool fits: eccentric (Couette shear times 1/sqrt(1 - eps^2)) or concentric (eps applies to the leakage only)"
    friction_coefficient: "", "", "f", ge 0.0, 1.0; "Friction coefficient of seals and of clamped fits"
    seal_width_m: "m", "mm", "l5", gt 0.0, 0.1; "Contact width of each piston rod seal"
    seal_pressure_coefficient: "", "", "zeta", ge 0.0, 1.0; "Share of the sealed pressure the O-ring puts on its contact"
    seal_preload_pressure_Pa: "Pa", "MPa", "", ge 0.0, 1e8; "Seal contact pressure from its squeeze alone"
    seal_breakaway_ratio: "", "", "", ge 1.0, 5.0; "Static over Coulomb seal friction (Stribeck peak)"
    stribeck_velocity_m_s: "m/s", "m/s", "", gt 0.0, 10.0; "Stribeck velocity of the seal friction"
    friction_smoothing_velocity_m_s: "m/s", "m/s", "", gt 0.0, 1.0; "Velocity over which friction changes sign (tanh smoothing)"
    front_dead_volume_m3: "m^3", "mL", "", gt 1e-8, 1.0; "Front chamber volume at the impact position, with its passages"
    rear_dead_volume_m3: "m^3", "mL", "", gt 1e-8, 1.0; "Rear chamber volume at the maximum stroke, with its passages"
    max_stroke_m: "m", "mm", "S_max", gt 0.0, 1.0; "Maximum design stroke: beyond it the piston strikes the casing (the rear stop)"
    rear_stop_stiffness_N_m: "N/m", "N/m", "", gt 0.0, 1e13; "Contact stiffness of the casing (rear stop) the piston strikes beyond S_max"
    rear_stop_damping_s_m: "s/m", "s/m", "", ge 0.0, 1e3; "Hunt-Crossley damping of the casing strike (force = k d (1 + c d'))"
    inclination_deg: "deg", "deg", "", ge -90.0, 90.0; "Feed inclination below horizontal (gravity pushes the piston forward)"
}
"signal" {
    return_signal_position_m: "m", "mm", "S_R", gt 0.0, 1.0; "Return-signal advance: piston travel at which the return signal hole starts to open"
    stroke_signal_position_m: "m", "mm", "", gt 0.0, 1.0; "Distance before the impact point at which the stroke signal hole starts to open"
    signal_hole_diameter_m: "m", "mm", "d0", gt 0.0, 0.05; "Diameter of the signal holes (differential topology: the orifice between each signal groove and the control chamber)"
    signal_overlap_m: "m", "mm", "", ge 0.0, 0.05; "Land overlap between a signal hole's pressure and drain openings (double-pilot topology)"
    pilot_dead_volume_m3: "m^3", "mL", "", gt 1e-9, 1e-2; "Volume of the control chamber (each pilot chamber) with its signal passages at the spool's nearest position"
}
"valve" {
    valve_topology: "", "", "", ge 0.0, 1.0, ["differential", "double_pilot"]; "Reversing valve topology: differential (normal chamber at supply on A6 - A7, one control chamber A1 fed, trapped and drained by the piston) or double_pilot (two pilot chambers fed from the working chambers)"
    spool_mass_kg: "kg", "kg", "m_v", gt 0.0, 100.0; "Reversing valve spool mass"
    spool_large_diameter_m: "m", "mm", "d6", gt 0.0, 0.5; "Spool large land diameter: A6 of the normal chamber (differential), outer edge of the pilot annulus (double pilot); the metering diameter"
    spool_small_diameter_m: "m", "mm", "d7", gt 0.0, 0.5; "Spool small land diameter: A7 of the normal chamber (differential), inner edge of the pilot annulus (double pilot)"
    control_area_m2: "m^2", "mm^2", "A1", gt 0.0, 0.1; "Area of the spool's control chamber (differential topology): pushes it to the return position when pressurised"
    control_land_length_m: "m", "mm", "l7", gt 0.0, 0.5; "Mating length of the land sealing the control chamber (its leakage Qu2 to the return gallery)"
    spool_stroke_m: "m", "mm", "", gt 0.0, 0.1; "Spool travel between its stops"
    spool_overlap_m: "m", "mm", "", ge 0.0, 0.05; "Overlap of the metering edges (all ports closed over this travel at mid-stroke)"
    spool_land_length_m: "m", "mm", "l6", gt 0.0, 0.5; "Mating length of each metering land (friction, clamping, and the normal chamber's leakage Qu1)"
    spool_clearance_m: "m", "mm", "h5", gt 1e-7, 1e-3; "Radial clearance between spool and valve body (leakage, viscous friction, clamping)"
    valve_clamping_coefficient: "", "", "tau2", ge 0.0, 0.3; "Hydraulic clamping coefficient of the spool"
    spool_jet_angle_deg: "deg", "deg", "", ge 0.0, 90.0; "Jet angle of the flow through a metering edge (steady flow force 2 C_d C_v A dp cos(angle))"
    valve_port_diameter_m: "m", "mm", "", gt 0.0, 0.2; "Diameter of the drilled port behind each metering edge (caps the port area)"
    valve_chamber_volume_m3: "m^3", "mL", "", gt 1e-9, 1e-2; "Oil volume of each valve chamber (P2, P4) with half of its passage"
    cushion_land_length_m: "m", "mm", "", gt 0.0, 0.1; "Length of the end-cushion land"
    cushion_clearance_m: "m", "mm", "", gt 1e-7, 1e-3; "Radial clearance of the end-cushion land"
    cushion_length_m: "m", "mm", "", gt 0.0, 0.05; "Travel before each stop over which the cushion engages"
    spool_stop_stiffness_N_m: "N/m", "N/m", "", gt 0.0, 1e13; "Stiffness of the spool end stops"
    spool_stop_damping_s_m: "s/m", "s/m", "", ge 0.0, 1e3; "Hunt-Crossley damping of the spool end stops"
}
"passages" {
    passage_model: "", "", "", ge 0.0, 2.0, ["inertial", "none", "resistive"]; "Valve-to-chamber passages: inertial (valve chambers P2, P4 joined to the piston chambers by d x l lines with inertance and their loss law), none (the valve's edges open straight into the piston chambers) or resistive (the same lines without inertance: the flow their loss law gives for the pressure drop, as a quasi-steady orifice equation)"
    passage_diameter_m: "m", "mm", "d", gt 1e-4, 0.2; "Bore of the passages from the valve chambers (P2, P4) to the front and rear piston chambers"
    passage_length_m: "m", "mm", "l", gt 1e-4, 10.0; "Length of each valve-to-chamber passage"
    passage_friction_factor: "", "", "Lambda", ge 0.0, 1.0; "Darcy friction factor of the valve-to-chamber passages (constant flow law)"
    passage_minor_loss: "", "", "", ge 0.0, 20.0; "Minor-loss coefficient of each valve-to-chamber passage (entry + exit; constant and churchill flow laws)"
    passage_flow_law: "", "", "", ge 0.0, 2.0, ["constant", "churchill", "laminar"]; "Pressure loss of the passages: constant ((Lambda l/d + zeta) rho u^2/2 plus the Hagen-Poiseuille term), churchill (Darcy factor from the Reynolds number and roughness, laminar to turbulent, plus zeta) or laminar (the slender-hole law 128 mu l Q / (pi d^4) alone)"
    passage_count: "", "", "", ge 1.0, 16.0, integer; "Number of parallel passages of d x l feeding each piston chamber"
    passage_roughness_m: "m", "mm", "", ge 0.0, 1e-3; "Wall roughness height of the passages (churchill flow law)"
}
"impact" {
    contact_model: "", "", "", ge 0.0, 1.0, ["wave", "restitution"]; "Piston-shank blow: wave (1-D stress waves in piston and drill steel, coupled to the hydraulics; rebound, energy to rock and penetration from the waves) or restitution (the piston held for the wave's round trip and returned with the closed-form coefficient e v_i)"
    steel_youngs_modulus_Pa: "Pa", "GPa", "", gt 1e9, 1e12; "Young's modulus of piston and shank steel"
    steel_density_kg_m3: "kg/m^3", "kg/m^3", "", gt 1000.0, 20000.0; "Density of piston and shank steel"
    shank_diameter_m: "m", "mm", "", gt 0.0, 0.5; "Shank adapter diameter (its wave impedance)"
    shank_length_m: "m", "mm", "", gt 0.0, 10.0; "Shank adapter length (the wave's round trip sets the contact time)"
    rock_stiffness_N_m: "N/m", "GN/m", "K_rock", gt 0.0, 1e13; "Loading stiffness of rock (or rig impact cylinder) at the shank"
    rock_unloading_factor: "", "", "gamma", ge 1.0, 1e9; "Unloading over loading stiffness of the rock (1: elastic; very large: no elastic recovery)"
    min_bounce_velocity_m_s: "m/s", "m/s", "", gt 0.0, 10.0; "Impacts slower than this end in rest on the shank instead of a bounce"
}
"drill steel" {
    piston_front_rod_length_m: "m", "mm", "", gt 0.0, 1.0; "Length of the piston's striking-end section (diameter d2) in the wave model"
    rod_length_m: "m", "m", "", ge 0.0, 50.0; "Drill rod length between coupling and bit (0: no rod, the shank loads the rock)"
    rod_diameter_m: "m", "mm", "", gt 0.0, 0.5; "Drill rod diameter (solid section of equal area)"
    coupling_length_m: "m", "mm", "", ge 0.0, 1.0; "Coupling sleeve length between shank and rod (0: none; only with a rod)"
    coupling_diameter_m: "m", "mm", "", gt 0.0, 0.5; "Coupling diameter (solid section of equal area, sleeve with the thread ends inside)"
    bit_mass_kg: "kg", "kg", "", ge 0.0, 100.0; "Lumped bit mass on the rock (0: none)"
    feed_force_N: "N", "kN", "", ge 0.0, 1e6; "Feed force holding the string against the rock (acts on the shank's rear face)"
    gauge_position_m: "m", "mm", "", ge 0.0, 50.0; "Virtual strain gauge: distance from the shank's striking face along the steel"
    wave_cell_length_m: "m", "mm", "", gt 1e-5, 0.05; "Cell length of the wave model (cells of equal travel time)"
}
}

impl Params {
    /// Rules that tie parameters together (the geometry must be buildable and the signals must
    /// lie inside the stroke).
    pub fn validate(&self) -> Result<(), ParamError> {
        let p = self;
        let err = |name: &str, value: f64, rule: String| Err(ParamError::new(name, value, rule));
        if p.front_collar_diameter_m <= p.front_rod_diameter_m {
            return err("front_collar_diameter_m", p.front_collar_diameter_m,
                format!("must exceed front_rod_diameter_m ({} m) so the front chamber has an area", p.front_rod_diameter_m));
        }
        if p.rear_collar_diameter_m <= p.rear_rod_diameter_m {
            return err("rear_collar_diameter_m", p.rear_collar_diameter_m,
                format!("must exceed rear_rod_diameter_m ({} m) so the rear chamber has an area", p.rear_rod_diameter_m));
        }
        if p.spool_large_diameter_m <= p.spool_small_diameter_m {
            return err("spool_large_diameter_m", p.spool_large_diameter_m,
                format!("must exceed spool_small_diameter_m ({} m) so the normal chamber (pilot annulus) has a net area", p.spool_small_diameter_m));
        }
        let net_area = std::f64::consts::PI / 4.0 * (p.spool_large_diameter_m.powi(2) - p.spool_small_diameter_m.powi(2));
        if p.valve_topology == 0.0 && p.control_area_m2 <= net_area {
            return err("control_area_m2", p.control_area_m2,
                format!("must exceed the normal chamber's net area pi/4 (d6^2 - d7^2) = {net_area:e} m^2, or the control chamber cannot return the spool"));
        }
        if p.return_signal_position_m + p.signal_hole_diameter_m > p.max_stroke_m {
            return err("return_signal_position_m", p.return_signal_position_m,
                format!("plus signal_hole_diameter_m ({} m) must not exceed max_stroke_m ({} m): the return signal hole must open fully inside the stroke",
                    p.signal_hole_diameter_m, p.max_stroke_m));
        }
        let gap = p.stroke_signal_position_m + p.signal_hole_diameter_m + p.signal_overlap_m;
        if gap >= p.return_signal_position_m {
            return err("stroke_signal_position_m", p.stroke_signal_position_m,
                format!("plus signal_hole_diameter_m and signal_overlap_m ({gap} m in all) must stay below return_signal_position_m ({} m)",
                    p.return_signal_position_m));
        }
        if p.stroke_signal_position_m >= p.max_stroke_m {
            return err("stroke_signal_position_m", p.stroke_signal_position_m,
                format!("must be less than max_stroke_m ({} m)", p.max_stroke_m));
        }
        if p.spool_overlap_m >= p.spool_stroke_m {
            return err("spool_overlap_m", p.spool_overlap_m,
                format!("must be less than spool_stroke_m ({} m) or the valve never opens", p.spool_stroke_m));
        }
        if 2.0 * p.cushion_length_m >= p.spool_stroke_m {
            return err("cushion_length_m", p.cushion_length_m,
                format!("must be less than half of spool_stroke_m ({} m)", p.spool_stroke_m));
        }
        if p.return_back_pressure_Pa >= p.relief_pressure_Pa {
            return err("relief_pressure_Pa", p.relief_pressure_Pa,
                format!("must exceed return_back_pressure_Pa ({} Pa)", p.return_back_pressure_Pa));
        }
        Ok(())
    }

    /// The spec of a parameter by canonical name.
    pub fn spec(name: &str) -> Option<&'static ParamSpec> {
        SPECS.iter().find(|s| s.name == name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_unique_and_symbols_unique() {
        let mut names: Vec<_> = SPECS.iter().map(|s| s.name).collect();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), SPECS.len());
        let mut syms: Vec<_> = SPECS.iter().map(|s| s.symbol).filter(|s| !s.is_empty()).collect();
        let n = syms.len();
        syms.sort();
        syms.dedup();
        assert_eq!(syms.len(), n);
    }

    #[test]
    fn range_rule_names_value_and_bounds() {
        let spec = Params::spec("piston_mass_kg").unwrap();
        let e = spec.check(-1.0).unwrap_err();
        assert_eq!(e.name, "piston_mass_kg");
        assert!(e.rule.contains("(0, 1000]"), "{}", e.rule);
        assert!(spec.check(f64::NAN).unwrap_err().rule.contains("finite"));
        assert!(spec.check(11.5).is_ok());
    }

    #[test]
    fn a_choice_is_an_option_index() {
        for spec in SPECS.iter().filter(|s| !s.options.is_empty()) {
            // the range is exactly the option indices
            assert_eq!((spec.min, spec.max, spec.min_exclusive), (0.0, (spec.options.len() - 1) as f64, false), "{}", spec.name);
            assert!(spec.check(0.5).unwrap_err().rule.starts_with("must be one of"));
            assert!(spec.check(spec.max + 1.0).is_err());
            assert_eq!(spec.option(spec.max), spec.options.last().copied());
        }
        assert!(Params::spec("valve_topology").is_some_and(|s| s.options.contains(&"double_pilot")));
    }

    #[test]
    fn a_count_is_a_whole_number() {
        let spec = Params::spec("passage_count").unwrap();
        assert!(spec.integer && spec.options.is_empty());
        assert!(spec.check(2.0).is_ok());
        let e = spec.check(1.5).unwrap_err();
        assert!(e.rule.starts_with("must be a whole number in [1, 16]"), "{}", e.rule);
        assert!(spec.check(0.0).is_err());
    }
}

/// A complete parameter set for the core's own unit tests (the paper's values and the
/// assumptions of the shipped reference drill). The shipped, documented set is
/// `python/rockdrill/data/reference.toml`; the Python tests check the full model with it.
#[doc(hidden)]
pub fn test_drill() -> Params {
    let mm = 1e-3;
    Params {
        oil_density_kg_m3: 850.0, oil_viscosity_Pa_s: 3.893e-2, oil_bulk_modulus_Pa: 700e6,
        entrained_air_fraction: 1e-3, discharge_coefficient: 0.6, orifice_critical_reynolds: 12.0,
        orifice_min_transition_pressure_Pa: 1e4,
        pump_flow_m3_s: 140.0 / 60_000.0, relief_pressure_Pa: 20e6, relief_override_Pa: 1.5e6,
        supply_volume_m3: 0.5e-3, return_volume_m3: 0.5e-3, return_line_drop_Pa: 2e6, return_line_law: 0.0, return_back_pressure_Pa: 0.0,
        hp_precharge_Pa: 6e6, hp_volume_m3: 208e-6, lp_precharge_Pa: 1.5e6, lp_volume_m3: 208e-6,
        acc_line_diameter_m: 16.0 * mm, acc_line_length_m: 50.0 * mm, acc_line_friction_factor: 0.04,
        acc_line_minor_loss: 1.5, gas_polytropic_exponent: 1.4, acc_min_gas_fraction: 0.1, acc_screen_volume_m3: 1e-6,
        piston_mass_kg: 11.5, front_collar_diameter_m: 83.0 * mm, front_rod_diameter_m: 78.0 * mm,
        rear_collar_diameter_m: 81.0 * mm, rear_rod_diameter_m: 75.0 * mm,
        front_collar_length_m: 47.5 * mm, front_rod_fit_length_m: 27.0 * mm, rear_collar_length_m: 81.0 * mm,
        rear_rod_fit_length_m: 43.0 * mm, front_collar_clearance_m: 0.01 * mm, front_rod_clearance_m: 0.01 * mm,
        rear_collar_clearance_m: 0.01 * mm, rear_rod_clearance_m: 0.01 * mm, eccentricity: 0.9,
        piston_clamping_coefficient: 0.209, piston_clamping_law: 1.0, clamping_wedge_coefficient: 0.16, fit_shear_law: 1.0,
        friction_coefficient: 0.05, seal_width_m: 6.1 * mm,
        seal_pressure_coefficient: 0.1, seal_preload_pressure_Pa: 1e6, seal_breakaway_ratio: 1.3,
        stribeck_velocity_m_s: 0.05, friction_smoothing_velocity_m_s: 0.01,
        front_dead_volume_m3: 15e-6, rear_dead_volume_m3: 15e-6, max_stroke_m: 57.0 * mm,
        rear_stop_stiffness_N_m: 1e9, rear_stop_damping_s_m: 0.5, inclination_deg: 0.0,
        return_signal_position_m: 28.5 * mm, stroke_signal_position_m: 8.0 * mm, signal_hole_diameter_m: 3.0 * mm,
        signal_overlap_m: 0.5 * mm, pilot_dead_volume_m3: 2e-6,
        valve_topology: 0.0, spool_mass_kg: 0.5, spool_large_diameter_m: 37.0 * mm, spool_small_diameter_m: 35.0 * mm,
        control_area_m2: 226.2e-6, control_land_length_m: 5.0 * mm,
        spool_stroke_m: 6.0 * mm, spool_overlap_m: 0.5 * mm, spool_land_length_m: 8.0 * mm,
        spool_clearance_m: 0.05 * mm, valve_clamping_coefficient: 0.261, spool_jet_angle_deg: 69.0,
        valve_port_diameter_m: 20.0 * mm, valve_chamber_volume_m3: 8e-6,
        cushion_land_length_m: 5.0 * mm, cushion_clearance_m: 0.05 * mm, cushion_length_m: 1.0 * mm,
        spool_stop_stiffness_N_m: 1e8, spool_stop_damping_s_m: 0.5,
        passage_model: 0.0, passage_diameter_m: 10.0 * mm, passage_length_m: 100.0 * mm, passage_friction_factor: 0.1, passage_minor_loss: 1.5,
        passage_flow_law: 1.0, passage_count: 1.0, passage_roughness_m: 5e-6,
        steel_youngs_modulus_Pa: 210e9, steel_density_kg_m3: 7850.0, shank_diameter_m: 50.0 * mm,
        contact_model: 0.0, shank_length_m: 0.55, rock_stiffness_N_m: 1.5e9, rock_unloading_factor: 10.0, min_bounce_velocity_m_s: 0.05,
        piston_front_rod_length_m: 84.0 * mm, rod_length_m: 0.0, rod_diameter_m: 45.0 * mm, coupling_length_m: 0.2,
        coupling_diameter_m: 63.0 * mm, bit_mass_kg: 0.0, feed_force_N: 0.0, gauge_position_m: 0.275, wave_cell_length_m: 2.0 * mm,
    }
}

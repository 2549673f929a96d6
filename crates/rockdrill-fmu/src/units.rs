//! A unit in the core's pint spelling ("kg/m^3", "Pa*s", "m^3/s") as the FMI base-unit
//! exponents a host converts with (the `<BaseUnit>` of modelDescription.xml).

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BaseUnit {
    pub kg: i32,
    pub m: i32,
    pub s: i32,
    pub rad: i32,
    /// Value in SI = factor * value in this unit.
    pub factor: f64,
}

const ONE: BaseUnit = BaseUnit { kg: 0, m: 0, s: 0, rad: 0, factor: 1.0 };

fn symbol(name: &str) -> Option<BaseUnit> {
    let u = |kg, m, s| BaseUnit { kg, m, s, ..ONE };
    Some(match name {
        "m" => u(0, 1, 0),
        "kg" => u(1, 0, 0),
        "s" => u(0, 0, 1),
        "Pa" => u(1, -1, -2),
        "N" => u(1, 1, -2),
        "J" => u(1, 2, -2),
        "W" => u(1, 2, -3),
        "Hz" => u(0, 0, -1),
        "rad" => BaseUnit { rad: 1, ..ONE },
        "deg" => BaseUnit { rad: 1, factor: std::f64::consts::PI / 180.0, ..ONE },
        _ => return None,
    })
}

impl BaseUnit {
    fn times(self, other: BaseUnit, power: i32) -> BaseUnit {
        BaseUnit {
            kg: self.kg + power * other.kg,
            m: self.m + power * other.m,
            s: self.s + power * other.s,
            rad: self.rad + power * other.rad,
            factor: self.factor * other.factor.powi(power),
        }
    }
}

/// Parses `a*b^n/c*d`: factors joined by `*`, everything after a `/` divides.
pub fn base_unit(unit: &str) -> Result<BaseUnit, String> {
    let mut out = ONE;
    for (k, part) in unit.split('/').enumerate() {
        let sign = if k == 0 { 1 } else { -1 };
        for factor in part.split('*') {
            let (name, power) = match factor.split_once('^') {
                Some((n, p)) => (n, p.parse::<i32>().map_err(|_| format!("unit '{unit}': bad exponent in '{factor}'"))?),
                None => (factor, 1),
            };
            let b = symbol(name.trim()).ok_or_else(|| format!("unit '{unit}': unknown symbol '{name}'"))?;
            out = out.times(b, sign * power);
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn compound_units_reduce_to_base_exponents() {
        assert_eq!(base_unit("Pa*s").unwrap(), BaseUnit { kg: 1, m: -1, s: -1, ..ONE });
        assert_eq!(base_unit("m^3/s").unwrap(), BaseUnit { m: 3, s: -1, ..ONE });
        assert_eq!(base_unit("kg/m^3").unwrap(), BaseUnit { kg: 1, m: -3, ..ONE });
        assert_eq!(base_unit("N/m").unwrap(), BaseUnit { kg: 1, s: -2, ..ONE });
        assert!((base_unit("deg").unwrap().factor - 0.017453292519943295).abs() < 1e-18);
        assert!(base_unit("furlong").unwrap_err().contains("furlong"));
    }

    #[test]
    fn every_parameter_unit_is_known() {
        for spec in rockdrill_core::SPECS.iter().filter(|s| !s.unit.is_empty()) {
            base_unit(spec.unit).unwrap_or_else(|e| panic!("{}: {e}", spec.name));
        }
    }
}

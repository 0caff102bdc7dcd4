//! The published numbers of Sayed, Frederking & Barker (ISOPE 2000), in one place: Table 1
//! (maximum force per shape at base conditions), Table 2 (the shape coefficients S of Eq. 4.4),
//! Eq. 4.4 with its exponents (Eqs. 4.1-4.3), and the Kulluk field data the paper quotes in
//! section 4 (Wright 1999). The study, the Kulluk validation and the report compare with these;
//! nothing is tuned to them.

use icepic_solver::scene::Shape;

/// Table 1: the maximum force at base conditions (h = 1 m, phi = 40 deg, V = 0.5 m/s), MN.
pub fn table1_peak_mn(shape: Shape) -> f64 {
    match shape {
        Shape::Square => 0.502,
        Shape::Octagon => 0.452,
        Shape::Circle => 0.424,
        Shape::Diamond => 0.399,
        Shape::RotatedSquare => 0.490,
    }
}

/// Table 2: the shape coefficient S of Eq. 4.4, MN.
pub fn table2_shape_coefficient(shape: Shape) -> f64 {
    match shape {
        Shape::Square => 0.30,
        Shape::Octagon => 0.27,
        Shape::Circle => 0.25,
        Shape::Diamond => 0.24,
        Shape::RotatedSquare => 0.29,
    }
}

/// The structures of Tables 1 and 2 as the paper names them (every one 100 m wide, the rotated
/// square's 100 m side presenting 141 m).
pub fn structure_name(shape: Shape) -> &'static str {
    match shape {
        Shape::Square => "Square, 100 m wide",
        Shape::Octagon => "Octagon, 100 m wide",
        Shape::Circle => "Circle, 100 m wide",
        Shape::Diamond => "Diamond, 100 m wide",
        Shape::RotatedSquare => "Rotated square, 141 m wide",
    }
}

/// Eq. 4.1: F ~ h^1.67.
pub const H_EXPONENT: f64 = 1.67;
/// Eq. 4.2: F ~ (sin phi / sin 40 deg)^1.8.
pub const PHI_EXPONENT: f64 = 1.8;
/// Eq. 4.3: F ~ exp(1.07 V).
pub const V_COEFFICIENT: f64 = 1.07;

/// The base conditions of section 4, around which Figs. 7-9 vary one parameter at a time:
/// h (m), phi (deg), V (m/s).
pub const BASE_H: f64 = 1.0;
pub const BASE_PHI: f64 = 40.0;
pub const BASE_V: f64 = 0.5;

/// sin phi / sin 40 deg, the friction term of Eq. 4.2.
pub fn phi_ratio(phi_deg: f64) -> f64 {
    phi_deg.to_radians().sin() / BASE_PHI.to_radians().sin()
}

/// Eq. 4.4 (MN): F = S exp(1.07 V) h^1.67 (sin phi / sin 40 deg)^1.8, phi in degrees, V in m/s,
/// h in m.
pub fn eq44(s: f64, h: f64, phi_deg: f64, v: f64) -> f64 {
    s * (V_COEFFICIENT * v).exp() * h.powf(H_EXPONENT) * phi_ratio(phi_deg).powf(PHI_EXPONENT)
}

/// The Kulluk (section 4, after Wright 1999): a circular unit 70 m wide at the waterline in
/// managed ice, h = 2 m, drifting at 0.25-0.50 m/s; the paper evaluates Eq. 4.4 for it with
/// phi = 30 deg and the 100 m circle's S unchanged.
pub mod kulluk {
    /// Waterline diameter (m).
    pub const WIDTH_M: f64 = 70.0;
    /// Managed ice thickness (m).
    pub const THICKNESS_M: f64 = 2.0;
    /// The friction angle the paper uses for it (deg).
    pub const FRICTION_ANGLE_DEG: f64 = 30.0;
    /// The drift speeds of the field data (m/s).
    pub const SPEED_RANGE: (f64, f64) = (0.25, 0.5);
    /// The measured mooring forces, "less than 0.8 to 1.0 MN".
    pub const FORCE_RANGE_MN: (f64, f64) = (0.8, 1.0);
    /// The paper's Eq. 4.4 estimate at the two ends of the speed range, "0.66 MN to 0.86 MN".
    pub const EQ44_ESTIMATE_MN: (f64, f64) = (0.66, 0.86);
    pub const FIELD_SOURCE: &str = "Kulluk mooring forces in managed ice, 'less than 0.8 to 1.0 MN' (Wright 1999, as quoted in Sayed et al. 2000, section 4)";
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The paper's own numbers: Eq. 4.4 with S = 0.25 gives 0.66 and 0.86 MN for the Kulluk
    /// (h = 2 m, phi = 30 deg, V = 0.25 and 0.5 m/s), to the two digits printed (half a unit of
    /// the last digit).
    #[test]
    fn eq44_reproduces_the_papers_kulluk_estimate() {
        let s = table2_shape_coefficient(Shape::Circle);
        let (v0, v1) = kulluk::SPEED_RANGE;
        let (e0, e1) = kulluk::EQ44_ESTIMATE_MN;
        assert!((eq44(s, kulluk::THICKNESS_M, kulluk::FRICTION_ANGLE_DEG, v0) - e0).abs() < 0.005);
        assert!((eq44(s, kulluk::THICKNESS_M, kulluk::FRICTION_ANGLE_DEG, v1) - e1).abs() < 0.005);
    }
}

//! Ice pressure, Eq. 2.5: p = P* h exp(-K (1 - A)), a vertically integrated mean normal
//! stress (N/m), compressive positive. Zero where there is no ice.

use crate::particle_to_grid::IceFields;
use crate::scene::Rheology;

pub fn pressure(r: &Rheology, fields: &IceFields, out: &mut [f64]) {
    for (c, p) in out.iter_mut().enumerate() {
        let (a, h) = (fields.concentration[c], fields.thickness[c]);
        *p = if a > 0.0 { r.p_star * h * (-r.k * (1.0 - a)).exp() } else { 0.0 };
    }
}

//! Ice pressure, Eq. 2.5: p = P* h exp(-K (1 - A)), a vertically integrated mean normal
//! stress (N/m), compressive positive. Zero where there is no ice.

use crate::particle_to_grid::IceFields;
use crate::planted::{self, Bug};
use crate::scene::Rheology;

pub fn pressure(r: &Rheology, fields: &IceFields, out: &mut [f64]) {
    let p_star = if planted::is(Bug::PStarOnePercent) { 1.01 * r.p_star } else { r.p_star };
    let k = if planted::is(Bug::KOffByOne) { r.k + 1.0 } else { r.k };
    for (c, p) in out.iter_mut().enumerate() {
        let (a, h) = (fields.concentration[c], fields.thickness[c]);
        *p = if a > 0.0 { p_star * h * (-k * (1.0 - a)).exp() } else { 0.0 };
    }
}

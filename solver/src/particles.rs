//! The PIC particles (section 2.1, App. A): each carries an area and a volume; its thickness is
//! volume/area. They are computational constructs, not floes. Stored as a struct of arrays.

use crate::scene::Scene;
use crate::structure;

#[derive(Debug, Clone, Default, PartialEq)]
pub struct Particles {
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    /// Area (m^2); lowered by the ridging correction, never raised.
    pub area: Vec<f64>,
    /// Volume (m^3); constant for the life of a particle.
    pub volume: Vec<f64>,
}

impl Particles {
    pub fn len(&self) -> usize {
        self.x.len()
    }
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }
    /// Total volume (m^3), compensated sum: the mass check compares it at 1e-12 relative over
    /// ~1e5 particles, where a plain running sum can lose ~1e-12.
    pub fn total_volume(&self) -> f64 {
        compensated_sum(self.volume.iter().copied())
    }
    pub fn total_area(&self) -> f64 {
        compensated_sum(self.area.iter().copied())
    }

    /// Initial placement (section 3): a regular lattice over the ice rectangle with about
    /// `particles_per_cell * concentration` particles per cell, so that every particle has the
    /// area of 1/particles_per_cell of a cell. The lattice is symmetric about the rectangle's
    /// centre lines. Particles inside a structure are left out (the paper's ice from
    /// node 30 overlaps the structure).
    pub fn initial(scene: &Scene) -> Particles {
        let ice = &scene.ice;
        let dx = scene.domain.cell_size;
        let (y0, y1) = scene.ice_y_range();
        let (lx, ly) = (ice.x_max - ice.x_min, y1 - y0);
        let mut p = Particles::default();
        if lx <= 0.0 || ly <= 0.0 {
            return p;
        }
        let spacing = dx / (ice.particles_per_cell * ice.concentration).sqrt();
        let (cols, rows) = (((lx / spacing).round() as usize).max(1), ((ly / spacing).round() as usize).max(1));
        let (sx, sy) = (lx / cols as f64, ly / rows as f64);
        let area = ice.concentration * sx * sy;
        let structures = scene.structures();
        for a in 0..cols {
            let x = ice.x_min + (a as f64 + 0.5) * sx;
            for b in 0..rows {
                let y = y0 + (b as f64 + 0.5) * sy;
                if structures.iter().any(|s| structure::contains(s, x, y)) {
                    continue;
                }
                p.x.push(x);
                p.y.push(y);
                p.area.push(area);
                p.volume.push(area * ice.thickness);
            }
        }
        p
    }

    /// Keep the particles for which `keep` is true, in order.
    pub fn retain(&mut self, keep: &[bool]) {
        let mut k = 0;
        for n in 0..self.len() {
            if keep[n] {
                self.x[k] = self.x[n];
                self.y[k] = self.y[n];
                self.area[k] = self.area[n];
                self.volume[k] = self.volume[n];
                k += 1;
            }
        }
        self.x.truncate(k);
        self.y.truncate(k);
        self.area.truncate(k);
        self.volume.truncate(k);
    }
}

/// Neumaier's compensated summation: the error of the sum is O(eps), not O(n eps).
pub fn compensated_sum(values: impl Iterator<Item = f64>) -> f64 {
    let (mut sum, mut c) = (0.0f64, 0.0f64);
    for x in values {
        let t = sum + x;
        c += if sum.abs() >= x.abs() { (sum - t) + x } else { (x - t) + sum };
        sum = t;
    }
    sum + c
}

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
    /// Velocity (m/s) the particle carries as momentum when the scene transports momentum on
    /// the particles (`solver.momentum_transport = "particles"`, see
    /// [`crate::particle_momentum`]); empty otherwise.
    pub u: Vec<f64>,
    pub v: Vec<f64>,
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

    /// Initial placement (section 3: "Particles were initially placed at approximately equal
    /// intervals for each grid cell"; "Lower concentration values of a cell were represented by
    /// proportionally fewer particles"). Cell by cell: every cell that the ice rectangle
    /// overlaps receives n = max(1, round(particles_per_cell A f)) particles, f the fraction of
    /// the cell inside the rectangle, laid out by [`cell_pattern`] over that overlap, each with
    /// area A (overlap area) / n. So every particle of a full cell has the area A dx^2 / n, the
    /// rectangle holds exactly A times its area, and the count per cell does not depend on
    /// where a global lattice happens to fall (a lattice of spacing dx / sqrt(ppc A), which this
    /// replaces, printed a cell-scale pattern of +-0.05 on A = 0.8 at 8 per cell).
    ///
    /// Why the grid concentration is then exactly A: Eq. A.6 deposits with tent weights onto
    /// the cell centres. In a block of cells holding the same pattern, the deposit on a cell is
    /// the sum over its own pattern of the tent weights shifted by whole cells, and the shifted
    /// tents sum to one (partition of unity), so the cell receives exactly A dx^2 whatever the
    /// pattern. Next to a wall (y = 0, width) the clamped weights give the whole weight to the
    /// first centre, which also sums to one, because the pattern is symmetric about its cell's
    /// centre lines. Cells next to the rectangle's own edges (beside open water) and partial
    /// cells are smeared by the deposit over one cell, as any tent deposit of an edge must.
    ///
    /// The pattern of each cell is symmetric about the cell's centre lines, so the whole
    /// placement is symmetric about the channel's centre line when the rectangle is.
    /// Particles that fall inside a structure are left out (the paper's ice from node 30
    /// overlaps the structure): a cell cut by a structure keeps the particles outside it, so
    /// its ice area is that of its pattern outside the structure, to within one particle.
    pub fn initial(scene: &Scene) -> Particles {
        let ice = &scene.ice;
        let dx = scene.domain.cell_size;
        let (y0, y1) = scene.ice_y_range();
        let mut p = Particles::default();
        if ice.x_max <= ice.x_min || y1 <= y0 {
            return p;
        }
        let structures = scene.structures();
        let (nx, ny) = scene.cells();
        // Cells overlapping [lo, hi] along one axis, as (index, overlap start, overlap end).
        let spans = |lo: f64, hi: f64, count: usize| -> Vec<(usize, f64, f64)> {
            let first = ((lo / dx).floor().max(0.0) as usize).min(count - 1);
            (first..count)
                .map(|k| (k, (k as f64 * dx).max(lo), ((k + 1) as f64 * dx).min(hi)))
                .take_while(|&(_, a, _)| a < hi)
                .filter(|&(_, a, b)| b > a)
                .collect()
        };
        let (columns, rows) = (spans(ice.x_min, ice.x_max, nx), spans(y0, y1, ny));
        for &(_, ax, bx) in &columns {
            for &(_, ay, by) in &rows {
                let (lx, ly) = (bx - ax, by - ay);
                let fraction = lx * ly / (dx * dx);
                let n = ((ice.particles_per_cell * ice.concentration * fraction).round() as usize).max(1);
                let area = ice.concentration * lx * ly / n as f64;
                for (fx, fy) in cell_pattern(n, lx, ly) {
                    let (x, y) = (ax + fx * lx, ay + fy * ly);
                    if structures.iter().any(|s| structure::contains(s, x, y)) {
                        continue;
                    }
                    p.x.push(x);
                    p.y.push(y);
                    p.area.push(area);
                    p.volume.push(area * ice.thickness);
                }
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
                if !self.u.is_empty() {
                    self.u[k] = self.u[n];
                    self.v[k] = self.v[n];
                }
                k += 1;
            }
        }
        self.x.truncate(k);
        self.y.truncate(k);
        self.area.truncate(k);
        self.volume.truncate(k);
        if !self.u.is_empty() {
            self.u.truncate(k);
            self.v.truncate(k);
        }
    }
}

/// Positions of `n` particles in a cell (or part of one) of size lx by ly, as fractions of its
/// sides: r rows at equal intervals (r near sqrt(n ly / lx), so the spacing is about the same
/// along both axes), each row's particles at equal intervals along it. The row counts are a
/// palindrome and each row is centred, so the pattern is symmetric about both centre lines of
/// the cell; it is the same for every cell of the same size, which is what makes the grid
/// concentration uniform (see [`Particles::initial`]). E.g. n = 5: rows of 2, 1, 2; n = 8:
/// 3, 2, 3; n = 24: five rows of 5, 5, 4, 5, 5.
pub fn cell_pattern(n: usize, lx: f64, ly: f64) -> Vec<(f64, f64)> {
    let ideal = ((n as f64 * ly / lx).sqrt().round() as usize).clamp(1, n.max(1));
    // The nearest row count with a palindromic split: r = 1 and r = n always have one.
    let counts = (0..=n)
        .flat_map(|d| [ideal + d, ideal.wrapping_sub(d)])
        .filter(|&r| (1..=n).contains(&r))
        .find_map(|r| row_counts(n, r))
        .unwrap_or_default();
    let r = counts.len() as f64;
    let mut out = Vec::with_capacity(n);
    for (b, &c) in counts.iter().enumerate() {
        let fy = (b as f64 + 0.5) / r;
        out.extend((0..c).map(|k| ((k as f64 + 0.5) / c as f64, fy)));
    }
    out
}

/// Split n particles over r rows as evenly as possible with counts symmetric about the middle
/// (row b and row r-1-b equal), or `None` when that is impossible (n - r floor(n/r) odd with r
/// even). The rows given one more are spread over the pairs.
fn row_counts(n: usize, r: usize) -> Option<Vec<usize>> {
    let (base, mut extra) = (n / r, n % r);
    let mut counts = vec![base; r];
    if extra % 2 == 1 {
        if r % 2 == 0 {
            return None;
        }
        counts[r / 2] += 1;
        extra -= 1;
    }
    let (pairs, raised) = (r / 2, extra / 2);
    for k in 0..pairs {
        if (k + 1) * raised / pairs > k * raised / pairs {
            counts[k] += 1;
            counts[r - 1 - k] += 1;
        }
    }
    Some(counts)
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

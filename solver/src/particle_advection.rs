//! Particle advection, App. A: velocities from the nodes by the bilinear map (Eq. A.3) and the
//! midpoint rule X(t+dt) = X + u(X + u(X) dt/2) dt (Eq. A.4, A.5), with the grid velocity of
//! the last momentum solve. Then the boundaries of section 2.3: full slip at the walls
//! y = 0 and y = width (a particle that crossed is reflected back inside, x unchanged), and
//! removal at the open edges x = 0 and x = length, with the volume tallied as outflow.

use rayon::prelude::*;

use crate::grid::Grid;
use crate::particles::Particles;
use crate::weights::velocity_at;

/// Particles per parallel task of [`advect`]: a fixed chunking, so the work is split the same
/// way whatever the thread count (each particle's update is its own, so the bits would not
/// change anyway; the chunk only sets the grain, large enough that scheduling costs nothing).
const CHUNK: usize = 4096;

/// Advect every particle by one step; returns the volume that left through the open edges.
/// The positions are updated in parallel (rayon, disjoint chunks); the outflow is summed in
/// particle order afterwards, so the result is bit-identical for any thread count.
pub fn advect(grid: &Grid, u: &[f64], v: &[f64], dt: f64, p: &mut Particles) -> f64 {
    let (length, width) = (grid.length(), grid.width());
    p.x.par_chunks_mut(CHUNK).zip(p.y.par_chunks_mut(CHUNK)).for_each(|(xs, ys)| {
        for (x, y) in xs.iter_mut().zip(ys.iter_mut()) {
            let (x0, y0) = (*x, *y);
            let (u0, v0) = velocity_at(grid, u, v, x0, y0);
            let (xm, ym) = (x0 + 0.5 * dt * u0, (y0 + 0.5 * dt * v0).clamp(0.0, width));
            let (um, vm) = velocity_at(grid, u, v, xm, ym);
            *x = x0 + dt * um;
            *y = reflect(y0 + dt * vm, width);
        }
    });
    let keep: Vec<bool> = p.x.iter().map(|x| (0.0..=length).contains(x)).collect();
    let mut outflow = 0.0;
    for (k, volume) in keep.iter().zip(&p.volume) {
        if !k {
            outflow += volume;
        }
    }
    if outflow > 0.0 {
        p.retain(&keep);
    }
    outflow
}

/// Reflect a coordinate back into [0, width] (full-slip wall).
#[inline]
fn reflect(y: f64, width: f64) -> f64 {
    let y = if y < 0.0 {
        -y
    } else if y > width {
        2.0 * width - y
    } else {
        y
    };
    y.clamp(0.0, width)
}

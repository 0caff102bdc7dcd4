//! Particle advection, App. A: velocities from the nodes by the bilinear map (Eq. A.3) and the
//! midpoint rule X(t+dt) = X + u(X + u(X) dt/2) dt (Eq. A.4, A.5), with the grid velocity of
//! the last momentum solve. Then the boundaries of section 2.3: full slip at the walls
//! y = 0 and y = width (a particle that crossed is reflected back inside, x unchanged), and
//! removal at the open edges x = 0 and x = length, with the volume tallied as outflow.

use crate::grid::Grid;
use crate::particles::Particles;
use crate::weights::velocity_at;

/// Advect every particle by one step; returns the volume that left through the open edges.
pub fn advect(grid: &Grid, u: &[f64], v: &[f64], dt: f64, p: &mut Particles) -> f64 {
    let (length, width) = (grid.length(), grid.width());
    let mut keep = vec![true; p.len()];
    let mut outflow = 0.0;
    for n in 0..p.len() {
        let (x0, y0) = (p.x[n], p.y[n]);
        let (u0, v0) = velocity_at(grid, u, v, x0, y0);
        let (xm, ym) = (x0 + 0.5 * dt * u0, (y0 + 0.5 * dt * v0).clamp(0.0, width));
        let (um, vm) = velocity_at(grid, u, v, xm, ym);
        let x = x0 + dt * um;
        let y = reflect(y0 + dt * vm, width);
        if !(0.0..=length).contains(&x) {
            keep[n] = false;
            outflow += p.volume[n];
        }
        p.x[n] = x;
        p.y[n] = y;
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

//! Claims about the particle advection of App. A: the midpoint rule (Eq. A.4, A.5) with the
//! bilinear velocity map (Eq. A.3), full slip at the side walls and removal at the open ends
//! (section 2.3). A linear velocity field is reproduced exactly by the bilinear map, so the
//! midpoint rule's answer is known in closed form: for U(X) = M X + c one step moves X to
//! X + dt U(X + dt/2 U(X)).

use approx::assert_relative_eq;
use icepic_solver::grid::Grid;
use icepic_solver::particle_advection::advect;
use icepic_solver::particles::Particles;

/// Node velocities of the linear field u = a x + b y + u0, v = c x + d y + v0.
fn linear_field(grid: &Grid, [a, b, c, d]: [f64; 4], [u0, v0]: [f64; 2]) -> (Vec<f64>, Vec<f64>) {
    let (mut u, mut v) = (vec![0.0; grid.nodes()], vec![0.0; grid.nodes()]);
    for i in 0..=grid.nx {
        for j in 0..=grid.ny {
            let (x, y) = grid.node_xy(i, j);
            u[grid.node(i, j)] = a * x + b * y + u0;
            v[grid.node(i, j)] = c * x + d * y + v0;
        }
    }
    (u, v)
}

fn particles(at: &[(f64, f64)]) -> Particles {
    let n = at.len();
    Particles {
        x: at.iter().map(|p| p.0).collect(),
        y: at.iter().map(|p| p.1).collect(),
        area: vec![10.0; n],
        volume: (0..n).map(|k| 10.0 + k as f64).collect(),
        ..Particles::default()
    }
}

#[test]
fn a_step_is_the_midpoint_rule_in_a_velocity_field_that_varies_along_both_axes() {
    let grid = Grid::new(40, 20, 10.0);
    let m = [2e-3, -1e-3, 1.5e-3, -2.5e-3];
    let c = [-0.5, 0.1];
    let (u, v) = linear_field(&grid, m, c);
    let velocity = |x: f64, y: f64| (m[0] * x + m[1] * y + c[0], m[2] * x + m[3] * y + c[1]);
    let start = [(123.0, 87.0), (250.5, 140.25), (333.3, 20.7)];
    let mut p = particles(&start);
    let dt = 4.0;
    let outflow = advect(&grid, &u, &v, dt, &mut p);
    assert_eq!(outflow, 0.0);
    for (k, &(x0, y0)) in start.iter().enumerate() {
        let (u0, v0) = velocity(x0, y0);
        let (um, vm) = velocity(x0 + 0.5 * dt * u0, y0 + 0.5 * dt * v0);
        assert_relative_eq!(p.x[k], x0 + dt * um, max_relative = 1e-13);
        assert_relative_eq!(p.y[k], y0 + dt * vm, max_relative = 1e-13);
        // Not the one-stage (Euler) step: the fields differ by dt^2/2 M U, here > 1e-3 m.
        assert!((p.x[k] - (x0 + dt * u0)).hypot(p.y[k] - (y0 + dt * v0)) > 1e-3);
    }
}

#[test]
fn a_particle_that_crosses_a_side_wall_is_reflected_back_with_x_unchanged() {
    let grid = Grid::new(20, 10, 10.0);
    // Uniform v toward the wall y = 0, and toward y = 100 m for the second case.
    for (v0, y0, expected_y) in [(-1.0, 1.0, 3.0), (1.0, 99.0, 97.0)] {
        let (u, v) = linear_field(&grid, [0.0; 4], [-0.25, v0]);
        let mut p = particles(&[(100.0, y0)]);
        advect(&grid, &u, &v, 4.0, &mut p);
        assert_relative_eq!(p.y[0], expected_y, max_relative = 1e-14);
        assert_relative_eq!(p.x[0], 99.0, max_relative = 1e-14);
    }
}

#[test]
fn particles_that_leave_through_the_open_ends_are_removed_with_their_volume_as_outflow() {
    let grid = Grid::new(20, 10, 10.0);
    let (u, v) = linear_field(&grid, [0.0; 4], [-1.0, 0.0]);
    // Two particles cross the downstream end x = 0; the others stay, in their order.
    let mut p = particles(&[(2.0, 50.0), (50.0, 50.0), (1.0, 20.0), (150.0, 70.0)]);
    let outflow = advect(&grid, &u, &v, 3.0, &mut p);
    assert_eq!(outflow, 10.0 + 12.0, "the volumes of particles 0 and 2");
    assert_eq!(p.x, vec![47.0, 147.0]);
    assert_eq!(p.volume, vec![11.0, 13.0]);
    // And through x = length, against the drift (an opposing wind or a reversed current).
    let (u, v) = linear_field(&grid, [0.0; 4], [1.0, 0.0]);
    let mut p = particles(&[(199.0, 50.0), (100.0, 50.0)]);
    assert_eq!(advect(&grid, &u, &v, 3.0, &mut p), 10.0);
    assert_eq!(p.x, vec![103.0]);
}
